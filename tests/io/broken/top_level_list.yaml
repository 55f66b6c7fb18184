# expect: 3: expected a rulebase: a mapping with keys name, description, inputs, outputs, operators, rules; got a list
# a list where the rulebase mapping belongs
- if theta is PO1 then force is PL

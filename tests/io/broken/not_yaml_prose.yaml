# expect: 3: expected a rulebase: a mapping with keys
# plain prose is a YAML string, not a rulebase
This is not a rulebase at all, just a sentence someone pasted by mistake.

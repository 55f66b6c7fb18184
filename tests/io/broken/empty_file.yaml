# expect: 1: empty file: expected a rulebase

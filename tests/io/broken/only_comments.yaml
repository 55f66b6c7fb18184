# expect: 1: empty file: expected a rulebase
# only comments and blank lines


# expect: 3: missing 'outputs': a mapping of output variables
# no outputs section
name: no-outputs
inputs:
  x:
    range: [0, 1]
    terms: {A: triangle 0 0 1}
rules:
  - if x is A then y is B

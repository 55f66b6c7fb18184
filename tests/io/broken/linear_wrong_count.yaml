# expect: 14: a linear takes 2 (c_1 c_0: one per input, then the constant) parameters, term 'C' has 3
# a first-order TSK consequent with one coefficient too many
name: tsk
inputs:
  x:
    range: [0, 1]
    terms:
      A: triangle 0 0 1
outputs:
  y:
    range: [0, 10]
    terms:
      B: constant 1
      C: linear 2 0.5 1  # <- the error: one input, so "c_1 c_0"
operators: {defuzzifier: wavg}
rules:
  - if x is A then y is B
  - if x is not A then y is C

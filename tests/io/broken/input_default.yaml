# expect: 12: 'default' is only for outputs ('x' is an input)
# a default on an input
name: broken
inputs:
  theta:
    range: [-0.21, 0.21]
    terms:
      NE1: triangle -0.21 -0.21 0
      PO1: triangle 0 0.21 0.21
  x:
    range: [-2.4, 2.4]
    default: 0  # <- the error
    terms:
      NE3: triangle -2.4 -2.4 0
      PO3: triangle 0 2.4 2.4
outputs:
  force:
    range: [-10, 10]
    default: 0
    terms:
      NL: triangle -15 -10 -5
      ZE: triangle -5 0 5
      PL: triangle 5 10 15
operators: {conjunction: softmin, softmin_k: 10, defuzzifier: lmom}
rules:
  - if theta is PO1 then force is PL
  - if theta is NE1 and x is PO3 then force is NL

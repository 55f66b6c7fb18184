# expect: 22: needs defuzzifier 'wavg' or 'wsum'
# constant consequents with a grid/lmom defuzzifier
name: broken
inputs:
  theta:
    range: [-0.21, 0.21]
    terms:
      NE1: triangle -0.21 -0.21 0
      PO1: triangle 0 0.21 0.21
  x:
    range: [-2.4, 2.4]
    terms:
      NE3: triangle -2.4 -2.4 0
      PO3: triangle 0 2.4 2.4
outputs:
  force:
    range: [-10, 10]
    default: 0
    terms:
      NL: constant -10
      ZE: constant 0
      PL: constant 10  # <- the error
operators: {conjunction: softmin, softmin_k: 10, defuzzifier: lmom}
rules:
  - if theta is PO1 then force is PL
  - if theta is NE1 and x is PO3 then force is NL

# expect: 8: bell width a must be > 0
# a generalised bell of negative width
name: bell
inputs:
  x:
    range: [0, 1]
    terms:
      A: bell -0.2 2 0.5  # <- the error
outputs:
  y:
    range: [0, 1]
    terms: {B: triangle 0 1 1}
rules:
  - if x is A then y is B

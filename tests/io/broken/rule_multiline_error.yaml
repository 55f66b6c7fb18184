# expect: 15: unknown term 'HUGE' of 'x' — did you mean 'HIGH'?
# a long rule folded over two lines: the error is still located on its own line
name: folded
inputs:
  x:
    range: [0, 1]
    terms: {LOW: triangle 0 0 1, HIGH: triangle 0 1 1}
outputs:
  y:
    range: [0, 1]
    terms: {B: triangle 0 1 1}
rules:
  - if x is LOW then y is B
  - if x is LOW or
    x is HUGE then y is B

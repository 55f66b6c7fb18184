# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Fuzzy Q-learning (Jouffe 1998) on Gymnasium's MountainCarContinuous-v0: a grid partition of
# the observation [position, velocity] (7 x 7 triangles summing to one, product conjunction)
# and full thrust either way as the candidate actions of every rule; the applied force is the
# strength-weighted sum of the rules' chosen candidates. Term placement is ours (not from the
# paper). The written consequents (push along the velocity, the energy-pumping heuristic) are
# only the starting point of the learned rulebase.
name: fql_mountaincar
description: FQL grid rulebase for MountainCarContinuous-v0 (49 rules, 2 candidate forces a rule)
inputs:
  position:
    range: [-1.2, 0.6]
    terms:
      NL: triangle -1.2 -1.2 -0.9
      NM: triangle -1.2 -0.9 -0.6
      NS: triangle -0.9 -0.6 -0.3
      Z: triangle -0.6 -0.3 0
      PS: triangle -0.3 0 0.3
      PM: triangle 0 0.3 0.6
      PL: triangle 0.3 0.6 0.6
  velocity:
    range: [-0.07, 0.07]
    terms:
      NL: triangle -0.07 -0.07 -0.04667
      NM: triangle -0.07 -0.04667 -0.02333
      NS: triangle -0.04667 -0.02333 0
      Z: triangle -0.02333 0 0.02333
      PS: triangle 0 0.02333 0.04667
      PM: triangle 0.02333 0.04667 0.07
      PL: triangle 0.04667 0.07 0.07
outputs:
  force:
    range: [-1, 1]
    default: 0
    terms:
      left: singleton -1
      right: singleton 1
operators: {conjunction: product, defuzzifier: wavg}
rules:
  - if position is NL and velocity is NL then force is left
  - if position is NL and velocity is NM then force is left
  - if position is NL and velocity is NS then force is left
  - if position is NL and velocity is Z then force is right
  - if position is NL and velocity is PS then force is right
  - if position is NL and velocity is PM then force is right
  - if position is NL and velocity is PL then force is right
  - if position is NM and velocity is NL then force is left
  - if position is NM and velocity is NM then force is left
  - if position is NM and velocity is NS then force is left
  - if position is NM and velocity is Z then force is right
  - if position is NM and velocity is PS then force is right
  - if position is NM and velocity is PM then force is right
  - if position is NM and velocity is PL then force is right
  - if position is NS and velocity is NL then force is left
  - if position is NS and velocity is NM then force is left
  - if position is NS and velocity is NS then force is left
  - if position is NS and velocity is Z then force is right
  - if position is NS and velocity is PS then force is right
  - if position is NS and velocity is PM then force is right
  - if position is NS and velocity is PL then force is right
  - if position is Z and velocity is NL then force is left
  - if position is Z and velocity is NM then force is left
  - if position is Z and velocity is NS then force is left
  - if position is Z and velocity is Z then force is right
  - if position is Z and velocity is PS then force is right
  - if position is Z and velocity is PM then force is right
  - if position is Z and velocity is PL then force is right
  - if position is PS and velocity is NL then force is left
  - if position is PS and velocity is NM then force is left
  - if position is PS and velocity is NS then force is left
  - if position is PS and velocity is Z then force is right
  - if position is PS and velocity is PS then force is right
  - if position is PS and velocity is PM then force is right
  - if position is PS and velocity is PL then force is right
  - if position is PM and velocity is NL then force is left
  - if position is PM and velocity is NM then force is left
  - if position is PM and velocity is NS then force is left
  - if position is PM and velocity is Z then force is right
  - if position is PM and velocity is PS then force is right
  - if position is PM and velocity is PM then force is right
  - if position is PM and velocity is PL then force is right
  - if position is PL and velocity is NL then force is left
  - if position is PL and velocity is NM then force is left
  - if position is PL and velocity is NS then force is left
  - if position is PL and velocity is Z then force is right
  - if position is PL and velocity is PS then force is right
  - if position is PL and velocity is PM then force is right
  - if position is PL and velocity is PL then force is right

# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Individual sensor allocation of a vehicle in a team tracking targets (co-evolutionary
# perception-based RL: Berenji, Vengerov & Ametha). For a candidate target j, vehicle k perceives
#   x1 = sum_n V_n / (1 + d_kn^2)   potential of the targets it expects to track after aligning with j
#   x2 = sum_m 1 / (1 + d_jm^2)     potential of the other vehicles near target j
# and values the choice as sum_k mu_k theta_k; TD(lambda) learns theta1..theta4 (they start at 0).
# The team-motion policy learned alongside it is sensor_motion.yaml.
#
# Ranges and label parameters are ours: six targets of value at most 1 (x1 in [0, 6]) and two
# other vehicles (x2 in [0, 2]).
name: sensor-allocation
description: value of aligning the sensor with a candidate target, from x1 and x2 (4 rules)
inputs:
  x1:
    range: [0, 6]               # ours
    terms:
      SMALL: lshoulder 0 6
      LARGE: rshoulder 0 6
  x2:
    range: [0, 2]               # ours
    terms:
      SMALL: lshoulder 0 2
      LARGE: rshoulder 0 2
outputs:
  value:
    range: [-100, 100]          # ours
    default: 0
    terms:
      theta1: constant 0
      theta2: constant 0
      theta3: constant 0
      theta4: constant 0
operators:
  conjunction: product
  defuzzifier: wsum             # value = sum_k mu_k theta_k
rules:
  - if x1 is SMALL and x2 is SMALL then value is theta1
  - if x1 is SMALL and x2 is LARGE then value is theta2
  - if x1 is LARGE and x2 is SMALL then value is theta3
  - if x1 is LARGE and x2 is LARGE then value is theta4

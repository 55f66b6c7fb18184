# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Individual sensor allocation of a vehicle in a team tracking targets (co-evolutionary
# perception-based RL: Berenji, Vengerov & Ametha). For a candidate target j, vehicle k perceives
#   x1 = sum_n V_n / (1 + d_kn^2)   potential of the targets it expects to track after aligning with j
#   x2 = sum_m 1 / (1 + d_jm^2)     potential of the other vehicles near target j
# and values the choice as sum_k mu_k theta_k; TD(lambda) learns theta1..theta4 (they start at 0).
# The team-motion policy learned alongside it is sensor_motion.yaml.
#
# Ranges and label parameters are ours, fitted to envs/sensor_allocation_v0 (arena of side 2, six
# targets of value V ~ U(0.5, 1.5), 60 degree camera): x1 stays below 3 in practice (95 % below
# 2.4; larger values are clipped to 3, fully LARGE); x2 sums two other vehicles' 1 / (1 + d^2), so
# it lies in [0, 2]. LARGE rises linearly over the range, SMALL = 1 - LARGE.
name: sensor-allocation
description: value of aligning the sensor with a candidate target, from x1 and x2 (4 rules)
inputs:
  x1:
    range: [0, 3]               # ours
    terms:
      SMALL: lshoulder 0 3
      LARGE: rshoulder 0 3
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

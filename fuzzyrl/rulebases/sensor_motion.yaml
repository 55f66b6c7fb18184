# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Team motion policy of a vehicle tracking targets (co-evolutionary perception-based RL: Berenji,
# Vengerov & Ametha), learned alongside sensor_allocation.yaml with a common reward. For a
# candidate location the vehicle perceives
#   y1 = target potential there (sum over targets n of V_n / (1 + d^2))
#   y2 = vehicle potential there (sum over the other vehicles of 1 / (1 + d^2))
# and values moving there as sum_k mu_k theta_k; TD(lambda) learns theta1..theta4 (start 0).
#
# Ranges and label parameters are ours, fitted to envs/sensor_allocation_v0 (arena of side 2, six
# targets of value V ~ U(0.5, 1.5)): the target potential y1 of a location stays below 4 in
# practice (larger values are clipped to 4, fully LARGE); y2 sums two other vehicles'
# 1 / (1 + d^2), so it lies in [0, 2]. LARGE rises linearly over the range, SMALL = 1 - LARGE.
name: sensor-motion
description: value of moving to a candidate location, from target and vehicle potentials (4 rules)
inputs:
  y1:
    range: [0, 4]               # ours
    terms:
      SMALL: lshoulder 0 4
      LARGE: rshoulder 0 4
  y2:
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
  - if y1 is SMALL and y2 is SMALL then value is theta1
  - if y1 is SMALL and y2 is LARGE then value is theta2
  - if y1 is LARGE and y2 is SMALL then value is theta3
  - if y1 is LARGE and y2 is LARGE then value is theta4

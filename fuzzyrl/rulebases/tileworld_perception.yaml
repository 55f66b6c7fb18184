# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Perception rules of a coordinating Tileworld agent (MAC-FRL: Vengerov, Berenji & Vengerov 2002).
# For each neighbouring cell L_i the agent perceives the demand potential (sum over demand sources
# j of V_j / (1 + d_ij^2)) and the agent potential (the same with the other agents as sources, each
# of value 1). Rule k: IF demand potential is ... and agent potential is ... THEN the Q-value of
# moving to L_i is q_k; Q^i = sum_k mu_k q_k. Fuzzy Q-learning learns q1..q4 (they start at 0).
#
# Ranges and label parameters are ours, fitted to envs/tileworld_v0 (source values V ~ U(0.5, 1),
# 10 sources on 20 x 20 cells): the demand potential of a cell is below 0.35 95 % of the time and
# rarely above 1 (a fresh source on the cell itself), so its range is [0, 1] (larger values are
# clipped to 1, fully LARGE); the agent potential is 1 for another agent on the cell, 0.5 next to
# it (1/(1+d^2)), so its range is [0, 1] too. LARGE rises linearly over the range, SMALL = 1 - LARGE.
name: tileworld-perception
description: Tileworld agent, Q of moving to a cell from its demand and agent potentials (4 rules)
inputs:
  demand_potential:
    range: [0, 1]               # ours
    terms:
      SMALL: lshoulder 0 1
      LARGE: rshoulder 0 1
  agent_potential:
    range: [0, 1]               # ours
    terms:
      SMALL: lshoulder 0 1
      LARGE: rshoulder 0 1
outputs:
  q:
    range: [-100, 100]          # ours: bounds of the learned Q-values
    default: 0
    terms:
      q1: constant 0
      q2: constant 0
      q3: constant 0
      q4: constant 0
operators:
  conjunction: product
  defuzzifier: wsum             # Q = sum_k mu_k q_k (the strengths of the 4 rules sum to 1)
rules:
  - if demand_potential is SMALL and agent_potential is SMALL then q is q1
  - if demand_potential is SMALL and agent_potential is LARGE then q is q2
  - if demand_potential is LARGE and agent_potential is SMALL then q is q3
  - if demand_potential is LARGE and agent_potential is LARGE then q is q4

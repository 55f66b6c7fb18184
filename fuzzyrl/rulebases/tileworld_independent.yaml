# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Perception rules of an independent Tileworld agent (MAC-FRL: Vengerov, Berenji & Vengerov 2002):
# the coordinating agent's rules (tileworld_perception.yaml) without the agent potential, so the
# agent does not perceive its team. For each neighbouring cell L_i the agent perceives the demand
# potential (sum over demand sources j of V_j / (1 + d_ij^2)). Rule k: IF demand potential is ...
# THEN the Q-value of moving to L_i is q_k; Q^i = sum_k mu_k q_k. Fuzzy Q-learning learns q1, q2
# (they start at 0).
#
# Range and label parameters are ours, the same as the coordinating agent's (see there).
name: tileworld-independent
description: independent Tileworld agent, Q of moving to a cell from its demand potential (2 rules)
inputs:
  demand_potential:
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
operators:
  conjunction: product
  defuzzifier: wsum             # Q = sum_k mu_k q_k (the strengths of the 2 rules sum to 1)
rules:
  - if demand_potential is SMALL then q is q1
  - if demand_potential is LARGE then q is q2

# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Perception rules of a coordinating Tileworld agent (MAC-FRL: Vengerov, Berenji & Vengerov 2002).
# For each neighbouring cell L_i the agent perceives the demand potential (sum over demand sources
# j of V_j / (1 + d_ij^2)) and the agent potential (the same with the other agents as sources, each
# of value 1). Rule k: IF demand potential is ... and agent potential is ... THEN the Q-value of
# moving to L_i is q_k; Q^i = sum_k mu_k q_k. Fuzzy Q-learning learns q1..q4 (they start at 0).
#
# Ranges and label parameters are ours: demand potential in [0, 10], agent potential in [0, 4]
# (four other agents at most on the cell).
name: tileworld-perception
description: Tileworld agent, Q of moving to a cell from its demand and agent potentials (4 rules)
inputs:
  demand_potential:
    range: [0, 10]              # ours
    terms:
      SMALL: lshoulder 0 10
      LARGE: rshoulder 0 10
  agent_potential:
    range: [0, 4]               # ours
    terms:
      SMALL: lshoulder 0 4
      LARGE: rshoulder 0 4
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
  defuzzifier: wsum             # Q = sum_k mu_k q_k (not normalised, as in the paper)
rules:
  - if demand_potential is SMALL and agent_potential is SMALL then q is q1
  - if demand_potential is SMALL and agent_potential is LARGE then q is q2
  - if demand_potential is LARGE and agent_potential is SMALL then q is q3
  - if demand_potential is LARGE and agent_potential is LARGE then q is q4

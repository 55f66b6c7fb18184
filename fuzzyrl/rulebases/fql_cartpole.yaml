# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# Fuzzy Q-learning (Jouffe 1998) on Gymnasium's CartPole-v1: a grid partition of the observation
# [x, x_dot, theta, theta_dot] (triangles that sum to one on every input, product conjunction,
# so the rule strengths are a partition of unity) and the two pushes as the candidate actions of
# every rule. Ranges and term placement are ours (not from the paper); the observation is clipped
# to the ranges. Every input has an even number of terms, so that no term peaks at 0: with a term
# at 0 (N, Z, P), the rule of the upright state outweighs all others near balance and its one
# choice is the push there (FQL then stalls: docs/results.md, FQL CartPole-v1).
# The consequents written here are only the starting point of the learned rulebase: FQL learns
# which candidate each rule prefers.
name: fql_cartpole
description: FQL grid rulebase for CartPole-v1 (64 rules, 2 candidate actions a rule)
inputs:
  x:
    range: [-2.4, 2.4]  # m
    terms:
      N: triangle -2.4 -2.4 2.4
      P: triangle -2.4 2.4 2.4
  x_dot:
    range: [-2, 2]  # m/s
    terms:
      N: triangle -2 -2 2
      P: triangle -2 2 2
  theta:
    range: [-0.21, 0.21]  # rad (failure beyond 0.2095)
    terms:
      NL: triangle -0.21 -0.21 -0.07
      NS: triangle -0.21 -0.07 0.07
      PS: triangle -0.07 0.07 0.21
      PL: triangle 0.07 0.21 0.21
  theta_dot:
    range: [-2, 2]  # rad/s
    terms:
      NL: triangle -2 -2 -0.666667
      NS: triangle -2 -0.666667 0.666667
      PS: triangle -0.666667 0.666667 2
      PL: triangle 0.666667 2 2
outputs:
  push:
    range: [0, 1]
    default: 0
    terms:
      left: singleton 0    # action 0 of CartPole-v1
      right: singleton 1   # action 1
operators: {conjunction: product, defuzzifier: wavg}
rules:
  - if x is N and x_dot is N and theta is NL and theta_dot is NL then push is left
  - if x is N and x_dot is N and theta is NL and theta_dot is NS then push is left
  - if x is N and x_dot is N and theta is NL and theta_dot is PS then push is left
  - if x is N and x_dot is N and theta is NL and theta_dot is PL then push is left
  - if x is N and x_dot is N and theta is NS and theta_dot is NL then push is left
  - if x is N and x_dot is N and theta is NS and theta_dot is NS then push is left
  - if x is N and x_dot is N and theta is NS and theta_dot is PS then push is left
  - if x is N and x_dot is N and theta is NS and theta_dot is PL then push is left
  - if x is N and x_dot is N and theta is PS and theta_dot is NL then push is left
  - if x is N and x_dot is N and theta is PS and theta_dot is NS then push is left
  - if x is N and x_dot is N and theta is PS and theta_dot is PS then push is right
  - if x is N and x_dot is N and theta is PS and theta_dot is PL then push is right
  - if x is N and x_dot is N and theta is PL and theta_dot is NL then push is left
  - if x is N and x_dot is N and theta is PL and theta_dot is NS then push is left
  - if x is N and x_dot is N and theta is PL and theta_dot is PS then push is right
  - if x is N and x_dot is N and theta is PL and theta_dot is PL then push is right
  - if x is N and x_dot is P and theta is NL and theta_dot is NL then push is left
  - if x is N and x_dot is P and theta is NL and theta_dot is NS then push is left
  - if x is N and x_dot is P and theta is NL and theta_dot is PS then push is left
  - if x is N and x_dot is P and theta is NL and theta_dot is PL then push is left
  - if x is N and x_dot is P and theta is NS and theta_dot is NL then push is left
  - if x is N and x_dot is P and theta is NS and theta_dot is NS then push is left
  - if x is N and x_dot is P and theta is NS and theta_dot is PS then push is left
  - if x is N and x_dot is P and theta is NS and theta_dot is PL then push is left
  - if x is N and x_dot is P and theta is PS and theta_dot is NL then push is left
  - if x is N and x_dot is P and theta is PS and theta_dot is NS then push is left
  - if x is N and x_dot is P and theta is PS and theta_dot is PS then push is right
  - if x is N and x_dot is P and theta is PS and theta_dot is PL then push is right
  - if x is N and x_dot is P and theta is PL and theta_dot is NL then push is left
  - if x is N and x_dot is P and theta is PL and theta_dot is NS then push is left
  - if x is N and x_dot is P and theta is PL and theta_dot is PS then push is right
  - if x is N and x_dot is P and theta is PL and theta_dot is PL then push is right
  - if x is P and x_dot is N and theta is NL and theta_dot is NL then push is left
  - if x is P and x_dot is N and theta is NL and theta_dot is NS then push is left
  - if x is P and x_dot is N and theta is NL and theta_dot is PS then push is left
  - if x is P and x_dot is N and theta is NL and theta_dot is PL then push is left
  - if x is P and x_dot is N and theta is NS and theta_dot is NL then push is left
  - if x is P and x_dot is N and theta is NS and theta_dot is NS then push is left
  - if x is P and x_dot is N and theta is NS and theta_dot is PS then push is left
  - if x is P and x_dot is N and theta is NS and theta_dot is PL then push is left
  - if x is P and x_dot is N and theta is PS and theta_dot is NL then push is left
  - if x is P and x_dot is N and theta is PS and theta_dot is NS then push is left
  - if x is P and x_dot is N and theta is PS and theta_dot is PS then push is right
  - if x is P and x_dot is N and theta is PS and theta_dot is PL then push is right
  - if x is P and x_dot is N and theta is PL and theta_dot is NL then push is left
  - if x is P and x_dot is N and theta is PL and theta_dot is NS then push is left
  - if x is P and x_dot is N and theta is PL and theta_dot is PS then push is right
  - if x is P and x_dot is N and theta is PL and theta_dot is PL then push is right
  - if x is P and x_dot is P and theta is NL and theta_dot is NL then push is left
  - if x is P and x_dot is P and theta is NL and theta_dot is NS then push is left
  - if x is P and x_dot is P and theta is NL and theta_dot is PS then push is left
  - if x is P and x_dot is P and theta is NL and theta_dot is PL then push is left
  - if x is P and x_dot is P and theta is NS and theta_dot is NL then push is left
  - if x is P and x_dot is P and theta is NS and theta_dot is NS then push is left
  - if x is P and x_dot is P and theta is NS and theta_dot is PS then push is left
  - if x is P and x_dot is P and theta is NS and theta_dot is PL then push is left
  - if x is P and x_dot is P and theta is PS and theta_dot is NL then push is left
  - if x is P and x_dot is P and theta is PS and theta_dot is NS then push is left
  - if x is P and x_dot is P and theta is PS and theta_dot is PS then push is right
  - if x is P and x_dot is P and theta is PS and theta_dot is PL then push is right
  - if x is P and x_dot is P and theta is PL and theta_dot is NL then push is left
  - if x is P and x_dot is P and theta is PL and theta_dot is NS then push is left
  - if x is P and x_dot is P and theta is PL and theta_dot is PS then push is right
  - if x is P and x_dot is P and theta is PL and theta_dot is PL then push is right

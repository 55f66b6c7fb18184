# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# The ACFRL actor for wireless transmitter power control (Berenji & Vengerov; the fuzzy RL
# tutorial's six rules): the transmit power as a function of the buffer backlog and the channel
# interference. A zero-order Takagi-Sugeno-Kang rulebase: each rule's consequent is a constant
# p1..p6, and the power is their average weighted by the rule strengths. ACFRL learns p1..p6.
#
# Ranges and label parameters are ours (not published): a buffer of 20 packets, interference
# uniform in [0.1, 1] (success probability of a slot 1 - exp(-power / interference)). The start
# p_k = 1 is flat; Bambos & Kandukuri's optimal policy is hump-shaped in the interference, with a
# hump that grows with the backlog.
name: power-control-actor
description: ACFRL actor for transmitter power control (backlog x interference -> power, 6 rules)
inputs:
  backlog:
    range: [0, 20]              # packets in the buffer (ours: buffer size 20)
    terms:
      SMALL: lshoulder 0 20
      LARGE: rshoulder 0 20
  interference:
    range: [0.1, 1]             # channel interference (ours)
    terms:
      SMALL: lshoulder 0.1 0.55
      MEDIUM: triangle 0.1 0.55 1
      LARGE: rshoulder 0.55 1
outputs:
  power:
    range: [0, 5]               # transmit power (ours)
    default: 0
    terms:                      # the learned parameters of the actor
      p1: constant 1
      p2: constant 1
      p3: constant 1
      p4: constant 1
      p5: constant 1
      p6: constant 1
operators:
  conjunction: product
  defuzzifier: wavg             # power = sum_k w_k p_k / sum_k w_k
rules:
  - if backlog is SMALL and interference is SMALL then power is p1
  - if backlog is SMALL and interference is MEDIUM then power is p2
  - if backlog is SMALL and interference is LARGE then power is p3
  - if backlog is LARGE and interference is SMALL then power is p4
  - if backlog is LARGE and interference is MEDIUM then power is p5
  - if backlog is LARGE and interference is LARGE then power is p6

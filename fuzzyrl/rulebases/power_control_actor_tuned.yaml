# yaml-language-server: $schema=../schema/rulebase.schema.json
# Tuned by examples/acfrl_power_control.py: ACFRL (default ACFRLConfig, seed 0) trained
# 1500000 steps on fuzzyrl/PowerControl-v0 with arrival_rate=0.1 (other env
# arguments at their defaults) from the shipped power_control_actor.yaml;
# p1..p6 are learned, the labels are the shipped ones.
#
# The ACFRL actor for wireless transmitter power control (Berenji & Vengerov; the fuzzy RL
# tutorial's six rules): the transmit power as a function of the buffer backlog and the channel
# interference. A zero-order Takagi-Sugeno-Kang rulebase: each rule's consequent is a constant
# p1..p6, and the power is their average weighted by the rule strengths. ACFRL learns p1..p6.
#
# Ranges and label parameters are ours (not published), in the units of fuzzyrl/PowerControl-v0
# with its defaults: a buffer of 10 packets, interference in [0.25, 8] (success probability of a
# slot 1 - exp(-power / interference)), power in [0, 10]. The labels were chosen by a direct
# search of the six consequents on the env's exact model (examples/acfrl_power_control.py):
# * backlog SMALL is 0 at an empty buffer, so an empty buffer fires no rule and the power is the
#   output's default 0 (sending nothing costs nothing); SMALL peaks at 1 packet and LARGE is
#   full from 3 packets on (the backlogs a queue with arrival rates 0.1 .. 0.6 mostly visits);
# * interference MEDIUM peaks at 2.5, where the optimal power of a short queue is highest.
# The start p_k = 3 is flat; Bambos & Kandukuri's optimal policy is hump-shaped in the
# interference, with a hump that grows with the backlog.
name: power-control-actor
description: ACFRL actor for transmitter power control (backlog x interference -> power, 6 rules)
inputs:
  backlog:
    range: [0, 10]              # packets in the buffer (the env's buffer size 10)
    terms:
      SMALL: triangle 0 1 3
      LARGE: rshoulder 1 3
  interference:
    range: [0.25, 8]            # channel interference (the env's interference range)
    terms:
      SMALL: lshoulder 0.25 2.5
      MEDIUM: triangle 0.25 2.5 8
      LARGE: rshoulder 2.5 8
outputs:
  power:
    range: [0, 10]              # transmit power (the env's action box)
    default: 0                  # no rule fires at an empty buffer
    terms:                      # the learned parameters of the actor
      p1: constant 0.9986646816114713
      p2: constant 2.880038230639711
      p3: constant -0.8100741548067798
      p4: constant 0.9732966411757807
      p5: constant 3.899988153524614
      p6: constant 3.6579814453011625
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

# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# GARIC's action selection network for the cart-pole (Berenji & Khedkar 1992), with the fuzzy RL
# tutorial's 13 rules (FUZZ-IEEE 2007 tutorial). Inputs in SI units, as Gymnasium's CartPole reports
# them: theta (rad, positive = pole leaning right), theta_dot (rad/s), x (m), x_dot (m/s); the
# output is the force on the cart (N, positive = to the right).
#
# The label parameters are not published: these are ours, chosen so that every label is a
# triangle over the region it names ("a b c" = feet and peak). A label whose peak sits on the end
# of its range is a shoulder there (e.g. NE1 is 1 for every theta <= -0.21). They are a starting
# point: they are tuned (and the learning experiments detune the consequents) elsewhere.
name: cartpole-garic
description: GARIC action selection network for the cart-pole (the tutorial's 13 rules)
inputs:
  theta:
    range: [-0.21, 0.21]        # rad; the episode fails beyond ±12° = ±0.2094 rad
    terms:
      NE1: triangle -0.42 -0.21 0    # negative
      ZE1: triangle -0.1 0 0.1        # zero
      PO1: triangle 0 0.21 0.42      # positive
      VS1: triangle -0.05 0 0.05      # very small (about ±3°)
  theta_dot:
    range: [-2, 2]              # rad/s (ours: the pole rarely turns faster while balanced)
    terms:
      NE2: triangle -4 -2 0
      ZE2: triangle -0.5 0 0.5
      PO2: triangle 0 2 4
      VS2: triangle -0.3 0 0.3
  x:
    range: [-2.4, 2.4]          # m; the episode fails beyond ±2.4 m
    terms:
      NE3: triangle -4.8 -2.4 0
      PO3: triangle 0 2.4 4.8
  x_dot:
    range: [-3, 3]              # m/s (ours)
    terms:
      NE4: triangle -6 -3 0          # negative
      NS4: triangle -1 -0.5 0         # negative small
      PS4: triangle 0 0.5 1           # positive small
      PO4: triangle 0 3 6            # positive
outputs:
  force:
    range: [-10, 10]            # N; Gymnasium's CartPole pushes with ±10 N
    default: 0                  # no rule fires: no push (reported by the engine)
    terms:                      # symmetric triangles: the local mean of maximum is the peak
      PL: triangle 5 10 15            # positive large
      PM: triangle 2.5 5 7.5          # positive medium
      PS: triangle 1 2 3              # positive small
      PVS: triangle 0 0.5 1           # positive very small
      ZE: triangle -0.5 0 0.5         # zero
      NVS: triangle -1 -0.5 0         # negative very small
      NS: triangle -3 -2 -1           # negative small
      NM: triangle -7.5 -5 -2.5       # negative medium
      NL: triangle -15 -10 -5         # negative large
operators:
  conjunction: softmin          # GARIC's differentiable soft minimum ...
  softmin_k: 10                 # ... with the customary sharpness (k -> inf gives min)
  defuzzifier: lmom             # GARIC's local mean of maximum, rule by rule
rules:
  # balance the pole
  - if theta is PO1 and theta_dot is PO2 then force is PL
  - if theta is PO1 and theta_dot is ZE2 then force is PM
  - if theta is PO1 and theta_dot is NE2 then force is ZE
  - if theta is ZE1 and theta_dot is PO2 then force is PS
  - if theta is ZE1 and theta_dot is ZE2 then force is ZE
  - if theta is ZE1 and theta_dot is NE2 then force is NS
  - if theta is NE1 and theta_dot is PO2 then force is ZE
  - if theta is NE1 and theta_dot is ZE2 then force is NM
  - if theta is NE1 and theta_dot is NE2 then force is NL
  # bring the cart back to the centre while the pole is nearly upright: the signs look wrong but
  # are not, the controller first tilts the pole the other way
  - if theta is VS1 and theta_dot is VS2 and x is PO3 and x_dot is PO4 then force is PS
  - if theta is VS1 and theta_dot is VS2 and x is PO3 and x_dot is PS4 then force is PVS
  - if theta is VS1 and theta_dot is VS2 and x is NE3 and x_dot is NE4 then force is NS
  - if theta is VS1 and theta_dot is VS2 and x is NE3 and x_dot is NS4 then force is NVS

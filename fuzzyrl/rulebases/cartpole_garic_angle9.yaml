# yaml-language-server: $schema=../schema/rulebase.schema.json
#
# The 9 angle rules of the tutorial's 13-rule cart-pole base (cartpole_garic.yaml) alone: the
# controller sees theta and theta_dot only and never brings the cart back to the centre, so it
# balances the pole until the cart runs off the track. A member of heterogeneous GARIC-Q
# societies (Berenji & Saraf 1998: agents with different rule sets). Labels: those of
# cartpole_garic.yaml, unchanged (VS1 and VS2, used only by the cart rules, are left out).
#
# Inputs in SI units, as Gymnasium's CartPole reports them: theta (rad, positive = pole leaning
# right), theta_dot (rad/s); the output is the force on the cart (N, positive = to the right).
name: cartpole-garic-angle9
description: GARIC action selection network for the cart-pole, the 9 angle rules alone (θ, θ̇)
inputs:
  theta:
    range: [-0.21, 0.21]        # rad; the episode fails beyond ±12° = ±0.2094 rad
    terms:
      NE1: triangle -0.42 -0.21 0    # negative
      ZE1: triangle -0.1 0 0.1        # zero
      PO1: triangle 0 0.21 0.42      # positive
  theta_dot:
    range: [-2, 2]              # rad/s (ours: the pole rarely turns faster while balanced)
    terms:
      NE2: triangle -4 -2 0
      ZE2: triangle -0.5 0 0.5
      PO2: triangle 0 2 4
outputs:
  force:
    range: [-10, 10]            # N; Gymnasium's CartPole pushes with ±10 N
    default: 0                  # no rule fires: no push (reported by the engine)
    terms:                      # symmetric triangles: the local mean of maximum is the peak
      PL: triangle 5 10 15            # positive large
      PM: triangle 2.5 5 7.5          # positive medium
      PS: triangle 1 2 3              # positive small
      ZE: triangle -0.5 0 0.5         # zero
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

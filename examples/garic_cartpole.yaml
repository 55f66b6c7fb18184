# GARIC learns to balance the cart-pole from a detuned copy of the tutorial's 13-rule base
# (Berenji & Khedkar 1992).
#
#   fuzzyrl train examples/garic_cartpole.yaml            # writes runs/garic_cartpole/
#   python examples/garic_cartpole.py --seeds 10 --out runs/garic_cartpole_10
#
# A trial ends on failure (|theta| > 12 deg or |x| > 2.4 m) or after 100 000 balanced steps; a
# seed stops at its first successful trial or after 50 trials.
name: garic-cartpole
env: fuzzyrl/CartPoleContinuous-v0
env_kwargs: {max_episode_steps: 100000}
agent: garic
rulebase: ../rulebases/cartpole_garic.yaml
# the consequents of the pole-balancing rules shrunk to 0-5 % (the cart-centring labels PS, NS,
# PVS, NVS keep theirs): every seed's base fails within 100 steps (tests/agents/test_garic.py)
detune: {low: 0.0, high: 0.05, jitter: 0.3, terms: [PL, PM, ZE, NM, NL]}
config:                                         # GARICConfig; every value ours (see its docstring)
  observation: [x, x_dot, theta, theta_dot]     # the env's observation order
  aen_inputs: memberships   # the critic sees the ASN's label memberships (the paper: the state)
  dv_dF: none               # r̂ s estimates dv/dF (the paper also multiplies by sgn of a ratio)
  trace_decay: 0.9          # eligibility trace of the ASN update, Barto et al.'s delta (the
                            #   paper: none): the failing step gets 1 - 0.9 of the failure's r̂
  asn_perturbation: force   # the update correlates r̂ with F' - F in units of 3.5 N (the paper: s)
  sam_sigma: value          # SAM sigma = 3.5 N x clip(-v, 0, 1) (the paper: exp(-r̂))
  sigma_scale: 3.5
  learning_rate: 1.2        # consequent rate, in range-normalised units
  antecedent_learning_rate: 0.01   # antecedent rate, in range-normalised units
  discount: 0.98
  critic_learning_rate: 0.1
  critic_hidden_learning_rate: 0.06
  mirror_tying: true        # each ASN step symmetrised with its mirror label's (NE1<->PO1, PL<->NL,
                            #   ZE<->ZE...), so learning cannot bias the force at upright (the
                            #   lean-and-run trap)
seeds: 3
max_trials: 50
stop: {key: truncated, threshold: 1}            # a trial that reached the horizon
checkpoint_every: {episodes: 10}
out: runs/garic_cartpole

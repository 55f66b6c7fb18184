# GARIC learns to balance the cart-pole from a detuned copy of the tutorial's 13-rule base
# (Berenji & Khedkar 1992; spec/algorithms.md §2, spec/experiments.md).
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
detune: {low: 0.02, high: 0.1, jitter: 0.3}     # consequents shrunk: every seed fails < 100 steps
config:
  observation: [x, x_dot, theta, theta_dot]     # the env's observation order
seeds: 3
max_trials: 50
stop: {key: truncated, threshold: 1}            # a trial that reached the horizon
checkpoint_every: {episodes: 10}
out: runs/garic_cartpole

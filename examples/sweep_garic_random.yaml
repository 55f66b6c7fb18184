# GARIC on the cart-pole: a random search over five of its rates, 12 points × 3 seeds. The points
# are drawn from search_seed, so this file always gives the same 36 trials.
#
#   fuzzyrl sweep examples/sweep_garic_random.yaml [--backend ray] [--workers N]
experiment: garic_cartpole.yaml
search: random
samples: 12
search_seed: 0
parameters:
  config.learning_rate: {log_uniform: [0.1, 10.0]}
  config.critic_learning_rate: {uniform: [0.05, 0.5]}
  config.sigma_scale: {log_uniform: [0.25, 4.0]}
  config.discount: [0.9, 0.95, 0.99]  # a list in a random search: a choice
  config.hidden: {choice: [3, 5, 8]}
seeds: [0, 1, 2]
out: runs/sweep_garic_random

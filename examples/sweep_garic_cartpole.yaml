# GARIC on the cart-pole (examples/garic_cartpole.yaml): a grid over the ASN's consequent rate and
# the stochastic action modifier's scale, 5 seeds a point.
#
#   fuzzyrl sweep examples/sweep_garic_cartpole.yaml                  # a local process pool
#   fuzzyrl sweep examples/sweep_garic_cartpole.yaml --backend ray    # a local Ray instance
#   fuzzyrl sweep examples/sweep_garic_cartpole.yaml --address HOST:PORT   # a running Ray cluster
#
# Killed, it resumes where it stopped: run it again. Results in runs/sweep_garic_cartpole/:
# trials.csv (a trial a row), summary.csv (mean ± 95 % CI over the seeds a point, also printed),
# learning_curves.png, and each trial's run folder in trials/<id>/.
experiment: garic_cartpole.yaml       # relative to this file
search: grid
parameters:
  config.learning_rate: [0.5, 1.0, 2.0]
  config.sigma_scale: [0.5, 1.0]
n_seeds: 5                            # seeds 0..4 (without it: the experiment's seeds)
out: runs/sweep_garic_cartpole        # relative to the working directory

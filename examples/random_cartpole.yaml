# The uniform random policy on Gymnasium's CartPole-v1: the floor every learner must beat (an
# episode lasts about 22 steps). It learns nothing and needs no rulebase.
# `fuzzyrl train examples/random_cartpole.yaml`
name: random-cartpole
env: CartPole-v1
agent: random
seeds: 3
total_episodes: 200
out: runs/random_cartpole

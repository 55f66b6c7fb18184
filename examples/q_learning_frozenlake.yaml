# Tabular Q-learning (Watkins 1989; Sutton & Barto 1998 §6.5) on Gymnasium's FrozenLake-v1, the
# deterministic 4×4 lake: the classical baseline trained from an experiment file, with no
# rulebase. Optimistic initial values (q_init 1, the largest return) make it explore every
# action. `fuzzyrl train examples/q_learning_frozenlake.yaml`, then `fuzzyrl evaluate RUN_DIR`.
name: q-learning-frozenlake
env: FrozenLake-v1
env_kwargs: {is_slippery: false}
agent: q_learning
config: {discount: 0.95, learning_rate: 0.5, epsilon: 0.1, q_init: 1.0}
seeds: 3
total_episodes: 300
out: runs/q_learning_frozenlake

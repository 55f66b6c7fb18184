# FQL on Gymnasium's CartPole-v1, 64 seeds trained as one batched population (issue 9):
#
#   fuzzyrl train examples/fql_cartpole_population.yaml    # writes runs/fql_cartpole_population/
#
# `n_agents: 64` trains seeds 0..63 together (fuzzyrl.agents.population.FQLPopulation); every
# seed's folder (metrics.csv, agent.zip, tuned.yaml, checkpoints/) holds what training that seed
# alone writes (drop `n_agents` and set `seeds: 64` to check), for a fraction of the CPU time.
# The settings are examples/fql_cartpole.py's; a seed stops at its first 500-step episode.
name: fql-cartpole-population
env: CartPole-v1
agent: fql
rulebase: ../rulebases/fql_cartpole.yaml
config: {discount: 0.99, learning_rate: 0.05, trace_decay: 0.9, epsilon: 0.0, q_init: 100.0}
n_agents: 64
total_episodes: 100
stop: {key: truncated, threshold: 1}   # an episode that reached CartPole-v1's 500 steps
checkpoint_every: {episodes: 25}
out: runs/fql_cartpole_population

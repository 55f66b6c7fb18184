# FQL pursuers with one shared q table in the sisl pursuit, the thesis configuration (Salwala
# 2019: 16x16, 10 pursuers, 20 evaders, +5 a catch, +0.01 a tag, local rewards) on the native
# envs.pursuit_v0 (step for step PettingZoo's pursuit_v6). `fuzzyrl train examples/pursuit_fql.yaml`;
# `agent: pursuit_prl` (rulebase: shipped:pursuit_perception.yaml) for the PRL pursuers.
# examples/pursuit.py trains both beside SB3's PPO and DQN and writes the comparison.
name: pursuit-fql
env: envs.pursuit_v0                   # a PettingZoo module (parallel_env)
env_kwargs: {x_size: 16, y_size: 16, n_pursuers: 10, n_evaders: 20, obs_range: 10,
             catch_reward: 5.0, tag_reward: 0.01, urgency_reward: 0.0, shared_reward: false,
             surround: true, max_cycles: 200}
agent: pursuit_fql
rulebase: shipped:pursuit_fql.yaml     # shipped with fuzzyrl (fuzzyrl/rulebases/)
seeds: 3
total_episodes: 30
out: runs/pursuit_fql

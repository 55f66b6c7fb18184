# Distributed Q-learning (Lauer & Riedmiller 2000) on Claus & Boutilier's climbing game:
#   python -m fuzzyrl train examples/matrix_game_climbing.yaml
# (examples/matrix_games.py compares the learners over seeds.)
name: matrix-game-climbing
env: envs.matrix_game_v0             # a PettingZoo env: a module with parallel_env
env_kwargs: {game: climbing, rounds: 50}
agent: distributed_q
config: {discount: 0.0, epsilon: 0.2}   # a repeated stage game: no future to discount
seeds: 3
total_episodes: 40
out: runs/matrix_game_climbing

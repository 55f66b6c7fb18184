# JALs (Claus & Boutilier 1998) on a payoff table of one's own (examples/games/battle_of_the_sexes.yaml):
#   python -m fuzzyrl train examples/matrix_game_file.yaml
name: matrix-game-file
env: envs.matrix_game_v0
env_kwargs: {rounds: 50}
game_file: games/battle_of_the_sexes.yaml
agent: jal
config: {discount: 0.0, temperature: 2.0, exploration_decay: 0.9}
seeds: 2
total_episodes: 20
out: runs/matrix_game_file

# A payoff table written by hand (fuzzyrl/io/payoff_io.py): check it with
#   python -m fuzzyrl validate examples/games/battle_of_the_sexes.yaml
name: battle_of_the_sexes
description: two players who would rather meet than not, each preferring another place
players:                      # each player's name and its action names, in order
  alice: [opera, football]
  bob: [opera, football]
payoffs:                      # each player's payoff for every joint action
  alice:
    opera: [3, 0]             # alice at the opera: bob at the opera, at the football
    football: [0, 2]
  bob: [[2, 0], [0, 3]]       # the same shape as nested lists (alice's action, then bob's)

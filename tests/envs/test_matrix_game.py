"""The repeated matrix games: PettingZoo's API and seed tests, the tables as published, bad tables
refused."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

from envs import matrix_game_v0
from envs.matrix_game_v0 import GAMES, builtin_game


@pytest.mark.parametrize("game", GAMES)
def test_pettingzoo_api_and_seed_tests(game: str) -> None:
    parallel_api_test(matrix_game_v0.parallel_env(game=game, rounds=20), num_cycles=30)
    parallel_seed_test(lambda: matrix_game_v0.parallel_env(game=game, rounds=20), num_cycles=30)


def test_a_three_player_table_passes_the_api_test() -> None:
    payoffs = np.arange(3 * 2 * 3 * 2, dtype=float).reshape(3, 2, 3, 2)
    env = matrix_game_v0.parallel_env(payoffs=payoffs, rounds=5)
    parallel_api_test(env, num_cycles=10)
    assert env.possible_agents == ["player_0", "player_1", "player_2"]
    assert env.action_names["player_1"] == ("a0", "a1", "a2")
    env.reset()
    _, rewards, *_ = env.step({"player_0": 1, "player_1": 2, "player_2": 0})
    assert rewards == {f"player_{i}": payoffs[i, 1, 2, 0] for i in range(3)}


def test_each_round_pays_the_table_and_the_episode_truncates_after_its_rounds() -> None:
    env = matrix_game_v0.parallel_env(game="climbing", rounds=3)
    obs, _ = env.reset(seed=0)
    assert obs == {"player_0": 0, "player_1": 0}
    paid = []
    for joint in [(0, 0), (0, 1), (2, 2)]:
        step = dict(zip(env.agents, joint, strict=True))
        _, rewards, terminations, truncations, _ = env.step(step)
        paid.append(rewards["player_0"])
        assert rewards["player_0"] == rewards["player_1"]  # a common payoff
        assert not any(terminations.values())
    assert paid == [11.0, -30.0, 5.0]  # Claus & Boutilier's climbing game
    assert all(truncations.values()) and env.agents == []


def test_the_built_in_tables() -> None:
    climbing = builtin_game("climbing").payoffs[0]
    assert climbing.max() == 11 and np.unravel_index(climbing.argmax(), (3, 3)) == (0, 0)
    penalty = builtin_game("penalty").payoffs[0]
    assert penalty[0, 0] == penalty[2, 2] == 10 and penalty[0, 2] == penalty[2, 0] == -100
    assert builtin_game("penalty", k=-5).payoffs[0, 0, 2] == -5
    pd = builtin_game("prisoners_dilemma").payoffs  # defecting dominates, mutual defection pays 1
    assert (pd[0, 1] > pd[0, 0]).all() and pd[0, 1, 1] == pd[1, 1, 1] == 1
    for game in ("matching_pennies", "rock_paper_scissors"):
        p = builtin_game(game).payoffs
        assert (p[0] + p[1] == 0).all() and p[0].sum() == 0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"game": "climbin"}, "unknown game 'climbin'"),
        ({"payoffs": np.zeros((2, 2, 3)), "actions": [["a", "b"], ["a", "b"]]}, "shape"),
        ({"payoffs": np.zeros((1, 2))}, "at least two players"),
        ({"payoffs": [[[0, np.nan]], [[0, 0]]]}, "finite"),
        ({"rounds": 0}, "rounds"),
    ],
)
def test_bad_tables_are_refused(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        matrix_game_v0.parallel_env(**kwargs)


def test_an_action_outside_a_players_actions_is_refused() -> None:
    env = matrix_game_v0.parallel_env(game="matching_pennies")
    env.reset()
    with pytest.raises(ValueError, match="player_1: action 2"):
        env.step({"player_0": 0, "player_1": 2})

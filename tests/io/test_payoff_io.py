"""Payoff-table files: a good one loads as the env's arrays; every kind of mistake is located, in
``fuzzyrl validate`` and ``fuzzyrl train`` alike (exit 2, no traceback)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from envs import matrix_game_v0
from fuzzyrl.cli import main
from fuzzyrl.errors import RulebaseError
from fuzzyrl.io.payoff_io import is_payoff_file, load_payoff_table

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
GOOD = EXAMPLES / "games" / "battle_of_the_sexes.yaml"


def test_the_example_table_loads_as_the_envs_arrays() -> None:
    table = load_payoff_table(GOOD)
    assert table.name == "battle_of_the_sexes" and table.players == ("alice", "bob")
    assert table.actions == (("opera", "football"), ("opera", "football"))
    np.testing.assert_array_equal(table.payoffs, [[[3, 0], [0, 2]], [[2, 0], [0, 3]]])
    env = matrix_game_v0.parallel_env(**table.env_kwargs())
    env.reset()
    _, rewards, *_ = env.step({"alice": 1, "bob": 1})
    assert rewards == {"alice": 2.0, "bob": 3.0}
    assert is_payoff_file(GOOD) and not is_payoff_file(EXAMPLES / "random_cartpole.yaml")


HEAD = "players:\n  alice: [opera, football]\n  bob: [opera, football]\npayoffs:\n"


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        (  # ragged: a row of three entries where bob has two actions
            "  alice: [[3, 0, 1], [0, 2]]\n  bob: [[2, 0], [0, 3]]\n",
            [
                ":5:11: the payoff table of 'alice' needs 2 entries here, one for each action of "
                "'bob' (opera, football); got 3"
            ],
        ),
        (  # a missing player
            "  alice: [[3, 0], [0, 2]]\n",
            [":4:1: missing the payoffs of player 'bob'"],
        ),
        (  # a non-number
            "  alice: [[3, 0], [0, two]]\n  bob: [[2, 0], [0, 3]]\n",
            [":5:23: a payoff in the payoff table of 'alice' must be a number, got a string"],
        ),
        (  # a bad action name (and so the action it should have been is missing)
            "  alice:\n    opera: [3, 0]\n    footbal: [0, 2]\n  bob: [[2, 0], [0, 3]]\n",
            [
                ":5:3: the payoff table of 'alice' has no entry for action 'football' of 'alice'",
                ":7:5: unknown action 'footbal' of 'alice' in the payoff table of 'alice' — did "
                "you mean 'football'?",
            ],
        ),
        (  # an unknown player
            "  alice: [[3, 0], [0, 2]]\n  bob: [[2, 0], [0, 3]]\n  bobby: [[1]]\n",
            [":7:3: unknown player 'bobby' — did you mean 'bob'?"],
        ),
    ],
)
def test_mistakes_are_located_and_exit_2(tmp_path, capsys, body: str, expected: list[str]) -> None:
    path = tmp_path / "game.yaml"
    path.write_text(HEAD + body)
    with pytest.raises(RulebaseError) as err:
        load_payoff_table(path)
    assert [str(p) for p in err.value.problems] == [f"{path}{line}" for line in expected]
    capsys.readouterr()
    assert main(["validate", str(path)]) == 2
    assert capsys.readouterr().out.splitlines() == [f"{path}{line}" for line in expected]
    experiment = tmp_path / "exp.yaml"
    experiment.write_text(
        "env: envs.matrix_game_v0\ngame_file: game.yaml\nagent: jal\ntotal_episodes: 1\n"
    )
    assert main(["train", str(experiment), "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().out.splitlines() == [f"{path}{line}" for line in expected]


def test_player_lists_are_checked(tmp_path) -> None:
    path = tmp_path / "game.yaml"
    path.write_text("players:\n  alice: [a, a]\n  bob: 3\npayoffs: {}\n")
    with pytest.raises(RulebaseError) as err:
        load_payoff_table(path)
    messages = [p.message for p in err.value.problems]
    assert "action 'a' of player 'alice' is listed twice" in messages
    assert "player 'bob' needs a list of action names, got a number" in messages


def test_an_experiment_trains_on_a_table_file_and_evaluates_it_again(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    assert main(["train", str(EXAMPLES / "matrix_game_file.yaml"), "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(out), "--episodes", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 and all("mean length 50 steps" in line for line in lines)

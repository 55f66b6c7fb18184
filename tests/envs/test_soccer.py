"""Littman's soccer: PettingZoo's API and seed tests, the rules, the model against the env."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

from envs import soccer_v0
from envs.soccer_v0 import decode, encode, outcomes

N, S, E, W, STAND = range(5)


def test_pettingzoo_api_and_seed_tests() -> None:
    parallel_api_test(soccer_v0.parallel_env(), num_cycles=200)
    parallel_seed_test(lambda: soccer_v0.parallel_env(max_steps=40), num_cycles=200)


def test_the_start_is_littmans_and_the_ball_goes_to_either_player() -> None:
    env = soccer_v0.parallel_env()
    holders = set()
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        cells, ball = decode(int(obs["A"]))
        assert cells == ((1, 3), (2, 1)) and obs["A"] == obs["B"]
        holders.add(ball)
    assert holders == {0, 1}
    assert soccer_v0.N_STATES == 760


def test_moving_onto_the_other_player_gives_the_ball_to_the_one_standing_still() -> None:
    s = encode(((1, 2), (1, 1)), 0)  # A holds the ball, B just west of it
    for a_first in (True, False):
        nxt, scorer = outcomes(s, W, STAND, a_first)
        assert scorer == -1 and decode(nxt) == (((1, 2), (1, 1)), 1)
    # B moves into A, who stands: A keeps the ball; and the order matters when both move
    assert decode(outcomes(s, STAND, E, True)[0]) == (((1, 2), (1, 1)), 0)
    nxt_a, _ = outcomes(s, S, E, a_first=True)  # A leaves first, B steps into the empty cell
    nxt_b, _ = outcomes(s, S, E, a_first=False)  # B bumps into A first: A keeps the ball
    assert decode(nxt_a) == (((2, 2), (1, 2)), 0)
    assert decode(nxt_b) == (((2, 2), (1, 1)), 0)


@pytest.mark.parametrize("row", [0, 1, 2, 3])
def test_only_the_holder_scores_and_only_through_its_goal(row: int) -> None:
    a_scores = encode(((row, 0), (3 - row, 4)), 0)
    _, scorer = outcomes(a_scores, W, STAND, True)
    assert scorer == (0 if row in soccer_v0.GOAL_ROWS else -1)
    _, scorer = outcomes(a_scores, STAND, E, True)  # B without the ball: no goal
    assert scorer == -1
    b_scores = encode(((3 - row, 0), (row, 4)), 1)
    assert outcomes(b_scores, STAND, E, False)[1] == (1 if row in soccer_v0.GOAL_ROWS else -1)
    assert outcomes(b_scores, W, STAND, True)[1] == -1  # A's own side without the ball


def test_a_goal_ends_the_game_with_plus_and_minus_one() -> None:
    env = soccer_v0.parallel_env()
    env.reset(seed=0)
    env.state_index = encode(((1, 0), (3, 4)), 0)
    _, rewards, terminations, truncations, _ = env.step({"A": W, "B": N})
    assert rewards == {"A": 1.0, "B": -1.0}
    assert all(terminations.values()) and not any(truncations.values()) and env.agents == []


def test_a_game_without_goal_is_a_draw_after_max_steps() -> None:
    env = soccer_v0.parallel_env(max_steps=7)
    env.reset(seed=0)
    steps = 0
    while env.agents:
        _, rewards, terminations, truncations, _ = env.step({"A": STAND, "B": STAND})
        steps += 1
    assert steps == 7 and all(truncations.values()) and not any(terminations.values())
    assert rewards == {"A": 0.0, "B": 0.0}


def test_a_draw_chance_a_step_ends_standing_games_after_geometric_lengths() -> None:
    """Littman's 0.1 draw chance a step: games of two standing players last 1/p steps on average
    (truncated, never terminated), and PettingZoo's seed test still passes."""
    parallel_seed_test(lambda: soccer_v0.parallel_env(draw_probability=0.1), num_cycles=200)
    env = soccer_v0.parallel_env(max_steps=10_000, draw_probability=0.1)
    env.reset(seed=3)
    lengths = []
    for _ in range(2000):
        steps = 0
        while env.agents:
            _, _, terminations, truncations, _ = env.step({"A": STAND, "B": STAND})
            steps += 1
        assert all(truncations.values()) and not any(terminations.values())
        lengths.append(steps)
        env.reset()
    # the mean of 2 000 geometric lengths with p = 0.1: 10, standard error 0.21
    assert abs(np.mean(lengths) - 10.0) < 1.0 and min(lengths) == 1


def test_no_draw_chance_draws_nothing_more_from_the_generator() -> None:
    """With p = 0 the env's generator gives the ball's first holder and the move orders only,
    as before the option existed: a replica drawing just those follows the env state for state."""
    env = soccer_v0.parallel_env(max_steps=10_000)
    env.reset(seed=5)
    replica = np.random.default_rng(5)
    state = soccer_v0.start_states()[int(replica.integers(2))]
    moves = np.random.default_rng(0)
    for _ in range(500):
        a, b = int(moves.integers(5)), int(moves.integers(5))
        env.step({"A": a, "B": b})
        state, scorer = outcomes(state, a, b, bool(replica.integers(2) == 0))
        assert env.state_index == state
        if scorer >= 0:
            env.reset()
            state = soccer_v0.start_states()[int(replica.integers(2))]
    with pytest.raises(ValueError, match="draw_probability"):
        soccer_v0.parallel_env(draw_probability=1.0)


def test_the_model_is_the_envs_dynamics() -> None:
    P, R = soccer_v0.model()
    n = soccer_v0.N_STATES
    assert P.shape == ((n + 1) * 25, n + 1)
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    np.testing.assert_array_equal(R[1], -R[0])
    env = soccer_v0.parallel_env()
    rng = np.random.default_rng(1)

    def support(row: int) -> dict[int, float]:
        lo, hi = P.indptr[row], P.indptr[row + 1]
        return dict(zip(P.indices[lo:hi].tolist(), P.data[lo:hi].tolist(), strict=True))

    def play(s: int, a: int, b: int) -> tuple[int, float]:
        env.reset(seed=int(rng.integers(1 << 30)))
        env.state_index = s
        _, rewards, terminations, *_ = env.step({"A": a, "B": b})
        return (n if terminations["A"] else env.state_index), rewards["A"]

    for _ in range(2000):
        s, a, b = int(rng.integers(n)), int(rng.integers(5)), int(rng.integers(5))
        nxt, reward = play(s, a, b)
        assert nxt in support((s * 5 + a) * 5 + b)  # the env's outcome is one the model has
        if reward:  # a goal: the model's expected reward has its sign
            assert np.sign(R[0, s, a, b]) == reward and abs(R[0, s, a, b]) in (0.5, 1.0)
    # where the order matters (two outcomes of ½), the env plays both
    split = [row for row in range(n * 25) if len(support(row)) == 2][:: n // 4][:20]
    assert split
    for row in split:
        s, a, b = row // 25, row // 5 % 5, row % 5
        assert {play(s, a, b)[0] for _ in range(40)} == set(support(row))


def test_the_frame_shows_the_field_players_and_ball() -> None:
    env = soccer_v0.parallel_env(render_mode="rgb_array")
    env.reset(seed=0)
    env.state_index = encode(((1, 3), (2, 1)), 1)
    frame = env.render()
    assert frame is not None and frame.shape == (4 * 48, 5 * 48 + 48, 3) and frame.dtype == np.uint8
    cell, margin = soccer_v0.SoccerEnv.CELL, soccer_v0.SoccerEnv.CELL // 2

    def centre(r: int, c: int) -> tuple[int, ...]:
        return tuple(frame[int((r + 0.5) * cell), int(margin + (c + 0.5) * cell)])

    assert centre(1, 3)[0] > 150 and centre(1, 3)[2] < 100  # A red, without the ball
    assert centre(2, 1) == (255, 255, 255)  # the ball on B
    assert soccer_v0.parallel_env().render() is None


def test_the_hand_built_player_beats_a_random_one() -> None:
    env = soccer_v0.parallel_env()
    hand = soccer_v0.hand_built_policy("B")
    rng = np.random.default_rng(0)
    wins = 0
    for seed in range(100):
        obs, _ = env.reset(seed=seed)
        while env.agents:
            obs, rewards, *_ = env.step({"A": int(rng.integers(5)), "B": hand(obs["B"], rng)})
        wins += rewards["B"] > 0
    assert wins >= 90

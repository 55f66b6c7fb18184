"""Evaluation without learning: a learner's greedy (or stochastic) policy over fresh episodes, once
(:func:`evaluate_policy`) or periodically during training (:class:`EvalCallback`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fuzzyrl.agents.base import Learner
from fuzzyrl.train.callbacks import Callback, Every, write_csv
from fuzzyrl.train.loop import Loop
from fuzzyrl.train.records import EpisodeRecord, LoopState

__all__ = ["EvalCallback", "evaluate_policy"]


def evaluate_policy(
    agent: Learner,
    env: Any,
    n_episodes: int = 1,
    max_steps: int | None = None,
    deterministic: bool = True,
) -> tuple[list[float], list[int]]:
    """Returns and lengths of ``n_episodes`` episodes of ``agent.predict`` (no learning).

    Episode ``i`` is reset with :func:`episode_seed` ``(agent.seed, i, stream=1)``; an episode
    also ends after ``max_steps`` steps when given. The agent's counters are not changed.
    """
    loop = Loop(agent, env)
    returns: list[float] = []
    lengths: list[int] = []
    for _ in range(n_episodes):
        (record,) = loop.run(
            total_steps=max_steps, total_episodes=1, learn=False, deterministic=deterministic
        )
        returns.append(record.ret)
        lengths.append(record.length)
    return returns, lengths


class EvalCallback(Every, Callback):
    """Evaluate the agent's deterministic policy on ``eval_env`` periodically.

    Each evaluation runs ``n_episodes`` episodes (reset seeds from the evaluation stream, see
    :func:`fuzzyrl.train.records.episode_seed`) of at most ``max_steps`` steps and appends a row
    ``steps, episode, mean_return, std_return, mean_length`` to :attr:`results` (and to
    ``log_path`` as CSV when given).
    """

    def __init__(
        self,
        eval_env: Any,
        every_steps: int | None = None,
        every_episodes: int | None = None,
        n_episodes: int = 5,
        max_steps: int | None = None,
        deterministic: bool = True,
        log_path: str | Path | None = None,
    ):
        super().__init__(every_steps, every_episodes)
        self.eval_env = eval_env
        self.n_episodes = n_episodes
        self.max_steps = max_steps
        self.deterministic = deterministic
        self.log_path = None if log_path is None else Path(log_path)
        self.results: list[dict[str, float]] = []

    def on_training_start(self, state: LoopState) -> None:
        self.reset()
        self.due(state)

    def on_episode_end(self, state: LoopState, record: EpisodeRecord) -> None:
        if not self.due(state):
            return
        returns, lengths = evaluate_policy(
            state.agent,
            self.eval_env,
            n_episodes=self.n_episodes,
            max_steps=self.max_steps,
            deterministic=self.deterministic,
        )
        n = len(returns)
        mean = sum(returns) / n
        self.results.append(
            {
                "steps": state.agent.num_timesteps,
                "episode": state.agent.num_episodes,
                "mean_return": mean,
                "std_return": (sum((r - mean) ** 2 for r in returns) / n) ** 0.5,
                "mean_length": sum(lengths) / n,
            }
        )
        if self.log_path is not None:
            write_csv(self.log_path, self.results)

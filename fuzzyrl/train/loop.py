"""The generic episode loop: drives any Gymnasium env with any :class:`~fuzzyrl.agents.base.Learner`.

One step::

    action = agent.act(obs)
    next_obs, reward, terminated, truncated, info = env.step(action)
    agent.observe(obs, action, reward, next_obs, terminated, truncated, info)

An episode ends when the env says ``terminated`` (an end of the MDP: a failure, a goal) or
``truncated`` (a time limit: the success horizon of the cart-pole), as Gymnasium defines them;
the agent is told which, in :meth:`~fuzzyrl.agents.base.Learner.observe` and
:meth:`~fuzzyrl.agents.base.Learner.on_episode_end`. When the loop's own step budget runs out in
the middle of an episode, that episode is recorded as truncated (``budget`` is True in its
record) and the agent's ``on_episode_end`` is called with ``truncated=True``.

Reproducibility: episode ``k`` of an agent with seed ``s`` is reset with
:func:`episode_seed` ``(s, k)``, so a run depends on nothing but the seed and the counters, and
an agent saved between episodes and loaded again continues exactly (same resets, same RNG
state, same parameters).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from fuzzyrl.train.callbacks import Callback, as_callbacks

if TYPE_CHECKING:  # pragma: no cover
    from fuzzyrl.agents.base import Learner

#: the progress bar is advanced every this many steps (tqdm's own cost stays negligible).
_BAR_STRIDE = 500


def episode_seed(seed: int, episode: int, stream: int = 0) -> int:
    """The reset seed of episode ``episode`` of a run seeded ``seed`` (``stream`` 1: evaluation)."""
    return int(np.random.SeedSequence([seed, stream, episode]).generate_state(1)[0])


@dataclass
class EpisodeRecord:
    """One finished episode: what ``metrics.csv`` holds a row of."""

    episode: int  #: 0-based index of the episode in the agent's life
    steps: int  #: the agent's total steps when the episode ended
    ret: float  #: undiscounted return
    length: int
    terminated: bool
    truncated: bool
    failure: bool  #: ``info["failure"]`` when the env gives it, else ``terminated``
    budget: bool = False  #: cut by the loop's step budget rather than by the env
    extra: dict[str, float] = field(default_factory=dict)  #: the agent's episode metrics

    def row(self) -> dict[str, Any]:
        out = {
            "episode": self.episode,
            "steps": self.steps,
            "return": self.ret,
            "length": self.length,
            "terminated": int(self.terminated),
            "truncated": int(self.truncated),
            "failure": int(self.failure),
            "budget": int(self.budget),
        }
        out.update(self.extra)
        return out


@dataclass
class LoopState:
    """What callbacks see: the agent, the env, the records so far and the budget."""

    agent: Learner
    env: Any
    records: list[EpisodeRecord]
    total_steps: int | None
    total_episodes: int | None
    start_time: float
    start_steps: int

    @property
    def steps_per_second(self) -> float:
        elapsed = time.perf_counter() - self.start_time
        return (self.agent.num_timesteps - self.start_steps) / elapsed if elapsed > 0 else 0.0


def learn(
    learner: Any,
    env: Any,
    total_steps: int | None = None,
    total_episodes: int | None = None,
    progress_bar: bool = True,
    callback: Callback | Callable[..., Any] | Iterable[Any] | None = None,
    description: str | None = None,
) -> Any:
    """Train ``learner`` (or a population) on ``env`` for a budget of steps and/or episodes;
    return the episode records."""
    from fuzzyrl.agents.population import Population

    if isinstance(learner, Population):
        return learner.learn(env, total_steps, total_episodes, progress_bar, callback, description)
    return run(learner, env, total_steps, total_episodes, progress_bar, callback, description)


def run(
    agent: Learner,
    env: Any,
    total_steps: int | None = None,
    total_episodes: int | None = None,
    progress_bar: bool = True,
    callbacks: Callback | Callable[..., Any] | Iterable[Any] | None = None,
    description: str | None = None,
) -> list[EpisodeRecord]:
    """Train ``agent`` on ``env`` for ``total_steps`` more steps and/or ``total_episodes`` more
    episodes (whichever is reached first); return the records of the episodes run.

    A callback returning False (from ``on_step`` or ``on_episode_end``) stops the run after the
    current step. The progress bar (tqdm) shows steps, the last episode's return and length and
    the speed in steps per second.
    """
    if total_steps is None and total_episodes is None:
        raise ValueError("give total_steps or total_episodes (or both)")
    cbs = as_callbacks(callbacks)
    step_goal = None if total_steps is None else agent.num_timesteps + int(total_steps)
    episode_goal = None if total_episodes is None else agent.num_episodes + int(total_episodes)
    state = LoopState(
        agent, env, [], total_steps, total_episodes, time.perf_counter(), agent.num_timesteps
    )
    bar = make_progress_bar(progress_bar, total_steps, total_episodes, description)
    for cb in cbs:
        cb.on_training_start(state)
    stop = False
    try:
        while not stop:
            if episode_goal is not None and agent.num_episodes >= episode_goal:
                break
            if step_goal is not None and agent.num_timesteps >= step_goal:
                break
            record, stop = _episode(agent, env, state, cbs, step_goal, bar)
            state.records.append(record)
            if bar is not None:
                bar.set_postfix(
                    steps=agent.num_timesteps,
                    ep_return=f"{record.ret:.4g}",
                    ep_len=record.length,
                    steps_per_s=f"{state.steps_per_second:.0f}",
                    refresh=False,
                )
                if total_steps is None:
                    bar.update(1)
            for cb in cbs:
                if cb.on_episode_end(state, record) is False:
                    stop = True
    finally:
        for cb in cbs:
            cb.on_training_end(state)
        if bar is not None:
            bar.close()
    return state.records


def _episode(
    agent: Learner,
    env: Any,
    state: LoopState,
    cbs: list[Callback],
    step_goal: int | None,
    bar: Any,
) -> tuple[EpisodeRecord, bool]:
    obs, info = env.reset(seed=episode_seed(agent.seed, agent.num_episodes))
    agent.on_episode_start(obs, info)
    ret, length, pending = 0.0, 0, 0
    terminated = truncated = budget = stop = False
    step_cbs = [cb for cb in cbs if cb.wants_steps]
    while True:
        action = agent.act(obs)
        next_obs, reward, terminated, truncated, info = env.step(action)
        agent.num_timesteps += 1
        ret += float(reward)
        length += 1
        agent.observe(obs, action, reward, next_obs, terminated, truncated, info)
        obs = next_obs
        for cb in step_cbs:
            if cb.on_step(state) is False:
                stop = True
        if bar is not None and state.total_steps is not None:
            pending += 1
            if pending == _BAR_STRIDE:
                bar.update(pending)
                pending = 0
        if terminated or truncated:
            break
        if stop or (step_goal is not None and agent.num_timesteps >= step_goal):
            truncated = budget = True
            break
    if bar is not None and pending:
        bar.update(pending)
    agent.on_episode_end(terminated, truncated, info)
    record = EpisodeRecord(
        episode=agent.num_episodes,
        steps=agent.num_timesteps,
        ret=ret,
        length=length,
        terminated=bool(terminated),
        truncated=bool(truncated),
        failure=bool(info.get("failure", terminated)),
        budget=budget,
        extra=agent.episode_metrics(),
    )
    agent.num_episodes += 1
    return record, stop


def make_progress_bar(
    enabled: bool, total_steps: int | None, total_episodes: int | None, description: str | None
) -> Any:
    """A tqdm bar over ``total_steps`` steps, else over ``total_episodes`` episodes (None if
    not ``enabled``)."""
    if not enabled:
        return None
    from tqdm.auto import tqdm

    if total_steps is not None:
        return tqdm(total=total_steps, unit="step", desc=description, dynamic_ncols=True)
    return tqdm(total=total_episodes, unit="ep", desc=description, dynamic_ncols=True)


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
    returns: list[float] = []
    lengths: list[int] = []
    for i in range(n_episodes):
        obs, _ = env.reset(seed=episode_seed(agent.seed, i, stream=1))
        ret, length = 0.0, 0
        while True:
            obs, reward, terminated, truncated, _ = env.step(
                agent.predict(obs, deterministic=deterministic)
            )
            ret += float(reward)
            length += 1
            if terminated or truncated or (max_steps is not None and length >= max_steps):
                break
        returns.append(ret)
        lengths.append(length)
    return returns, lengths

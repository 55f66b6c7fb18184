"""What the loop records and what its callbacks see: episode records, the loop's state, the reset
seeds of episodes."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fuzzyrl.agents.base import Learner

__all__ = ["EpisodeRecord", "LoopState", "episode_seed"]


def episode_seed(seed: int, episode: int, stream: int = 0) -> int:
    """The reset seed of episode ``episode`` of a run seeded ``seed`` (``stream`` 1: evaluation)."""
    return int(np.random.SeedSequence([seed, stream, episode]).generate_state(1)[0])


@dataclass
class EpisodeRecord:
    """One finished episode: what ``metrics.csv`` holds a row of."""

    episode: int  #: 0-based index of the episode in the learner's life
    steps: int  #: the learner's total steps when the episode ended
    ret: float  #: undiscounted return (summed over the agents of a multi-agent env)
    length: int
    terminated: bool
    truncated: bool
    failure: bool  #: ``info["failure"]`` when the env gives it, else ``terminated``
    budget: bool = False  #: cut by the loop's budget rather than by the env
    extra: dict[str, float] = field(default_factory=dict)  #: the learner's episode metrics
    #: every agent's own return, in a multi-agent env
    agent_returns: dict[str, float] = field(default_factory=dict)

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
        out.update({f"return_{agent}": v for agent, v in self.agent_returns.items()})
        out.update(self.extra)
        return out


@dataclass
class LoopState:
    """What callbacks see: the learner (a population's member), its env, its records so far and
    the budget."""

    agent: Learner
    env: Any
    records: list[EpisodeRecord]
    total_steps: int | None
    total_episodes: int | None

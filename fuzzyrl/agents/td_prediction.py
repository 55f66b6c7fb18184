"""TD(0) and TD(λ) prediction: the state values of a fixed policy, learned from experience.

Source: Sutton & Barto (1998), *Reinforcement Learning: An Introduction*, §6.1 (TD(0)) and §7.3
(tabular TD(λ) with eligibility traces, the backward view); the tutorial's TD slide (seed ``001``).
For a transition ``(s, r, s')`` of the evaluated policy::

    δ = r + γ V(s') − V(s)            (V(s') taken as 0 when the episode terminated)
    e(s) ← e(s) + 1                    (accumulating; ``replacing`` traces set e(s) ← 1)
    V ← V + α δ e
    e ← γλ e

with the traces cleared at every episode start. ``λ = 0`` is TD(0); ``λ = 1`` with accumulating
traces is the every-visit Monte Carlo update made online.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.agents.discretize import UniformDiscretizer
from fuzzyrl.agents.tabular import TableConfig, TableLearner

Array = np.ndarray

#: a policy to evaluate: ``policy(obs, rng) -> action``.
Policy = Callable[[Any, np.random.Generator], Any]

__all__ = ["Policy", "PolicyEvaluator", "TDConfig", "TDPrediction"]


@dataclass
class TDConfig(TableConfig):
    """Hyper-parameters of TD prediction (ours)."""

    #: discount factor γ.
    discount: float = 0.9
    #: learning rate α.
    learning_rate: float = 0.05
    #: trace decay λ (0: TD(0)).
    trace_decay: float = 0.0
    #: ``"accumulating"`` or ``"replacing"`` traces.
    traces: str = "accumulating"


class PolicyEvaluator(TableLearner):
    """A table learner that follows a given policy (the base of the prediction methods).

    Parameters
    ----------
    policy
        ``policy(obs, rng) -> action``.
    observation_space, action_space, seed, config, discretizer
        As for every :class:`~fuzzyrl.agents.tabular.TableLearner`.
    """

    def __init__(
        self,
        policy: Policy,
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: TableConfig | None = None,
        discretizer: UniformDiscretizer | None = None,
    ) -> None:
        self.policy = policy
        super().__init__(observation_space, action_space, seed, config, discretizer)

    def act(self, obs: Any) -> Any:
        return self.policy(obs, self.rng)

    def predict(self, obs: Any, deterministic: bool = True) -> Any:
        return self.act(obs)


class TDPrediction(PolicyEvaluator):
    """Tabular TD(λ) estimate :attr:`V` of the value of ``policy`` (config: :class:`TDConfig`)."""

    config_class = TDConfig

    def _setup(self) -> None:
        if self.config.traces not in ("accumulating", "replacing"):
            raise ValueError(
                f"traces must be 'accumulating' or 'replacing', not {self.config.traces!r}"
            )
        self.V = np.zeros(self.n_states)
        self.e = np.zeros(self.n_states)

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self.e[:] = 0.0

    def observe(
        self,
        obs: Any,
        action: Any,
        reward: float,
        next_obs: Any,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        c = self.config
        s, s2 = self.state(obs), self.state(next_obs)
        v_next = 0.0 if terminated else self.V[s2]
        delta = float(reward) + c.discount * v_next - self.V[s]
        if c.traces == "replacing":
            self.e[s] = 1.0
        else:
            self.e[s] += 1.0
        self.V += c.learning_rate * delta * self.e
        self.e *= c.discount * c.trace_decay

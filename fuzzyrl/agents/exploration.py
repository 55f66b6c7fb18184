"""Action selection from value estimates: greedy, ε-greedy and Boltzmann, vectorised.

Every function takes values ``q[..., A]`` (any number of leading axes: one row per state, per rule
of a fuzzy rulebase, per agent ...) and draws one choice per row from a caller's
:class:`numpy.random.Generator` — there is no global random state.

* greedy: ``argmax_a q(a)``, ties broken uniformly at random (Berenji's FQ-learning algorithm:
  "if multiple exist, select randomly among them").
* ε-greedy: with probability ``1 - ε`` the greedy choice, otherwise a uniformly random one
  (Sutton & Barto 1998, §2.2; seed ``003``).
* Boltzmann (softmax): ``π(a) = exp(q(a)/T) / Σ_b exp(q(b)/T)`` with temperature ``T > 0``
  (Sutton & Barto 1998, §2.3), computed as ``exp((q - max q)/T)`` so that it never overflows.

:class:`Explorer` holds either strategy with a per-episode geometric decay of ε (or T);
:class:`ExplorationConfig` is the matching set of config fields that learners' configs inherit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Array = np.ndarray

__all__ = [
    "ExplorationConfig",
    "Explorer",
    "boltzmann",
    "boltzmann_probabilities",
    "epsilon_greedy",
    "epsilon_greedy_probabilities",
    "greedy",
    "sample",
]


def _is_max(q: Array) -> Array:
    return q >= q.max(axis=-1, keepdims=True)


def greedy(q: Array, rng: np.random.Generator) -> Array:
    """Index of the largest value of each row of ``q[..., A]``; ties broken uniformly at random.

    Returns an integer array of shape ``q.shape[:-1]`` (a numpy integer for a single row).
    """
    q = np.asarray(q, dtype=float)
    # a uniform key on the maximal entries and -1 elsewhere: its argmax is a uniform tie-break
    key = np.where(_is_max(q), rng.random(q.shape), -1.0)
    return np.argmax(key, axis=-1)


def epsilon_greedy(q: Array, epsilon: float, rng: np.random.Generator) -> Array:
    """ε-greedy choice per row of ``q[..., A]`` (the greedy one with random tie-break)."""
    q = np.asarray(q, dtype=float)
    choice = greedy(q, rng)
    explore = rng.random(choice.shape) < epsilon
    random = rng.integers(q.shape[-1], size=choice.shape)
    return np.where(explore, random, choice)


def epsilon_greedy_probabilities(q: Array, epsilon: float) -> Array:
    """π(a) of ε-greedy, ``[..., A]``: ties share the greedy mass ``1 - ε`` equally."""
    q = np.asarray(q, dtype=float)
    top = _is_max(q)
    return (1.0 - epsilon) * top / top.sum(axis=-1, keepdims=True) + epsilon / q.shape[-1]


def boltzmann_probabilities(q: Array, temperature: float) -> Array:
    """π(a) ∝ exp(q(a)/T), ``[..., A]``, stable for any finite ``q``."""
    if temperature <= 0.0:
        raise ValueError(f"the Boltzmann temperature must be positive, got {temperature}")
    q = np.asarray(q, dtype=float)
    e = np.exp((q - q.max(axis=-1, keepdims=True)) / temperature)
    return e / e.sum(axis=-1, keepdims=True)


def sample(probabilities: Array, rng: np.random.Generator) -> Array:
    """One index per row of ``probabilities[..., A]`` (inverse-CDF sampling, one uniform a row)."""
    cdf = np.cumsum(probabilities, axis=-1)
    u = rng.random(cdf.shape[:-1])[..., None] * cdf[..., -1:]
    return np.minimum((cdf <= u).sum(axis=-1), cdf.shape[-1] - 1)


def boltzmann(q: Array, temperature: float, rng: np.random.Generator) -> Array:
    """A Boltzmann (softmax) draw per row of ``q[..., A]``."""
    return sample(boltzmann_probabilities(q, temperature), rng)


@dataclass
class ExplorationConfig:
    """The exploration fields of a learner's config (a mixin of the config dataclasses)."""

    #: ``"epsilon_greedy"`` or ``"boltzmann"``.
    exploration: str = "epsilon_greedy"
    #: ε of ε-greedy (ours).
    epsilon: float = 0.1
    #: temperature T of Boltzmann exploration (ours).
    temperature: float = 1.0
    #: factor applied to ε (or T) after every episode (ours: 1.0, constant exploration).
    exploration_decay: float = 1.0
    #: floor of the decayed ε (or T) (ours).
    min_exploration: float = 0.0

    def explorer(self) -> Explorer:
        """The :class:`Explorer` these fields describe, at its initial level."""
        level = self.epsilon if self.exploration == "epsilon_greedy" else self.temperature
        return Explorer(self.exploration, level, self.exploration_decay, self.min_exploration)


class Explorer:
    """ε-greedy or Boltzmann selection whose ε (or T) decays geometrically episode by episode.

    Parameters
    ----------
    kind
        ``"epsilon_greedy"`` or ``"boltzmann"``.
    level
        The initial ε or temperature.
    decay, floor
        After each episode (:meth:`end_episode`) ``level ← max(floor, decay · level)``.
    """

    KINDS = ("epsilon_greedy", "boltzmann")

    def __init__(self, kind: str, level: float, decay: float = 1.0, floor: float = 0.0):
        if kind not in self.KINDS:
            raise ValueError(f"unknown exploration '{kind}': one of {', '.join(self.KINDS)}")
        self.kind = kind
        self.level = float(level)
        self.decay = float(decay)
        self.floor = float(floor)

    def select(self, q: Array, rng: np.random.Generator) -> Array:
        """One choice per row of ``q[..., A]``."""
        if self.kind == "epsilon_greedy":
            return epsilon_greedy(q, self.level, rng)
        return boltzmann(q, self.level, rng)

    def probabilities(self, q: Array) -> Array:
        """π(a) per row of ``q[..., A]``."""
        if self.kind == "epsilon_greedy":
            return epsilon_greedy_probabilities(q, self.level)
        return boltzmann_probabilities(q, self.level)

    def end_episode(self) -> None:
        """Decay ε (or T) once."""
        self.level = max(self.floor, self.level * self.decay)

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

The two exploration strategies are also small frozen dataclasses (:class:`EpsilonGreedy`,
:class:`Boltzmann`) with ``select(q, rng)`` and ``probabilities(q)``, so that a learner's typed
config can hold either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Array = np.ndarray

__all__ = [
    "Boltzmann",
    "EpsilonGreedy",
    "Exploration",
    "boltzmann",
    "boltzmann_probabilities",
    "epsilon_greedy",
    "epsilon_greedy_probabilities",
    "greedy",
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


@dataclass(frozen=True)
class EpsilonGreedy:
    """ε-greedy exploration; ``epsilon = 0`` is greedy with random tie-break."""

    epsilon: float = 0.1

    def select(self, q: Array, rng: np.random.Generator) -> Array:
        return epsilon_greedy(q, self.epsilon, rng)

    def probabilities(self, q: Array) -> Array:
        return epsilon_greedy_probabilities(q, self.epsilon)

    def scaled(self, factor: float) -> EpsilonGreedy:
        """The same strategy with ε multiplied by ``factor`` (for decay schedules)."""
        return EpsilonGreedy(self.epsilon * factor)


@dataclass(frozen=True)
class Boltzmann:
    """Boltzmann (softmax) exploration with temperature ``T``."""

    temperature: float = 1.0

    def select(self, q: Array, rng: np.random.Generator) -> Array:
        return boltzmann(q, self.temperature, rng)

    def probabilities(self, q: Array) -> Array:
        return boltzmann_probabilities(q, self.temperature)

    def scaled(self, factor: float) -> Boltzmann:
        """The same strategy with T multiplied by ``factor`` (for decay schedules)."""
        return Boltzmann(self.temperature * factor)


#: what a learner's config accepts as its exploration strategy.
Exploration = EpsilonGreedy | Boltzmann

"""The learner contract: what every learner of fuzzyrl is, fuzzy or not, single- or multi-agent.

A :class:`Learner` is built from the env's Gymnasium spaces, a seed and a typed config dataclass
(a subclass of :class:`LearnerConfig`); a :class:`RulebaseLearner` also from the
:class:`~fuzzyrl.fuzzy.model.RuleBase` it compiles, tunes and writes back::

    agent = GARIC(rulebase, env.observation_space, env.action_space, seed=0,
                  config=GARICConfig(learning_rate=0.5))
    fuzzyrl.train.loop.learn(agent, env, total_episodes=50, progress_bar=True, callback=None)
    action = agent.predict(obs, deterministic=True)
    agent.save("runs/garic.zip"); agent = GARIC.load("runs/garic.zip")  # or load_learner(path)
    dump_rulebase(agent.rulebase(), "tuned.yaml")

The loop is not the learner's (:mod:`fuzzyrl.train.loop`; ``agents`` never imports ``train``):
it drives any env with any learner through four hooks, which is all a new learner implements —

* :meth:`Learner.on_episode_start` ``(obs, info)`` — an episode begins;
* :meth:`Learner.act` ``(obs) -> action`` — the action applied while learning (with exploration);
* :meth:`Learner.observe` ``(obs, action, reward, next_obs, terminated, truncated, info)`` — learn
  from one transition (Gymnasium's semantics: ``terminated`` is an end of the MDP, so nothing
  is bootstrapped from ``next_obs``; ``truncated`` is a time limit, so it is);
* :meth:`Learner.on_episode_end` ``(terminated, truncated, info)``;

plus :meth:`Learner.predict` for acting without learning, and, for persistence, the state it
must save (:meth:`Learner._arrays` / :meth:`Learner._scalars` and their setters).

Multi-agent learners (:attr:`Learner.multi_agent`) act in a PettingZoo parallel env: their
spaces are dicts ``{agent name: space}``, and every hook takes and returns dicts keyed by the
agent names (observations, actions, rewards, terminations, truncations, infos), as
``ParallelEnv.step`` does. Parameter sharing is one learner serving several agents.

A learner trains as a member of a batch of independent learners (:mod:`fuzzyrl.agents.population`)
when its registry entry names a population class; the loop steps a single learner as a batch of
one.

Randomness: a learner's only random source is :attr:`Learner.rng`, a ``numpy.random.Generator``
created from the seed (no global random state). Its bit-generator state is saved, with the
arrays, the config and the counters, so that a loaded learner continues exactly where the saved
one stopped (the loop seeds every episode's reset from the seed and the episode number).

Inputs of rulebase learners: the rulebase's inputs are taken from the observation by name when
the config's ``observation`` lists the names of the observation's components (the cart-pole
observation is ``[x, x_dot, theta, theta_dot]`` and the GARIC rulebase's inputs are ``theta,
theta_dot, x, x_dot``); without it the observation is the rulebase's inputs in order.

Field names: the same idea has the same config field in every learner — ``learning_rate`` (a
step size), ``discount`` (γ), ``trace_decay`` (λ of an eligibility trace), prefixed by the part
they belong to where a learner has several (``critic_learning_rate``).

Config domains: every config is checked once, here, for every learner (:meth:`LearnerConfig.check`,
run by :meth:`LearnerConfig.from_dict` and by every learner's constructor), so a new learner gets
the checks without code of its own. A number must be finite (NaN and ±inf are refused
everywhere); a field's domain is its ``metadata["domain"]`` when it declares one
(``rate: float = bounded(0.5, low=0.0, high=1.0)``), else the one its name implies by the naming
convention above (:data:`NAME_DOMAINS`: a name ending in ``learning_rate`` is ≥ 0, ``discount``
and ``…decay`` in [0, 1], ``epsilon`` in [0, 1], ``temperature`` > 0, ``…scale`` ≥ 0,
``…correlation`` in [−1, 1], ``…power`` > 0); an integer is ≥ 0, and the size-shaped integers
have upper bounds (:data:`SIZE_DOMAINS`: ``hidden`` ≤ 4096, ``agents`` ≤ 1024, ``…knots`` ≤ 1000,
``bins`` ≤ 1000, ``batch_size`` ≤ 65 536, ``buffer_size`` ≤ 10⁷) so that a typo cannot allocate
the machine's memory. A value outside is a :class:`ConfigError` naming the field (located at its
line in an experiment file).

Divergence: :meth:`Learner.check_finite` refuses a learner whose saved state
(:meth:`Learner._arrays`) holds NaN, ±inf or a value beyond ±:data:`DIVERGED_MAGNITUDE` (whose
square overflows; in a float32 array, beyond its largest finite value), naming the step, the
episode and every non-finite block (:class:`~fuzzyrl.errors.DivergedError`). The loop calls
it at episode ends (at most every :data:`FINITE_CHECK_STEPS` steps, so that learners' step costs
are untouched), when training ends and when a step raises; :meth:`Learner.save` calls it too,
so no checkpoint, saved agent or tuned rulebase of a diverged learner is ever written, and
:meth:`Learner.load` refuses one.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import zipfile
from abc import ABC, abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
from gymnasium import spaces

from fuzzyrl.errors import DivergedError, SavedAgentError
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import RuleBase
from fuzzyrl.io.atomic import atomic_write
from fuzzyrl.io.yaml_io import dump_rulebase

Array = np.ndarray
L = TypeVar("L", bound="Learner")
C = TypeVar("C", bound="LearnerConfig")

#: format version of saved learners (2: the rulebases a learner needs are saved by name).
SAVE_FORMAT = 2
#: the loop checks a learner's parameters at the first episode end this many steps after the
#: last check (and when training ends): :meth:`Learner.check_finite`.
FINITE_CHECK_STEPS = 1000
#: a parameter beyond this magnitude counts as diverged (not finite): its square overflows
#: float64 (> 1.8e308), so the next product of two such values is ±inf.
DIVERGED_MAGNITUDE = 1e150


class ConfigError(ValueError):
    """A config mapping names an unknown field or gives a value of the wrong type.

    ``field`` is the offending key (for locating it in an experiment file); ``unknown`` tells
    an unknown key from a bad value.
    """

    def __init__(self, field: str, message: str, unknown: bool = False):
        self.field = field
        self.unknown = unknown
        super().__init__(message)


@dataclasses.dataclass(frozen=True)
class Domain:
    """The numbers a config field may take: from ``low`` to ``high``, each end open or closed."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)

    def __str__(self) -> str:
        if self.high == math.inf:
            return f"{'>' if self.low_open else '≥'} {self.low:g}"
        if self.low == -math.inf:
            return f"{'<' if self.high_open else '≤'} {self.high:g}"
        return (
            f"in {'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
            f"{')' if self.high_open else ']'}"
        )


def bounded(
    default: Any,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
) -> Any:
    """A config field with a default and a declared domain (overrides the name's)."""
    return dataclasses.field(
        default=default, metadata={"domain": Domain(low, high, low_open, high_open)}
    )


_UNIT = Domain(0.0, 1.0)
_NON_NEGATIVE = Domain(0.0)
_POSITIVE = Domain(0.0, low_open=True)

#: a float field's domain by how its name ends (``name == suffix`` or ``name`` ends in
#: ``_suffix``); the first match wins.
NAME_DOMAINS: tuple[tuple[str, Domain], ...] = (
    ("learning_rate", _NON_NEGATIVE),
    ("discount", _UNIT),
    ("decay", _UNIT),
    ("epsilon", _UNIT),
    ("min_exploration", _NON_NEGATIVE),
    ("temperature", _POSITIVE),
    ("temperature_min", _POSITIVE),
    ("scale", _NON_NEGATIVE),
    ("correlation", Domain(-1.0, 1.0)),
    ("power", _POSITIVE),
)
#: an integer field's domain by its name's ending (every other integer: ≥ 0) — upper bounds on
#: the numbers that size arrays or loops.
SIZE_DOMAINS: tuple[tuple[str, Domain], ...] = (
    ("hidden", Domain(1, 4096)),
    ("agents", Domain(1, 1024)),
    ("knots", Domain(2, 1000)),
    ("bins", Domain(0, 1000)),
    ("batch_size", Domain(1, 65_536)),
    ("buffer_size", Domain(1, 10_000_000)),
)


def _by_name(name: str, table: tuple[tuple[str, Domain], ...]) -> Domain | None:
    for suffix, domain in table:
        if name == suffix or name.endswith("_" + suffix):
            return domain
    return None


def field_domain(f: dataclasses.Field) -> Domain | None:
    """The domain of a config field: declared (``metadata["domain"]``), else by its name and
    type (:data:`NAME_DOMAINS`, :data:`SIZE_DOMAINS`); None for a field without one."""
    if "domain" in f.metadata:
        return f.metadata["domain"]
    kind = type(f.default)
    if kind is float:
        return _by_name(f.name, NAME_DOMAINS)
    if kind is int:
        return _by_name(f.name, SIZE_DOMAINS) or _NON_NEGATIVE
    return None


@dataclasses.dataclass
class LearnerConfig:
    """Hyper-parameters common to every learner (subclasses add theirs, all with defaults)."""

    #: names of the observation's components in order; the rulebase's inputs are picked from
    #: them by name. ``None``: the observation *is* the rulebase's inputs, in their order.
    observation: tuple[str, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain (JSON/YAML-able) values of every field."""
        out = dataclasses.asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items()}

    def narrowed(self, cls: type[C]) -> C:
        """This config's values of ``cls``'s fields, as a ``cls`` (a learner built of other
        learners hands each the part of its config that is theirs; ``cls`` is this config's
        class or a base of it)."""
        if not isinstance(self, cls):
            raise TypeError(f"a {type(self).__name__} has no {cls.__name__} part")
        return cls(**{f.name: getattr(self, f.name) for f in dataclasses.fields(cls)})

    @classmethod
    def from_dict(cls: type[C], values: Mapping[str, Any]) -> C:
        """Build a config from a mapping, checking names and types.

        Raises
        ------
        ConfigError
            For an unknown key (with the nearest field name) or a value of the wrong type.
        """
        from fuzzyrl.errors import did_you_mean

        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs: dict[str, Any] = {}
        for key, value in values.items():
            if key not in fields:
                raise ConfigError(
                    str(key),
                    f"unknown {cls.__name__} field '{key}'" + did_you_mean(key, fields),
                    unknown=True,
                )
            kwargs[key] = _coerce(cls, key, fields[key], value)
            _check_field(cls, fields[key], kwargs[key])
        return cls(**kwargs)

    def check(self) -> None:
        """Refuse a non-finite number or a value outside its field's domain (module docstring,
        "Config domains").

        Raises
        ------
        ConfigError
            Naming the field.
        """
        for f in dataclasses.fields(self):
            _check_field(type(self), f, getattr(self, f.name))


def _check_field(cls: type, f: dataclasses.Field, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float | tuple):
        return
    values = value if isinstance(value, tuple) else (value,)
    domain = field_domain(f)
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if not math.isfinite(v):
            raise ConfigError(f.name, f"{cls.__name__}.{f.name} must be a finite number, got {v}")
        if domain is not None and v not in domain:
            raise ConfigError(f.name, f"{cls.__name__}.{f.name} must be {domain}, got {v!r}")


def _coerce(cls: type, key: str, field: dataclasses.Field, value: Any) -> Any:
    """Check ``value`` against the field's default's type (ints are accepted for floats)."""
    default = field.default
    if default is None or default is dataclasses.MISSING:
        if key == "observation" and value is not None:
            if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
                raise ConfigError(key, f"{cls.__name__}.{key} must be a list of names")
            return tuple(value)
        return value
    want = type(default)
    if want is tuple and isinstance(value, list | tuple):
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            return tuple(float(v) for v in value)
        raise ConfigError(key, f"{cls.__name__}.{key} must be a list of numbers")
    if want is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if want is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if want in (bool, str) and isinstance(value, want):
        return value
    raise ConfigError(
        key,
        f"{cls.__name__}.{key} must be {want.__name__}, got {type(value).__name__} {value!r}",
    )


class Learner(ABC):
    """Base class of every learner: construction, hooks, prediction and persistence.

    Parameters
    ----------
    observation_space, action_space
        The env's Gymnasium spaces; for a :attr:`multi_agent` learner, dicts of them keyed by
        the PettingZoo agent names.
    seed
        Seeds :attr:`rng` (and, through the loop, the env's resets).
    config
        The learner's config dataclass (:attr:`config_class`); its defaults when omitted.
    """

    #: registry name (``agent:`` in an experiment file).
    name: ClassVar[str] = ""
    config_class: ClassVar[type[LearnerConfig]] = LearnerConfig
    #: acts in a PettingZoo parallel env: dicts keyed by agent name in and out of every hook.
    multi_agent: ClassVar[bool] = False
    #: built from a rulebase (``rulebase:`` is required in its experiment files).
    uses_rulebase: ClassVar[bool] = False

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: LearnerConfig | None = None,
    ) -> None:
        self.config = self._resolve_config(config)
        self.observation_space = observation_space
        self.action_space = action_space
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.num_timesteps = 0
        self.num_episodes = 0
        self._setup()

    @classmethod
    def _resolve_config(cls, config: LearnerConfig | None) -> Any:
        if config is None:
            return cls.config_class()
        if not isinstance(config, cls.config_class):
            raise TypeError(
                f"{cls.__name__} takes a {cls.config_class.__name__}, got {type(config).__name__}"
            )
        config.check()
        return config

    @classmethod
    def build(
        cls: type[L],
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: LearnerConfig | None = None,
        rulebase: RuleBase | None = None,
    ) -> L:
        """The one constructor the experiment runner and :meth:`load` call.

        ``rulebase`` is the experiment's ``rulebase:`` (None when it has none); a learner that
        does not use one refuses it.
        """
        if rulebase is not None:
            raise ValueError(f"agent '{cls.name}' takes no rulebase")
        return cls(observation_space, action_space, seed=seed, config=config)

    def _setup(self) -> None:  # noqa: B027 - optional hook
        """Create the learner's own state (called at the end of ``__init__``)."""

    # -- hooks called by the loop ------------------------------------------------------------
    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:  # noqa: B027 - optional hook
        """An episode begins with observation ``obs``."""

    @abstractmethod
    def act(self, obs: Any) -> Any:
        """The action applied while learning (exploration included)."""

    @abstractmethod
    def observe(
        self,
        obs: Any,
        action: Any,
        reward: Any,
        next_obs: Any,
        terminated: Any,
        truncated: Any,
        info: dict[str, Any],
    ) -> None:
        """Learn from one transition (Gymnasium's ``terminated`` / ``truncated`` semantics)."""

    def on_episode_end(self, terminated: Any, truncated: Any, info: dict[str, Any]) -> None:  # noqa: B027 - optional hook
        """The episode ended (by termination or truncation)."""

    def episode_metrics(self) -> dict[str, float]:
        """Learner-specific numbers of the episode just ended (extra ``metrics.csv`` columns)."""
        return {}

    @abstractmethod
    def predict(self, obs: Any, deterministic: bool = True) -> Any:
        """The action for ``obs`` without learning; ``deterministic=False`` explores."""

    def rulebases(self) -> dict[str, RuleBase]:
        """The learned rulebases by file stem (``tuned`` …), written into run folders."""
        return {}

    # -- divergence ----------------------------------------------------------------------------
    def check_finite(self) -> None:
        """Refuse a learner whose state holds NaN or ±inf (module docstring, "Divergence").

        Raises
        ------
        DivergedError
            Naming the learner, its seed, the step and episode, and every non-finite block with
            its first bad entry.
        """
        bad = []
        for block, values in self._arrays().items():
            a = np.asarray(values)
            if a.dtype.kind not in "fc":
                continue
            # the bound in the array's own precision (float32's largest is 3.4e38, so 1e150
            # would round to inf there and let an inf through)
            bound = min(DIVERGED_MAGNITUDE, float(np.finfo(a.dtype).max))
            with np.errstate(invalid="ignore"):
                finite = np.abs(a) <= bound  # False for NaN too
            if finite.all():
                continue
            first = int(np.flatnonzero(~finite.reshape(-1))[0])
            bad.append(
                f"'{block}' ({a.size - int(finite.sum())} of {a.size} not finite, first "
                f"{self._entry_name(block, first)} = {a.reshape(-1)[first]:.6g})"
            )
        if bad:
            raise DivergedError(
                f"agent '{self.name}' seed {self.seed} diverged: at step {self.num_timesteps} "
                f"(episode {self.num_episodes}) its parameters are not finite (NaN, ±inf or "
                f"beyond ±{DIVERGED_MAGNITUDE:.0e}): " + "; ".join(bad)
            )

    def _entry_name(self, block: str, index: int) -> str:
        """How to name entry ``index`` (flat) of array ``block`` in an error."""
        return f"[{index}]"

    # -- persistence ---------------------------------------------------------------------------
    def _arrays(self) -> dict[str, Array]:
        """Arrays to save (subclasses add theirs to ``super()._arrays()``)."""
        return {}

    def _set_arrays(self, arrays: Mapping[str, Array]) -> None:  # noqa: B027 - optional hook
        """Restore what :meth:`_arrays` saved."""

    def _scalars(self) -> dict[str, Any]:
        """JSON-able state to save beyond the arrays (subclasses extend)."""
        return {}

    def _set_scalars(self, scalars: Mapping[str, Any]) -> None:  # noqa: B027 - optional hook
        """Restore what :meth:`_scalars` saved."""

    def _construction_rulebases(self) -> dict[str, RuleBase]:
        """The rulebases :meth:`_from_saved` rebuilds the learner from, by name."""
        return {}

    @classmethod
    def _from_saved(
        cls: type[L],
        observation_space: Any,
        action_space: Any,
        seed: int,
        config: LearnerConfig,
        rulebases: Mapping[str, RuleBase],
    ) -> L:
        """A fresh learner as it was constructed before the saved one learned."""
        return cls.build(
            observation_space,
            action_space,
            seed=seed,
            config=config,
            rulebase=rulebases.get("rulebase"),
        )

    def save(self, path: str | Path) -> Path:
        """Write the learner to a zip atomically: arrays, config, RNG state and counters.

        The zip holds ``meta.json`` (learner name, config, seed, counters, RNG state, spaces,
        learner scalars), ``arrays.npz`` (the learner's arrays) and, for a learner built from
        rulebases, each of them as ``<name>.yaml`` as it was compiled. An interrupted save
        leaves any previous file at ``path`` intact (:func:`fuzzyrl.io.atomic.atomic_write`).
        """
        self.check_finite()
        rulebases = self._construction_rulebases()
        meta = {
            "format": SAVE_FORMAT,
            "agent": self.name,
            "seed": self.seed,
            "config": self.config.to_dict(),
            "num_timesteps": self.num_timesteps,
            "num_episodes": self.num_episodes,
            "rng": self.rng.bit_generator.state,
            "observation_space": space_to_dict(self.observation_space),
            "action_space": space_to_dict(self.action_space),
            "rulebases": sorted(rulebases),
            "scalars": self._scalars(),
        }
        arrays = io.BytesIO()
        np.savez(arrays, **self._arrays())
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("meta.json", json.dumps(meta, indent=1))
            zf.writestr("arrays.npz", arrays.getvalue())
            for stem, rb in rulebases.items():
                zf.writestr(f"{stem}.yaml", dump_rulebase(rb))
        return atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls: type[L], path: str | Path, saved: SavedLearner | None = None) -> L:
        """Read a learner of this class written by :meth:`save`; it continues exactly where it
        was saved. (:func:`fuzzyrl.agents.load_learner` reads one of any registered class and
        hands over the file's contents it has read, ``saved``.)"""
        if saved is None:
            saved = SavedLearner.read(path)
        if cls.name != saved.name:
            raise SavedAgentError(f"{path}: holds a '{saved.name}' agent, not '{cls.name}'")
        meta = saved.meta

        def step(what: str, fn: Any, *args: Any) -> Any:
            try:
                return fn(*args)
            except (ConfigError, DivergedError, KeyError, TypeError, ValueError) as err:
                raise SavedAgentError(f"{path}: {what}: {err}") from None

        spaces_ = [
            step(f"bad {key}", space_from_dict, meta[key])
            for key in ("observation_space", "action_space")
        ]
        config = step("bad config", cls.config_class.from_dict, meta["config"])
        learner = step(
            "cannot rebuild the agent",
            cls._from_saved,
            *spaces_,
            meta["seed"],
            config,
            saved.rulebases,
        )
        step("bad arrays", learner._set_arrays, saved.arrays)
        _check_arrays(path, learner._arrays(), saved.arrays)  # none broadcast, cast or left out
        step("bad RNG state", setattr, learner.rng.bit_generator, "state", meta["rng"])
        learner.num_timesteps = meta["num_timesteps"]
        learner.num_episodes = meta["num_episodes"]
        step("bad scalars", learner._set_scalars, meta["scalars"])
        step("its parameters", learner.check_finite)
        return learner


def _check_arrays(path: Any, expected: Mapping[str, Any], saved: Mapping[str, Array]) -> None:
    """The saved arrays have the names, dtypes and shapes of the learner's once it has taken
    them (what its rulebase and config imply: an array broadcast or cast into the learner's, or
    one the learner does not have, is refused); SavedAgentError naming the first that does
    not."""
    missing = sorted(set(expected) - set(saved))
    extra = sorted(set(saved) - set(expected))
    if missing or extra:
        raise SavedAgentError(
            f"{path}: arrays {missing} missing, {extra} unexpected (expected exactly "
            f"{sorted(expected)})"
        )
    for name, want in expected.items():
        want, got = np.asarray(want), saved[name]
        if got.dtype != want.dtype or got.shape != want.shape:
            raise SavedAgentError(
                f"{path}: array '{name}' is {got.dtype}{list(got.shape)}, expected "
                f"{want.dtype}{list(want.shape)} (what the agent's rulebase and config imply)"
            )


@dataclasses.dataclass
class SavedLearner:
    """The contents of a zip written by :meth:`Learner.save`."""

    name: str  #: the learner's registry name
    meta: dict[str, Any]
    arrays: dict[str, Array]
    rulebases: dict[str, RuleBase]

    @classmethod
    def read(cls, path: str | Path) -> SavedLearner:
        """Read and check a saved learner's zip: its members, their sizes, ``meta.json``'s
        format and fields, ``arrays.npz`` (no pickles) and the rulebases.

        Raises
        ------
        SavedAgentError
            One line naming ``path`` and what is wrong.
        OSError
            If the file cannot be read.
        RulebaseError
            For a saved rulebase that is not valid (located in ``path!<name>.yaml``).
        """
        from fuzzyrl.io.yaml_io import load_rulebase

        try:
            with zipfile.ZipFile(path) as zf:
                meta = _read_meta(path, _member(path, zf, "meta.json"))
                try:
                    with np.load(io.BytesIO(_member(path, zf, "arrays.npz"))) as npz:
                        arrays = {k: npz[k] for k in npz.files}
                except (ValueError, OSError, zipfile.BadZipFile, EOFError) as err:
                    raise SavedAgentError(f"{path}: arrays.npz is not readable: {err}") from None
                texts = {stem: _member(path, zf, f"{stem}.yaml") for stem in meta["rulebases"]}
        except (zipfile.BadZipFile, EOFError) as err:
            raise SavedAgentError(f"{path}: not a saved agent (not a zip file: {err})") from None
        rulebases = {}
        for stem, data in texts.items():
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError:
                raise SavedAgentError(f"{path}: {stem}.yaml is not UTF-8 text") from None
            rulebases[stem] = load_rulebase(f"{path}!{stem}.yaml", text=text)
        return cls(meta["agent"], meta, arrays, rulebases)


#: the largest member of a saved agent's zip read (uncompressed): a bound on what a damaged or
#: hostile file can make the loader allocate.
MAX_MEMBER_BYTES = 1 << 30

#: ``meta.json``'s fields and their JSON types.
_META_FIELDS: dict[str, type | tuple[type, ...]] = {
    "agent": str,
    "seed": int,
    "config": dict,
    "num_timesteps": int,
    "num_episodes": int,
    "rng": dict,
    "observation_space": dict,
    "action_space": dict,
    "rulebases": list,
    "scalars": dict,
}


def _member(path: Any, zf: zipfile.ZipFile, name: str) -> bytes:
    try:
        info = zf.getinfo(name)
    except KeyError:
        raise SavedAgentError(f"{path}: not a saved agent (no {name} in the zip)") from None
    if info.file_size > MAX_MEMBER_BYTES:
        raise SavedAgentError(
            f"{path}: {name} is {info.file_size} bytes, more than the {MAX_MEMBER_BYTES} read"
        )
    try:
        return zf.read(info)
    except (zipfile.BadZipFile, EOFError, ValueError, NotImplementedError) as err:
        raise SavedAgentError(f"{path}: {name} is damaged: {err}") from None


def _read_meta(path: Any, data: bytes) -> dict[str, Any]:
    try:
        meta = json.loads(data)
    except ValueError as err:
        raise SavedAgentError(f"{path}: meta.json is not valid JSON: {err}") from None
    if not isinstance(meta, dict):
        raise SavedAgentError(f"{path}: meta.json is not a JSON object")
    if meta.get("format") != SAVE_FORMAT:
        raise SavedAgentError(
            f"{path}: unsupported save format {meta.get('format')!r} (this fuzzyrl reads format "
            f"{SAVE_FORMAT})"
        )
    for key, kind in _META_FIELDS.items():
        value = meta.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise SavedAgentError(
                f"{path}: meta.json field '{key}' must be a {kind.__name__}, got {value!r:.60}"
            )
    if meta["num_timesteps"] < 0 or meta["num_episodes"] < 0:
        raise SavedAgentError(f"{path}: meta.json has negative counters")
    if not all(isinstance(s, str) and s.isidentifier() for s in meta["rulebases"]):
        raise SavedAgentError(f"{path}: meta.json 'rulebases' must be a list of names")
    return meta


class RulebaseLearner(Learner):
    """A learner built from a rulebase: compiles it, tunes its parameters, writes it back.

    Parameters
    ----------
    rulebase
        The fuzzy system the learner starts from; compiled into :attr:`fis`, whose flat
        ``params`` vector the learner updates in place.
    observation_space, action_space, seed, config
        As for every :class:`Learner`.
    """

    uses_rulebase: ClassVar[bool] = True

    def __init__(
        self,
        rulebase: RuleBase,
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: LearnerConfig | None = None,
    ) -> None:
        self.config = self._resolve_config(config)
        self.fis = CompiledFIS(rulebase)
        self._obs_index = self._observation_index(rulebase)
        super().__init__(observation_space, action_space, seed=seed, config=self.config)

    @classmethod
    def build(
        cls: type[L],
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: LearnerConfig | None = None,
        rulebase: RuleBase | None = None,
    ) -> L:
        if rulebase is None:
            raise ValueError(f"agent '{cls.name}' needs a rulebase")
        return cls(rulebase, observation_space, action_space, seed=seed, config=config)

    def _observation_index(self, rulebase: RuleBase) -> Array:
        names = self.config.observation
        inputs = rulebase.input_names
        if names is None:
            return np.arange(len(inputs))
        missing = [n for n in inputs if n not in names]
        if missing:
            raise ValueError(
                f"rulebase input(s) {', '.join(missing)} not among the observation's "
                f"components {list(names)}"
            )
        return np.array([list(names).index(n) for n in inputs], dtype=np.intp)

    def inputs(self, obs: Any) -> Array:
        """The rulebase's inputs (float64, rulebase order) from one observation."""
        return np.asarray(obs, dtype=np.float64).reshape(-1)[self._obs_index]

    def rulebase(self) -> RuleBase:
        """The rulebase with the learned parameters (write it with ``dump_rulebase``)."""
        return self.fis.to_rulebase()

    def rulebases(self) -> dict[str, RuleBase]:
        return {"tuned": self.rulebase()}

    def _arrays(self) -> dict[str, Array]:
        return {"params": self.fis.params}

    def _entry_name(self, block: str, index: int) -> str:
        if block == "params" and index < len(self.fis.param_names):
            return f"{self.fis.param_names[index]} [{index}]"
        return super()._entry_name(block, index)

    def _set_arrays(self, arrays: Mapping[str, Array]) -> None:
        self.fis.params[:] = arrays["params"]

    def _construction_rulebases(self) -> dict[str, RuleBase]:
        return {"rulebase": self.fis.rulebase}


def agent_names(observation_space: Mapping[str, Any], action_space: Mapping[str, Any]) -> list[str]:
    """The agents of a multi-agent learner's spaces (dicts keyed alike, in the env's order)."""
    agents = list(observation_space)
    if list(action_space) != agents:
        raise ValueError(
            f"the action spaces' agents {list(action_space)} are not the observation "
            f"spaces' {agents}"
        )
    return agents


def space_to_dict(space: Any) -> dict[str, Any]:
    """A JSON-able description of a Box, Discrete, MultiDiscrete or Dict space, or of a dict of
    spaces keyed by agent name (a multi-agent learner's)."""
    if isinstance(space, Mapping) and not isinstance(space, spaces.Space):
        return {"type": "agents", "spaces": {k: space_to_dict(v) for k, v in space.items()}}
    if isinstance(space, spaces.Dict):
        return {"type": "Dict", "spaces": {k: space_to_dict(v) for k, v in space.spaces.items()}}
    if isinstance(space, spaces.MultiDiscrete):
        return {"type": "MultiDiscrete", "nvec": space.nvec.tolist()}
    if isinstance(space, spaces.Box):
        return {
            "type": "Box",
            "low": space.low.tolist(),
            "high": space.high.tolist(),
            "shape": list(space.shape),
            "dtype": str(space.dtype),
        }
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    raise TypeError(
        f"cannot save a {type(space).__name__} space (Box, Discrete, MultiDiscrete and Dict only)"
    )


def space_from_dict(d: Mapping[str, Any]) -> Any:
    """The inverse of :func:`space_to_dict`."""
    if d["type"] == "agents":
        return {k: space_from_dict(v) for k, v in d["spaces"].items()}
    if d["type"] == "Dict":
        return spaces.Dict({k: space_from_dict(v) for k, v in d["spaces"].items()})
    if d["type"] == "MultiDiscrete":
        return spaces.MultiDiscrete(d["nvec"])
    if d["type"] == "Box":
        low = np.array(d["low"], dtype=d["dtype"]).reshape(d["shape"])
        high = np.array(d["high"], dtype=d["dtype"]).reshape(d["shape"])
        return spaces.Box(low, high, dtype=np.dtype(d["dtype"]))
    return spaces.Discrete(d["n"], start=d["start"])

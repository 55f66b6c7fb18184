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
"""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile
from abc import ABC, abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
from gymnasium import spaces

from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import RuleBase
from fuzzyrl.io.atomic import atomic_write
from fuzzyrl.io.yaml_io import dump_rulebase

Array = np.ndarray
L = TypeVar("L", bound="Learner")
C = TypeVar("C", bound="LearnerConfig")

#: format version of saved learners (2: the rulebases a learner needs are saved by name).
SAVE_FORMAT = 2


class ConfigError(ValueError):
    """A config mapping names an unknown field or gives a value of the wrong type.

    ``field`` is the offending key (for locating it in an experiment file); ``unknown`` tells
    an unknown key from a bad value.
    """

    def __init__(self, field: str, message: str, unknown: bool = False):
        self.field = field
        self.unknown = unknown
        super().__init__(message)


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
        return cls(**kwargs)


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
            raise ValueError(f"{path} holds a '{saved.name}' agent, not '{cls.name}'")
        learner = cls._from_saved(
            space_from_dict(saved.meta["observation_space"]),
            space_from_dict(saved.meta["action_space"]),
            saved.meta["seed"],
            cls.config_class.from_dict(saved.meta["config"]),
            saved.rulebases,
        )
        learner._set_arrays(saved.arrays)
        learner.rng.bit_generator.state = saved.meta["rng"]
        learner.num_timesteps = int(saved.meta["num_timesteps"])
        learner.num_episodes = int(saved.meta["num_episodes"])
        learner._set_scalars(saved.meta["scalars"])
        return learner


@dataclasses.dataclass
class SavedLearner:
    """The contents of a zip written by :meth:`Learner.save`."""

    name: str  #: the learner's registry name
    meta: dict[str, Any]
    arrays: dict[str, Array]
    rulebases: dict[str, RuleBase]

    @classmethod
    def read(cls, path: str | Path) -> SavedLearner:
        from fuzzyrl.io.yaml_io import load_rulebase

        with zipfile.ZipFile(path) as zf:
            meta = json.loads(zf.read("meta.json"))
            if meta.get("format") != SAVE_FORMAT:
                raise ValueError(f"{path}: unsupported save format {meta.get('format')!r}")
            arrays = dict(np.load(io.BytesIO(zf.read("arrays.npz"))))
            texts = {stem: zf.read(f"{stem}.yaml").decode("utf-8") for stem in meta["rulebases"]}
        rulebases = {
            stem: load_rulebase(f"{path}!{stem}.yaml", text=text) for stem, text in texts.items()
        }
        return cls(str(meta["agent"]), meta, arrays, rulebases)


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

    def _set_arrays(self, arrays: Mapping[str, Array]) -> None:
        self.fis.params[:] = arrays["params"]

    def _construction_rulebases(self) -> dict[str, RuleBase]:
        return {"rulebase": self.fis.rulebase}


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

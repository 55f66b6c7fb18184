"""The interface every fuzzy learner shares (the shape users of Stable-Baselines3 expect).

An :class:`Agent` is built from a :class:`~fuzzyrl.fuzzy.model.RuleBase`, the env's Gymnasium
spaces, a seed and a typed config dataclass (a subclass of :class:`AgentConfig`)::

    agent = GARIC(rulebase, env.observation_space, env.action_space, seed=0,
                  config=GARICConfig(eta=0.5))
    agent.learn(env, total_episodes=50, progress_bar=True, callback=None)
    action = agent.predict(obs, deterministic=True)
    agent.save("runs/garic.zip"); agent = Agent.load("runs/garic.zip")
    agent.rulebase().dump("tuned.yaml")

The episode loop is not the agent's: :func:`fuzzyrl.train.loop.run` drives any env with any agent
through four hooks, which is all a new learner implements —

* :meth:`Agent.on_episode_start` ``(obs, info)`` — a trial begins;
* :meth:`Agent.act` ``(obs) -> action`` — the action applied while learning (with exploration);
* :meth:`Agent.observe` ``(obs, action, reward, next_obs, terminated, truncated, info)`` — learn
  from one transition (Gymnasium's semantics: ``terminated`` is an end of the MDP, so nothing
  is bootstrapped from ``next_obs``; ``truncated`` is a time limit, so it is);
* :meth:`Agent.on_episode_end` ``(terminated, truncated, info)``;

plus :meth:`Agent.predict` for acting without learning, and, for persistence, what it must save
beyond the rulebase parameters (:meth:`Agent._arrays` / :meth:`Agent._scalars`).

Randomness: the agent's only random source is :attr:`Agent.rng`, a ``numpy.random.Generator``
created from the seed (no global random state). Its bit-generator state is saved, with the
parameters, the config and the counters, so that a loaded agent continues exactly where the
saved one stopped (the loop also seeds every episode's reset from the seed and the episode
number, see :func:`fuzzyrl.train.loop.episode_seed`).

Inputs: the rulebase's inputs are taken from the observation by name when the config's
``observation`` lists the names of the observation's components (the cart-pole observation is
``[x, x_dot, theta, theta_dot]`` and the GARIC rulebase's inputs are ``theta, theta_dot, x,
x_dot``); without it the observation is the rulebase's inputs in order.
"""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
from gymnasium import spaces

from fuzzyrl.fuzzy.model import RuleBase
from fuzzyrl.io.atomic import atomic_write

Array = np.ndarray
A = TypeVar("A", bound="Agent")
C = TypeVar("C", bound="AgentConfig")

#: format version of saved agents.
SAVE_FORMAT = 1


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
class AgentConfig:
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


class Agent(ABC):
    """Base class of the learners: construction, hooks, prediction and persistence.

    Parameters
    ----------
    rulebase
        The fuzzy system the agent starts from; compiled into :attr:`fis`, whose flat
        ``params`` vector the learner updates in place.
    observation_space, action_space
        The env's Gymnasium spaces.
    seed
        Seeds :attr:`rng` (and, through the loop, the env's resets).
    config
        The agent's config dataclass (:attr:`config_class`); its defaults when omitted.
    """

    #: registry name (``agent:`` in an experiment file).
    name: ClassVar[str] = ""
    config_class: ClassVar[type[AgentConfig]] = AgentConfig

    def __init__(
        self,
        rulebase: RuleBase,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        seed: int = 0,
        config: AgentConfig | None = None,
    ) -> None:
        if config is None:
            config = self.config_class()
        if not isinstance(config, self.config_class):
            raise TypeError(
                f"{type(self).__name__} takes a {self.config_class.__name__}, "
                f"got {type(config).__name__}"
            )
        self.observation_space = observation_space
        self.action_space = action_space
        self.seed = int(seed)
        self.config = config
        self.rng = np.random.default_rng(self.seed)
        self.fis = rulebase.compile()
        self.num_timesteps = 0
        self.num_episodes = 0
        self._obs_index = self._observation_index(rulebase)
        self._setup()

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

    def _setup(self) -> None:  # noqa: B027 - optional hook
        """Create the learner's own state (called at the end of ``__init__``)."""

    def inputs(self, obs: Any) -> Array:
        """The rulebase's inputs (float64, rulebase order) from one observation."""
        return np.asarray(obs, dtype=np.float64).reshape(-1)[self._obs_index]

    # -- hooks called by the loop ------------------------------------------------------------
    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:  # noqa: B027 - optional hook
        """A trial begins with observation ``obs``."""

    @abstractmethod
    def act(self, obs: Any) -> Any:
        """The action applied while learning (exploration included)."""

    @abstractmethod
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
        """Learn from one transition (Gymnasium's ``terminated`` / ``truncated`` semantics)."""

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:  # noqa: B027 - optional hook
        """The trial ended (by termination or truncation)."""

    def episode_metrics(self) -> dict[str, float]:
        """Learner-specific numbers of the episode just ended (extra ``metrics.csv`` columns)."""
        return {}

    @abstractmethod
    def predict(self, obs: Any, deterministic: bool = True) -> Any:
        """The action for ``obs`` without learning; ``deterministic=False`` explores."""

    # -- the public API ------------------------------------------------------------------------
    def learn(
        self: A,
        env: Any,
        total_steps: int | None = None,
        total_episodes: int | None = None,
        progress_bar: bool = True,
        callback: Callable[..., Any] | list[Callable[..., Any]] | None = None,
    ) -> A:
        """Train on ``env`` for a budget of steps or episodes (or both: whichever comes first).

        Counters continue from where they are (a loaded agent resumes). ``callback`` is one
        callable or a list (see :mod:`fuzzyrl.train.callbacks`); any callback returning False
        stops training. Returns the agent.
        """
        from fuzzyrl.train.loop import run

        run(
            self,
            env,
            total_steps=total_steps,
            total_episodes=total_episodes,
            progress_bar=progress_bar,
            callbacks=callback,
        )
        return self

    def rulebase(self) -> RuleBase:
        """The rulebase with the learned parameters (write it with ``.dump(path)``)."""
        return self.fis.to_rulebase()

    # -- persistence ---------------------------------------------------------------------------
    def _arrays(self) -> dict[str, Array]:
        """Arrays to save (subclasses add theirs to ``super()._arrays()``)."""
        return {"params": self.fis.params}

    def _set_arrays(self, arrays: Mapping[str, Array]) -> None:
        self.fis.params[:] = arrays["params"]

    def _scalars(self) -> dict[str, Any]:
        """JSON-able state to save beyond the arrays (subclasses extend)."""
        return {}

    def _set_scalars(self, scalars: Mapping[str, Any]) -> None:  # noqa: B027 - optional hook
        """Restore what :meth:`_scalars` saved."""

    def save(self, path: str | Path) -> Path:
        """Write the agent to a zip atomically: parameters, config, RNG state and counters.

        The zip holds ``meta.json`` (agent name, config, seed, counters, RNG state, spaces,
        learner scalars), ``arrays.npz`` (the flat rulebase parameters and the learner's own
        arrays) and ``rulebase.yaml`` (the rulebase as it was compiled). An interrupted save
        leaves any previous file at ``path`` intact (:func:`fuzzyrl.io.atomic.atomic_write`).
        """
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
            "scalars": self._scalars(),
        }
        arrays = io.BytesIO()
        np.savez(arrays, **self._arrays())
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("meta.json", json.dumps(meta, indent=1))
            zf.writestr("arrays.npz", arrays.getvalue())
            zf.writestr("rulebase.yaml", self.fis.rulebase.dump())
        return atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls, path: str | Path) -> Agent:
        """Read an agent written by :meth:`save`; it continues exactly where it was saved.

        Called on :class:`Agent` itself, the class is found in the registry by the saved name.
        """
        from fuzzyrl import load_rulebase
        from fuzzyrl.agents import agent_class

        with zipfile.ZipFile(path) as zf:
            meta = json.loads(zf.read("meta.json"))
            arrays = dict(np.load(io.BytesIO(zf.read("arrays.npz"))))
            rb_text = zf.read("rulebase.yaml").decode("utf-8")
        if meta.get("format") != SAVE_FORMAT:
            raise ValueError(f"{path}: unsupported save format {meta.get('format')!r}")
        klass = agent_class(meta["agent"]) if cls is Agent else cls
        if klass.name != meta["agent"]:
            raise ValueError(f"{path} holds a '{meta['agent']}' agent, not '{klass.name}'")
        rulebase = load_rulebase(f"{path}!rulebase.yaml", text=rb_text)
        agent = klass(
            rulebase,
            space_from_dict(meta["observation_space"]),
            space_from_dict(meta["action_space"]),
            seed=meta["seed"],
            config=klass.config_class.from_dict(meta["config"]),
        )
        agent._set_arrays(arrays)
        agent.rng.bit_generator.state = meta["rng"]
        agent.num_timesteps = int(meta["num_timesteps"])
        agent.num_episodes = int(meta["num_episodes"])
        agent._set_scalars(meta["scalars"])
        return agent


def space_to_dict(space: spaces.Space) -> dict[str, Any]:
    """A JSON-able description of a Box or Discrete space."""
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
    raise TypeError(f"cannot save a {type(space).__name__} space (Box and Discrete only)")


def space_from_dict(d: Mapping[str, Any]) -> spaces.Space:
    """The inverse of :func:`space_to_dict`."""
    if d["type"] == "Box":
        low = np.array(d["low"], dtype=d["dtype"]).reshape(d["shape"])
        high = np.array(d["high"], dtype=d["dtype"]).reshape(d["shape"])
        return spaces.Box(low, high, dtype=np.dtype(d["dtype"]))
    return spaces.Discrete(d["n"], start=d["start"])

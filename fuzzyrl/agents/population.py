"""Populations: ``n_agents`` independent learners of one kind trained as one batched program.

A population is built like one agent, with a list of seeds (or ``n_agents`` and a first seed)::

    pop = FQLPopulation(rulebase, env.observation_space, env.action_space, n_agents=64, seed=0)
    records = pop.learn([gym.make("CartPole-v1") for _ in range(64)], total_steps=10_000)
    pop.members[3]            # the FQL agent of seed 3, as if it had been trained alone

Member ``i`` is the single agent built with seed ``seeds[i]`` (:attr:`Population.members`: the
learner's own class, constructed as usual, so its initial parameters and its random draws are
the single agent's) and its results are those of ``member.learn(envs[i], total_steps)`` run on
its own: the same episode resets (:func:`fuzzyrl.train.loop.episode_seed` of its seed and
episode number), the same random numbers in the same order from its own ``rng``, the same
updates. :meth:`Population.learn` takes :meth:`RulebaseLearner.learn
<fuzzyrl.agents.base.RulebaseLearner.learn>`'s budgets (steps and/or episodes, a member's own), its
callbacks (one a member, or shared; each sees its member as the single run would) and its
progress bar. What is batched is the arithmetic: every step, one inference-engine call evaluates all
members' states (with one parameter row a member, ``params=[B, n_params]``, when the learner
tunes the rulebase) and the learner's updates run on stacked arrays ``[B, ...]``.

Random draws stay per member — member ``i``'s come from its own generator, in the single
agent's order — in one of two ways:

* :class:`MemberDraws`: a loop of ``B`` small generator calls, one a member, each asking for
  what the single agent asks for (GARIC's SAM noise, PRL's choices). A numpy generator call
  costs some µs whatever its size, so with a few calls a member a step this loop can be most
  of a population's step.
* :class:`MemberStreams`: for a learner whose single agent takes its uniforms in order from a
  :class:`~fuzzyrl.agents.exploration.UniformStream` (FQL). The members' blocks are stacked
  ``[B, block]``; a step serves every member's uniforms with one fancy index, and only a member
  that runs short draws (its next block, from its own generator, as its stream would).

Environments: one single env a member (``envs[i]``), stepped together. Gymnasium's vector envs
reset a finished sub-env from the vector env's one generator (and on the *next* step), so they
cannot give member ``i`` the start states of its own seed; a list of single envs can.

Floating point: the batched reductions (a sum over a member's rules inside a ``[B, R]`` array,
a batched matrix product) may round differently from the single agent's in the last bit, so
the numbers agree to ~1e-12, not bit for bit (the tests use 1e-9).
"""

from __future__ import annotations

import copy
import operator
import time
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np
from gymnasium import spaces

from fuzzyrl.agents.base import LearnerConfig, RulebaseLearner
from fuzzyrl.agents.exploration import UniformStream, boltzmann, epsilon_greedy
from fuzzyrl.fuzzy.model import RuleBase
from fuzzyrl.train.callbacks import Callback, as_callbacks
from fuzzyrl.train.loop import EpisodeRecord, LoopState, episode_seed, make_progress_bar

Array = np.ndarray
M = TypeVar("M", bound=RulebaseLearner)

__all__ = ["MemberDraws", "MemberStreams", "Population", "Transition", "select"]


@dataclass(frozen=True)
class Transition:
    """One step of every member: states ``X[B, n_inputs]``, rewards, next states, and where the
    episode terminated and where that was a failure (``[B]`` bool)."""

    X: Array
    rewards: Array
    X_next: Array
    terminated: Array
    failure: Array


class MemberDraws:
    """A random source for rows that belong to members, each row drawn from its member's generator.

    The leading axis of every requested ``size`` is the concatenation of the members' rows:
    ``counts[i]`` rows belong to member ``i``. Each draw asks each member's generator for its own
    rows (shape ``(counts[i], *size[1:])``), so a member's generator sees exactly the calls the
    single agent would make on its own rows. Passed where a ``numpy.random.Generator`` is
    expected (:mod:`fuzzyrl.agents.exploration`).

    Parameters
    ----------
    rngs
        The members' generators.
    counts
        Rows of each member, ``[len(rngs)]``.
    """

    def __init__(self, rngs: Sequence[np.random.Generator], counts: Array | Sequence[int]):
        self.rngs = rngs
        self.counts = counts.tolist() if isinstance(counts, np.ndarray) else list(counts)
        self.rows = sum(self.counts)
        self._one_row = self.rows == len(self.counts) and max(self.counts, default=1) == 1

    def _draw(self, method: str, size: Any, *args: Any) -> Array:
        if isinstance(size, (int, np.integer)):
            n, rest = int(size), []
        else:
            n, *rest = (int(k) for k in np.atleast_1d(size))
        if n != self.rows:
            raise ValueError(f"{n} rows requested, the members have {self.rows}")
        if not rest and self._one_row:
            # one value a member: scalar calls give the same numbers from the same states as
            # size=1 and cost a fraction (rng.integers(n): ~1 µs, rng.integers(n, size=1): ~4 µs)
            return np.array(list(map(operator.methodcaller(method, *args), self.rngs)))
        sizes = [(k, *rest) for k in self.counts] if rest else self.counts  # an int: parsed faster
        parts = [
            getattr(rng, method)(*args, size=k) for rng, k in zip(self.rngs, sizes, strict=True)
        ]
        return np.concatenate(parts)

    def random(self, size: Any) -> Array:
        """Uniform on [0, 1)."""
        return self._draw("random", size)

    def integers(self, high: int, size: Any) -> Array:
        """Uniform integers in ``[0, high)``."""
        return self._draw("integers", size, high)

    def standard_normal(self, size: Any) -> Array:
        """Standard normal draws."""
        return self._draw("standard_normal", size)


class MemberStreams:
    """The members' :class:`~fuzzyrl.agents.exploration.UniformStream` s, stacked for a population.

    :meth:`take` gives member ``i`` the uniforms its own stream's ``take`` would give it, the
    members' blocks held as ``U[B, block]`` with one position each; :meth:`write_back` leaves
    every stream where the population left it. The streams must have one block size.
    """

    def __init__(self, streams: Sequence[UniformStream]):
        self.streams = list(streams)
        self.block = self.streams[0].block
        if any(st.block != self.block for st in self.streams):
            raise ValueError("the members' streams have different block sizes")
        self.U = np.stack([st.buffer for st in self.streams])
        self.pos = np.array([st.pos for st in self.streams], dtype=np.intp)
        self._row_start = np.arange(len(self.streams)) * self.block  # of U's rows in U.ravel()

    def take(self, counts: Array, d: int) -> Array:
        """``d`` uniforms a row for ``counts[i]`` rows of each member ``i`` (member order) →
        ``[Σ counts, d]``: member ``i``'s rows get its next ``counts[i] · d``, in order."""
        need = counts * d
        short = self.pos + need > self.block
        if short.any():  # as UniformStream.take
            if need.max() > self.block:
                raise ValueError(
                    f"{need.max()} uniforms asked for at once, the block has {self.block}"
                )
            for i in np.flatnonzero(short):
                self.streams[i].fresh_block(out=self.U[i])
                self.pos[i] = 0
        # member i's uniforms are U[i, pos[i]:pos[i] + need[i]], laid one after the other
        offset = self._row_start + self.pos - (need.cumsum() - need)
        flat = offset.repeat(need)
        flat += np.arange(len(flat))
        self.pos += need
        return self.U.ravel()[flat].reshape(-1, d)

    def keep(self, rows: Array) -> None:
        """Keep only the streams of the members ``rows`` (the others written back before)."""
        self.streams = [self.streams[r] for r in rows]
        self.U, self.pos = self.U[rows], self.pos[rows]
        self._row_start = np.arange(len(rows)) * self.block

    def write_back(self, rows: Array | None = None) -> None:
        """Give the streams of the members ``rows`` (all by default) their blocks and positions."""
        for i in range(len(self.streams)) if rows is None else rows:
            self.streams[i].buffer, self.streams[i].pos = self.U[i].copy(), int(self.pos[i])


def select(
    kind: str,
    levels: Array,
    q: Array,
    counts: Array | Sequence[int],
    rngs: Sequence[np.random.Generator],
) -> Array:
    """ε-greedy or Boltzmann choices for rows ``q[N, A]`` of members with their own ε (or T).

    ``counts[i]`` consecutive rows belong to member ``i``, whose exploration level is
    ``levels[i]`` and whose generator is ``rngs[i]``; each member draws what
    :meth:`~fuzzyrl.agents.exploration.Explorer.select` would draw on its rows alone.
    """
    rows_levels = np.repeat(levels, counts)
    draw = epsilon_greedy if kind == "epsilon_greedy" else boltzmann
    return draw(q, rows_levels, MemberDraws(rngs, counts))


class Population(ABC, Generic[M]):
    """``n_agents`` learners of :attr:`member_class` trained together (see the module docstring).

    Parameters
    ----------
    rulebase
        As for one agent, for every member; or one a member (``n_agents`` of them), which may
        differ in their terms' parameters only, and only where the learner batches every
        member's own parameters (not where :attr:`shared_parameters`): a GARIC population
        of seed-detuned bases (:func:`fuzzyrl.agents.garic.detune`).
    observation_space, action_space, config
        As for one agent; every member gets the same.
    n_agents, seed
        The number of members and the first one's seed: member ``i`` has seed ``seed + i``.
    seeds
        Or one seed a member (``n_agents``, if given, must be their number).

    Attributes
    ----------
    members : list of RulebaseLearner
        The members, single agents of :attr:`member_class`; up to date after :meth:`learn`.
    batch : list of RulebaseLearner
        During :meth:`learn`, the members whose rows the hooks compute, row ``r`` member
        ``batch[r]``: all of them, unless the learner drops finished ones (:meth:`keep`).
    """

    member_class: ClassVar[type[RulebaseLearner]]
    #: every member evaluates the first member's rulebase (its parameters too), so the members'
    #: rulebases must be equal, not just alike in structure.
    shared_parameters: ClassVar[bool] = False

    def __init__(
        self,
        rulebase: RuleBase | Sequence[RuleBase],
        observation_space: spaces.Space,
        action_space: spaces.Space,
        n_agents: int | None = None,
        seed: int = 0,
        config: LearnerConfig | None = None,
        seeds: Sequence[int] | None = None,
    ) -> None:
        if seeds is None:
            if n_agents is None:
                raise ValueError("give n_agents (members of seeds seed, seed + 1, ...) or seeds")
            seeds = [int(seed) + i for i in range(n_agents)]
        elif n_agents is not None and n_agents != len(seeds):
            raise ValueError(f"n_agents={n_agents} but {len(seeds)} seeds")
        if not seeds:
            raise ValueError("a population needs at least one member")
        rulebases = [rulebase] * len(seeds) if isinstance(rulebase, RuleBase) else list(rulebase)
        if len(rulebases) != len(seeds):
            raise ValueError(f"{len(rulebases)} rulebases for {len(seeds)} members")
        for i, rb in enumerate(rulebases[1:], 1):
            if rb != rulebases[0] and (self.shared_parameters or not _alike(rb, rulebases[0])):
                what = "be equal" if self.shared_parameters else "differ in term parameters only"
                raise ValueError(
                    f"member {i}'s rulebase '{rb.name}' is not the first member's: the rulebases "
                    f"of a {type(self).__name__} must {what}"
                )
        self.members: list[M] = [
            self.member_class(rb, observation_space, action_space, seed=s, config=config)
            for rb, s in zip(rulebases, seeds, strict=True)
        ]
        self.config = self.members[0].config
        self.fis = self.members[0].fis
        self.rngs = [m.rng for m in self.members]
        self.batch: list[M] = list(self.members)
        self.action_space = action_space

    @property
    def n_agents(self) -> int:
        return len(self.members)

    def inputs(self, obs: Sequence[Any]) -> Array:
        """The rulebase's inputs ``[n, n_inputs]`` from ``n`` observations, one a row."""
        X = np.asarray(obs, dtype=np.float64).reshape(len(obs), -1)
        return X[:, self.members[0]._obs_index]

    # -- the batched learner (one method a hook of the single agent) ------------------------------
    @abstractmethod
    def begin(self) -> None:
        """Stack the members' learned arrays for training."""

    @abstractmethod
    def finish(self) -> None:
        """Write the stacked arrays back into the members."""

    @abstractmethod
    def start(self, rows: Array, X: Array) -> None:
        """Episodes begin for the members ``rows`` in states ``X[len(rows), n_inputs]``."""

    @abstractmethod
    def act(self, X: Array) -> Array:
        """Every member's action (with exploration) in its state ``X[B, n_inputs]``, a row each."""

    @abstractmethod
    def observe(self, t: Transition) -> None:
        """Every member learns from its transition."""

    def end(self, rows: Array) -> None:  # noqa: B027 - optional hook
        """The episodes of the members ``rows`` ended."""

    def metrics(self, i: int) -> dict[str, float]:
        """Member ``i``'s :meth:`~fuzzyrl.agents.base.Learner.episode_metrics` (episode ended)."""
        return {}

    def sync(self, rows: Array) -> None:
        """Write the stacked state of the rows ``rows`` into their members (by default: of
        all, by :meth:`finish`; a learner may write just the rows asked for)."""
        self.finish()

    def keep(self, rows: Array) -> bool:
        """Keep only the rows ``rows`` in the batch (the others' members have finished and are
        written back); True if the learner did. By default it does not, and the finished rows
        are computed on to the end of :meth:`learn` (their results unused)."""
        return False

    # -- training --------------------------------------------------------------------------------
    def learn(
        self,
        envs: Any,
        total_steps: int | None = None,
        total_episodes: int | None = None,
        progress_bar: bool = True,
        callback: Any = None,
        description: str | None = None,
    ) -> list[list[EpisodeRecord]]:
        """Train every member for ``total_steps`` more steps and/or ``total_episodes`` more
        episodes (its own, whichever it reaches first), all together; returns each member's
        episode records (as :func:`fuzzyrl.train.loop.run`).

        Member ``i`` ends up as ``members[i].learn(env, total_steps, total_episodes,
        callback=...)`` would have left it on its own env, and its callbacks see what they
        would see there.

        Parameters
        ----------
        envs
            One single env a member (member ``i`` on ``envs[i]``), or a Gymnasium vector env
            without autoreset (``AutoresetMode.DISABLED``, sub-env ``i`` for member ``i``) whose
            ``reset(seed=[...], options={"reset_mask": mask})`` resets the masked sub-envs with
            their own seeds, as ``SyncVectorEnv`` does.
        total_steps, total_episodes
            The budget of every member (at least one of them).
        progress_bar
            A tqdm bar over the steps (without ``total_steps``: over all members' episodes).
        callback
            As :func:`fuzzyrl.train.loop.learn`'s — one callback or a list
            — called for every member (``state.agent`` is the member, ``state.env`` its env or
            the vector env); or a list of ``n_agents`` lists, member ``i``'s callbacks the
            ``i``-th (stateful ones — a :class:`~fuzzyrl.train.callbacks.CSVLogger`, a
            :class:`~fuzzyrl.train.callbacks.CheckpointCallback` — want one a member). A
            callback returning False stops that member, as it stops a single run.
        description
            The progress bar's label.

        Members finish at different steps when a budget of episodes or a callback stops them.
        A finished member is kept aside as a checkpoint keeps an agent (its arrays and scalars,
        its generator's state, its counters: :class:`_Kept`) and put back at the end. Its row
        leaves the batch where the learner can drop rows (:meth:`keep`; FQL) and the envs are
        single ones; otherwise the batch computes it on, with its env, until the last member
        is done — which, as the member is put back, changes nothing of it. Before a member's
        callbacks run, its state is written into it (:meth:`sync`), so that they see (and
        save) what the single agent would be at that episode's end.
        """
        if total_steps is None and total_episodes is None:
            raise ValueError("give total_steps or total_episodes (or both)")
        B = self.n_agents
        driver = _VectorDriver(envs) if hasattr(envs, "num_envs") else _ListDriver(envs)
        if driver.n != B:
            raise ValueError(f"{driver.n} envs for {B} members")
        cbs = _member_callbacks(callback, B)
        step_cbs = [[cb for cb in c if cb.wants_steps] for c in cbs]
        stepping = np.array([bool(c) for c in step_cbs])  # members with step callbacks
        records: list[list[EpisodeRecord]] = [[] for _ in range(B)]
        t0 = np.array([m.num_timesteps for m in self.members])
        now = time.perf_counter()
        states = [
            LoopState(m, driver.env(i), records[i], total_steps, total_episodes, now, int(t0[i]))
            for i, m in enumerate(self.members)
        ]
        bar = make_progress_bar(
            progress_bar,
            total_steps,
            None if total_episodes is None else B * total_episodes,
            description,
        )
        kept: dict[int, _Kept] = {}  # the finished members, as they finished
        finished = np.full(B, total_steps == 0 or total_episodes == 0)
        step = 0
        begun = False
        try:
            for i, state in enumerate(states):
                for cb in cbs[i]:
                    cb.on_training_start(state)
            if finished.all():
                return records
            live = np.arange(B)  # the members in the batch, one a row
            self.batch = list(self.members)
            self.begin()
            begun = True
            obs = driver.reset(live, self._episode_seeds(live))
            X = self.inputs(obs)
            self.start(live, X)
            ret = np.zeros(B)
            length = np.zeros(B, dtype=np.int64)
            while True:
                obs, rewards, terminated, truncated, failure = driver.step(self.act(X))
                step += 1
                ret += rewards
                length += 1
                X_next = self.inputs(obs)
                self.observe(Transition(X, rewards, X_next, terminated, failure))
                gone = finished[live]  # rows of finished members still computed
                stop = np.zeros(len(live), dtype=bool)  # rows whose members finish now
                for r in (stepping[live] & ~gone).nonzero()[0] if stepping.any() else ():
                    i = live[r]
                    self._counters(i, t0, step)
                    stop[r] = any([cb.on_step(states[i]) is False for cb in step_cbs[i]])
                if total_steps is not None and step >= total_steps:
                    stop[:] = True
                done = terminated | truncated
                if not (done.any() or stop.any()):  # no episode ends: on to the next step
                    if bar is not None:
                        _advance(bar, 1 if total_steps is not None else 0, step, records, ())
                    X = X_next
                    continue
                cut = stop & ~done & ~gone  # episodes cut by a member's budget or callback
                ended = (done | cut).nonzero()[0]
                if len(ended):
                    self.end(ended)
                mine = ended[~gone[ended]]  # the rows whose episodes count
                for r in mine:
                    i, m = live[r], self.batch[r]
                    records[i].append(
                        EpisodeRecord(
                            episode=m.num_episodes,
                            steps=int(t0[i]) + step,
                            ret=float(ret[r]),
                            length=int(length[r]),
                            terminated=bool(terminated[r]),
                            truncated=bool(truncated[r] or cut[r]),
                            failure=bool(failure[r]),
                            budget=bool(cut[r]),
                            extra=self.metrics(r),
                        )
                    )
                    m.num_episodes += 1
                    if total_episodes is not None and len(records[i]) >= total_episodes:
                        stop[r] = True
                heard = [r for r in mine if cbs[live[r]] or stop[r]]  # callbacks, or finished
                if heard:
                    self.sync(np.array(heard))
                for r in heard:
                    i = live[r]
                    self._counters(i, t0, step)
                    for cb in cbs[i]:
                        if cb.on_episode_end(states[i], records[i][-1]) is False:
                            stop[r] = True
                    if stop[r]:
                        kept[i] = _Kept(self.members[i])
                        finished[i] = True
                if bar is not None:
                    _advance(
                        bar, 1 if total_steps is not None else len(mine), step, records, live[mine]
                    )
                ret[ended] = 0.0
                length[ended] = 0
                if finished.all():
                    break
                keep = ~finished[live]
                if not keep.all() and driver.can_keep and self.keep(keep.nonzero()[0]):
                    rows = keep.nonzero()[0]
                    driver.keep(rows)
                    live, ret, length, X_next = live[rows], ret[rows], length[rows], X_next[rows]
                    ended = (np.cumsum(keep) - 1)[ended[keep[ended]]]  # as rows of the new batch
                    self.batch = [self.members[i] for i in live]
                if len(ended):
                    X_start = self.inputs(driver.reset(ended, self._episode_seeds(live[ended])))
                    X_next = X_next.copy()  # (the transition keeps its own)
                    X_next[ended] = X_start
                    self.start(ended, X_start)
                X = X_next
        finally:
            if begun:
                self.finish()
            for i in range(B):
                if i in kept:
                    kept[i].restore()
                else:
                    self._counters(i, t0, step)
            if bar is not None:
                bar.close()
            for i, state in enumerate(states):
                for cb in cbs[i]:
                    cb.on_training_end(state)
        return records

    def _counters(self, i: int, t0: Array, step: int) -> None:
        """Member ``i``'s step counter after ``step`` steps of :meth:`learn`."""
        self.members[i].num_timesteps = int(t0[i]) + step

    def _episode_seeds(self, rows: Array) -> list[int]:
        """The reset seeds of the next episodes of the members ``rows`` (indices of
        :attr:`members`; as the single loop's)."""
        return [episode_seed(self.members[i].seed, self.members[i].num_episodes) for i in rows]


def _alike(a: RuleBase, b: RuleBase) -> bool:
    """``a`` and ``b`` are equal but for their terms' parameters."""
    params = {(v.name, t.name): t.params for v in (*b.inputs, *b.outputs) for t in v.terms}
    return a.with_term_params(params) == b


def _member_callbacks(callback: Any, n: int) -> list[list[Callback]]:
    """Every member's callbacks: a list of ``n`` lists, one a member, or the same for all."""
    if (
        isinstance(callback, list | tuple)
        and len(callback) == n
        and all(isinstance(c, list | tuple) for c in callback)
    ):
        return [as_callbacks(c) for c in callback]
    return [as_callbacks(callback)] * n


def _advance(
    bar: Any, n: int, step: int, records: list[list[EpisodeRecord]], ended: Sequence[int] | Array
) -> None:
    """Move the progress bar on by ``n``; every 100 steps, show the episodes so far and the
    mean return of those that just ended."""
    bar.update(n)
    if step % 100 == 0:
        done = sum(len(r) for r in records)
        shown = {"episodes": done}
        if len(ended):
            shown["ep_return"] = f"{np.mean([records[i][-1].ret for i in ended]):.4g}"
        bar.set_postfix(shown, refresh=False)


class _Kept:
    """A finished member's state as a checkpoint keeps it (:meth:`RulebaseLearner.save
    <fuzzyrl.agents.base.RulebaseLearner.save>`: arrays, scalars, generator state, counters), to put
    back after the batch has gone on computing its row."""

    def __init__(self, member: RulebaseLearner):
        self.member = member
        self.arrays = {k: np.array(v, copy=True) for k, v in member._arrays().items()}
        self.scalars = copy.deepcopy(member._scalars())
        self.rng = copy.deepcopy(member.rng.bit_generator.state)
        self.counters = (member.num_timesteps, member.num_episodes)

    def restore(self) -> None:
        m = self.member
        m._set_arrays(self.arrays)
        m._set_scalars(self.scalars)
        m.rng.bit_generator.state = self.rng
        m.num_timesteps, m.num_episodes = self.counters


class _ListDriver:
    """One single env a member, stepped in turn."""

    #: the batch may drop envs (:meth:`keep`).
    can_keep = True

    def __init__(self, envs: Sequence[Any]):
        self.envs = list(envs)
        self.n = len(self.envs)

    def keep(self, rows: Array) -> None:
        """Step (and reset) only the envs ``rows`` from now on."""
        self.envs = [self.envs[r] for r in rows]
        self.n = len(self.envs)

    def env(self, i: int) -> Any:
        """Member ``i``'s env."""
        return self.envs[i]

    def reset(self, rows: Array, seeds: list[int]) -> Array:
        return np.array([self.envs[i].reset(seed=s)[0] for i, s in zip(rows, seeds, strict=True)])

    def step(self, actions: Array) -> tuple[Array, Array, Array, Array, Array]:
        obs, rewards, terminated, truncated, failure = [], [], [], [], []
        for env, action in zip(self.envs, actions, strict=True):
            o, r, te, tr, info = env.step(action)
            obs.append(o)
            rewards.append(r)
            terminated.append(te)
            truncated.append(tr)
            failure.append(info.get("failure", te))
        return (
            np.array(obs),
            np.array(rewards, dtype=np.float64),
            np.array(terminated, dtype=bool),
            np.array(truncated, dtype=bool),
            np.array(failure, dtype=bool),
        )


class _VectorDriver:
    """A Gymnasium vector env without autoreset, its sub-envs reset one by one with their seeds."""

    #: a vector env steps all its sub-envs: the batch keeps every row.
    can_keep = False

    def __init__(self, env: Any):
        from gymnasium.vector import AutoresetMode

        mode = env.metadata.get("autoreset_mode")
        if mode != AutoresetMode.DISABLED:
            raise ValueError(
                f"a population needs a vector env without autoreset (AutoresetMode.DISABLED), "
                f"this one resets in mode {mode}: its sub-envs' new episodes would not start "
                "from the members' own episode seeds"
            )
        self.vector_env = env
        self.n = env.num_envs

    def env(self, i: int) -> Any:
        """What a member's callbacks see as its env: the vector env."""
        return self.vector_env

    def reset(self, rows: Array, seeds: list[int]) -> Array:
        per_env: list[int | None] = [None] * self.n
        for i, s in zip(rows, seeds, strict=True):
            per_env[i] = s
        mask = np.zeros(self.n, dtype=bool)
        mask[rows] = True
        obs, _ = self.vector_env.reset(seed=per_env, options={"reset_mask": mask})
        return np.asarray(obs)[rows]

    def step(self, actions: Array) -> tuple[Array, Array, Array, Array, Array]:
        obs, rewards, terminated, truncated, info = self.vector_env.step(actions)
        terminated = np.asarray(terminated, dtype=bool)
        failure = terminated.copy()
        if "failure" in info:
            known = info.get("_failure", np.ones(self.n, dtype=bool))
            failure[known] = np.asarray(info["failure"], dtype=bool)[known]
        return (
            np.asarray(obs),
            np.asarray(rewards, dtype=np.float64),
            terminated,
            np.asarray(truncated, dtype=bool),
            failure,
        )

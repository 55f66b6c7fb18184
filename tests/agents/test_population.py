"""Populations: member i trained in the batch ends as the single agent of seed seeds[i] alone."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import envs  # noqa: F401 - registers the fuzzyrl/* ids
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents.exploration import UniformStream
from fuzzyrl.agents.fql import FQL, FQLConfig, FQLPopulation
from fuzzyrl.agents.garic import GARIC, GARICConfig, detune
from fuzzyrl.agents.garic_population import GARICPopulation
from fuzzyrl.agents.population import MemberDraws, MemberStreams
from fuzzyrl.agents.prl import PerceptionQ, PRLConfig
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.train.callbacks import Callback, CheckpointCallback, CSVLogger, StopOnThreshold
from fuzzyrl.train.loop import learn

SEEDS = [3, 8, 21]
STEPS = 300
CARTPOLE = "fuzzyrl/CartPoleContinuous-v0"
CARTPOLE_OBS = ("x", "x_dot", "theta", "theta_dot")
TOL = 1e-9


def _singles(cls, rulebase, env_id, config, steps=STEPS):
    """The single agents of SEEDS, each trained alone by the loop, and their records."""
    out = []
    for seed in SEEDS:
        env = gym.make(env_id)
        agent = cls(rulebase, env.observation_space, env.action_space, seed=seed, config=config)
        out.append((agent, learn(agent, env, total_steps=steps, progress_bar=False)))
    return out


def _assert_same_run(pop_records, member, single, single_records, arrays):
    assert len(pop_records) == len(single_records)
    for got, want in zip(pop_records, single_records, strict=True):
        assert got.row() == pytest.approx(want.row(), rel=TOL, abs=TOL)
    assert len(pop_records) > 1  # the reset of a next episode was checked too
    assert member.rng.bit_generator.state == single.rng.bit_generator.state  # same draws
    assert (member.num_timesteps, member.num_episodes) == (
        single.num_timesteps,
        single.num_episodes,
    )
    for name in arrays:
        np.testing.assert_allclose(
            getattr(member, name), getattr(single, name), rtol=TOL, atol=TOL, err_msg=name
        )


def _fql_box_rulebase():
    rb = load_rulebase(rulebase_path("fql_cartpole"))
    return rb.with_term_params({("push", "left"): (-10.0,), ("push", "right"): (10.0,)})


FQL_CASES = {
    # CartPole-v1 (Discrete: the vote of the rules' choices), ε-greedy decaying per episode
    "discrete-epsilon": (
        "CartPole-v1",
        lambda: load_rulebase(rulebase_path("fql_cartpole")),
        FQLConfig(epsilon=0.3, exploration_decay=0.9, q_init=100.0, learning_rate=0.05),
    ),
    # continuous force (the weighted sum of the candidates), Boltzmann: members' T diverge
    "box-boltzmann": (
        CARTPOLE,
        _fql_box_rulebase,
        FQLConfig(exploration="boltzmann", temperature=2.0, exploration_decay=0.8),
    ),
}


@pytest.mark.parametrize("case", list(FQL_CASES))
def test_fql_population_members_equal_the_single_agents(case):
    env_id, make_rulebase, config = FQL_CASES[case]
    rb = make_rulebase()
    env = gym.make(env_id)
    pop = FQLPopulation(rb, env.observation_space, env.action_space, seeds=SEEDS, config=config)
    records = learn(pop, [gym.make(env_id) for _ in SEEDS], total_steps=STEPS)
    singles = _singles(FQL, rb, env_id, config)
    for i, (single, single_records) in enumerate(singles):
        member = pop.members[i]
        _assert_same_run(records[i], member, single, single_records, ("q", "e"))
        assert member.explorer.level == single.explorer.level
        assert not np.allclose(member.q, config.q_init)  # it learned
    assert not np.allclose(pop.members[0].q, pop.members[1].q)  # members are independent


GARIC_CASES = {
    "paper": GARICConfig(
        observation=CARTPOLE_OBS,
        dv_dF="sign",
        trace_decay=0.0,
        aen_inputs="state",
        sam_sigma="r_hat",
    ),
    "defaults": GARICConfig(observation=CARTPOLE_OBS),
    "traces-correlated-sam-strength-critic": GARICConfig(
        observation=CARTPOLE_OBS,
        trace_decay=0.8,
        critic_trace_decay=0.5,
        sam_correlation=0.5,
        aen_inputs="strengths",
        dv_dF="none",
        sam_sigma="value",
    ),
}


def _garic_rulebase():
    return detune(load_rulebase(rulebase_path("cartpole_garic")), 0)


@pytest.mark.parametrize("case", list(GARIC_CASES))
def test_garic_population_members_equal_the_single_agents(case):
    config = GARIC_CASES[case]
    rb = _garic_rulebase()
    env = gym.make(CARTPOLE)
    pop = GARICPopulation(rb, env.observation_space, env.action_space, seeds=SEEDS, config=config)
    records = learn(pop, [gym.make(CARTPOLE) for _ in SEEDS], total_steps=STEPS)
    start = CompiledFIS(rb).params
    for i, (single, single_records) in enumerate(_singles(GARIC, rb, CARTPOLE, config)):
        member = pop.members[i]
        _assert_same_run(records[i], member, single, single_records, ("aen_a", "aen_b", "aen_c"))
        np.testing.assert_allclose(member.fis.params, single.fis.params, rtol=TOL, atol=TOL)
        assert not np.allclose(member.fis.params, start)  # its ASN learned


def test_a_vector_env_without_autoreset_gives_the_same_members_as_single_envs():
    config = GARIC_CASES["paper"]
    rb = _garic_rulebase()
    vec = SyncVectorEnv(
        [lambda: gym.make(CARTPOLE) for _ in SEEDS], autoreset_mode=AutoresetMode.DISABLED
    )
    pop = GARICPopulation(
        rb, vec.single_observation_space, vec.single_action_space, n_agents=3, seed=5, config=config
    )
    records = learn(pop, vec, total_steps=200)
    assert [m.seed for m in pop.members] == [5, 6, 7]
    alone = GARICPopulation(
        rb, vec.single_observation_space, vec.single_action_space, n_agents=3, seed=5, config=config
    )
    expected = learn(alone, [gym.make(CARTPOLE) for _ in SEEDS], total_steps=200)
    assert [[r.row() for r in rs] for rs in records] == [[r.row() for r in rs] for rs in expected]
    for a, b in zip(pop.members, alone.members, strict=True):
        np.testing.assert_array_equal(a.fis.params, b.fis.params)


def test_a_vector_env_that_autoresets_is_refused():
    vec = gym.make_vec(CARTPOLE, num_envs=2, vectorization_mode="vector_entry_point")
    pop = GARICPopulation(
        _garic_rulebase(),
        vec.single_observation_space,
        vec.single_action_space,
        n_agents=2,
        config=GARIC_CASES["paper"],
    )
    with pytest.raises(ValueError, match="without autoreset"):
        learn(pop, vec, total_steps=10)


def test_member_draws_give_each_member_its_own_stream():
    counts = np.array([2, 0, 3])
    draws = MemberDraws([np.random.default_rng(s) for s in (1, 2, 3)], counts)
    u = draws.random((5, 4))
    k = draws.integers(7, 5)
    expected = [np.random.default_rng(s) for s in (1, 2, 3)]
    want_u = np.concatenate([g.random((n, 4)) for g, n in zip(expected, counts, strict=True)])
    want_k = np.concatenate([g.integers(7, size=n) for g, n in zip(expected, counts, strict=True)])
    np.testing.assert_array_equal(u, want_u)
    np.testing.assert_array_equal(k, want_k)
    with pytest.raises(ValueError, match="rows"):
        draws.random(4)
    # one row a member (scalar calls): what size=1 calls give, leaving the same states
    rngs, expected = ([np.random.default_rng(s) for s in (4, 5)] for _ in range(2))
    one = MemberDraws(rngs, [1, 1])
    for _ in range(50):
        got = [one.integers(1000, 2), one.random(2), one.standard_normal(2)]
        want = [
            np.concatenate([g.integers(1000, size=1) for g in expected]),
            np.concatenate([g.random(1) for g in expected]),
            np.concatenate([g.standard_normal(1) for g in expected]),
        ]
        for a, b in zip(got, want, strict=True):
            np.testing.assert_array_equal(a, b)
    assert [g.bit_generator.state for g in rngs] == [g.bit_generator.state for g in expected]


def test_member_streams_give_each_member_what_its_own_stream_gives():
    def streams():
        return [UniformStream(np.random.default_rng(s), block=10) for s in (1, 2, 3)]

    together, alone = MemberStreams(streams()), streams()
    for counts in ([2, 0, 3], [1, 4, 0], [3, 3, 3], [0, 0, 5], [5, 1, 2]):  # refills on the way
        counts = np.array(counts)
        got = together.take(counts, 2)
        want = [st.take(2 * n).reshape(n, 2) for st, n in zip(alone, counts, strict=True)]
        np.testing.assert_array_equal(got, np.concatenate(want))
    together.write_back()
    for a, b in zip(together.streams, alone, strict=True):
        assert a.pos == b.pos and a.rng.bit_generator.state == b.rng.bit_generator.state
        np.testing.assert_array_equal(a.buffer, b.buffer)
    with pytest.raises(ValueError, match="block"):
        together.take(np.array([6, 0, 0]), 2)


@pytest.mark.parametrize(
    "config",
    [
        PRLConfig(epsilon=0.2, trace_decay=0.5),
        PRLConfig(exploration="boltzmann", temperature=0.5, trace_decay=0.9, discount=0.8),
    ],
    ids=["epsilon", "boltzmann"],
)
def test_perception_q_rows_equal_the_single_learners(config):
    # one PerceptionQ of B rows, a generator a row, against B single learners (B = 1)
    rb = load_rulebase(rulebase_path("tileworld_perception"))
    seeds, n, T = (4, 9, 30), 8, 60
    rows = np.arange(len(seeds))
    pop = PerceptionQ(rb, config, [np.random.default_rng(s) for s in seeds])
    singles = [PerceptionQ(rb, config, np.random.default_rng(s)) for s in seeds]
    world = np.random.default_rng(0)  # the candidates' percepts and the rewards
    X = world.uniform(0.0, 1.0, (len(seeds), n, 2))
    for t in range(T):
        explore = t % 10 != 9
        k, F = pop.choose(X, explore=explore)
        X_next = world.uniform(0.0, 1.0, X.shape)
        rewards = X[rows, k, 0] - 0.5  # rewarded for a high demand potential
        terminal = np.full(len(seeds), t % 20 == 19)
        delta = pop.update(F[rows, k], rewards, pop.features(X_next), terminal)
        for i, q in enumerate(singles):
            k_i, F_i = q.choose(X[i : i + 1], explore=explore)
            assert k_i.tolist() == [k[i]]
            np.testing.assert_allclose(F_i[0], F[i], rtol=TOL, atol=TOL)
            one = slice(i, i + 1)
            d = q.update(F_i[:, k[i]], rewards[one], q.features(X_next[one]), terminal[one])
            assert d[0] == pytest.approx(delta[i], abs=TOL)
        if terminal[0]:
            pop.start_episode()
            for q in singles:
                q.start_episode()
        X = X_next
    for theta, e, single in zip(pop.theta, pop.e, singles, strict=True):
        np.testing.assert_allclose(theta, single.theta[0], rtol=TOL, atol=TOL)
        np.testing.assert_allclose(e, single.e[0], rtol=TOL, atol=TOL)
    for draws, single in zip(pop.draws.rngs, singles, strict=True):
        assert draws.bit_generator.state == single.draws.bit_generator.state
    assert not np.allclose(pop.theta, 0.0)  # learned
    assert not np.allclose(pop.theta[0], pop.theta[1])  # independently


#: the engine's triangle/LMOM fast path (min), its general path (product)
@pytest.mark.parametrize("conjunction", ["min", "product"])
def test_garic_population_other_conjunctions(conjunction):
    base = _garic_rulebase()
    rb = base.replace(operators=dataclasses.replace(base.operators, conjunction=conjunction))
    config = GARIC_CASES["defaults"]
    env = gym.make(CARTPOLE)
    pop = GARICPopulation(rb, env.observation_space, env.action_space, seeds=SEEDS, config=config)
    records = learn(pop, [gym.make(CARTPOLE) for _ in SEEDS], total_steps=200)
    for i, (single, single_records) in enumerate(_singles(GARIC, rb, CARTPOLE, config, 200)):
        _assert_same_run(records[i], pop.members[i], single, single_records, ("aen_b",))
        np.testing.assert_allclose(pop.members[i].fis.params, single.fis.params, atol=TOL)


class _Walk(gym.Env):
    """x in [0, 1] pushed by the action (Discrete(2): ∓0.1; Box: 0.1 a) plus noise; ends outside."""

    def __init__(self, discrete: bool):
        self.discrete = discrete
        self.observation_space = gym.spaces.Box(0.0, 1.0, (1,), np.float64)
        if discrete:
            self.action_space = gym.spaces.Discrete(2)
        else:
            self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.t = self.np_random.uniform(0.2, 0.8), 0
        return np.array([self.x]), {}

    def step(self, action):
        push = (2 * int(action) - 1) if self.discrete else float(np.asarray(action)[0])
        self.x += 0.1 * push + self.np_random.normal(0.0, 0.05)
        self.t += 1
        out = not 0.0 <= self.x <= 1.0
        return np.array([min(max(self.x, 0.0), 1.0)]), -float(out), out, self.t >= 30, {}


#: two rules that leave a gap (0.4, 0.6) where no rule fires
GAP = """
name: gap
inputs:
  x:
    range: [0, 1]
    terms: {LO: triangle 0 0 0.4, HI: triangle 0.6 1 1}
outputs:
  u:
    range: [-1, 1]
    default: 0.25
    terms: {neg: singleton -1, pos: singleton 1}
operators: {conjunction: product, defuzzifier: wavg}
rules:
  - if x is LO then u is pos
  - if x is HI then u is neg
"""


@pytest.mark.parametrize("discrete", [True, False], ids=["discrete", "box"])
def test_fql_population_where_no_rule_fires(discrete):
    rb = load_rulebase("gap.yaml", text=GAP)
    config = FQLConfig(epsilon=0.2)
    env = _Walk(discrete)
    pop = FQLPopulation(rb, env.observation_space, env.action_space, seeds=SEEDS, config=config)
    records = learn(pop, [_Walk(discrete) for _ in SEEDS], total_steps=STEPS)
    unfired = 0
    for i, seed in enumerate(SEEDS):
        single = _CountingFQL(rb, env.observation_space, env.action_space, seed=seed, config=config)
        single_records = learn(single, _Walk(discrete), total_steps=STEPS, progress_bar=False)
        _assert_same_run(records[i], pop.members[i], single, single_records, ("q", "e"))
        unfired += single.unfired
    assert unfired > 10  # the gap was visited: the default (or a random) action was checked


class _CountingFQL(FQL):
    """FQL counting the states it acted in where no rule fired."""

    unfired = 0

    def act(self, obs):
        self.unfired += not self.fis.strengths(self.inputs(obs)).any()
        return super().act(obs)


# -- Population.learn: budgets of episodes, callbacks, progress bar ------------------------------
FQL_LEARN = FQLConfig(epsilon=0.3, exploration_decay=0.9, q_init=100.0, learning_rate=0.05)


def _fql(seed_or_seeds, config=FQL_LEARN):
    rb = load_rulebase(rulebase_path("fql_cartpole"))
    env = gym.make("CartPole-v1")
    if isinstance(seed_or_seeds, list):
        return FQLPopulation(
            rb, env.observation_space, env.action_space, seeds=seed_or_seeds, config=config
        )
    return FQL(rb, env.observation_space, env.action_space, seed=seed_or_seeds, config=config)


def _assert_same_member(member, single, member_records, single_records):
    assert len(member_records) == len(single_records)
    for got, want in zip(member_records, single_records, strict=True):
        assert got.row() == pytest.approx(want.row(), rel=TOL, abs=TOL)
    assert member.rng.bit_generator.state == single.rng.bit_generator.state
    assert (member.num_timesteps, member.num_episodes) == (
        single.num_timesteps,
        single.num_episodes,
    )
    assert member.stream.pos == single.stream.pos
    assert member.explorer.level == single.explorer.level
    np.testing.assert_allclose(member.q, single.q, rtol=TOL, atol=TOL)
    np.testing.assert_allclose(member.e, single.e, rtol=TOL, atol=TOL)


def _cartpoles(kind):
    """One CartPole-v1 a member: single envs, or a vector env without autoreset."""
    if kind == "list":
        return [gym.make("CartPole-v1") for _ in SEEDS]
    makers = [lambda: gym.make("CartPole-v1") for _ in SEEDS]
    return SyncVectorEnv(makers, autoreset_mode=AutoresetMode.DISABLED)


@pytest.mark.parametrize("kind", ["list", "vector"])
@pytest.mark.parametrize(
    "budgets",
    [[(None, 6)], [(400, 3)], [(150, None), (None, 2)]],  # episodes; both; two calls in a row
    ids=["episodes", "steps-and-episodes", "continued"],
)
def test_population_budgets_of_episodes_end_members_as_single_runs(budgets, kind):
    pop = _fql(SEEDS)
    singles = [_fql(s) for s in SEEDS]
    for steps, episodes in budgets:
        batch = _cartpoles(kind)
        records = learn(pop, batch, total_steps=steps, total_episodes=episodes, progress_bar=False)
        for i, single in enumerate(singles):
            want = learn(single, gym.make("CartPole-v1"), steps, episodes, progress_bar=False)
            _assert_same_member(pop.members[i], single, records[i], want)
    # the members finished at different steps: the batch went on past the first one, without
    # the finished members' rows where the envs are single ones (FQLPopulation.keep)
    assert len({m.num_timesteps for m in pop.members}) == len(SEEDS)
    assert len(pop.batch) == (1 if kind == "list" else len(SEEDS))


def test_garic_population_budget_of_episodes():
    config = GARIC_CASES["defaults"]
    rb = _garic_rulebase()
    env = gym.make(CARTPOLE)
    pop = GARICPopulation(rb, env.observation_space, env.action_space, seeds=SEEDS, config=config)
    records = learn(pop, [gym.make(CARTPOLE) for _ in SEEDS], total_episodes=4, progress_bar=False)
    for i, seed in enumerate(SEEDS):
        single = GARIC(rb, env.observation_space, env.action_space, seed=seed, config=config)
        want = learn(single, gym.make(CARTPOLE), total_episodes=4, progress_bar=False)
        _assert_same_run(records[i], pop.members[i], single, want, ("aen_a", "aen_b", "aen_c"))
        np.testing.assert_allclose(pop.members[i].fis.params, single.fis.params, atol=TOL)
    assert len({m.num_timesteps for m in pop.members}) == len(SEEDS)


def _member_callbacks(folder, seed):
    return [
        CSVLogger(folder / f"metrics_{seed}.csv"),
        CheckpointCallback(folder / f"checkpoints_{seed}", every_episodes=2),
        StopOnThreshold(100, key="length"),
    ]


def test_population_callbacks_see_and_save_each_member_as_its_single_run(tmp_path):
    pop = _fql(SEEDS)
    seen = []  # one function for every member

    def note(state, record):
        seen.append((state.agent.seed, record.episode, state.agent.num_timesteps))

    callbacks = [[*_member_callbacks(tmp_path / "pop", s), note] for s in SEEDS]
    records = learn(
        pop,
        [gym.make("CartPole-v1") for _ in SEEDS],
        total_steps=1500,
        total_episodes=12,
        callback=callbacks,
        progress_bar=False,
    )
    along = []
    for i, seed in enumerate(SEEDS):
        single = _fql(seed)
        seen_before = len(seen)
        want = learn(
            single,
            gym.make("CartPole-v1"),
            1500,
            12,
            progress_bar=False,
            callback=[*_member_callbacks(tmp_path / "single", seed), note],
        )
        along.append(seen[seen_before:])
        _assert_same_member(pop.members[i], single, records[i], want)
        name = f"metrics_{seed}.csv"
        assert (tmp_path / "pop" / name).read_text() == (tmp_path / "single" / name).read_text()
        saved = sorted(p.name for p in (tmp_path / "single" / f"checkpoints_{seed}").iterdir())
        assert saved == sorted(p.name for p in (tmp_path / "pop" / f"checkpoints_{seed}").iterdir())
        assert len(saved) > 2
        for name in saved:  # a member's checkpoints are its single run's
            a = FQL.load(tmp_path / "pop" / f"checkpoints_{seed}" / name)
            b = FQL.load(tmp_path / "single" / f"checkpoints_{seed}" / name)
            _assert_same_member(a, b, [], [])
    # the population called the function with each member's state as its single run did
    pop_seen = seen[: len(seen) - sum(len(a) for a in along)]
    for seed, alone in zip(SEEDS, along, strict=True):
        assert [s for s in pop_seen if s[0] == seed] == alone
    ends = [len(r) for r in records]
    assert min(ends) < 12 and any(r[-1].length >= 100 for r in records)  # stopped on threshold


class _StopAt(Callback):
    """Stops the agent of ``seed`` after its ``at``-th step (a step callback)."""

    wants_steps = True

    def __init__(self, seed, at):
        self.seed, self.at = seed, at

    def on_step(self, state):
        return not (state.agent.seed == self.seed and state.agent.num_timesteps >= self.at)


def test_a_step_callback_stops_one_member_mid_episode():
    pop = _fql(SEEDS)
    stop = _StopAt(SEEDS[1], 37)
    records = learn(
        pop,
        [gym.make("CartPole-v1") for _ in SEEDS],
        total_steps=200,
        callback=stop,
        progress_bar=False,
    )
    for i, seed in enumerate(SEEDS):
        single = _fql(seed)
        want = learn(
            single, gym.make("CartPole-v1"), total_steps=200, progress_bar=False, callback=stop
        )
        _assert_same_member(pop.members[i], single, records[i], want)
    assert pop.members[1].num_timesteps == 37 and records[1][-1].budget
    assert pop.members[0].num_timesteps == pop.members[2].num_timesteps == 200


def test_population_progress_bar(capsys):
    pop = _fql(SEEDS)
    learn(pop, [gym.make("CartPole-v1") for _ in SEEDS], total_steps=250, description="pop")
    err = capsys.readouterr().err
    assert "pop" in err and "250/250" in err and "episodes=" in err
    learn(pop, [gym.make("CartPole-v1") for _ in SEEDS], total_episodes=2, description="eps")
    assert "6/6" in capsys.readouterr().err  # episodes of all members
    with pytest.raises(ValueError, match="total_steps or total_episodes"):
        learn(pop, [gym.make("CartPole-v1") for _ in SEEDS])


def test_the_population_classes_are_registered_under_their_learners_names():
    from fuzzyrl.agents import AGENTS, POPULATIONS, population_class

    assert population_class("fql") is FQLPopulation and population_class("garic") is GARICPopulation
    assert all(AGENTS[name] is cls.member_class for name, cls in POPULATIONS.items())
    with pytest.raises(KeyError, match="did you mean 'garic'"):
        population_class("garik")


def test_members_rulebases_must_be_alike_and_for_fql_equal():
    rb = _garic_rulebase()
    env = gym.make(CARTPOLE)
    spaces_ = (env.observation_space, env.action_space)
    detuned = [detune(rb, s) for s in SEEDS]
    pop = GARICPopulation(detuned, *spaces_, seeds=SEEDS, config=GARIC_CASES["defaults"])
    for member, base in zip(pop.members, detuned, strict=True):
        assert member.fis.rulebase == base
    other = load_rulebase(rulebase_path("fql_cartpole"))
    with pytest.raises(ValueError, match="differ in term parameters only"):
        GARICPopulation([rb, other, rb], *spaces_, seeds=SEEDS, config=GARIC_CASES["defaults"])
    box = _fql_box_rulebase()
    with pytest.raises(ValueError, match="must be equal"):
        FQLPopulation(
            [box, box.with_term_params({("push", "left"): (-5.0,)}), box], *spaces_, seeds=SEEDS
        )
    with pytest.raises(ValueError, match="2 rulebases for 3 members"):
        FQLPopulation([box, box], *spaces_, seeds=SEEDS)

"""Perception teams as Learners: built from the env's spaces, hooks with dicts, exact resume."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from envs import sensor_allocation_v0, tileworld_v0
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents import agent_class, load_learner
from fuzzyrl.agents.coevolutionary_prl import CoevolutionaryPRLConfig
from fuzzyrl.agents.tileworld_agents import MACFRLConfig

#: team → (env factory, its arguments (episodes of 40 steps), a config that explores and decays)
CASES = {
    "mac_frl": (
        tileworld_v0.parallel_env,
        {"radius": 5.0, "max_cycles": 40},
        MACFRLConfig(epsilon=0.3, exploration_decay=0.9, trace_decay=0.5),
    ),
    "coevolutionary_prl": (
        sensor_allocation_v0.parallel_env,
        {"max_cycles": 40},
        CoevolutionaryPRLConfig(
            exploration="boltzmann", temperature=0.5, exploration_decay=0.9, trace_decay=0.5
        ),
    ),
}


def spaces_of(env) -> tuple[dict, dict]:
    agents = env.possible_agents
    return {a: env.observation_space(a) for a in agents}, {a: env.action_space(a) for a in agents}


def play(team, env, steps: int, observations=None):
    """Train ``team`` for ``steps`` steps from ``observations`` (None: a new episode, reset
    with the seed ``team.seed + episode``); the rewards ``[steps, agents]`` and the
    observations of the episode in progress (None if it just ended)."""
    rewards = []
    for _ in range(steps):
        if observations is None:
            observations, infos = env.reset(seed=team.seed + team.num_episodes)
            team.on_episode_start(observations, infos)
        actions = team.act(observations)
        nxt, reward, terminations, truncations, infos = env.step(actions)
        team.observe(observations, actions, reward, nxt, terminations, truncations, infos)
        team.num_timesteps += 1
        rewards.append([reward[a] for a in env.possible_agents])
        observations = nxt
        if not env.agents:
            team.on_episode_end(terminations, truncations, infos)
            team.num_episodes += 1
            observations = None
    return np.array(rewards), observations


@pytest.mark.parametrize("sharing", [True, False], ids=["shared", "own"])
@pytest.mark.parametrize("name", list(CASES))
def test_a_loaded_team_continues_exactly(tmp_path, name, sharing):
    make_env, kwargs, config = CASES[name]
    config = dataclasses.replace(config, parameter_sharing=sharing)
    cls = agent_class(name)
    assert cls.multi_agent and cls.uses_rulebase
    env = make_env(**kwargs)
    whole = cls.build(*spaces_of(env), seed=3, config=config)
    reference, _ = play(whole, env, 100)
    env = make_env(**kwargs)
    first = cls.build(*spaces_of(env), seed=3, config=config)
    part1, observations = play(first, env, 60)  # an episode ended, the second half-way
    resumed = load_learner(first.save(tmp_path / "team.zip"))
    assert type(resumed) is cls and resumed.config == config
    assert resumed.observation_space == whole.observation_space
    assert resumed.action_space == whole.action_space
    part2, _ = play(resumed, env, 40, observations)
    np.testing.assert_array_equal(np.concatenate([part1, part2]), reference)
    for policy, want in zip(resumed.policies.values(), whole.policies.values(), strict=True):
        np.testing.assert_array_equal(policy.theta, want.theta)
        np.testing.assert_array_equal(policy.e, want.e)
        decayed = config.explorer().level * 0.9**2  # two episodes ended
        assert policy.explorer.level == want.explorer.level == pytest.approx(decayed)
    assert resumed.rng.bit_generator.state == whole.rng.bit_generator.state
    assert (resumed.num_timesteps, resumed.num_episodes) == (100, 2)
    assert not np.allclose(reference.sum(), 0.0)


def test_rulebases_are_named_by_policy_and_agent():
    env = sensor_allocation_v0.parallel_env()
    cls = agent_class("coevolutionary_prl")
    assert list(cls.build(*spaces_of(env)).rulebases()) == ["tuned_sensor", "tuned_motion"]
    own = cls.build(*spaces_of(env), config=CoevolutionaryPRLConfig(parameter_sharing=False))
    assert list(own.rulebases()) == [
        f"tuned_{p}_{i}" for p in ("sensor", "motion") for i in range(3)
    ]
    env = tileworld_v0.parallel_env()
    assert list(agent_class("mac_frl").build(*spaces_of(env)).rulebases()) == ["tuned"]


def test_an_experiments_rulebase_is_the_experiment_policys():
    env = tileworld_v0.parallel_env()
    independent = load_rulebase(rulebase_path("tileworld_independent"))
    team = agent_class("mac_frl").build(*spaces_of(env), seed=0, rulebase=independent)
    assert tuple(team.percept_names) == ("demand_potential",)
    assert team.rulebases()["tuned"].name == independent.name
    env = sensor_allocation_v0.parallel_env()
    sensor = load_rulebase(rulebase_path("sensor_allocation"))
    team = agent_class("coevolutionary_prl").build(*spaces_of(env), rulebase=sensor)
    assert team.policies["sensor"].fis.rulebase is sensor
    assert team.policies["motion"].fis.rulebase.name == "sensor-motion"  # shipped


def test_teams_refuse_unknown_policies_and_mismatched_agents():
    env = tileworld_v0.parallel_env()
    obs, act = spaces_of(env)
    cls = agent_class("mac_frl")
    rb = load_rulebase(rulebase_path("tileworld_perception"))
    with pytest.raises(ValueError, match="no policy sensor"):
        cls(obs, act, rulebases={"sensor": rb})
    with pytest.raises(ValueError, match="agents"):
        cls(obs, dict(list(act.items())[1:]))

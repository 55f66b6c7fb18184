"""GARICPopulation runs every GARIC option as the single agent does (the example's included)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the fuzzyrl/* ids
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents.garic import GARIC, GARICConfig, detune
from fuzzyrl.agents.garic_population import GARICPopulation
from fuzzyrl.train.loop import learn

CARTPOLE = "fuzzyrl/CartPoleContinuous-v0"
OBS = ("x", "x_dot", "theta", "theta_dot")
SEEDS = [1, 4]
STEPS = 400
TOL = 1e-9


@pytest.mark.parametrize(
    "options",
    [
        {"asn_perturbation": "force", "sigma_decay": 0.99, "sam_sigma": "value"},
        {
            "asn_perturbation": "force",
            "sigma_decay": 0.995,
            "sam_sigma": "r_hat",
            "trace_decay": 0.0,
        },
        {
            "asn_perturbation": "force",
            "sam_sigma": "value",
            "trace_decay": 0.9,
            "mirror_tying": True,
        },
    ],
)
def test_members_equal_single_agents_with_the_force_perturbation_and_sigma_decay(options):
    config = GARICConfig(observation=OBS, **options)
    rb = detune(load_rulebase(rulebase_path("cartpole_garic")), 0)
    env = gym.make(CARTPOLE)
    pop = GARICPopulation(rb, env.observation_space, env.action_space, seeds=SEEDS, config=config)
    records = learn(pop, [gym.make(CARTPOLE) for _ in SEEDS], total_steps=STEPS)
    for i, seed in enumerate(SEEDS):
        env = gym.make(CARTPOLE)
        single = GARIC(rb, env.observation_space, env.action_space, seed=seed, config=config)
        want = learn(single, env, total_steps=STEPS, progress_bar=False)
        assert len(records[i]) == len(want) > 1
        for got, exp in zip(records[i], want, strict=True):
            assert got.row() == pytest.approx(exp.row(), rel=TOL, abs=TOL)
        member = pop.members[i]
        np.testing.assert_allclose(member.fis.params, single.fis.params, rtol=TOL, atol=TOL)
        np.testing.assert_allclose(member.aen_b, single.aen_b, rtol=TOL, atol=TOL)
    # the options matter: without them the members would have learnt something else
    plain = GARICPopulation(
        rb,
        env.observation_space,
        env.action_space,
        seeds=SEEDS,
        config=GARICConfig(observation=OBS, sam_sigma=options["sam_sigma"]),
    )
    learn(plain, [gym.make(CARTPOLE) for _ in SEEDS], total_steps=STEPS)
    assert not np.allclose(plain.members[0].fis.params, pop.members[0].fis.params)

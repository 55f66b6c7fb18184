"""Every experiment file shipped in examples/ trains at a tiny budget through ``fuzzyrl train``
(one seed, or a population of two; its own budget key cut to a few steps or one episode): the run
folder gets its summary, every seed's agent loads back, and ``fuzzyrl evaluate`` plays it (the
full budgets' results are in docs/results.md)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from fuzzyrl.agents import AGENTS, load_learner
from fuzzyrl.io.yaml_io import read_document
from fuzzyrl.train.experiment import evaluate_command, load_experiment, run_all

ROOT = Path(__file__).resolve().parents[2]
EXPERIMENTS = sorted(
    p for p in (ROOT / "examples").glob("*.yaml") if not p.name.startswith("sweep_")
)
#: the learners whose modules need PyTorch (fuzzyrl[deep])
DEEP = {"independent_dqn", "dqn", "a2c", "reinforce"}


def tiny(path: Path) -> dict[str, Any]:
    """Overrides that keep the file's own keys but cut its budget and seeds."""
    _, doc = read_document(path, kind="experiment", keys=("env", "agent", "..."))
    out: dict[str, Any] = {}
    if "n_agents" in doc:
        out["n_agents"] = 2
    else:
        out["seeds"] = 1
    if "total_steps" in doc:
        out["total_steps"] = 20
    for key in ("total_episodes", "max_trials"):
        if key in doc:
            out[key] = 1
    for key in ("checkpoint_every", "evaluate_every"):
        if key in doc and "steps" in doc[key]:
            out[f"{key}.steps"] = 10
        elif key in doc:
            out[f"{key}.episodes"] = 1
    if "evaluate_every" in doc:
        for key in ("n_episodes", "max_steps"):
            if key in doc["evaluate_every"]:
                out[f"evaluate_every.{key}"] = 2
    return out


def test_every_example_experiment_file_is_here() -> None:
    assert len(EXPERIMENTS) >= 17, [p.name for p in EXPERIMENTS]


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.stem)
def test_the_example_experiment_trains_saves_and_loads(path: Path, tmp_path: Path) -> None:
    exp = load_experiment(path, tiny(path))
    if exp.agent in DEEP:
        pytest.importorskip("torch", reason="the deep learners need pip install 'fuzzyrl[deep]'")
    results = run_all(exp, tmp_path, progress_bar=False)
    assert len(results) == (2 if exp.n_agents else 1)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert sorted(summary["seeds"]) == sorted(str(s) for s in exp.seeds)
    for r in results:
        agent = load_learner(r.folder / "agent.zip")
        assert type(agent) is AGENTS[exp.agent]
        # a step budget is spent to the step (the MAC-FRL protocol's world goes on between
        # tests, so no episode need end); an episode budget is the steps of its episodes
        spent = exp.total_steps or sum(rec.length for rec in r.records)
        assert agent.num_timesteps == spent > 0
    # and `fuzzyrl evaluate` plays every seed's agent on the run's env
    assert evaluate_command(str(tmp_path), episodes=1, max_steps=20) == 0

"""Experiment files: located errors for bad ones (CLI exit 2), the run folder of a good one."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl import load_rulebase
from fuzzyrl.cli import main
from fuzzyrl.errors import RulebaseError
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.train.experiment import load_experiment

GOOD = """\
name: tiny
env: fuzzyrl/CartPoleContinuous-v0
env_kwargs: {max_episode_steps: 200}
agent: garic
rulebase: shipped:cartpole_garic.yaml
detune: {low: 0.02, high: 0.1}
config:
  observation: [x, x_dot, theta, theta_dot]
  learning_rate: 0.3
seeds: 2
max_trials: 3
checkpoint_every: {episodes: 2}
"""


def _write(tmp_path: Path, text: str, name: str = "exp.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("change", "line", "col", "message"),
    [
        (("agent: garic", "agent: garik"), 4, 8, "unknown agent 'garik' — did you mean 'garic'?"),
        (("  learning_rate: 0.3", "  learning_ratee: 0.3"), 9, 3, "unknown GARICConfig field 'learning_ratee' — did you mean 'learning_rate'?"),  # noqa: E501
        (("  learning_rate: 0.3", "  learning_rate: fast"), 9, 18, "GARICConfig.learning_rate must be float, got str 'fast'"),  # noqa: E501
        (("max_trials: 3", "max_trails: 3"), 11, 1, "unknown key 'max_trails' in the experiment"),
        (("max_trials: 3", "max_trials: 0"), 11, 13, "'max_trials' must be an integer ≥ 1, got 0"),
        (("seeds: 2", "seeds: [0, x]"), 10, 8, "'seeds' must be a count or a list of integers"),
        (("env: fuzzyrl/CartPoleContinuous-v0", "env: fuzzyrl/CartPoleContinous-v0"), 2, 6,
         "unknown env id 'fuzzyrl/CartPoleContinous-v0' — did you mean"),
        (("rulebase: shipped:cartpole_garic.yaml", "rulebase: nowhere.yaml"), 5, 11, "no rulebase file 'nowhere.yaml'"),  # noqa: E501
        (("rulebase: shipped:cartpole_garic.yaml", "rulebase: exp.yaml"), 5, 11, "'rulebase: exp.yaml' names this experiment file itself"),  # noqa: E501
        (("rulebase: shipped:cartpole_garic.yaml", "rulebase: ./cartpole_garic.yaml"), 5, 11, "write 'shipped:cartpole_garic.yaml'"),  # noqa: E501
        (("detune: {low: 0.02, high: 0.1}", "detune: {low: 0.02, hihg: 0.1}"), 6, 21,
         "unknown key 'hihg' in detune — did you mean 'high'?"),
        (("checkpoint_every: {episodes: 2}", "checkpoint_every: {every: 2}"), 12, 20,
         "unknown key 'every' in checkpoint_every"),
    ],
)  # fmt: skip
def test_bad_experiment_files_give_located_errors(
    tmp_path: Path, change: tuple[str, str], line: int, col: int, message: str
) -> None:
    old, new = change
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(RulebaseError) as info:
        load_experiment(path)
    found = [p for p in info.value.problems if message in p.message]
    assert found, info.value.problems
    where = found[0].where
    assert (where.file, where.line, where.column) == (str(path), line, col)


@pytest.mark.parametrize(
    ("text", "line", "col", "message"),
    [
        ("", 1, 1, "empty file: expected an experiment: a mapping with keys env, agent, ..."),
        ("# a comment\n- env\n", 2, 1, "expected an experiment: a mapping with keys"),
        ("env: !!python/object:os.system x\n", 1, 6, "YAML tags such as '!!python/object:os.system'"
         " are not allowed: an experiment holds plain mappings"),
        ("env: &e x\nagent: *e\n", 2, 8, "YAML aliases (*e) are not supported"),
        ("env: x\n---\nagent: y\n", 2, 1, "an experiment holds one YAML document, not several"),
        ("env: [x\n", 2, 1, "not valid YAML"),
        ("env: x\x07\n", 1, 1, "not valid YAML"),
    ],
)  # fmt: skip
def test_an_experiment_file_is_read_as_strictly_as_a_rulebase(
    tmp_path: Path, text: str, line: int, col: int, message: str
) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(RulebaseError) as info:
        load_experiment(path)
    found = [p for p in info.value.problems if message in p.message]
    assert found, info.value.problems
    assert (found[0].where.line, found[0].where.column) == (line, col)


def test_every_problem_is_reported_at_once_and_a_missing_budget_is_one(tmp_path: Path) -> None:
    text = GOOD.replace("max_trials: 3\n", "").replace("agent: garic", "agent: 3")
    with pytest.raises(RulebaseError) as info:
        load_experiment(_write(tmp_path, text))
    messages = [p.message for p in info.value.problems]
    assert any("missing a budget" in m for m in messages)
    assert any("'agent' must be a string" in m for m in messages)


def test_the_cli_prints_located_problems_and_exits_2(tmp_path: Path, capsys) -> None:
    path = _write(tmp_path, GOOD.replace("  learning_rate: 0.3", "  learning_ratee: 0.3"))
    assert main(["train", str(path)]) == 2
    out = capsys.readouterr()
    assert out.out.startswith(f"{path}:9:3: unknown GARICConfig field 'learning_ratee'")
    assert "Traceback" not in out.out + out.err
    _write(tmp_path, "env: [unclosed\n", "broken.yaml")
    assert main(["train", str(tmp_path / "broken.yaml")]) == 2
    assert "broken.yaml:" in capsys.readouterr().out
    assert main(["evaluate", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().out


def test_overrides_replace_dotted_keys_and_are_checked(tmp_path: Path) -> None:
    path = _write(tmp_path, GOOD)
    exp = load_experiment(path, overrides={"config.learning_rate": 0.7})
    assert exp.config["learning_rate"] == 0.7
    with pytest.raises(RulebaseError, match="did you mean 'discount'"):
        load_experiment(path, overrides={"config.discont": 0.7})


def test_train_writes_the_run_folder_and_evaluate_reads_it(tmp_path: Path, capsys) -> None:
    path = _write(tmp_path, GOOD)
    out = tmp_path / "run"
    assert main(["train", str(path), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    line = captured.out.strip().splitlines()[-1]
    # no seed reached the time limit in 3 trials, and the experiment does not stop there
    assert line.startswith("tiny: last episode return per seed: ")
    assert line.endswith(f"run folder {out}")
    assert "tiny seed 0" in captured.err  # the progress bar
    assert (out / "config.yaml").read_text() == GOOD
    summary = json.loads((out / "summary.json").read_text())
    assert summary["horizon"] == 200 and set(summary["seeds"]) == {"0", "1"}
    assert (out / "learning_curve.png").read_bytes()[:4] == b"\x89PNG"
    for seed in (0, 1):
        folder = out / f"seed_{seed}"
        rows = list(csv.DictReader((folder / "metrics.csv").open()))
        assert len(rows) == 3 and {"episode", "steps", "return", "length"} <= set(rows[0])
        assert summary["seeds"][str(seed)]["episodes"] == 3
        assert load_rulebase(folder / "tuned.yaml").name == "cartpole-garic"
        assert (folder / "checkpoints" / "agent_ep000002.zip").is_file()
    assert main(["evaluate", str(out), "--episodes", "1", "--max-steps", "50"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [ln.split(":")[0] for ln in lines] == ["seed 0", "seed 1"]


# -- n_agents: the seeds as one population ------------------------------------------------------
FQL_POP = """\
name: fql-pop
env: CartPole-v1
agent: fql
rulebase: shipped:fql_cartpole.yaml
config: {epsilon: 0.3, exploration_decay: 0.9, q_init: 100.0, learning_rate: 0.05}
n_agents: 3
total_episodes: 5
total_steps: 600
checkpoint_every: {episodes: 2}
"""


@pytest.mark.parametrize(
    ("change", "line", "col", "message"),
    [
        (("n_agents: 3", "n_agents: 0"), 6, 11, "'n_agents' must be an integer ≥ 1, got 0"),
        (("n_agents: 3", "n_agents: many"), 6, 11, "'n_agents' must be an integer ≥ 1, got 'many'"),
        (("n_agents: 3", "n_agents: 3\nseeds: [4, 5]"), 6, 11,
         "n_agents: 3 but 'seeds' gives 2 seeds"),
        (("agent: fql", "agent: garic_q"), 6, 11,
         "agent 'garic_q' does not train as a population; n_agents works with fql, garic"),
        (("n_agents: 3", "n_agents: 3\ndetune: {low: 0.5}"), 6, 11,
         "a population of 'fql' shares one rulebase, and 'detune' gives every seed its own"),
    ],
)  # fmt: skip
def test_bad_n_agents_give_located_errors(tmp_path, change, line, col, message):
    old, new = change
    path = _write(tmp_path, FQL_POP.replace(old, new))
    with pytest.raises(RulebaseError) as info:
        load_experiment(path)
    found = [p for p in info.value.problems if message in p.message]
    assert found, info.value.problems
    assert (found[0].where.line, found[0].where.column) == (line, col)


def test_the_cli_exits_2_on_a_bad_n_agents(tmp_path: Path, capsys) -> None:
    path = _write(tmp_path, FQL_POP.replace("n_agents: 3", "n_agents: -2"))
    assert main(["train", str(path), "--no-progress"]) == 2
    assert capsys.readouterr().out.startswith(f"{path}:6:11: 'n_agents' must be an integer")


def _same_run_folders(a: Path, b: Path, seeds) -> None:
    """The run folders of a population and of separate seeds hold the same results."""
    from fuzzyrl.agents import load_learner

    sa, sb = (json.loads((f / "summary.json").read_text())["seeds"] for f in (a, b))
    assert set(sa) == set(sb) == {str(s) for s in seeds}
    for s in seeds:
        ka, kb = ({k: v for k, v in d[str(s)].items() if k != "seconds"} for d in (sa, sb))
        assert ka.keys() == kb.keys()
        for key, value in ka.items():  # pytest.approx takes no None (a seed without success)
            if value is None or isinstance(value, str | bool):
                assert value == kb[key], key
            else:
                assert value == pytest.approx(kb[key], rel=1e-9), key
        fa, fb = a / f"seed_{s}", b / f"seed_{s}"
        rows_a = list(csv.DictReader((fa / "metrics.csv").open()))
        rows_b = list(csv.DictReader((fb / "metrics.csv").open()))
        assert len(rows_a) == len(rows_b) > 1
        for ra, rb in zip(rows_a, rows_b, strict=True):
            assert ra.keys() == rb.keys()
            assert [float(v) for v in ra.values()] == pytest.approx(
                [float(v) for v in rb.values()], rel=1e-9, abs=1e-9
            )
        ta, tb = (CompiledFIS(load_rulebase(f / "tuned.yaml")) for f in (fa, fb))
        assert ta.rulebase.rules == tb.rulebase.rules
        np.testing.assert_allclose(ta.params, tb.params, rtol=1e-9, atol=1e-9)
        names = sorted(p.name for p in (fa / "checkpoints").iterdir())
        assert names == sorted(p.name for p in (fb / "checkpoints").iterdir()) and names
        for name in ["../agent.zip", *names]:
            x, y = load_learner(fa / "checkpoints" / name), load_learner(fb / "checkpoints" / name)
            assert x.rng.bit_generator.state == y.rng.bit_generator.state
            assert (x.num_timesteps, x.num_episodes) == (y.num_timesteps, y.num_episodes)
            for key, value in x._arrays().items():
                np.testing.assert_allclose(value, y._arrays()[key], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("case", ["fql", "garic-detuned"])
def test_n_agents_trains_the_seeds_as_one_population_into_the_folders_of_separate_seeds(
    tmp_path: Path, capsys, case
) -> None:
    text = FQL_POP if case == "fql" else GOOD.replace("seeds: 2", "n_agents: 2")
    seeds = [0, 1, 2] if case == "fql" else [0, 1]
    pop, alone = tmp_path / "pop", tmp_path / "alone"
    assert main(["train", str(_write(tmp_path, text)), "--out", str(pop)]) == 0
    assert f"{len(seeds)} seeds" in capsys.readouterr().err  # the population's progress bar
    separate = text.replace(f"n_agents: {len(seeds)}", f"seeds: {len(seeds)}")
    path = _write(tmp_path, separate, "separate.yaml")
    assert main(["train", str(path), "--out", str(alone), "--no-progress"]) == 0
    _same_run_folders(pop, alone, seeds)
    assert load_experiment(tmp_path / "exp.yaml").n_agents == len(seeds)


def test_train_never_replaces_an_earlier_run_unless_asked(tmp_path: Path, capsys) -> None:
    path = _write(tmp_path, GOOD.replace("max_trials: 3", "max_trials: 1"))
    out = tmp_path / "run"
    assert main(["train", str(path), "--out", str(out), "--no-progress"]) == 0
    summary = (out / "summary.json").read_bytes()
    (out / "seed_7").mkdir()  # a seed of some other run
    capsys.readouterr()
    assert main(["train", str(path), "--out", str(out), "--no-progress"]) == 2
    assert "already holds a run" in capsys.readouterr().out
    assert (out / "summary.json").read_bytes() == summary and (out / "seed_7").is_dir()
    assert main(["train", str(path), "--out", str(out), "--no-progress", "--overwrite"]) == 0
    assert sorted(p.name for p in out.glob("seed_*")) == ["seed_0", "seed_1"]  # no stale seed
    other = tmp_path / "notes"
    other.mkdir()
    (other / "thesis.txt").write_text("mine")
    assert main(["train", str(path), "--out", str(other), "--overwrite"]) == 2
    assert "not a run folder" in capsys.readouterr().out
    assert (other / "thesis.txt").read_text() == "mine"

"""Every example script without a test module of its own runs end to end at a tiny budget, in
a fresh interpreter as a user runs it (``python examples/NAME.py ... --out DIR``), and writes its
``results.json`` with the headline keys its issue names (the full runs' numbers are in
docs/results.md)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: script → (tiny arguments, the keys results.json must hold)
SCRIPTS: dict[str, tuple[list[str], set[str]]] = {
    "acfrl_power_control": (
        ["--steps", "100", "--eval-steps", "50", "--curve-every", "50", "--jobs", "1"],
        {"acfrl_cost", "optimal_cost", "heuristic_cost", "best_constant_cost"},
    ),
    "env_baselines": ([], {"tileworld (radius 5) random", "sensor allocation greedy"}),
    "fql_mountaincar": (["--episodes", "2", "--eval", "1"], {"final_return"}),
    "fql_cartpole": (["--episodes", "3"], {"episodes_to_475", "best_100_average"}),
    "garic_cartpole": (
        ["--max-trials", "2", "--horizon", "200", "--no-progress"], {"trials_to_success", "seeds"}
    ),
    "garicq_cartpole": (
        ["--blocks", "tuned", "--methods", "garic,multi_garic_q", "--horizon", "200",
         "--max-trials", "2", "--max-steps", "300", "--workers", "1"],
        {"tuned"},
    ),
    "init_acrobot": (
        ["--steps", "300", "--learners", "fql_uniform", "fql_cmeans"],
        {"final_return", "budget_env_steps"},
    ),
    "power_control_baselines": (["--steps", "200"], {"optimal_cost", "heuristic_cost"}),
    "prl_sensor_allocation": (
        ["--train-steps", "200", "--eval-episodes", "1", "--workers", "1"],
        {"before", "after", "lambda"},
    ),
    "prl_tileworld": (
        ["--train-steps", "100", "--test-steps", "50"],
        {"coordinating", "independent", "random"},
    ),
    "pursuit": (
        ["--episodes", "1", "--learners", "fql,prl", "--eval-episodes", "1"],
        {"final_return", "budget_env_steps"},
    ),
}  # fmt: skip


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_the_example_script_writes_its_results(script: str, tmp_path: Path) -> None:
    args, keys = SCRIPTS[script]
    run = subprocess.run(
        [sys.executable, str(ROOT / "examples" / f"{script}.py"), "--seeds", "1", *args,
         "--out", str(tmp_path)],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    results = json.loads((tmp_path / "results.json").read_text())
    assert keys <= set(results), sorted(results)
    if script == "garicq_cartpole":
        assert [len(v["trials_to_success"]) for v in results["tuned"].values()] == [1, 1]
    if script == "prl_sensor_allocation":
        assert results["lambda"] == [0.0, 0.5, 0.9]
        assert len(results["before"]) == len(results["after"]) == 3
    if script == "pursuit":
        assert results["budget_env_steps"] == 200
        assert [len(results["final_return"][k]) for k in ("fql", "prl")] == [1, 1]


#: the example scripts whose own test modules run them (tests/test_ball_screw_example.py,
#: tests/test_hose_transport_example.py, tests/train/test_lbforaging_example.py, ...)
OWN_TESTS = {"ball_screw", "hose_transport", "lbforaging", "matrix_games", "soccer"}


def test_every_example_script_is_run_by_a_test() -> None:
    scripts = {p.stem for p in (ROOT / "examples").glob("*.py")}
    assert scripts == set(SCRIPTS) | OWN_TESTS

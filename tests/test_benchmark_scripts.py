"""The benchmarks run end to end at a tiny size, in a fresh interpreter as in docs/results.md
(``python benchmarks/NAME.py ...``): exit 0, and ``results.json`` with its keys where the script
writes one. The timings themselves are measured by running them at full size (docs/results.md);
bench_inference (the peers' engine table) takes too long at any size to run here."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: script → (tiny arguments, the keys of results.json written into --out, or None: no --out)
SCRIPTS: dict[str, tuple[list[str], set[str] | None]] = {
    "bench_dqn": (["--hidden", "16", "--warmup", "10", "--steps", "50", "--repeats", "1"], None),
    "bench_envs": (
        ["--steps", "20", "--repeats", "1", "--num-envs", "4", "--pursuit-games", "4",
         "--pursuit-steps", "10"],
        {"pursuit_speedup", "cartpole_vector_ratio", "steps_per_second"},
    ),
    "bench_games": (["--steps", "50", "--repeats", "1"], None),
    "bench_garicq": (["--steps", "50", "--rounds", "1", "--agents", "3", "--multi"], None),
    "bench_population": (
        ["--agents", "4", "--steps", "50", "--rounds", "1"], {"speedup", "agent_steps_per_s"}
    ),
    "bench_training": (["--steps", "100", "--repeats", "1"], None),
    "bench_validation": (["--repeats", "1"], {"validate_1mb_s", "ruamel_over_fuzzyrl_1mb"}),
}  # fmt: skip


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_the_benchmark_runs(script: str, tmp_path: Path) -> None:
    if script == "bench_dqn" and importlib.util.find_spec("stable_baselines3") is None:
        pytest.skip("bench_dqn times SB3's DQN beside ours: pip install 'fuzzyrl[baselines]'")
    args, keys = SCRIPTS[script]
    out = [] if keys is None else ["--out", str(tmp_path)]
    run = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / f"{script}.py"), *args, *out],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    if keys is not None:
        results = json.loads((tmp_path / "results.json").read_text())
        assert keys <= set(results), sorted(results)

"""examples/lbforaging.py at a tiny budget: ``--learners`` runs only the rows it names, and an
unknown row is refused with exit status 2 (the full runs' numbers are in docs/results.md)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from typing import Any

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "lbforaging.py"


def example() -> Any:
    pytest.importorskip("torch", reason="the LBF example's DQNs need fuzzyrl[deep]")
    pytest.importorskip("lbforaging", reason="the LBF example needs the lbforaging package")
    spec = importlib.util.spec_from_file_location("lbforaging_example", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_learners_runs_only_the_rows_it_names(tmp_path: Path) -> None:
    example().main(
        ["--parts", "variants", "--learners", "dqn_lr_0.005", "--steps", "100",
         "--eval-every", "100", "--lbf-seeds", "1", "--out", str(tmp_path)]
    )  # fmt: skip
    results = json.loads((tmp_path / "results.json").read_text())
    assert set(results["dqn_variants"]) == {"lr_0.005"}
    assert len(results["dqn_variants"]["lr_0.005"]) == 1  # one final return a seed
    assert "dqn" not in results.get("final_return", {})
    assert set(results["cpu_seconds"]) == {"dqn_lr_0.005"}


def test_an_unknown_learner_row_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        example().main(
            ["--parts", "variants", "--learners", "dqn_naive,sarsa", "--out", str(tmp_path)]
        )
    assert exit_.value.code == 2
    assert "no row sarsa" in capsys.readouterr().err
    assert not (tmp_path / "results.json").exists()

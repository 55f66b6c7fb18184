"""examples/soccer.py end to end at a tiny budget: the keys of results.json, frames, curves."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "soccer.py"


def example() -> Any:
    spec = importlib.util.spec_from_file_location("soccer_example", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_soccer_example_writes_the_issues_keys(tmp_path: Path) -> None:
    example().main(
        ["--seeds", "2", "--steps", "300", "--challenger-steps", "300", "--test-steps", "300",
         "--max-steps", "30", "--window", "2", "--players", "MR", "MM", "QQ",
         "--out", str(tmp_path)]
    )  # fmt: skip
    results = json.loads((tmp_path / "results.json").read_text())
    assert set(results["table"]) == {"MR", "MM", "QQ"} and len(results["cpu_seconds"]) == 2
    assert set(results["win_rate_vs_challenger"]) == {"minimax_q", "independent_q"}
    assert all(len(v) == 2 for v in results["win_rate_vs_challenger"].values())
    assert set(results["state_value"]) == {"shapley", "minimax_q"}
    assert 0.0 < results["state_value"]["shapley"] < 1.0
    assert len(results["state_value"]["minimax_q"]) == 2
    assert (tmp_path / "learning_curves.png").stat().st_size > 0
    assert len(list((tmp_path / "frames").glob("frame_*.png"))) >= 2
    assert results["seeds"] == [0, 1]
    # --first-seed runs the same seed again, alone: a long run split over processes
    example().main(
        ["--seeds", "1", "--first-seed", "1", "--steps", "300", "--challenger-steps", "300",
         "--test-steps", "300", "--max-steps", "30", "--window", "2", "--players", "MM", "QQ",
         "--out", str(tmp_path / "seed_1")]
    )  # fmt: skip
    alone = json.loads((tmp_path / "seed_1" / "results.json").read_text())
    assert alone["seeds"] == [1]
    assert alone["state_value"]["minimax_q"] == results["state_value"]["minimax_q"][1:]
    assert alone["table"]["QQ"] == {
        o: {k: v[1:] for k, v in row.items()} for o, row in results["table"]["QQ"].items()
    }


def test_the_soccer_example_needs_the_players_of_its_keys(tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exit_:
        example().main(["--players", "MR", "QQ", "--out", str(tmp_path)])
    assert exit_.value.code == 2

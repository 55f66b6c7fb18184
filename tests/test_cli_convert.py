"""`fuzzyrl convert`: FLL ⇄ YAML, the same system on both sides, located errors on bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.cli import main
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.io.fll import load_fll

DATA = Path(__file__).parent / "io" / "data"


def _outputs(rb, X):
    return CompiledFIS(rb)(X)


def test_fll_to_yaml_gives_a_valid_rulebase_computing_the_same_outputs(tmp_path, capsys):
    out = tmp_path / "tipping.yaml"
    assert main(["convert", str(DATA / "tipping.fll"), str(out)]) == 0
    assert main(["validate", str(out)]) == 0
    X = np.random.default_rng(0).uniform(0, 10, (50, 2))
    np.testing.assert_allclose(
        _outputs(load_rulebase(str(out)), X),
        _outputs(load_fll(DATA / "tipping.fll"), X),
        atol=1e-12,
    )
    assert "->" in capsys.readouterr().out


def test_yaml_to_fll_and_back_keeps_the_system(tmp_path):
    fll = tmp_path / "tsk.fll"
    assert main(["convert", rulebase_path("power_control_actor"), str(fll)]) == 0
    original = load_rulebase(rulebase_path("power_control_actor"))
    again = load_fll(fll)
    rng = np.random.default_rng(1)
    lo = np.array([v.range[0] for v in original.inputs])
    hi = np.array([v.range[1] for v in original.inputs])
    X = rng.uniform(lo, hi, (100, len(lo)))
    np.testing.assert_allclose(_outputs(again, X), _outputs(original, X), atol=1e-12)


def test_bad_input_is_a_located_error_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.fll"
    bad.write_text("Engine: e\nInputVariable: x\n  range: 1 0\n")
    assert main(["convert", str(bad), str(tmp_path / "x.yaml")]) == 2
    err = capsys.readouterr().out
    assert "bad.fll:" in err and "Traceback" not in err
    assert not (tmp_path / "x.yaml").exists()
    assert main(["convert", str(DATA / "tipping.fll"), str(tmp_path / "x.json")]) == 2
    assert "unknown file format '.json'" in capsys.readouterr().out

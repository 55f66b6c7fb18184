"""The compiled engine's documented edge cases: no rule fired, out-of-range and non-finite inputs,
single states, parameters updated in place and written back."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fuzzyrl import InputError, Operators, RuleBase, Term, Variable, load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.rule_grammar import parse_rule


def _gap_rulebase(defuzzifier: str, default: float | None) -> RuleBase:
    """x in [0, 10]; LO covers [0, 4], HI [6, 10]: nothing fires for x in (4, 6)."""
    x = Variable(
        "x", (0.0, 10.0), (Term("LO", "triangle", (0, 0, 4)), Term("HI", "triangle", (6, 10, 10)))
    )
    tsk = defuzzifier in ("wavg", "wsum")
    terms = (
        (Term("NEG", "constant", (-1.0,)), Term("POS", "constant", (1.0,)))
        if tsk
        else (Term("NEG", "triangle", (-1, -1, 0)), Term("POS", "triangle", (0, 1, 1)))
    )
    y = Variable("y", (-1.0, 1.0), terms, default=default)
    rules = (parse_rule("if x is LO then y is NEG"), parse_rule("if x is HI then y is POS"))
    return RuleBase("gap", (x,), (y,), rules, Operators(defuzzifier=defuzzifier))


@pytest.mark.parametrize(
    "defuzzifier", ["centroid", "bisector", "mom", "som", "lom", "wavg", "wsum", "lmom"]
)
def test_no_rule_fired_gives_the_default_and_is_reported(defuzzifier):
    fis = CompiledFIS(_gap_rulebase(defuzzifier, 0.25))
    ev = fis.evaluate([[1.0], [5.0], [9.0]])
    assert ev.fired[:, 0].tolist() == [True, False, True]
    assert ev.outputs[1, 0] == 0.25
    assert ev.no_rule_fired == 1
    assert ev.outputs[0, 0] < 0 < ev.outputs[2, 0]
    assert np.isfinite(ev.outputs).all()


def test_no_rule_fired_without_a_default_gives_the_range_midpoint():
    rb = _gap_rulebase("centroid", None)
    rb = rb.replace(outputs=(replace(rb.outputs[0], range=(-1.0, 3.0)),))
    assert CompiledFIS(rb)([5.0])[0] == 1.0


def test_no_rule_fired_has_zero_gradient():
    g = CompiledFIS(_gap_rulebase("wavg", 0.25)).gradient([[5.0]])
    assert not g.fired[0, 0]
    assert not g.d_params.any() and not g.d_inputs.any()


def test_inputs_outside_the_range_are_clipped():
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    inside = fis([[0.0, 10.0], [10.0, 3.0]])
    outside = fis([[-4.0, 17.0], [123.0, 3.0]])
    np.testing.assert_array_equal(outside, inside)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs_raise_input_error_naming_row_and_variable(bad):
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    with pytest.raises(InputError, match=r"'service'.*row 2"):
        fis([[1.0, 2.0], [3.0, 4.0], [5.0, bad]])


def test_wrong_input_shape_raises_input_error():
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    with pytest.raises(InputError, match=r"\[B, 2\]"):
        fis([[1.0, 2.0, 3.0]])


def test_single_state_is_a_batch_of_one():
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    single = fis([6.5, 9.8])
    assert single.shape == (1,)
    assert single[0] == fis([[6.5, 9.8]])[0, 0]
    # scikit-fuzzy's tutorial reports 19.85 for these inputs; our grid centroid differs from
    # its cut-point-refined universe by less than one grid step (1 % of the tip here)
    assert single[0] == pytest.approx(19.85, abs=0.05)


def test_params_updated_in_place_are_seen_and_written_back():
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    before = fis([[6.5, 9.8]])[0, 0]
    k = fis.param_names.index("tip.high.b")
    fis.params[k] = 20.0
    after = fis([[6.5, 9.8]])[0, 0]
    assert after < before
    rb = fis.to_rulebase()
    assert rb.variable("tip").term("high").params == (13.0, 20.0, 25.0)
    assert CompiledFIS(rb)([[6.5, 9.8]])[0, 0] == pytest.approx(after, abs=1e-12)

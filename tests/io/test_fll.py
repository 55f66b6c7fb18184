"""fuzzylite FLL import: engines in tests/io/data load and evaluate to worked numbers; problems
are reported at their line and column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyrl import Operators, RulebaseError, Term, load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.io.fll import dump_fll, load_fll

DATA = Path(__file__).parent / "data"


def test_tipping_engine_is_the_shipped_tipping_rulebase():
    rb = load_fll(DATA / "tipping.fll")
    shipped = load_rulebase(rulebase_path("tipping"))
    assert rb.inputs == shipped.inputs
    assert rb.outputs == shipped.outputs
    assert rb.rules == shipped.rules
    assert rb.operators == shipped.operators  # Centroid 25 (intervals) = resolution 26 (points)
    X = np.array([[6.5, 9.8], [2.0, 3.0], [9.0, 1.0]])
    np.testing.assert_array_equal(CompiledFIS(rb)(X), CompiledFIS(shipped)(X))
    # scikit-fuzzy's tutorial value is 19.85 for these inputs (see tests/fuzzy/test_peers.py)
    assert CompiledFIS(rb)([6.5, 9.8])[0] == pytest.approx(19.85, abs=0.05)


def test_obstacle_avoidance_evaluates_to_the_closed_form():
    rb = load_fll(DATA / "obstacle_avoidance.fll")
    assert rb.variable("obstacle").terms == (
        Term("left", "lshoulder", (0.0, 1.0)),
        Term("right", "rshoulder", (0.0, 1.0)),
    )
    ops = rb.operators
    assert (ops.implication, ops.defuzzifier, ops.resolution) == ("product", "centroid", 101)
    assert rb.outputs[0].default is None
    # obstacle 0.25: max(0.75 y, 0.25 (1 - y)), crossing at y = 0.25 (a grid point, so the
    # piecewise-linear set is exact): area 13/32, moment 97/384
    assert CompiledFIS(rb)([0.25])[0] == pytest.approx((97 / 384) / (13 / 32), abs=1e-12)
    # symmetric: obstacle on the right → steer left by as much
    y = CompiledFIS(rb)([[0.25], [0.75]])[:, 0]
    assert y[0] + y[1] == pytest.approx(1.0, abs=1e-12)


def test_takagi_sugeno_engine_evaluates_to_worked_numbers():
    rb = load_fll(DATA / "dimmer_tsk.fll")
    assert rb.name == "Dimmer"
    assert rb.variable("power").term("HIGH") == Term("HIGH", "linear", (-0.5, 0.1, 0.9))
    assert rb.operators.conjunction == "product" and rb.operators.defuzzifier == "wavg"
    fis = CompiledFIS(rb)
    # ambient 0.3: DARK 0.8 (HIGH = -0.5·0.3 + 0.1·0.4 + 0.9 = 0.79), MEDIUM 0.2 (0.5)
    assert fis([0.3, 0.4])[0] == pytest.approx(0.8 * 0.79 + 0.2 * 0.5, abs=1e-12)
    # ambient 0.7: MEDIUM 0.2 (0.5), BRIGHT 0.8 with weight 0.5 (0.25)
    assert fis([0.7, 0.0])[0] == pytest.approx((0.2 * 0.5 + 0.4 * 0.25) / 0.6, abs=1e-12)


def test_fll_text_is_accepted_as_well_as_a_path():
    text = (DATA / "obstacle_avoidance.fll").read_text()
    from_text, from_path = load_fll(text), load_fll(str(DATA / "obstacle_avoidance.fll"))
    assert from_text == from_path
    assert from_text.source == "<fll>" and from_path.source.endswith("obstacle_avoidance.fll")


def test_bell_and_sigmoid_parameters_are_reordered():
    rb = load_fll(
        "Engine: e\n"
        "InputVariable: x\n  range: 0 10\n"
        "  term: B Bell 5.000 2.000 3.000\n"  # centre width slope
        "  term: S Sigmoid 4.000 -2.000\n"  # inflection slope
        "  term: G Gaussian 1.000 0.500 1.000\n"  # a trailing height of 1
        "OutputVariable: y\n  range: 0 1\n  defuzzifier: Bisector 200\n"
        "  term: T Triangle 0 0.5 1\n"
        "RuleBlock: r\n  rule: if x is B then y is T\n  rule: if x is S then y is T\n"
    )
    x = rb.variable("x")
    assert x.term("B").params == (2.0, 3.0, 5.0)
    assert x.term("S").params == (-2.0, 4.0)
    assert x.term("G").params == (1.0, 0.5)
    assert (rb.operators.defuzzifier, rb.operators.resolution) == ("bisector", 201)


def _error(text: str) -> RulebaseError:
    with pytest.raises(RulebaseError) as info:
        load_fll(text)
    return info.value


BASE = (
    "Engine: e\n"  # 1
    "InputVariable: x\n"  # 2
    "  range: 0 10\n"  # 3
    "  term: A Triangle 0 5 10\n"  # 4
    "OutputVariable: y\n"  # 5
    "  range: 0 1\n"  # 6
    "  term: T Triangle 0 0.5 1\n"  # 7
    "RuleBlock: r\n"  # 8
    "  rule: if x is A then y is T\n"  # 9
)


@pytest.mark.parametrize(
    ("old", "new", "line", "column", "message"),
    [
        ("A Triangle 0 5 10", "A Rectangle 0 5", 4, 11, "term class 'Rectangle'"),
        ("A Triangle 0 5 10", "A Triangle 0 five 10", 4, 22, "expected a number, got 'five'"),
        ("A Triangle 0 5 10", "A Triangle 0 5", 4, 9, "a Triangle takes 3 parameters"),
        ("A Triangle 0 5 10", "A Triangle 0 5 10 0.5", 4, 9, "height 0.5"),
        ("if x is A then", "if x is B then", 9, 17, "unknown term 'B' of 'x'"),
        # fuzzylite's hedge 'extremely' reads as a term name here, then 'A' is unexpected
        ("if x is A then", "if x is extremely A then", 9, 27, "expected 'and', 'or' or 'then'"),
        ("rule: if x is A", "rule: if (x is A)", 9, 12, "parentheses"),
        ("RuleBlock: r\n", "RuleBlock: r\n  conjunction: EinsteinProduct\n", 9, 16, "conjunction"),
        ("range: 0 1\n", "range: 0 1\n  defuzzifier: Tsukamoto\n", 7, 16, "defuzzifier"),
        ("range: 0 10\n", "range: 10 0\n", 3, 10, "reversed"),
        ("range: 0 1\n", "range: 0 1\n  defuzzifier: Centroid 1\n", 7, 16, "resolution"),
        ("  range: 0 10\n", "", 2, 1, "has no 'range'"),
        ("RuleBlock: r\n", "RuleBlock: r\n  enabled: false\n", 9, 12, "disabled"),
    ],
)
def test_problems_are_located(old: str, new: str, line: int, column: int, message: str):
    text = BASE.replace(old, new, 1)
    assert text != BASE
    err = _error(text)
    first = err.first
    assert message in first.message
    assert (first.where.line, first.where.column) == (line, column)


def test_every_problem_is_reported_at_once():
    text = BASE.replace("A Triangle 0 5 10", "A Cosine 5 1").replace("T Triangle", "T Spike")
    err = _error(text)
    assert [p.where.line for p in err.problems] == [4, 7]


@pytest.mark.parametrize(
    "name", ["tipping", "cartpole_garic", "power_control_actor", "tileworld_perception"]
)
def test_dump_then_load_gives_the_rulebase_back(name: str):
    rb = load_rulebase(rulebase_path(name))
    if rb.operators.defuzzifier == "lmom":
        with pytest.raises(ValueError, match="local-mean-of-maximum"):
            dump_fll(rb)
        rb = rb.replace(operators=Operators(defuzzifier="bisector", resolution=57))
    back = load_fll(dump_fll(rb))
    assert (back.inputs, back.outputs, back.rules) == (rb.inputs, rb.outputs, rb.rules)
    assert back.operators == rb.operators

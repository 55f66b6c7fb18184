"""Semantic checks of rulebases built in Python (the loader's own use is tested in tests/io)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from fuzzyrl.errors import Location
from fuzzyrl.fuzzy.model import (
    Antecedent,
    Consequent,
    Operators,
    Rule,
    RuleBase,
    Term,
    Variable,
)
from fuzzyrl.fuzzy.rule_grammar import parse_rule
from fuzzyrl.fuzzy.validate import findings, problems


def _tri(name: str, a: float, b: float, c: float) -> Term:
    return Term(name, "triangle", (a, b, c))


def _base(**changes: object) -> RuleBase:
    x = Variable("x", (0.0, 10.0), (_tri("LO", 0, 0, 5), _tri("HI", 5, 10, 10)))
    y = Variable("y", (-1.0, 1.0), (_tri("NEG", -1, -1, 0), _tri("POS", 0, 1, 1)), default=0.0)
    rb = RuleBase(
        name="demo",
        inputs=(x,),
        outputs=(y,),
        rules=(
            parse_rule("if x is LO then y is NEG"),
            parse_rule("if x is not very HI then y is POS with 0.5"),
        ),
        source="demo.py",
    )
    return rb.replace(**changes)


def _messages(rb: RuleBase) -> list[str]:
    return [p.message for p in problems(rb)]


def _with_input_terms(*terms: Term) -> RuleBase:
    rb = _base()
    return rb.replace(inputs=(replace(rb.inputs[0], terms=terms),))


def _with_output_terms(*terms: Term, **ops: object) -> RuleBase:
    rb = _base()
    return rb.replace(outputs=(replace(rb.outputs[0], terms=terms),), operators=Operators(**ops))


def test_valid_base_has_no_problems() -> None:
    assert problems(_base()) == []


@pytest.mark.parametrize(
    ("rng", "fragment"),
    [
        ((10.0, 0.0), "is reversed"),
        ((1.0, 1.0), "is empty"),
        ((0.0, math.inf), "two finite numbers"),
        ((0.0,), "two finite numbers"),
        ((0.0, math.nan), "two finite numbers"),
    ],
)
def test_bad_ranges(rng: tuple[float, ...], fragment: str) -> None:
    rb = _base()
    rb = rb.replace(inputs=(replace(rb.inputs[0], range=rng),))
    (msg,) = _messages(rb)
    assert fragment in msg


@pytest.mark.parametrize(
    ("term", "fragment"),
    [
        (Term("LO", "triangel", (0, 0, 5)), "unknown shape 'triangel' of term 'LO' — did you mean"),
        (Term("LO", "triangle", (0, 5)), "a triangle takes 3 parameters, term 'LO' has 2"),
        (Term("LO", "triangle", (5, 0, 10)), "a <= b <= c with a < c"),
        (Term("LO", "triangle", (3, 3, 3)), "a <= b <= c with a < c"),
        (Term("LO", "trapezoid", (0, 2, 1, 4)), "a <= b <= c <= d"),
        (Term("LO", "gaussian", (0, 0)), "sigma must be > 0"),
        (Term("LO", "bell", (-1, 2, 0)), "width a must be > 0"),
        (Term("LO", "rshoulder", (5, 1)), "rshoulder parameters must satisfy a < b"),
        (Term("LO", "lshoulder", (5, 5)), "lshoulder parameters must satisfy a < b"),
        (Term("LO", "triangle", (0, math.nan, 5)), "not a finite number"),
        (Term("LO", "constant", (1.0,)), "only allowed on outputs"),
        (Term("if", "triangle", (0, 0, 5)), "is a rule keyword"),
        (Term("2x", "triangle", (0, 0, 5)), "not a valid name"),
    ],
)
def test_bad_input_terms(term: Term, fragment: str) -> None:
    rb = _with_input_terms(term, _tri("HI", 5, 10, 10))
    msgs = _messages(rb)
    assert any(fragment in m for m in msgs), msgs


def test_good_shapes_pass() -> None:
    rb = _with_input_terms(
        Term("LO", "trapezoid", (0, 0, 2, 5)),
        Term("HI", "gaussian", (10, 2)),
        Term("A", "bell", (1, 2, 5)),
        Term("B", "sigmoid", (-3, 5)),
        Term("C", "rshoulder", (5, 8)),
        Term("D", "lshoulder", (2, 5)),
    )
    assert problems(rb) == []


def test_duplicate_term_and_variable_names() -> None:
    rb = _with_input_terms(_tri("LO", 0, 0, 5), _tri("HI", 5, 10, 10), _tri("LO", 1, 2, 3))
    assert _messages(rb) == ["duplicate term 'LO' of 'x'"]
    rb = _base()
    clash = replace(rb.outputs[0], name="x")
    msgs = _messages(rb.replace(outputs=(rb.outputs[0], clash)))
    assert "duplicate variable 'x' (already an input)" in msgs
    msgs = _messages(rb.replace(inputs=(rb.inputs[0], rb.inputs[0])))
    assert msgs == ["duplicate variable 'x'"]


def test_unknown_names_in_rules_with_suggestion_and_offset() -> None:
    rb = _base(rules=(parse_rule("if x is HIGH then y is POS"),))
    (f,) = findings(rb)
    assert f.message == "unknown term 'HIGH' of 'x' — did you mean 'HI'?"
    assert f.path == ("rules", 0) and f.offset == len("if x is ")
    rb = _base(rules=(parse_rule("if xx is HI then z is POS"),))
    msgs = _messages(rb)
    assert msgs == [
        "unknown input variable 'xx' — did you mean 'x'?",
        "unknown output variable 'z' (expected one of 'y')",
    ]


def test_input_used_as_consequent_and_vice_versa() -> None:
    rb = _base(rules=(parse_rule("if y is POS then x is LO"),))
    assert _messages(rb) == [
        "'y' is an output: only inputs may appear before 'then'",
        "'x' is an input: only outputs may appear after 'then'",
    ]


def test_rule_level_checks() -> None:
    r = Rule((Antecedent("x", "LO", ("much",)),), (Consequent("y", "POS"),), weight=1.5)
    r2 = Rule((Antecedent("x", "LO"), Antecedent("x", "HI")), (), connective="xor")
    msgs = _messages(_base(rules=(r, r2)))
    assert "unknown hedge 'much' (expected one of 'not', 'very', 'somewhat')" in msgs
    assert "rule weight must be in [0, 1], got 1.5" in msgs
    assert "a rule needs at least one consequent" in msgs
    assert "connective must be 'and' or 'or', got 'xor'" in msgs
    assert any("appears twice in one rule" in m for m in msgs)
    assert _messages(_base(rules=())) == ["no rules: at least one rule is needed"]


def test_operators() -> None:
    ops = Operators(conjunction="prod", defuzzifier="centriod", softmin_k=0.0, resolution=2)
    msgs = _messages(_base(operators=ops))
    assert "unknown conjunction 'prod' — did you mean 'product'?" in msgs
    assert "unknown defuzzifier 'centriod' — did you mean 'centroid'?" in msgs
    assert "softmin_k must be a number > 0, got 0" in msgs
    assert "resolution must be an integer >= 3, got 2" in msgs
    assert _messages(_base(operators=Operators(resolution=True))) == [
        "resolution must be an integer >= 3, got True"
    ]


def test_tsk_consequents_need_weighted_defuzzifier() -> None:
    terms = (Term("NEG", "constant", (-1.0,)), Term("POS", "linear", (0.5, 0.1)))
    assert _messages(_with_output_terms(*terms, defuzzifier="wavg")) == []
    assert _messages(_with_output_terms(*terms, defuzzifier="wsum")) == []
    msgs = _messages(_with_output_terms(*terms, defuzzifier="centroid"))
    assert len(msgs) == 2 and all("needs defuzzifier 'wavg' or 'wsum'" in m for m in msgs)
    msgs = _messages(_with_output_terms(*terms, defuzzifier="lmom"))
    assert len(msgs) == 2
    # a linear consequent has one coefficient per input plus the constant
    bad = (Term("NEG", "constant", (-1.0,)), Term("POS", "linear", (0.5,)))
    (msg,) = _messages(_with_output_terms(*bad, defuzzifier="wavg"))
    assert "a linear takes 2 (c_1 c_0: one per input, then the constant)" in msg and "has 1" in msg


def test_weighted_defuzzifier_refuses_mamdani_terms() -> None:
    rb = _base(operators=Operators(defuzzifier="wavg"))
    msgs = _messages(rb)
    assert len(msgs) == 2
    assert "defuzzifier 'wavg' needs constant, linear or singleton output terms" in msgs[0]


def test_lmom_needs_alpha_cut() -> None:
    ok = (_tri("NEG", -1, -1, 0), Term("POS", "singleton", (1.0,)))
    assert _messages(_with_output_terms(*ok, defuzzifier="lmom")) == []


def test_default_inside_range() -> None:
    rb = _base()
    out = replace(rb.outputs[0], default=2.0)
    assert _messages(rb.replace(outputs=(out,))) == [
        "default 2 of 'y' must be a number inside its range [-1, 1]"
    ]
    assert _messages(rb.replace(outputs=(replace(out, default=None),))) == []
    # an input's default means nothing to the engine: allowed in Python (the file format refuses it)
    assert _messages(rb.replace(inputs=(replace(rb.inputs[0], default=1.0),))) == []


def test_needs_inputs_outputs_and_terms() -> None:
    rb = _base(inputs=(), rules=())
    msgs = _messages(rb)
    assert "no inputs: at least one variable is needed" in msgs
    rb = _base()
    msgs = _messages(rb.replace(outputs=(replace(rb.outputs[0], terms=()),)))
    assert "variable 'y' has no terms" in msgs


def test_model_locations_are_used() -> None:
    rb = _base()
    rule = replace(parse_rule("if x is HIGH then y is POS"), where=Location("f.yaml", 12, 5))
    (p,) = problems(rb.replace(rules=(rule,)))
    assert str(p.where) == f"f.yaml:12:{5 + len('if x is ')}"
    (p,) = problems(rb.replace(operators=Operators(conjunction="avg")))
    assert str(p.where) == "demo.py"


def test_suggestion_ignores_case() -> None:
    (msg,) = _messages(_base(rules=(parse_rule("if x is lo then y is POS"),)))
    assert msg == "unknown term 'lo' of 'x' — did you mean 'LO'?"

"""scikit-fuzzy interop: RuleBase → ControlSystem → RuleBase round trips, systems written with
scikit-fuzzy's own API read back, and clear errors for what either side cannot express."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import skfuzzy as fuzz
from skfuzzy import control as ctrl

from fuzzyrl import Operators, RuleBase, RulebaseError, Term, Variable, load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.rule_grammar import parse_rule
from fuzzyrl.io.skfuzzy_io import (
    from_skfuzzy,
    identify_term,
    skfuzzy_outputs,
    skfuzzy_simulation,
    to_simpful,
    to_skfuzzy,
)


def _without_defaults(rb: RuleBase) -> RuleBase:
    """scikit-fuzzy has no output default: what a round trip can give back."""
    return rb.replace(outputs=tuple(replace(v, default=None) for v in rb.outputs))


def _every_shape() -> RuleBase:
    """Every term shape scikit-fuzzy has, hedge 'not', weights, product/probsum, mom."""
    x = Variable(
        "x",
        (-1.0, 2.0),
        (
            Term("LOW", "lshoulder", (-0.4, 0.3)),
            Term("MID", "gaussian", (0.5, 0.35)),
            Term("HIGH", "rshoulder", (0.9, 1.6)),
        ),
    )
    z = Variable(
        "z",
        (0.0, 10.0),
        (Term("S", "sigmoid", (-1.5, 4.0)), Term("B", "bell", (2.0, 2.5, 6.0))),
    )
    y = Variable(
        "y",
        (0.0, 1.0),
        (
            Term("NONE", "triangle", (0.0, 0.0, 0.3)),
            Term("SOME", "trapezoid", (0.1, 0.35, 0.55, 0.8)),
            Term("ALL", "triangle", (0.6, 1.0, 1.0)),
        ),
    )
    rules = (
        parse_rule("if x is LOW and z is S then y is NONE"),
        parse_rule("if x is MID or z is B then y is SOME with 0.75"),
        parse_rule("if x is not HIGH and z is B then y is ALL with 0.5"),
        parse_rule("if x is HIGH then y is ALL"),
    )
    ops = Operators(conjunction="product", disjunction="probsum", defuzzifier="mom", resolution=81)
    return RuleBase("every_shape", (x, z), (y,), rules, ops)


@pytest.mark.parametrize(
    "rb",
    [load_rulebase(rulebase_path("tipping")), _every_shape()],
    ids=["tipping", "every-shape"],
)
def test_round_trip_through_scikit_fuzzy_is_equal(rb: RuleBase):
    back = from_skfuzzy(to_skfuzzy(rb), name=rb.name)
    expected = _without_defaults(rb).replace(description="")
    assert back.inputs == expected.inputs
    assert back.outputs == expected.outputs
    assert back.rules == expected.rules
    assert back.operators == expected.operators
    assert back == expected


def test_round_trip_keeps_every_defuzzifier():
    rb = load_rulebase(rulebase_path("tipping"))
    for method in ("centroid", "bisector", "mom", "som", "lom"):
        ops = replace(rb.operators, defuzzifier=method)
        assert from_skfuzzy(to_skfuzzy(rb.replace(operators=ops))).operators == ops


def test_the_converted_system_computes_what_we_compute():
    rb = _every_shape()
    X = np.array([[-0.8, 1.0], [0.4, 5.5], [1.7, 9.0], [0.95, 3.3]])
    ours = CompiledFIS(rb)(X)
    theirs = skfuzzy_outputs(skfuzzy_simulation(rb), X, rb.input_names, rb.output_names)
    h = 1.0 / (rb.operators.resolution - 1)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=h)  # see tests/fuzzy/test_peers.py


def test_a_system_written_with_scikit_fuzzy_reads_back():
    """The tutorial's system, written with automf and trimf, evaluates as scikit-fuzzy does."""
    quality = ctrl.Antecedent(np.arange(0, 11, 1), "quality")
    service = ctrl.Antecedent(np.arange(0, 11, 1), "service")
    tip = ctrl.Consequent(np.arange(0, 26, 1), "tip")
    quality.automf(3)
    service.automf(3)
    tip["low"] = fuzz.trimf(tip.universe, [0, 0, 13])
    tip["medium"] = fuzz.trimf(tip.universe, [0, 13, 25])
    tip["high"] = fuzz.trimf(tip.universe, [13, 25, 25])
    system = ctrl.ControlSystem(
        [
            ctrl.Rule(quality["poor"] | service["poor"], tip["low"]),
            ctrl.Rule(service["average"], tip["medium"]),
            ctrl.Rule(service["good"] | quality["good"], tip["high"]),
        ]
    )
    rb = from_skfuzzy(system, name="tutorial")
    assert rb.input_names == ("quality", "service")
    assert rb.variable("quality").terms == (
        Term("poor", "triangle", (0.0, 0.0, 5.0)),
        Term("average", "triangle", (0.0, 5.0, 10.0)),
        Term("good", "triangle", (5.0, 10.0, 10.0)),
    )
    assert rb.operators.resolution == 26
    assert rb.rules[0].connective == "or"
    sim = ctrl.ControlSystemSimulation(system)
    sim.input["quality"] = 6.5
    sim.input["service"] = 9.8
    sim.compute()
    assert CompiledFIS(rb)([6.5, 9.8])[0] == pytest.approx(sim.output["tip"], abs=0.05)


@pytest.mark.parametrize(
    ("shape", "params"),
    [
        ("triangle", (1.234, 4.5, 8.76)),  # kinks between the samples
        ("trapezoid", (-3.3, 0.7, 2.9, 5.05)),
        ("gaussian", (4.2, 1.3)),
        ("sigmoid", (1.7, 6.1)),
        ("sigmoid", (-0.9, 3.3)),
        ("bell", (1.6, 2.2, 5.4)),
        ("rshoulder", (2.2, 7.7)),
        ("lshoulder", (1.1, 3.9)),
    ],
)
def test_identify_term_recovers_the_parameters(shape: str, params: tuple[float, ...]):
    from fuzzyrl.io.skfuzzy_io import skfuzzy_membership

    universe = np.linspace(0.0, 10.0, 101)
    mf = skfuzzy_membership(Term("t", shape, params), universe)
    found = identify_term("t", universe, mf)
    assert found.shape == shape
    np.testing.assert_allclose(found.params, params, rtol=1e-6, atol=1e-9)


def test_identify_term_refuses_other_shapes():
    universe = np.linspace(0.0, 10.0, 101)
    with pytest.raises(RulebaseError, match="term 'pi'.*cannot express"):
        identify_term("pi", universe, fuzz.pimf(universe, 1, 3, 6, 9))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"operators": Operators(implication="product")}, "implication 'product'"),
        ({"operators": Operators(aggregation="sum")}, "aggregation 'sum'"),
        ({"operators": Operators(conjunction="softmin")}, "conjunction 'softmin'"),
        ({"operators": Operators(defuzzifier="lmom")}, "defuzzifier 'lmom'"),
        ({"rules": (parse_rule("if food is very good then tip is high"),)}, "hedges 'very'"),
    ],
)
def test_to_skfuzzy_names_what_it_cannot_express(change: dict, message: str):
    rb = load_rulebase(rulebase_path("tipping")).replace(**change)
    with pytest.raises(RulebaseError, match=message):
        to_skfuzzy(rb)


def test_to_skfuzzy_refuses_tsk_and_locates_the_term():
    rb = load_rulebase(rulebase_path("power_control_actor"))
    with pytest.raises(RulebaseError, match=r"power_control_actor.yaml:\d+:\d+: .*'constant'"):
        to_skfuzzy(rb)


def test_to_simpful_names_what_it_cannot_express():
    rb = load_rulebase(rulebase_path("tipping"))
    with pytest.raises(RulebaseError, match="defuzzifier 'mom'"):
        to_simpful(rb.replace(operators=Operators(defuzzifier="mom")))
    with pytest.raises(RulebaseError, match="disjunction 'probsum'"):
        to_simpful(rb.replace(operators=Operators(disjunction="probsum")))


def test_from_skfuzzy_refuses_mixed_connectives():
    x = ctrl.Antecedent(np.linspace(0, 1, 11), "x")
    y = ctrl.Consequent(np.linspace(0, 1, 11), "y")
    x.automf(3)
    y.automf(3)
    rule = ctrl.Rule((x["poor"] & x["good"]) | x["average"], y["good"])
    with pytest.raises(RulebaseError, match="mixes 'and' and 'or'"):
        from_skfuzzy(ctrl.ControlSystem([rule]))


def test_from_skfuzzy_refuses_an_uneven_output_universe():
    x = ctrl.Antecedent(np.linspace(0, 1, 11), "x")
    y = ctrl.Consequent(np.array([0.0, 0.1, 0.5, 0.9, 1.0]), "y")
    x.automf(3)
    y.automf(3)
    with pytest.raises(RulebaseError, match="not evenly spaced"):
        from_skfuzzy(ctrl.ControlSystem([ctrl.Rule(x["poor"], y["good"])]))

"""The rule grammar: what parses into what, and where malformed rules are reported."""

from __future__ import annotations

import string

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.fuzzy.model import Antecedent, Consequent, Rule
from fuzzyrl.fuzzy.rule_grammar import (
    KEYWORDS,
    RuleSyntaxError,
    parse_rule,
    parse_rule_spans,
    tokenize,
)
from fuzzyrl.io.yaml_io import format_rule


def test_simple_rule() -> None:
    rule = parse_rule("if theta is PO1 and theta_dot is PO2 then force is PL")
    assert rule == Rule(
        antecedents=(Antecedent("theta", "PO1"), Antecedent("theta_dot", "PO2")),
        consequents=(Consequent("force", "PL"),),
        connective="and",
        weight=1.0,
    )
    assert rule.text == "if theta is PO1 and theta_dot is PO2 then force is PL"


def test_or_rule_several_consequents_and_weight() -> None:
    rule = parse_rule("if food is poor or service is poor then tip is low and mood is bad with .25")
    assert rule.connective == "or"
    assert rule.consequents == (Consequent("tip", "low"), Consequent("mood", "bad"))
    assert rule.weight == 0.25


@pytest.mark.parametrize(
    ("text", "hedges"),
    [
        ("if x is A then y is B", ()),
        ("if x is not A then y is B", ("not",)),
        ("if x is not very A then y is B", ("not", "very")),
        ("if x is very somewhat very A then y is B", ("very", "somewhat", "very")),
        ("if x is not somewhat A then y is B", ("not", "somewhat")),
    ],
)
def test_hedges_in_written_order(text: str, hedges: tuple[str, ...]) -> None:
    assert parse_rule(text).antecedents[0].hedges == hedges


def test_spans_point_at_names() -> None:
    text = "if theta is PO1 and x_dot is NS4 then force is PVS with 0.8"
    parsed = parse_rule_spans(text)
    (v0, t0), (v1, t1) = parsed.antecedent_spans
    assert text[v0:].startswith("theta") and text[t0:].startswith("PO1")
    assert text[v1:].startswith("x_dot") and text[t1:].startswith("NS4")
    (cv, ct) = parsed.consequent_spans[0]
    assert text[cv:].startswith("force") and text[ct:].startswith("PVS")
    assert parsed.weight_offset is not None and text[parsed.weight_offset :] == "0.8"


def test_whitespace_is_free() -> None:
    assert parse_rule("  if   x is  A\tthen y is B ") == parse_rule("if x is A then y is B")


@pytest.mark.parametrize(
    ("text", "column", "fragment"),
    [
        ("", 0, "expected 'if' at the start of the rule, got the end"),
        ("when x is A then y is B", 0, "expected 'if'"),
        ("IF x is A then y is B", 0, "keywords are lower-case"),
        ("if x A then y is B", 5, "expected 'is' after 'x', got 'A'"),
        ("if x is then y is B", 8, "expected a term name of 'x', got 'then'"),
        ("if x is A then y is", 19, "got the end of the rule"),
        ("if x is A y is B", 10, "expected 'and', 'or' or 'then', got 'y'"),
        ("if x is A and y is B or z is C then w is D", 21, "mixing 'and' and 'or'"),
        ("if (x is A and y is B) then w is D", 3, "parentheses are not supported"),
        ("if x is A then y is B or z is C", 22, "'or' is not allowed after 'then'"),
        ("if x is A then y is very B", 20, "hedges ('very') are not allowed in a consequent"),
        ("if x is very not A then y is B", 13, "'not' must come first"),
        ("if x is not not A then y is B", 12, "'not' must come first"),
        ("if x is A then y is B with", 26, "a number (the rule weight)"),
        ("if x is A then y is B with high", 27, "a number (the rule weight)"),
        ("if x is A then y is B with 0.5 extra", 31, "'and', 'with' or the end"),
        ("if x is A; then y is B", 9, "unexpected character ';'"),
        ("if x is A then y is B; import os", 21, "unexpected character ';'"),
        ("if is is A then y is B", 3, "expected a variable name, got 'is'"),
    ],
)
def test_syntax_errors_have_offset_and_expectation(text: str, column: int, fragment: str) -> None:
    with pytest.raises(RuleSyntaxError) as info:
        parse_rule(text)
    assert info.value.offset == column
    assert fragment in info.value.message


def test_tokenize_ends_with_end_token() -> None:
    toks = tokenize("if x is 0.5")
    assert [t.kind for t in toks] == ["name", "name", "name", "number", "end"]
    assert toks[-1].offset == len("if x is 0.5")


_NAMES = st.builds(
    str.__add__,
    st.sampled_from(string.ascii_letters + "_"),
    st.text(alphabet=string.ascii_letters + string.digits + "_", max_size=5),
).filter(lambda s: s not in KEYWORDS)
_HEDGES = st.tuples(st.booleans(), st.lists(st.sampled_from(["very", "somewhat"]), max_size=3)).map(
    lambda t: ("not",) * t[0] + tuple(t[1])
)


@st.composite
def _rules(draw: st.DrawFn) -> Rule:
    ants = draw(st.lists(st.builds(Antecedent, _NAMES, _NAMES, _HEDGES), min_size=1, max_size=4))
    cons = draw(st.lists(st.builds(Consequent, _NAMES, _NAMES), min_size=1, max_size=3))
    weight = draw(st.one_of(st.just(1.0), st.floats(0, 1)))
    # one antecedent has no connective: it reads back as the default, "and"
    connective = draw(st.sampled_from(["and", "or"])) if len(ants) > 1 else "and"
    return Rule(tuple(ants), tuple(cons), connective, weight)


@settings(max_examples=200, deadline=None)
@given(_rules())
def test_written_rules_parse_back(rule: Rule) -> None:
    text = format_rule(rule)
    assert parse_rule(text) == rule
    assert parse_rule(text).text == text


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=80))
def test_any_text_parses_or_fails_cleanly(text: str) -> None:
    try:
        rule = parse_rule(text)
    except RuleSyntaxError as err:
        assert 0 <= err.offset <= len(text)
    else:
        assert rule.antecedents and rule.consequents

"""The rule grammar: what parses into what, and where malformed rules are reported."""

from __future__ import annotations

import pytest

from fuzzyrl.fuzzy.model import Antecedent, Consequent, Rule
from fuzzyrl.io.rule_grammar import RuleSyntaxError, parse_rule, parse_rule_spans, tokenize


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

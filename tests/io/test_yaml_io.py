"""Rulebase files: loading with locations, refusing what must not run, round trip, schema."""

from __future__ import annotations

import ast
import json
import os
import stat
from pathlib import Path

import jsonschema
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML

from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.errors import RulebaseError
from fuzzyrl.fuzzy import model
from fuzzyrl.fuzzy.model import Operators, RuleBase, Term, Variable
from fuzzyrl.fuzzy.rule_grammar import parse_rule
from fuzzyrl.io.yaml_io import SCHEMA_PATH, DocumentReader, dump_rulebase, format_number

RULEBASES = Path(__file__).resolve().parents[2] / "fuzzyrl" / "rulebases"
SHIPPED = sorted(RULEBASES.glob("*.yaml"))

COMMENTED = """\
# yaml-language-server: $schema=../schema/rulebase.schema.json
# a header comment
name: demo
description: a small base
inputs:
  speed:                       # m/s
    range: [0, 10]
    terms:
      slow: triangle 0.0 0 5   # written with "0.0" on purpose
      fast: triangle 5 10 10
outputs:
  brake:
    range: [-1, 1]
    default: 0
    terms:
      soft: triangle -1 -1 0
      hard: triangle 0 1 1     # the strong one
operators:
  conjunction: min
  defuzzifier: centroid        # grid defuzzifier
rules:
  # the only two rules
  - if speed is slow then brake is soft
  - if speed is not very fast then brake is hard with 0.8
"""


def _load(text: str, name: str = "demo.yaml") -> RuleBase:
    return load_rulebase(name, text=text)


def _errors(text: str) -> list[str]:
    with pytest.raises(RulebaseError) as info:
        _load(text)
    return [str(p) for p in info.value.problems]


# -- the shipped rulebases ----------------------------------------------------------------------
def test_the_issues_rulebases_ship() -> None:
    assert {p.stem for p in SHIPPED} >= {
        "cartpole_garic",
        "power_control_actor",
        "sensor_allocation",
        "sensor_motion",
        "tileworld_perception",
        "tipping",
    }


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_rulebases_load_and_start_with_schema_line(path: Path) -> None:
    rb = load_rulebase(path)
    assert rb.rules and rb.inputs and rb.outputs
    first = path.read_text().splitlines()[0]
    assert first == "# yaml-language-server: $schema=../schema/rulebase.schema.json"
    assert (path.parent / "../schema/rulebase.schema.json").resolve() == SCHEMA_PATH
    assert rulebase_path(path.stem) == str(path) or Path(rulebase_path(path.stem)).samefile(path)


def test_cartpole_has_the_tutorials_13_rules() -> None:
    table = """
        PO1 PO2 - - PL | PO1 ZE2 - - PM | PO1 NE2 - - ZE | ZE1 PO2 - - PS | ZE1 ZE2 - - ZE
        ZE1 NE2 - - NS | NE1 PO2 - - ZE | NE1 ZE2 - - NM | NE1 NE2 - - NL
        VS1 VS2 PO3 PO4 PS | VS1 VS2 PO3 PS4 PVS | VS1 VS2 NE3 NE4 NS | VS1 VS2 NE3 NS4 NVS
    """
    rows = [r.split() for r in table.replace("\n", "|").split("|") if r.strip()]
    rb = load_rulebase(RULEBASES / "cartpole_garic.yaml")
    assert rb.input_names == ("theta", "theta_dot", "x", "x_dot")
    got = []
    for rule in rb.rules:
        labels = {a.variable: a.term for a in rule.antecedents}
        got.append([labels.get(v, "-") for v in rb.input_names] + [rule.consequents[0].term])
        assert rule.connective == "and" and rule.weight == 1.0
        assert all(not a.hedges for a in rule.antecedents)
    assert got == rows
    force = rb.outputs[0]
    assert force.range == (-10.0, 10.0) and force.default == 0.0
    assert set(force.term_names) == {"PL", "PM", "PS", "PVS", "ZE", "NVS", "NS", "NM", "NL"}
    assert all(t.shape == "triangle" for v in (*rb.inputs, *rb.outputs) for t in v.terms)
    assert rb.operators == Operators(conjunction="softmin", softmin_k=10.0, defuzzifier="lmom")
    assert rb.variable("theta").range == (-0.21, 0.21)


def test_power_control_actor_is_tsk_with_six_constants() -> None:
    rb = load_rulebase(RULEBASES / "power_control_actor.yaml")
    power = rb.outputs[0]
    assert power.term_names == ("p1", "p2", "p3", "p4", "p5", "p6")
    assert {t.shape for t in power.terms} == {"constant"}
    assert rb.variable("backlog").term_names == ("SMALL", "LARGE")
    assert rb.variable("interference").term_names == ("SMALL", "MEDIUM", "LARGE")
    pairs = [
        (r.antecedents[0].term, r.antecedents[1].term, r.consequents[0].term) for r in rb.rules
    ]
    assert pairs == [
        (b, i, f"p{k}")
        for k, (b, i) in enumerate(
            ((b, i) for b in ("SMALL", "LARGE") for i in ("SMALL", "MEDIUM", "LARGE")), start=1
        )
    ]
    assert (rb.operators.conjunction, rb.operators.defuzzifier) == ("product", "wavg")


@pytest.mark.parametrize(
    ("name", "inputs", "consequents"),
    [
        ("tileworld_perception", ("demand_potential", "agent_potential"), ("q1", "q2", "q3", "q4")),
        ("sensor_allocation", ("x1", "x2"), ("theta1", "theta2", "theta3", "theta4")),
        ("sensor_motion", ("y1", "y2"), ("theta1", "theta2", "theta3", "theta4")),
    ],
)
def test_perception_rulebases(
    name: str, inputs: tuple[str, ...], consequents: tuple[str, ...]
) -> None:
    rb = load_rulebase(RULEBASES / f"{name}.yaml")
    assert rb.input_names == inputs
    assert [r.consequents[0].term for r in rb.rules] == list(consequents)
    assert all(v.term_names == ("SMALL", "LARGE") for v in rb.inputs)
    assert rb.operators.conjunction == "product" and rb.operators.defuzzifier in ("wsum", "wavg")
    # every SMALL/LARGE combination once
    combos = {tuple(a.term for a in r.antecedents) for r in rb.rules}
    assert len(combos) == 4


def test_tipping_is_scikit_fuzzys_example() -> None:
    rb = load_rulebase(RULEBASES / "tipping.yaml")
    assert rb.input_names == ("food", "service") and rb.output_names == ("tip",)
    assert rb.variable("tip").term("medium").params == (0.0, 13.0, 25.0)
    assert [r.connective for r in rb.rules] == ["or", "and", "or"]


# -- locations ----------------------------------------------------------------------------------
def test_locations_of_loaded_parts() -> None:
    rb = _load(COMMENTED)
    assert str(rb.variable("speed").where) == "demo.yaml:6:3"
    assert str(rb.variable("speed").term("fast").where) == "demo.yaml:10:13"
    assert str(rb.rules[1].where) == "demo.yaml:24:5"
    assert rb.rules[1].text == "if speed is not very fast then brake is hard with 0.8"
    assert rb.source == "demo.yaml"


def test_name_defaults_to_file_stem_and_default_may_be_omitted() -> None:
    text = COMMENTED.replace("name: demo\n", "").replace("    default: 0\n", "")
    rb = _load(text, "some/dir/my_base.yaml")
    assert rb.name == "my_base"
    assert rb.outputs[0].default is None


def test_every_problem_is_collected_in_line_order() -> None:
    text = (
        COMMENTED.replace("range: [0, 10]", "range: [10, 0]")
        .replace("triangle 5 10 10", "triangle 10 5 10")
        .replace("conjunction: min", "conjunction: minimum")
        .replace("brake is soft", "brake is sofft")
    )
    errors = _errors(text)
    assert errors == [
        "demo.yaml:7:12: range [10, 0] of 'speed' is reversed: lo < hi needed",
        "demo.yaml:10:13: triangle parameters must satisfy a <= b <= c with a < c "
        "(term 'fast' is triangle 10 5 10)",
        "demo.yaml:19:16: unknown conjunction 'minimum' — did you mean 'min'?",
        "demo.yaml:23:36: unknown term 'sofft' of 'brake' — did you mean 'soft'?",
    ]


def test_a_broken_part_is_reported_once() -> None:
    # the term cannot be read: no second message about its parameter count, nor about rules using it
    errors = _errors(COMMENTED.replace("triangle 5 10 10", "triangle 5 ten 10"))
    assert errors == ["demo.yaml:10:24: expected a number (parameter 2 of term 'fast'), got 'ten'"]
    errors = _errors(COMMENTED.replace("    terms:\n      slow", "    termz:\n      slow"))
    assert errors == [
        "demo.yaml:6:3: variable 'speed' needs terms: {NAME: 'shape p1 p2 ...', ...}",
        "demo.yaml:8:5: unknown key 'termz' in variable 'speed' — did you mean 'terms'?",
    ]


def test_column_inside_quoted_and_folded_rules() -> None:
    quoted = COMMENTED.replace(
        "  - if speed is slow then brake is soft", "  - 'if speed is slow then brake is sooft'"
    )
    assert _errors(quoted)[0].startswith("demo.yaml:23:37: unknown term 'sooft'")
    folded = COMMENTED.replace(
        "  - if speed is slow then brake is soft", "  - if speed is slow\n    then brake is sooft"
    )
    assert _errors(folded)[0].startswith("demo.yaml:24:19: unknown term 'sooft'")


# -- nothing is executed ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "tag",
    [
        "!!python/object/apply:os.system",
        "!!python/object/apply:subprocess.call",
        "!!python/object/new:os.system",
    ],
)
def test_object_tags_are_refused_and_never_constructed(tmp_path: Path, tag: str) -> None:
    flag = tmp_path / "constructed"
    payload = f'[["touch {flag}"]]' if tag.endswith("call") else f'["touch {flag}"]'
    path = tmp_path / "evil.yaml"
    path.write_text(f"name: {tag} {payload}\n" + COMMENTED.split("\n", 3)[3])
    with pytest.raises(RulebaseError) as info:
        load_rulebase(path)
    (problem,) = info.value.problems
    assert problem.where.line == 1 and problem.where.column == 7
    assert "YAML tags such as '!!python/object" in problem.message
    assert not flag.exists()


def test_any_tag_and_alias_is_refused() -> None:
    errors = _errors(COMMENTED.replace("default: 0", "default: !!float 0"))
    assert errors == [
        "demo.yaml:14:14: YAML tags such as '!!float' are not allowed: a rulebase holds plain "
        "mappings, lists, strings and numbers (nothing is constructed from a tag)"
    ]
    errors = _errors(
        COMMENTED.replace("range: [0, 10]", "range: &r [0, 10]").replace(
            "range: [-1, 1]", "range: *r"
        )
    )
    assert errors == ["demo.yaml:13:12: YAML aliases (*r) are not supported: write the value out"]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=200))
def test_arbitrary_text_gives_only_rulebase_errors(text: str) -> None:
    try:
        _load(text)
    except RulebaseError as err:
        assert err.problems and all(p.where.line >= 1 for p in err.problems)


@settings(max_examples=150, deadline=None)
@given(
    st.integers(0, len(COMMENTED) - 1),
    st.integers(1, 8),
    st.sampled_from(["", "x", ":", "- ", "[", "'", "\n  ", "1e9", "#"]),
)
def test_damaged_files_give_only_rulebase_errors(start: int, length: int, insert: str) -> None:
    text = COMMENTED[:start] + insert + COMMENTED[start + length :]
    try:
        rb = _load(text)
    except RulebaseError as err:
        assert err.problems
    else:
        assert isinstance(rb, RuleBase)


# -- dump ---------------------------------------------------------------------------------------
def test_round_trip_keeps_comments_order_and_untouched_text(tmp_path: Path) -> None:
    rb = _load(COMMENTED)
    changed = rb.with_term_params(
        {("speed", "fast"): (4.5, 9.75, 10), ("brake", "soft"): (-1, -0.15, 0)}
    )
    text = dump_rulebase(changed)
    for line in COMMENTED.splitlines():
        if "fast: triangle" in line or "soft: triangle" in line:
            continue
        assert line.rstrip() in text, line  # every other line, comments included, as written
    assert "      fast: triangle 4.5 9.75 10\n" in text
    assert "      soft: triangle -1 -0.15 0\n" in text
    assert "slow: triangle 0.0 0 5   # written" in text  # unchanged term keeps its text
    keys = [ln.split(":")[0].strip() for ln in text.splitlines() if ln and ln[0].isalpha()]
    assert keys == ["name", "description", "inputs", "outputs", "operators", "rules"]
    again = _load(text)
    assert again == changed
    assert again != rb
    # the original document is not touched by the dump
    assert dump_rulebase(rb) == COMMENTED


def test_dump_writes_other_changes_too() -> None:
    rb = _load(COMMENTED)
    new_rules = (*rb.rules[:1], parse_rule("if speed is fast then brake is hard"))
    speed = rb.variable("speed")
    speed = Variable(
        speed.name, (0.0, 12.0), (*speed.terms, Term("crawl", "gaussian", (0.0, 0.5))), None
    )
    changed = rb.replace(
        inputs=(speed,),
        rules=new_rules,
        operators=Operators(conjunction="product", defuzzifier="centroid", resolution=51),
        description="",
    )
    text = dump_rulebase(changed)
    assert "description" not in text
    assert "range: [0, 12]" in text and "crawl: gaussian 0 0.5" in text
    assert "conjunction: product" in text and "resolution: 51" in text
    assert "# the only two rules" in text
    assert _load(text) == changed


def test_dump_of_python_built_rulebase(tmp_path: Path) -> None:
    rb = _load(COMMENTED).replace(document=None)
    path = tmp_path / "fresh.yaml"
    text = dump_rulebase(rb, path)
    assert path.read_text() == text
    first = text.splitlines()[0]
    assert first.startswith("# yaml-language-server: $schema=")
    assert (tmp_path / first.split("=", 1)[1]).resolve() == SCHEMA_PATH
    assert "range: [0, 10]" in text and "with 0.8" in text
    assert "operators" not in text  # only operators that differ from the defaults are written
    assert load_rulebase(path) == rb
    data = YAML(typ="safe").load(text)
    jsonschema.validate(data, json.loads(SCHEMA_PATH.read_text()))


@pytest.mark.parametrize(
    ("x", "text"),
    [
        (-0.15, "-0.15"),
        (10.0, "10"),
        (0.1 + 0.2, "0.30000000000000004"),
        (1e-6, "1e-06"),
        (-0.0, "-0"),
    ],
)
def test_numbers_are_written_compactly_and_exactly(x: float, text: str) -> None:
    assert format_number(x) == text
    assert float(text) == x


def test_atomic_write_keeps_mode_and_leaves_no_temp(tmp_path: Path) -> None:
    path = tmp_path / "base.yaml"
    path.write_text(COMMENTED)
    os.chmod(path, 0o640)
    rb = load_rulebase(path)
    dump_rulebase(rb.with_term_params({("speed", "slow"): (0, 0, 4)}), str(path))
    assert "slow: triangle 0 0 4" in path.read_text()
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base.yaml"]


def test_failed_write_leaves_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "base.yaml"
    path.write_text(COMMENTED)
    rb = load_rulebase(path).with_term_params({("speed", "slow"): (0, 0, 4)})

    def broken_replace(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        dump_rulebase(rb, path)
    assert path.read_text() == COMMENTED
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base.yaml"]


# -- the JSON Schema ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def validator() -> jsonschema.Draft202012Validator:
    schema = json.loads(SCHEMA_PATH.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_rulebases_match_the_schema(
    validator: jsonschema.Draft202012Validator, path: Path
) -> None:
    data = YAML(typ="safe").load(path.read_text())
    assert list(validator.iter_errors(data)) == []


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("name: demo", "nme: demo"),
        ("range: [0, 10]", "range: [0]"),
        ("range: [0, 10]", "range: [0, ten]"),
        ("triangle 5 10 10", "triangle 5 10"),
        ("triangle 5 10 10", "triangel 5 10 10"),
        ("triangle 5 10 10", "constant 5"),  # TSK consequents only on outputs
        ("conjunction: min", "conjunction: mni"),
        ("defuzzifier: centroid", "defuzzifier: centroid\n  resolution: 2"),
        ("  - if speed is slow then brake is soft", "  - speed is slow"),
        ("    default: 0", "    default: zero"),
        ("  speed:  ", "  2speed:  "),
    ],
)
def test_broken_files_do_not_match_the_schema(
    validator: jsonschema.Draft202012Validator, old: str, new: str
) -> None:
    assert old in COMMENTED
    data = YAML(typ="safe").load(COMMENTED.replace(old, new))
    assert list(validator.iter_errors(data)) != []
    with pytest.raises(RulebaseError):
        _load(COMMENTED.replace(old, new))


def test_schema_lists_what_the_model_knows() -> None:
    schema = json.loads(SCHEMA_PATH.read_text())
    ops = schema["properties"]["operators"]["properties"]
    assert set(ops) == set(Operators.__dataclass_fields__)
    assert tuple(ops["conjunction"]["enum"]) == model.CONJUNCTIONS
    assert tuple(ops["disjunction"]["enum"]) == model.DISJUNCTIONS
    assert tuple(ops["implication"]["enum"]) == model.IMPLICATIONS
    assert tuple(ops["aggregation"]["enum"]) == model.AGGREGATIONS
    assert tuple(ops["defuzzifier"]["enum"]) == model.DEFUZZIFIERS
    pattern = schema["$defs"]["output_term"]["pattern"]
    assert all(shape in pattern for shape in model.SHAPE_ARITY)


def test_windows_line_ends_keep_locations() -> None:
    text = COMMENTED.replace("brake is soft", "brake is sofft").replace("\n", "\r\n")
    assert _errors(text) == [
        "demo.yaml:23:36: unknown term 'sofft' of 'brake' — did you mean 'soft'?"
    ]


def test_no_eval_or_exec_anywhere_in_the_package() -> None:
    package = Path(__file__).resolve().parents[2] / "fuzzyrl"
    calls = []
    for source in package.rglob("*.py"):
        tree = ast.parse(source.read_text(), str(source))
        calls += [
            f"{source.relative_to(package)}:{node.lineno}"
            for node in ast.walk(tree)
            if isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("eval", "exec")
        ]
    assert calls == []


def test_nodes_added_after_loading_are_located_at_their_parent() -> None:
    doc = YAML(typ="rt").load(COMMENTED)
    doc["operators"]["added"] = "x"  # e.g. a sweep's override
    reader = DocumentReader("demo.yaml", COMMENTED, doc)
    assert str(reader.locate(("operators", "added"))) == "demo.yaml:18:1"


def test_the_package_writes_a_tuned_rulebase_that_loads_back(tmp_path: Path) -> None:
    import fuzzyrl

    tuned = load_rulebase(rulebase_path("tipping")).with_term_params(
        {("service", "poor"): (0.0, 0.0, 4.5)}
    )
    path = tmp_path / "tuned.yaml"
    text = fuzzyrl.dump_rulebase(tuned, str(path))
    assert path.read_text() == text == dump_rulebase(tuned)
    assert fuzzyrl.load_rulebase(str(path)) == tuned

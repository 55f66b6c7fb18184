"""An importer of fuzzylite's FLL files (the fuzzylite language) into a :class:`RuleBase`, and
:func:`dump_fll`, which writes one (what the benchmarks hand to pyfuzzylite).

An FLL file is a sequence of sections — ``Engine:``, ``InputVariable:``, ``OutputVariable:``,
``RuleBlock:`` — each followed by indented ``key: value`` lines::

    Engine: tipping
    InputVariable: service
      range: 0.000 10.000
      term: poor Triangle 0.000 0.000 5.000
    OutputVariable: tip
      range: 0.000 25.000
      aggregation: Maximum
      defuzzifier: Centroid 100
      default: nan
      term: low Triangle 0.000 0.000 13.000
    RuleBlock: mamdani
      conjunction: Minimum
      disjunction: Maximum
      implication: Minimum
      activation: General
      rule: if service is poor then tip is low

How FLL maps onto fuzzyrl (anything else is an error located at its line and column):

=====================================  ==========================================================
FLL                                    fuzzyrl
=====================================  ==========================================================
``Triangle a b c``                     ``triangle a b c``
``Trapezoid a b c d``                  ``trapezoid a b c d``
``Gaussian mean sd``                   ``gaussian mean sigma``
``Bell centre width slope``            ``bell width slope centre`` (our order is scikit-fuzzy's)
``Sigmoid inflection slope``           ``sigmoid gain centre`` (gain = slope)
``Ramp start end``                     ``rshoulder start end`` if start < end, else
                                       ``lshoulder end start``
``Constant v`` / ``Linear c_1 … c_0``  ``constant v`` / ``linear c_1 … c_n c_0``
conjunction ``Minimum`` /              ``min`` / ``product`` (``none``: min)
``AlgebraicProduct``
disjunction ``Maximum`` /              ``max`` / ``probsum`` (``none``: max)
``AlgebraicSum``
implication ``Minimum`` /              ``min`` / ``product``
``AlgebraicProduct``
aggregation (or older ``accumulation``)  ``max`` / ``sum``
``Maximum`` / ``UnboundedSum``
activation ``General`` (or none)       every rule fires (our only activation)
``Centroid N``, ``Bisector N``,        ``centroid``, ``bisector``, ``mom``, ``som``, ``lom`` with
``MeanOfMaximum N``,                   ``resolution`` N + 1 grid points (N intervals)
``SmallestOfMaximum N``,
``LargestOfMaximum N``
``WeightedAverage`` / ``WeightedSum``  ``wavg`` / ``wsum``
``default: nan`` / ``default: v``      no default (the range midpoint) / ``default: v``
=====================================  ==========================================================

A term's optional trailing height must be 1; ``enabled``, ``lock-range``, ``lock-previous`` and
``description`` are read and ignored (a disabled variable or rule block is an error). Several rule
blocks are merged when they agree on their operators. Rules use fuzzyrl's rule grammar (fuzzylite's
``extremely``, ``seldom`` and ``any`` hedges and parentheses are not part of it).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from fuzzyrl.errors import Location, Problem, RulebaseError, did_you_mean
from fuzzyrl.fuzzy.model import Operators, Rule, RuleBase, Term, Variable
from fuzzyrl.fuzzy.rule_grammar import RuleSyntaxError, parse_rule
from fuzzyrl.fuzzy.validate import problems
from fuzzyrl.io.yaml_io import format_rule

#: FLL term class → (our shape, number of FLL parameters or None for "one an input + 1").
_TERMS: dict[str, tuple[str, int | None]] = {
    "Triangle": ("triangle", 3),
    "Trapezoid": ("trapezoid", 4),
    "Gaussian": ("gaussian", 2),
    "Bell": ("bell", 3),
    "Sigmoid": ("sigmoid", 2),
    "Ramp": ("ramp", 2),
    "Constant": ("constant", 1),
    "Linear": ("linear", None),
}
_CONJUNCTIONS = {"Minimum": "min", "AlgebraicProduct": "product", "none": None}
_DISJUNCTIONS = {"Maximum": "max", "AlgebraicSum": "probsum", "none": None}
_IMPLICATIONS = {"Minimum": "min", "AlgebraicProduct": "product", "none": None}
_AGGREGATIONS = {"Maximum": "max", "UnboundedSum": "sum", "none": None}
_ACTIVATIONS = {"General": None, "none": None}
_DEFUZZIFIERS = {
    "Centroid": "centroid",
    "Bisector": "bisector",
    "MeanOfMaximum": "mom",
    "SmallestOfMaximum": "som",
    "LargestOfMaximum": "lom",
    "WeightedAverage": "wavg",
    "WeightedSum": "wsum",
}
_IGNORED = frozenset({"enabled", "description", "lock-range", "lock-previous", "lock-valid"})
_SECTION = re.compile(r"(Engine|InputVariable|OutputVariable|RuleBlock)\s*:\s*(.*)\Z")
_KEY = re.compile(r"([A-Za-z-]+)\s*:\s*(.*)\Z")


@dataclass
class _Line:
    """One ``key: value`` line, with the column where the value starts."""

    key: str
    value: str
    line: int
    column: int


@dataclass
class _Section:
    kind: str
    name: str
    line: int
    entries: list[_Line] = field(default_factory=list)


class _Reader:
    def __init__(self, text: str, source: str):
        self.source = source
        self.found: list[Problem] = []
        #: where each part of the rulebase was written, by validation path (see locate)
        self.places: dict[tuple[str | int, ...], Location] = {}
        self.n_rules = 0
        self.sections = self._split(text)

    # -- problems ---------------------------------------------------------------------------------
    def where(self, line: int, column: int = 1) -> Location:
        return Location(self.source, line, column)

    def problem(self, line: int, column: int, message: str) -> None:
        self.found.append(Problem(self.where(line, column), message))

    def locate(self, path: tuple[str | int, ...], offset: int | None) -> Location:
        """The validator's locator: the line of the part a path names (or of its parent)."""
        while path and path not in self.places:
            path = path[:-1]
        where = self.places.get(path, Location(self.source))
        if path and path[0] == "rules" and offset is not None:
            where = Location(where.file, where.line, where.column + offset)
        return where

    # -- layout -----------------------------------------------------------------------------------
    def _split(self, text: str) -> list[_Section]:
        sections: list[_Section] = []
        for number, raw in enumerate(text.splitlines(), start=1):
            stripped = raw.split("#", 1)[0].rstrip()
            if not stripped.strip():
                continue
            indent = len(stripped) - len(stripped.lstrip())
            body = stripped.strip()
            head = _SECTION.match(body)
            if head:
                sections.append(_Section(head.group(1), head.group(2).strip(), number))
                continue
            m = _KEY.match(body)
            if m is None:
                self.problem(number, indent + 1, f"expected 'key: value', got {body!r}")
            elif not sections:
                self.problem(number, indent + 1, "expected 'Engine:' before anything else")
            else:
                column = indent + 1 + body.index(m.group(2)) if m.group(2) else len(raw) + 1
                sections[-1].entries.append(_Line(m.group(1), m.group(2).strip(), number, column))
        return sections

    # -- values -----------------------------------------------------------------------------------
    def numbers(self, entry: _Line, words: list[str] | None = None) -> list[float] | None:
        out = []
        for word in entry.value.split() if words is None else words:
            try:
                out.append(float(word))
            except ValueError:
                column = entry.column + entry.value.find(word)
                self.problem(entry.line, column, f"expected a number, got {word!r}")
                return None
        return out

    def choice(self, entry: _Line, table: dict[str, str | None], what: str) -> str | None:
        name = entry.value.split()[0] if entry.value else ""
        if name in table:
            return table[name]
        self.problem(
            entry.line,
            entry.column,
            f"{what} {name!r} is not supported by fuzzyrl" + did_you_mean(name, table),
        )
        return None

    def enabled(self, section: _Section, entry: _Line) -> None:
        if entry.key == "enabled" and entry.value.lower() == "false":
            self.problem(
                entry.line,
                entry.column,
                f"'{section.name}' is disabled: fuzzyrl has no disabled parts (remove it)",
            )

    # -- terms ------------------------------------------------------------------------------------
    def term(self, entry: _Line, n_inputs: int) -> Term | None:
        words = entry.value.split()
        if len(words) < 2:
            self.problem(entry.line, entry.column, "expected 'term: NAME Class parameters...'")
            return None
        name, cls, args = words[0], words[1], words[2:]
        where = self.where(entry.line, entry.column)
        if cls not in _TERMS:
            column = entry.column + entry.value.find(cls, len(name))
            self.problem(
                entry.line,
                column,
                f"term class '{cls}' (term '{name}') is not supported by fuzzyrl"
                + did_you_mean(cls, _TERMS),
            )
            return None
        shape, arity = _TERMS[cls]
        params = self.numbers(entry, args)
        if params is None:
            return None
        expected = n_inputs + 1 if arity is None else arity
        if arity is not None and len(params) == arity + 1:  # an optional trailing height
            if params[-1] != 1.0:
                self.problem(
                    entry.line,
                    entry.column,
                    f"term '{name}' has height {params[-1]:g}: fuzzyrl terms have height 1",
                )
                return None
            params = params[:-1]
        if len(params) != expected:
            self.problem(
                entry.line,
                entry.column,
                f"a {cls} takes {expected} parameters, term '{name}' has {len(params)}",
            )
            return None
        if cls == "Bell":  # FLL: centre width slope → ours: width slope centre
            params = [params[1], params[2], params[0]]
        elif cls == "Sigmoid":  # FLL: inflection slope → ours: gain centre
            params = [params[1], params[0]]
        elif cls == "Ramp":
            shape = "rshoulder" if params[0] < params[1] else "lshoulder"
            params = sorted(params)
        return Term(name, shape, tuple(params), where=where)

    # -- variables --------------------------------------------------------------------------------
    def variable(self, section: _Section, n_inputs: int) -> tuple[Variable, Operators]:
        """The variable and the output operators it declares (aggregation, defuzzifier)."""
        rng: tuple[float, float] | None = None
        default: float | None = None
        terms: list[Term] = []
        ops: dict[str, object] = {}
        output = section.kind == "OutputVariable"
        base = ("outputs" if output else "inputs", section.name)
        self.places[base] = self.where(section.line)
        for entry in section.entries:
            key = entry.key
            self.places[(*base, key)] = self.where(entry.line, entry.column)
            if output and key in ("aggregation", "accumulation", "defuzzifier"):
                keys = ("defuzzifier", "resolution") if key == "defuzzifier" else ("aggregation",)
                for k in keys:
                    self.places[("operators", k)] = self.where(entry.line, entry.column)
            if key in _IGNORED:
                self.enabled(section, entry)
            elif key == "range":
                values = self.numbers(entry)
                if values is not None and len(values) == 2:
                    rng = (values[0], values[1])
                elif values is not None:
                    self.problem(entry.line, entry.column, "expected 'range: MIN MAX'")
            elif key == "term":
                term = self.term(entry, n_inputs)
                if term is not None:
                    terms.append(term)
                    self.places[(*base, "terms", term.name)] = term.where
            elif output and key in ("aggregation", "accumulation"):
                value = self.choice(entry, _AGGREGATIONS, "aggregation")
                if value:
                    ops["aggregation"] = value
            elif output and key == "defuzzifier":
                self.defuzzifier(entry, ops)
            elif output and key == "default":
                values = self.numbers(entry)
                if values and not math.isnan(values[0]):
                    default = values[0]
            else:
                self.problem(
                    entry.line, 1, f"unknown key '{key}' in {section.kind} '{section.name}'"
                )
        if rng is None:
            self.problem(section.line, 1, f"{section.kind} '{section.name}' has no 'range'")
            rng = (0.0, 1.0)
        var = Variable(
            section.name, rng, tuple(terms), default=default, where=self.where(section.line)
        )
        return var, Operators(**ops)

    def defuzzifier(self, entry: _Line, ops: dict[str, object]) -> None:
        words = entry.value.split()
        value = self.choice(entry, {**_DEFUZZIFIERS, "none": None}, "defuzzifier")
        if value is None:
            return
        ops["defuzzifier"] = value
        if value in ("wavg", "wsum") or len(words) < 2:
            return  # the TSK defuzzifiers' type (TakagiSugeno, Automatic...) changes nothing
        resolution = self.numbers(entry, words[1:2])
        if resolution is not None:
            ops["resolution"] = int(resolution[0]) + 1

    # -- rule blocks ------------------------------------------------------------------------------
    def rule_block(self, section: _Section) -> tuple[dict[str, str], list[Rule]]:
        ops: dict[str, str] = {}
        rules: list[Rule] = []
        tables = {
            "conjunction": _CONJUNCTIONS,
            "disjunction": _DISJUNCTIONS,
            "implication": _IMPLICATIONS,
            "activation": _ACTIVATIONS,
            "accumulation": _AGGREGATIONS,
        }
        for entry in section.entries:
            if entry.key in tables:
                key = "aggregation" if entry.key == "accumulation" else entry.key
                self.places[("operators", key)] = self.where(entry.line, entry.column)
            if entry.key in _IGNORED:
                self.enabled(section, entry)
            elif entry.key in tables:
                value = self.choice(entry, tables[entry.key], entry.key)
                if value:
                    ops["aggregation" if entry.key == "accumulation" else entry.key] = value
            elif entry.key == "rule":
                rule = self.rule(entry)
                if rule is not None:
                    rules.append(rule)
                    self.places[("rules", self.n_rules)] = rule.where
                    self.n_rules += 1
            else:
                self.problem(entry.line, 1, f"unknown key '{entry.key}' in RuleBlock")
        return ops, rules

    def rule(self, entry: _Line) -> Rule | None:
        try:
            rule = parse_rule(entry.value)
        except RuleSyntaxError as err:
            self.problem(entry.line, entry.column + err.offset, err.message)
            return None
        return Rule(
            rule.antecedents,
            rule.consequents,
            rule.connective,
            rule.weight,
            text=rule.text,
            where=self.where(entry.line, entry.column),
        )

    # -- engine -----------------------------------------------------------------------------------
    def engine(self) -> RuleBase:
        if not self.sections or self.sections[0].kind != "Engine":
            line = self.sections[0].line if self.sections else 1
            self.problem(line, 1, "an FLL file starts with 'Engine: NAME'")
        engine = self.sections[0] if self.sections else _Section("Engine", "fll", 1)
        description = next((e.value for e in engine.entries if e.key == "description"), "")
        n_inputs = sum(s.kind == "InputVariable" for s in self.sections)
        inputs, outputs = [], []
        out_ops: list[tuple[_Section, Operators]] = []
        block_ops: list[tuple[_Section, dict[str, str]]] = []
        rules: list[Rule] = []
        for section in self.sections[1:]:
            if section.kind == "Engine":
                self.problem(section.line, 1, "one 'Engine:' an FLL file")
            elif section.kind == "RuleBlock":
                ops, block_rules = self.rule_block(section)
                block_ops.append((section, ops))
                rules.extend(block_rules)
            else:
                var, ops = self.variable(section, n_inputs)
                (inputs if section.kind == "InputVariable" else outputs).append(var)
                if section.kind == "OutputVariable":
                    out_ops.append((section, ops))
        operators = self.merge(out_ops, block_ops)
        return RuleBase(
            name=engine.name or "fll",
            inputs=tuple(inputs),
            outputs=tuple(outputs),
            rules=tuple(rules),
            operators=operators,
            description=description,
            source=self.source,
        )

    def merge(
        self,
        out_ops: list[tuple[_Section, Operators]],
        block_ops: list[tuple[_Section, dict[str, str]]],
    ) -> Operators:
        """One operator set from the outputs' and the rule blocks' (which must agree)."""
        merged: dict[str, object] = {}
        output_keys = ("aggregation", "defuzzifier", "resolution")
        default = Operators()
        for section, ops in out_ops:
            self.agree(merged, {k: getattr(ops, k) for k in output_keys}, section, default)
        for section, ops in block_ops:
            self.agree(merged, ops, section, default)
        return Operators(**merged)

    def agree(self, merged: dict, new: dict, section: _Section, default: Operators) -> None:
        for key, value in new.items():
            if key in merged and merged[key] != value and value != getattr(default, key):
                self.problem(
                    section.line,
                    1,
                    f"{section.kind} '{section.name}' uses {key} {value!r}, another part "
                    f"{merged[key]!r}: fuzzyrl has one {key} a rulebase",
                )
            elif key not in merged or merged[key] == getattr(default, key):
                merged[key] = value


def load_fll(path_or_text: str | os.PathLike[str]) -> RuleBase:
    """Read a fuzzylite FLL engine (a file path, or the FLL text itself) into a RuleBase.

    Parameters
    ----------
    path_or_text
        A path to an ``.fll`` file, or a string holding FLL text (recognised by a newline or by
        starting with ``Engine:``).

    Returns
    -------
    RuleBase
        Validated; term, variable and rule locations point into the file.

    Raises
    ------
    RulebaseError
        Every problem found, each located by line and column (unsupported term classes, norms,
        defuzzifiers, malformed numbers and rules, and the rulebase's semantic checks).
    """
    text = str(path_or_text)
    if isinstance(path_or_text, os.PathLike) or (
        "\n" not in text and not text.lstrip().startswith("Engine:")
    ):
        source = str(path_or_text)
        text = Path(path_or_text).read_text(encoding="utf-8-sig")
    else:
        source = "<fll>"
    reader = _Reader(text, source)
    rb = reader.engine()
    if reader.found:
        raise RulebaseError(reader.found)
    found = problems(rb, reader.locate)
    if found:
        raise RulebaseError(found)
    return rb


#: our shape → how FLL writes it (class name, parameter order as indices into ours).
_FLL_CLASSES: dict[str, tuple[str, tuple[int, ...] | None]] = {
    "triangle": ("Triangle", (0, 1, 2)),
    "trapezoid": ("Trapezoid", (0, 1, 2, 3)),
    "gaussian": ("Gaussian", (0, 1)),
    "bell": ("Bell", (2, 0, 1)),
    "sigmoid": ("Sigmoid", (1, 0)),
    "rshoulder": ("Ramp", (0, 1)),
    "lshoulder": ("Ramp", (1, 0)),
    "constant": ("Constant", (0,)),
    "singleton": ("Constant", (0,)),
    "linear": ("Linear", None),
}


def _fll_name(table: dict[str, str | None], value: str) -> str:
    return next(k for k, v in table.items() if v == value)


def dump_fll(rb: RuleBase) -> str:
    """The rulebase as FLL text (the inverse of :func:`load_fll` for what FLL can say).

    A grid defuzzifier is written with ``resolution - 1`` intervals; the ``softmin`` conjunction
    and the ``lmom`` defuzzifier have no FLL equivalent and raise ``ValueError``; a singleton
    output term is written as a ``Constant``.
    """
    ops = rb.operators
    if ops.conjunction == "softmin" or ops.defuzzifier == "lmom":
        raise ValueError("FLL has no softmin conjunction and no local-mean-of-maximum defuzzifier")

    def fmt(x: float) -> str:
        return repr(float(x))

    def terms(var: Variable) -> list[str]:
        lines = []
        for t in var.terms:
            cls, order = _FLL_CLASSES[t.shape]
            params = t.params if order is None else [t.params[i] for i in order]
            lines.append(f"  term: {t.name} {cls} {' '.join(fmt(p) for p in params)}")
        return lines

    out = [f"Engine: {rb.name}"]
    if rb.description:
        out.append(f"  description: {rb.description}")
    for var in rb.inputs:
        out += [f"InputVariable: {var.name}", f"  range: {fmt(var.range[0])} {fmt(var.range[1])}"]
        out += terms(var)
    defuzz = _fll_name(_DEFUZZIFIERS, ops.defuzzifier)
    if ops.defuzzifier in ("wavg", "wsum"):
        defuzz += " TakagiSugeno"
    else:
        defuzz += f" {ops.resolution - 1}"
    for var in rb.outputs:
        out += [
            f"OutputVariable: {var.name}",
            f"  range: {fmt(var.range[0])} {fmt(var.range[1])}",
            f"  aggregation: {_fll_name(_AGGREGATIONS, ops.aggregation)}",
            f"  defuzzifier: {defuzz}",
            f"  default: {'nan' if var.default is None else fmt(var.default)}",
        ]
        out += terms(var)
    out += [
        "RuleBlock: rules",
        f"  conjunction: {_fll_name(_CONJUNCTIONS, ops.conjunction)}",
        f"  disjunction: {_fll_name(_DISJUNCTIONS, ops.disjunction)}",
        f"  implication: {_fll_name(_IMPLICATIONS, ops.implication)}",
        "  activation: General",
    ]
    out += [f"  rule: {format_rule(r)}" for r in rb.rules]
    return "\n".join(out) + "\n"

"""Interoperability with scikit-fuzzy's ``skfuzzy.control`` and with simpful.

:func:`to_skfuzzy` builds a :class:`skfuzzy.control.ControlSystem` from a :class:`RuleBase`,
:func:`from_skfuzzy` reads one back, and :func:`to_simpful` builds a :class:`simpful.FuzzySystem`.
They are what the peer-agreement tests and the benchmarks run; both peers are optional
dependencies, imported when these functions are called.

What scikit-fuzzy can express (anything else raises :class:`~fuzzyrl.errors.RulebaseError`):

* terms triangle, trapezoid, gaussian, bell and sigmoid, and the shoulders (as trapezoids whose
  plateau runs past the end of the range); no singletons, no TSK consequents;
* conjunction ``min`` or ``product`` and disjunction ``max`` or ``probsum`` (a rule's
  ``and_func``/``or_func``), the hedge ``not`` (``~``), rule weights (``term % w``);
* implication ``min`` and aggregation ``max`` only (scikit-fuzzy clips the consequent at the rule
  strength and takes the maximum of the clipped sets);
* the defuzzifiers centroid, bisector, mom, som and lom.

scikit-fuzzy samples membership functions on each variable's universe and interpolates between
the samples. An output's universe is our grid (``resolution`` points on its range); an input's
is ``input_points`` points plus the kinks of its piecewise-linear terms, so that interpolation is
exact for them. :func:`from_skfuzzy` identifies each sampled term as one of our shapes (exactly for
the piecewise-linear ones; by fitting for the smooth ones) and fails on any other sampled set.
"""

from __future__ import annotations

import functools
import operator
import re
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING

import numpy as np

from fuzzyrl.errors import Location, Problem, RulebaseError
from fuzzyrl.fuzzy.model import (
    GRID_DEFUZZIFIERS,
    Antecedent,
    Consequent,
    Operators,
    Rule,
    RuleBase,
    Term,
    Variable,
)
from fuzzyrl.fuzzy.terms import membership

if TYPE_CHECKING:  # pragma: no cover
    import simpful
    from skfuzzy import control as ctrl

#: shapes scikit-fuzzy samples with its own membership functions.
SKFUZZY_SHAPES = ("triangle", "trapezoid", "gaussian", "bell", "sigmoid", "lshoulder", "rshoulder")
#: shapes simpful has membership functions for.
SIMPFUL_SHAPES = ("triangle", "trapezoid", "gaussian", "sigmoid", "lshoulder", "rshoulder")
#: piecewise-linear shapes (identified exactly from their samples).
_LINEAR_PIECES = ("triangle", "trapezoid", "lshoulder", "rshoulder")

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def probsum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Probabilistic sum ``a + b - a b`` (the ``or_func`` of a ``probsum`` disjunction)."""
    return a + b - a * b


def _fail(where: str, message: str) -> RulebaseError:
    return RulebaseError(Problem(Location(where), message))


# -- RuleBase -> scikit-fuzzy --------------------------------------------------------------------
def _check_expressible(
    rb: RuleBase,
    peer: str,
    shapes: tuple[Sequence[str], Sequence[str]],
    ops: dict[str, Sequence[str]],
) -> None:
    """Raise RulebaseError listing everything of ``rb`` that ``peer`` cannot express.

    ``shapes`` are the term shapes allowed on inputs and on outputs, ``ops`` the allowed values of
    each operator.
    """
    found = []
    where = Location(rb.source)
    for key, allowed in ops.items():
        value = getattr(rb.operators, key)
        if value not in allowed:
            found.append(
                Problem(where, f"{peer} cannot express {key} '{value}' (only {', '.join(allowed)})")
            )
    for var, allowed in [(v, shapes[0]) for v in rb.inputs] + [(v, shapes[1]) for v in rb.outputs]:
        for t in var.terms:
            if t.shape not in allowed:
                found.append(
                    Problem(
                        t.where or where,
                        f"{peer} has no '{t.shape}' membership function (term '{t.name}' of "
                        f"'{var.name}'; it can express {', '.join(allowed)} there)",
                    )
                )
    for i, rule in enumerate(rb.rules):
        for a in rule.antecedents:
            if a.hedges not in ((), ("not",)):
                found.append(
                    Problem(
                        rule.where or where,
                        f"{peer} cannot express the hedges {' '.join(a.hedges)!r} of rule {i + 1} "
                        "(only 'not')",
                    )
                )
    if found:
        raise RulebaseError(found)


def _kinks(var: Variable) -> np.ndarray:
    """Kinks of the piecewise-linear terms of ``var`` inside its range."""
    lo, hi = var.range
    pts = [p for t in var.terms if t.shape in _LINEAR_PIECES for p in t.params]
    return np.array([p for p in pts if lo < p < hi], dtype=float)


def skfuzzy_membership(term: Term, universe: np.ndarray) -> np.ndarray:
    """``term`` sampled on ``universe`` with scikit-fuzzy's own membership functions."""
    import skfuzzy as fuzz

    p = list(term.params)
    span = float(universe[-1] - universe[0]) + 1.0
    if term.shape == "triangle":
        return fuzz.trimf(universe, p)
    if term.shape == "trapezoid":
        return fuzz.trapmf(universe, p)
    if term.shape == "rshoulder":
        return fuzz.trapmf(universe, [p[0], p[1], universe[-1] + span, universe[-1] + 2 * span])
    if term.shape == "lshoulder":
        return fuzz.trapmf(universe, [universe[0] - 2 * span, universe[0] - span, p[0], p[1]])
    if term.shape == "gaussian":
        return fuzz.gaussmf(universe, p[0], p[1])
    if term.shape == "bell":
        return fuzz.gbellmf(universe, p[0], p[1], p[2])
    if term.shape == "sigmoid":  # skfuzzy's sigmf(x, centre, gain)
        return fuzz.sigmf(universe, p[1], p[0])
    raise ValueError(f"scikit-fuzzy has no '{term.shape}' membership function")


def to_skfuzzy(rb: RuleBase, *, input_points: int = 1001) -> ctrl.ControlSystem:
    """Build a scikit-fuzzy ``ControlSystem`` equivalent to ``rb``.

    Parameters
    ----------
    rb
        A Mamdani rulebase within what scikit-fuzzy can express (see the module docstring).
    input_points
        Points of each input universe (the kinks of its piecewise-linear terms are added).

    Returns
    -------
    skfuzzy.control.ControlSystem
        Rules labelled ``"rule 1"``, ``"rule 2"``, … in the rulebase's order.

    Raises
    ------
    RulebaseError
        Listing every part of ``rb`` scikit-fuzzy cannot express.
    """
    from skfuzzy import control as ctrl

    _check_expressible(
        rb,
        "scikit-fuzzy",
        (SKFUZZY_SHAPES, SKFUZZY_SHAPES),
        {
            "conjunction": ("min", "product"),
            "disjunction": ("max", "probsum"),
            "implication": ("min",),
            "aggregation": ("max",),
            "defuzzifier": GRID_DEFUZZIFIERS,
        },
    )
    ops = rb.operators
    variables: dict[str, ctrl.Antecedent | ctrl.Consequent] = {}
    for var in rb.inputs:
        grid = np.linspace(var.range[0], var.range[1], input_points)
        variables[var.name] = ctrl.Antecedent(np.union1d(grid, _kinks(var)), var.name)
    for var in rb.outputs:
        grid = np.linspace(var.range[0], var.range[1], ops.resolution)
        variables[var.name] = ctrl.Consequent(grid, var.name, defuzzify_method=ops.defuzzifier)
    for var in (*rb.inputs, *rb.outputs):
        sk = variables[var.name]
        for t in var.terms:
            sk[t.name] = skfuzzy_membership(t, sk.universe)
    and_func = np.fmin if ops.conjunction == "min" else np.multiply
    or_func = np.fmax if ops.disjunction == "max" else probsum
    rules = []
    for i, rule in enumerate(rb.rules):
        clauses = [
            ~variables[a.variable][a.term] if a.hedges else variables[a.variable][a.term]
            for a in rule.antecedents
        ]
        antecedent = functools.reduce(
            operator.and_ if rule.connective == "and" else operator.or_, clauses
        )
        consequents = [variables[c.variable][c.term] % float(rule.weight) for c in rule.consequents]
        rules.append(
            ctrl.Rule(
                antecedent, consequents, label=f"rule {i + 1}", and_func=and_func, or_func=or_func
            )
        )
    return ctrl.ControlSystem(rules)


def skfuzzy_simulation(
    system: RuleBase | ctrl.ControlSystem, **kwargs: object
) -> ctrl.ControlSystemSimulation:
    """A ``ControlSystemSimulation`` of a rulebase (converted by :func:`to_skfuzzy`) or system.

    Keyword arguments go to ``ControlSystemSimulation`` (e.g. ``cache=False``).
    """
    from skfuzzy import control as ctrl

    if isinstance(system, RuleBase):
        system = to_skfuzzy(system)
    return ctrl.ControlSystemSimulation(system, **kwargs)


def skfuzzy_outputs(
    sim: ctrl.ControlSystemSimulation,
    X: np.ndarray,
    input_names: Sequence[str],
    output_names: Sequence[str],
) -> np.ndarray:
    """Evaluate a simulation row by row: ``X[B, n_in] → [B, n_out]``.

    scikit-fuzzy raises when an output's aggregated set is empty (no rule fired) for the centroid
    and bisector; such outputs are NaN here. (Its mom/som/lom then return the mean/min/max of the
    whole universe instead.)
    """
    from skfuzzy.control.exceptions import EmptyMembershipError

    X = np.atleast_2d(np.asarray(X, dtype=float))
    out = np.full((X.shape[0], len(output_names)), np.nan)
    known = {a.label for a in sim.ctrl.antecedents}  # an input no rule uses is not in the system
    for b, row in enumerate(X):
        sim.inputs({k: v for k, v in zip(input_names, row, strict=True) if k in known})
        try:
            sim.compute()
        except (EmptyMembershipError, ValueError):
            continue  # skfuzzy's "no rule fired" (ValueError: a consequent got no value)
        for o, name in enumerate(output_names):
            if name in sim.output:
                out[b, o] = sim.output[name]
    return out


# -- scikit-fuzzy -> RuleBase --------------------------------------------------------------------
def _tidy(params: Sequence[float], universe: np.ndarray) -> tuple[float, ...]:
    """Parameters rounded to 12 significant digits of the universe's span (undoes the round-off
    of identification: 4.999999999999999 → 5.0, -8e-16 → 0.0)."""
    span = float(universe[-1] - universe[0])
    decimals = max(0, 12 - int(np.floor(np.log10(span))))
    return tuple(float(f"{float(p):.{decimals}f}") + 0.0 for p in params)


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float] | None:
    """Slope and intercept of the line through the points, None if fewer than two."""
    if len(x) < 2:
        return None
    slope, intercept = np.polyfit(x, y, 1)
    return float(slope), float(intercept)


def _piecewise_linear(x: np.ndarray, y: np.ndarray) -> Iterator[tuple[str, tuple[float, ...]]]:
    """Candidate piecewise-linear terms through the samples (checked by the caller)."""
    top = np.flatnonzero(np.isclose(y, 1.0, rtol=0.0, atol=1e-12))
    if len(top) == 0:
        return
    p0, p1 = x[top[0]], x[top[-1]]
    inner = (y > 1e-12) & (y < 1.0 - 1e-12)
    rise = _line(x[inner & (x < p0)], y[inner & (x < p0)])
    fall = _line(x[inner & (x > p1)], y[inner & (x > p1)])
    if rise is None:  # a vertical edge or the foot on the last zero sample before the top
        zeros = x[(x < p0) & (y <= 1e-12)]
        a, b = (zeros[-1] if len(zeros) and top[0] > 0 and y[top[0] - 1] > 0 else p0), p0
    else:
        a, b = -rise[1] / rise[0], (1.0 - rise[1]) / rise[0]
    if fall is None:
        zeros = x[(x > p1) & (y <= 1e-12)]
        d, c = (zeros[0] if len(zeros) and top[-1] < len(x) - 1 and y[top[-1] + 1] > 0 else p1), p1
    else:
        d, c = -fall[1] / fall[0], (1.0 - fall[1]) / fall[0]
    left_open, right_open = top[0] == 0 and a >= b, top[-1] == len(x) - 1 and d <= c
    if left_open and not right_open and p0 < p1:
        yield "lshoulder", (c, d)
    if right_open and not left_open and p0 < p1:
        yield "rshoulder", (a, b)
    if np.isclose(b, c, rtol=0.0, atol=1e-12 * max(1.0, abs(b))):
        yield "triangle", (a, 0.5 * (b + c), d)
    yield "trapezoid", (a, b, c, d)


def _smooth(x: np.ndarray, y: np.ndarray) -> Iterator[tuple[str, tuple[float, ...]]]:
    """Candidate gaussian, sigmoid and bell terms fitted to the samples."""
    pos = y > 1e-9
    if pos.sum() >= 3:
        a2, a1, _ = np.polyfit(x[pos], np.log(y[pos]), 2)
        if a2 < 0:
            sigma2 = -0.5 / a2
            yield "gaussian", (a1 * sigma2, np.sqrt(sigma2))
    inner = pos & (y < 1.0 - 1e-9)
    fit = _line(x[inner], np.log(y[inner] / (1.0 - y[inner])))
    if fit is not None and fit[0] != 0.0:
        yield "sigmoid", (fit[0], -fit[1] / fit[0])
    if inner.sum() >= 3:
        from scipy.optimize import least_squares

        c0 = float(x[np.argmax(y)])
        half = x[y >= 0.5]
        a0 = max(0.5 * float(half[-1] - half[0]), float(x[1] - x[0]))

        def residual(p: np.ndarray) -> np.ndarray:
            return membership("bell", p, x) - y

        res = least_squares(residual, [a0, 2.0, c0], bounds=([1e-12, 1e-3, -np.inf], np.inf))
        yield "bell", tuple(res.x)


def identify_term(name: str, universe: np.ndarray, mf: np.ndarray, *, where: str = "") -> Term:
    """Our term whose samples on ``universe`` are ``mf`` (within 1e-9, or 1e-7 for a fitted bell).

    Piecewise-linear shapes are tried first (lshoulder/rshoulder when the plateau reaches an end of
    the universe, then triangle, then trapezoid), then gaussian, sigmoid and bell.

    Raises
    ------
    RulebaseError
        When no shape reproduces the samples.
    """
    x = np.asarray(universe, dtype=float)
    y = np.asarray(mf, dtype=float)
    for shape, params in (*_piecewise_linear(x, y), *_smooth(x, y)):
        tol = 1e-7 if shape == "bell" else 1e-9
        for p in (_tidy(params, x), tuple(float(v) for v in params)):
            if not np.all(np.isfinite(p)):
                continue
            if np.max(np.abs(membership(shape, p, x) - y)) <= tol:
                return Term(name, shape, p)
    raise _fail(
        where or "<skfuzzy>",
        f"term '{name}': its sampled membership function is none of "
        f"{', '.join(SKFUZZY_SHAPES)}: fuzzyrl cannot express it",
    )


_AND_FUNCS: dict[str, tuple[Callable, ...]] = {
    "min": (np.fmin, np.minimum),
    "product": (np.multiply,),
}
_OR_FUNCS: dict[str, tuple[Callable, ...]] = {
    "max": (np.fmax, np.maximum),
    "probsum": (probsum,),
}


def _func_name(func: Callable, table: dict[str, tuple[Callable, ...]], what: str) -> str:
    for name, funcs in table.items():
        if any(func is f for f in funcs):
            return name
    raise _fail(
        "<skfuzzy>", f"{what} {getattr(func, '__name__', func)!r} has no fuzzyrl equivalent"
    )


def _flatten(node: object, kind: str) -> list[object]:
    """The operands of a chain of ``kind`` aggregates (``a & b & c`` → [a, b, c])."""
    from skfuzzy.control.term import TermAggregate

    if isinstance(node, TermAggregate) and node.kind == kind:
        return [*_flatten(node.term1, kind), *_flatten(node.term2, kind)]
    return [node]


def _antecedents(rule: ctrl.Rule, label: str) -> tuple[str, list[Antecedent]]:
    from skfuzzy.control.term import Term as SkTerm
    from skfuzzy.control.term import TermAggregate

    top = rule.antecedent
    connective = top.kind if isinstance(top, TermAggregate) and top.kind in ("and", "or") else "and"
    out = []
    for clause in _flatten(top, connective):
        hedges: tuple[str, ...] = ()
        if isinstance(clause, TermAggregate) and clause.kind == "not":
            clause, hedges = clause.term1, ("not",)
        if not isinstance(clause, SkTerm):
            raise _fail(
                "<skfuzzy>",
                f"{label}: '{top}' mixes 'and' and 'or' (or negates a group): a fuzzyrl rule has "
                "one connective and hedges on single clauses; split the rule",
            )
        out.append(Antecedent(clause.parent.label, clause.label, hedges))
    return connective, out


def _variable(sk: object, section: str) -> Variable:
    label = sk.label
    if not isinstance(label, str) or not _NAME.match(label):
        raise _fail("<skfuzzy>", f"{section[:-1]} label {label!r} is not a valid fuzzyrl name")
    u = np.asarray(sk.universe, dtype=float)
    terms = tuple(
        identify_term(t.label, u, t.mf, where=f"<skfuzzy {label}>") for t in sk.terms.values()
    )
    return Variable(label, (float(u[0]), float(u[-1])), terms)


def from_skfuzzy(system: ctrl.ControlSystem, *, name: str = "skfuzzy") -> RuleBase:
    """Read a scikit-fuzzy ``ControlSystem`` back into a :class:`RuleBase`.

    Variables are taken in order of first appearance in the rules, terms in their order on the
    variable, rules in the system's order. The resolution is the number of points of the outputs'
    universe, which must be evenly spaced (our grid is); all rules must share one ``and_func`` and
    one ``or_func``, all outputs one defuzzifier, and every output the max accumulation.

    Raises
    ------
    RulebaseError
        For what fuzzyrl cannot express (a membership function of another shape, a rule mixing
        and/or, an unknown operator function, an uneven output universe).
    """
    from skfuzzy.control.antecedent_consequent import accumulation_max, accumulation_mult

    rules = list(system.rules)
    if not rules:
        raise _fail("<skfuzzy>", "the control system has no rules")
    ands = {
        _func_name(
            r.and_func, {**_AND_FUNCS, "product": (np.multiply, accumulation_mult)}, "and_func"
        )
        for r in rules
    }
    ors = {_func_name(r.or_func, _OR_FUNCS, "or_func") for r in rules}
    if len(ands) > 1 or len(ors) > 1:
        raise _fail("<skfuzzy>", "rules use different and/or functions: fuzzyrl has one of each")
    inputs: dict[str, Variable] = {}
    outputs: dict[str, Variable] = {}
    methods, sizes = set(), set()
    out_rules = []
    for i, r in enumerate(rules):
        connective, ants = _antecedents(r, f"rule {i + 1} ('{r.label}')")
        for t in r.antecedent_terms:
            if t.parent.label not in inputs:
                inputs[t.parent.label] = _variable(t.parent, "inputs")
        weights = {float(c.weight) for c in r.consequent}
        if len(weights) > 1:
            raise _fail("<skfuzzy>", f"rule {i + 1}: one weight a rule in fuzzyrl, got {weights}")
        for c in r.consequent:
            var = c.term.parent
            if var.accumulation_method not in (accumulation_max, np.fmax):
                raise _fail("<skfuzzy>", f"output '{var.label}': only max accumulation")
            if var.label not in outputs:
                outputs[var.label] = _variable(var, "outputs")
                u = np.asarray(var.universe, dtype=float)
                if not np.allclose(np.diff(u), u[1] - u[0], rtol=1e-9, atol=0.0):
                    raise _fail(
                        "<skfuzzy>",
                        f"output '{var.label}': its universe is not evenly spaced (fuzzyrl "
                        "defuzzifies on an even grid of 'resolution' points)",
                    )
                methods.add(var.defuzzify_method)
                sizes.add(len(u))
        out_rules.append(
            Rule(
                tuple(ants),
                tuple(Consequent(c.term.parent.label, c.term.label) for c in r.consequent),
                connective=connective,
                weight=weights.pop(),
            )
        )
    if len(methods) > 1 or len(sizes) > 1:
        raise _fail(
            "<skfuzzy>", "outputs differ in defuzzifier or universe size: fuzzyrl has one of each"
        )
    method = methods.pop()
    if method not in GRID_DEFUZZIFIERS:
        raise _fail("<skfuzzy>", f"defuzzifier '{method}' has no fuzzyrl equivalent")
    ops = Operators(
        conjunction=ands.pop(),
        disjunction=ors.pop(),
        defuzzifier=method,
        resolution=sizes.pop(),
    )
    return RuleBase(name, tuple(inputs.values()), tuple(outputs.values()), tuple(out_rules), ops)


# -- RuleBase -> simpful -------------------------------------------------------------------------
def _simpful_function(term: Term, lo: float, hi: float) -> object:
    import simpful as sf

    p = term.params
    far = (hi - lo) + 1.0
    if term.shape == "triangle":
        return sf.Triangular_MF(*p)
    if term.shape == "trapezoid":
        return sf.Trapezoidal_MF(*p)
    if term.shape == "rshoulder":
        return sf.Trapezoidal_MF(p[0], p[1], hi + far, hi + 2 * far)
    if term.shape == "lshoulder":
        return sf.Trapezoidal_MF(lo - 2 * far, lo - far, p[0], p[1])
    if term.shape == "gaussian":
        return sf.Gaussian_MF(p[0], p[1])
    return sf.Sigmoid_MF(c=p[1], a=p[0])  # sigmoid: the only one left (checked by the caller)


def _simpful_rule(rule: Rule) -> str:
    clauses = [
        f"(NOT ({a.variable} IS {a.term}))" if a.hedges else f"({a.variable} IS {a.term})"
        for a in rule.antecedents
    ]
    conn = " AND " if rule.connective == "and" else " OR "
    text = functools.reduce(lambda acc, c: f"({acc}{conn}{c})", clauses[1:], clauses[0])
    if len(clauses) > 1:
        text = text[1:-1]  # simpful wants "IF (A) AND (B) THEN", not "IF ((A) AND (B)) THEN"
    consequents = " AND ".join(
        f"({c.variable} IS {c.variable}__{c.term})" for c in rule.consequents
    )
    weight = f" WEIGHT {rule.weight!r}" if rule.weight != 1.0 else ""
    return f"IF {text} THEN {consequents}{weight}"


def to_simpful(rb: RuleBase) -> simpful.FuzzySystem:
    """Build a simpful ``FuzzySystem`` equivalent to ``rb``.

    Mamdani rulebases (centroid only, min implication; conjunction min or product; disjunction
    max) and zero-/first-order TSK ones (``wavg`` with constant, singleton or linear consequents)
    are supported.
    Output terms are named ``<output>__<term>`` (simpful keeps TSK values in one namespace).
    Evaluate with :func:`simpful_outputs`.

    Raises
    ------
    RulebaseError
        Listing every part of ``rb`` simpful cannot express.
    """
    import simpful as sf

    tsk = rb.operators.defuzzifier == "wavg"
    _check_expressible(
        rb,
        "simpful",
        (SIMPFUL_SHAPES, ("constant", "singleton", "linear") if tsk else SIMPFUL_SHAPES),
        {
            "conjunction": ("min", "product"),
            "disjunction": ("max",),
            "implication": ("min",),
            "aggregation": ("max", "sum"),
            "defuzzifier": ("centroid", "wavg"),
        },
    )
    fs = sf.FuzzySystem(
        operators=["AND_PRODUCT"] if rb.operators.conjunction == "product" else None,
        show_banner=False,
        verbose=False,
    )
    for var in rb.inputs:
        sets = [
            sf.FuzzySet(function=_simpful_function(t, *var.range), term=t.name) for t in var.terms
        ]
        fs.add_linguistic_variable(
            var.name, sf.LinguisticVariable(sets, concept=var.name, universe_of_discourse=var.range)
        )
    for var in rb.outputs:
        for t in var.terms:
            label = f"{var.name}__{t.name}"
            if tsk and t.shape in ("constant", "singleton"):
                fs.set_crisp_output_value(label, t.params[0])
            elif tsk:
                terms = [f"{c!r}*{x}" for c, x in zip(t.params[:-1], rb.input_names, strict=True)]
                fs.set_output_function(label, " + ".join([*terms, repr(t.params[-1])]))
        if not tsk:
            sets = [
                sf.FuzzySet(function=_simpful_function(t, *var.range), term=f"{var.name}__{t.name}")
                for t in var.terms
            ]
            fs.add_linguistic_variable(
                var.name,
                sf.LinguisticVariable(sets, concept=var.name, universe_of_discourse=var.range),
            )
    fs.add_rules([_simpful_rule(r) for r in rb.rules], verbose=False)
    return fs


def simpful_outputs(fs: simpful.FuzzySystem, rb: RuleBase, X: np.ndarray) -> np.ndarray:
    """Evaluate a simpful system built by :func:`to_simpful`, row by row: ``[B, n_out]``.

    Mamdani inference integrates on ``resolution`` points (``subdivisions``) with ``max`` or
    ``sum`` as simpful's aggregation function. Where no rule fires, simpful returns 0 (and this
    function passes that on).
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    out = np.empty((X.shape[0], len(rb.outputs)))
    ops = rb.operators
    for b, row in enumerate(X):
        for name, value in zip(rb.input_names, row, strict=True):
            fs.set_variable(name, float(value))
        if ops.defuzzifier == "wavg":
            res = fs.Sugeno_inference(rb.output_names, ignore_warnings=True)
        else:
            res = fs.Mamdani_inference(
                rb.output_names,
                subdivisions=ops.resolution,
                aggregation_function=max if ops.aggregation == "max" else sum,
                ignore_warnings=True,
            )
        out[b] = [res[name] for name in rb.output_names]
    return out

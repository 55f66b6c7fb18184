"""Inference benchmarks: fuzzyrl beside pyfuzzylite 8, scikit-fuzzy, simpful and a numba kernel.

Not a test: it prints a table and writes ``--out DIR/results.json``. Every peer runs in the same
invocation on the same inputs (slow peers on the first rows only; rates are rows a second):

1. **Mamdani batch** — 2 inputs × 3 triangles, 9 rules, min/max, centroid on 101 points,
   10 000 rows: fuzzyrl against pyfuzzylite 8's vectorised engine (target: fuzzyrl ≥ 2× faster),
   scikit-fuzzy's ControlSystem with array inputs and simpful (≥ 100×), and a numba kernel of
   the same computation written here (fuzzyrl within 3× of it).
2. **Single state** — a 9-rule zero-order TSK: microseconds a call (target ≤ 10 µs) beside
   pyfuzzylite's and (for the Mamdani system of case 1, which is all it has) scikit-fuzzy's.
3. **Large rulebase** — 5 inputs × 7 terms, the full grid of 16 807 rules: compile time (target
   < 1 s) and rows a second (target ≥ 10 000), Mamdani centroid and zero-order TSK.

pyfuzzylite 8 needs numpy < 2: it runs in its own virtualenv (``benchmarks/.venv-fuzzylite``,
made on first use) as a subprocess, given the rulebase as FLL text
(:func:`fuzzyrl.io.fll.dump_fll`); if that fails the benchmark says so and goes on without it.

If ``OPENBLAS_CORETYPE`` or ``OPENBLAS_L2_SIZE`` is set (they override OpenBLAS's detection of
the CPU and of its cache, and so the kernels the timed code runs), the script re-runs itself with
both unset, in its own process only.

Usage: ``python benchmarks/bench_inference.py --out runs/bench [--quick] [--clock cpu]``
(``--clock cpu`` times by this process's CPU time: steadier when other jobs share the cores).
The measured numbers are in ``docs/results.md``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from fuzzyrl import Antecedent, Consequent, Operators, Rule, RuleBase, Term, Variable
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.io.fll import dump_fll
from fuzzyrl.io.skfuzzy_io import simpful_outputs, skfuzzy_simulation, to_simpful

HERE = Path(__file__).resolve().parent
VENV = HERE / ".venv-fuzzylite"
OPENBLAS_VARS = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


# -- rulebases ----------------------------------------------------------------------------------
def triangles(n: int, lo: float = 0.0, hi: float = 1.0) -> tuple[Term, ...]:
    """n evenly spaced triangles whose feet are the neighbours' peaks (a strong partition)."""
    peaks = np.linspace(lo, hi, n)
    h = peaks[1] - peaks[0]
    return tuple(
        Term(f"T{k}", "triangle", (float(p - h), float(p), float(p + h)))
        for k, p in enumerate(peaks)
    )


def full_grid(n_inputs: int, n_terms: int, defuzzifier: str = "centroid") -> RuleBase:
    """Inputs on [0, 1] with ``n_terms`` triangles, every combination a rule; the consequent is
    the output term nearest the mean of the antecedent indices (constants for TSK)."""
    inputs = tuple(Variable(f"x{i}", (0.0, 1.0), triangles(n_terms)) for i in range(n_inputs))
    if defuzzifier == "wavg":
        terms = tuple(Term(f"T{k}", "constant", (k / (n_terms - 1),)) for k in range(n_terms))
    else:
        terms = triangles(n_terms)
    output = Variable("y", (0.0, 1.0), terms, default=0.5)
    rules = tuple(
        Rule(
            tuple(Antecedent(f"x{i}", f"T{k}") for i, k in enumerate(combo)),
            (Consequent("y", f"T{round(sum(combo) / n_inputs)}"),),
        )
        for combo in itertools.product(range(n_terms), repeat=n_inputs)
    )
    return RuleBase(
        f"grid{n_inputs}x{n_terms}", inputs, (output,), rules, Operators(defuzzifier=defuzzifier)
    )


# -- timing -------------------------------------------------------------------------------------
#: the clock: wall time, or (``--clock cpu``) this process's CPU time, steadier on a shared machine
CLOCKS = {"wall": "perf_counter", "cpu": "process_time"}
clock = time.perf_counter


def seconds(fn: Callable[[], object], repeat: int, number: int = 1) -> float:
    """Best of ``repeat`` runs of the mean of ``number`` calls (seconds a call)."""
    fn()
    best = np.inf
    for _ in range(repeat):
        t = clock()
        for _ in range(number):
            fn()
        best = min(best, (clock() - t) / number)
    return best


# -- the numba kernel (the same computation as fuzzyrl's, for triangle-only Mamdani min/max) ----
def numba_kernel() -> Callable | None:
    try:
        from numba import njit
    except ImportError:
        return None

    @njit(cache=False, fastmath=False)
    def mamdani(X, P, term_var, ant, cons, grid, T, default, out):  # pragma: no cover - jitted
        n_terms = P.shape[0]
        n_out, G = T.shape
        R, S = ant.shape
        h = grid[1] - grid[0]
        mu = np.empty(n_terms)
        W = np.empty(n_out)
        for b in range(X.shape[0]):
            for t in range(n_terms):
                x = X[b, term_var[t]]
                a, p, c = P[t, 0], P[t, 1], P[t, 2]
                v = min((x - a) / (p - a), (c - x) / (c - p))
                mu[t] = min(max(v, 0.0), 1.0)
            W[:] = 0.0
            for r in range(R):
                w = 1.0
                for s in range(S):
                    w = min(w, mu[ant[r, s]])
                if w > W[cons[r]]:
                    W[cons[r]] = w
            area = 0.0
            moment = 0.0
            prev = 0.0
            for g in range(G):
                m = 0.0
                for o in range(n_out):
                    m = max(m, min(W[o], T[o, g]))
                if g > 0:  # the piecewise-linear set through the grid points
                    y0 = grid[g - 1]
                    area += 0.5 * h * (prev + m)
                    moment += h / 6.0 * (prev * (2.0 * y0 + grid[g]) + m * (y0 + 2.0 * grid[g]))
                prev = m
            out[b] = moment / area if area > 0.0 else default

    return mamdani


def numba_runner(rb: RuleBase) -> Callable[[np.ndarray], np.ndarray] | None:
    kernel = numba_kernel()
    if kernel is None:
        return None
    keys = [(v.name, t.name) for v in rb.inputs for t in v.terms]
    P = np.array([t.params for v in rb.inputs for t in v.terms])
    term_var = np.array([i for i, v in enumerate(rb.inputs) for _ in v.terms])
    ant = np.array([[keys.index((a.variable, a.term)) for a in r.antecedents] for r in rb.rules])
    out_var = rb.outputs[0]
    cons = np.array([out_var.term_names.index(r.consequents[0].term) for r in rb.rules])
    grid = np.linspace(*out_var.range, rb.operators.resolution)
    from fuzzyrl.fuzzy.terms import membership

    T = np.array([membership(t.shape, t.params, grid) for t in out_var.terms])

    def run(X: np.ndarray) -> np.ndarray:
        out = np.empty(len(X))
        kernel(X, P, term_var, ant, cons, grid, T, float(out_var.default), out)
        return out

    return run


# -- pyfuzzylite in its own virtualenv -----------------------------------------------------------
_WORKER = r"""
import json, sys, time
import numpy as np
import fuzzylite as fl
job = json.loads(sys.stdin.read())
engine = fl.FllImporter().from_string(job["fll"])
X = np.load(job["inputs"])
names = [v.name for v in engine.input_variables]
out = engine.output_variables[0]
def batch():
    for i, name in enumerate(names):
        engine.input_variable(name).value = X[:, i]
    engine.process()
    return np.asarray(out.value, dtype=float)
clock = getattr(time, job["clock"])
def best(fn, repeat, number=1):
    fn()
    b = float("inf")
    for _ in range(repeat):
        t = clock()
        for _ in range(number):
            fn()
        b = min(b, (clock() - t) / number)
    return b
result = {"version": fl.__version__}
if job["mode"] == "batch":
    result["seconds"] = best(batch, job["repeat"])
    np.save(job["outputs"], batch())
else:
    x = [float(v) for v in X[0]]
    def one():
        for name, v in zip(names, x):
            engine.input_variable(name).value = v
        engine.process()
        return out.value
    result["seconds"] = best(one, job["repeat"], job["number"])
    result["value"] = float(one())
print(json.dumps(result))
"""


def fuzzylite_python() -> tuple[str | None, str]:
    """The virtualenv's python (made on first use), or None and why not."""
    python = VENV / "bin" / "python"
    if not python.exists():
        try:
            subprocess.run(
                [sys.executable, "-m", "venv", str(VENV)], check=True, capture_output=True
            )
            subprocess.run(
                [str(python), "-m", "pip", "install", "-q", "pyfuzzylite==8.*", "numpy<2"],
                check=True,
                capture_output=True,
                timeout=600,
            )
        except (subprocess.SubprocessError, OSError) as err:
            return None, f"could not make {VENV} with pyfuzzylite 8: {err}"
    return str(python), ""


def run_fuzzylite(rb: RuleBase, X: np.ndarray, mode: str, repeat: int, number: int = 1) -> dict:
    python, why = fuzzylite_python()
    if python is None:
        return {"skipped": why}
    with tempfile.TemporaryDirectory() as tmp:
        inputs, outputs = Path(tmp) / "x.npy", Path(tmp) / "y.npy"
        np.save(inputs, X)
        job = {
            "fll": dump_fll(rb),
            "inputs": str(inputs),
            "outputs": str(outputs),
            "mode": mode,
            "repeat": repeat,
            "number": number,
            "clock": clock.__name__,
        }
        proc = subprocess.run(
            [python, "-c", _WORKER], input=json.dumps(job), capture_output=True, text=True
        )
        if proc.returncode != 0:
            return {"skipped": f"pyfuzzylite failed: {proc.stderr.strip().splitlines()[-1:]}"}
        result = json.loads(proc.stdout)
        if mode == "batch":
            result["outputs"] = np.load(outputs)
        return result


# -- the cases ------------------------------------------------------------------------------------
def row(table: list, case: str, engine: str, rows: int, sec: float, note: str = "") -> dict:
    entry = {"case": case, "engine": engine, "rows": rows, "seconds": sec, "note": note}
    entry["rows_per_s"] = rows / sec if sec > 0 else None
    table.append(entry)
    return entry


def case_batch(table: list, n_rows: int, repeat: int, slow_rows: int) -> dict:
    rb = full_grid(2, 3)
    rb = rb.replace(outputs=(Variable("y", (0.0, 1.0), triangles(5), default=0.5),))
    rb = rb.replace(
        rules=tuple(
            Rule(
                r.antecedents, (Consequent("y", f"T{sum(int(a.term[1]) for a in r.antecedents)}"),)
            )
            for r in rb.rules
        )
    )
    X = np.random.default_rng(0).uniform(0.0, 1.0, (n_rows, 2))
    fis = CompiledFIS(rb)
    ours = fis(X)[:, 0]
    case = "mamdani 2x3, 9 rules"
    base = row(table, case, "fuzzyrl", n_rows, seconds(lambda: fis(X), repeat))
    checks: dict[str, float] = {}
    kernel = numba_runner(rb)
    if kernel is not None:
        row(table, case, "numba kernel", n_rows, seconds(lambda: kernel(X), repeat))
        checks["numba kernel"] = float(np.abs(kernel(X) - ours).max())
    fl = run_fuzzylite(rb, X, "batch", repeat)
    if "skipped" in fl:
        row(table, case, "pyfuzzylite", 0, 0.0, fl["skipped"])
    else:
        row(table, case, f"pyfuzzylite {fl['version']}", n_rows, fl["seconds"], "vectorised")
        checks["pyfuzzylite"] = float(np.abs(fl["outputs"] - ours).max())
    Xs = X[:slow_rows]
    sim = skfuzzy_simulation(rb, cache=False)

    def skfuzzy_array() -> np.ndarray:
        sim.input["x0"], sim.input["x1"] = Xs[:, 0], Xs[:, 1]
        sim.compute()
        return sim.output["y"]

    row(
        table,
        case,
        "scikit-fuzzy",
        slow_rows,
        seconds(skfuzzy_array, max(1, repeat // 3)),
        "array input",
    )
    checks["scikit-fuzzy"] = float(np.abs(skfuzzy_array() - ours[:slow_rows]).max())
    fs = to_simpful(rb)
    few = Xs[: max(1, slow_rows // 5)]
    row(
        table,
        case,
        "simpful",
        len(few),
        seconds(lambda: simpful_outputs(fs, rb, few), 1),
        "row by row",
    )
    checks["simpful"] = float(np.abs(simpful_outputs(fs, rb, few)[:, 0] - ours[: len(few)]).max())
    return {"max_abs_difference_to_fuzzyrl": checks, "fuzzyrl_rows_per_s": base["rows_per_s"]}


def case_single(table: list, number: int, repeat: int) -> dict:
    rb = full_grid(2, 3, "wavg")
    fis = CompiledFIS(rb)
    x = np.array([0.37, 0.81])
    case = "single state"
    row(table, case, "fuzzyrl (TSK, 9 rules)", 1, seconds(lambda: fis(x), repeat, number))
    fl = run_fuzzylite(rb, x[None, :], "single", repeat, number)
    if "skipped" in fl:
        row(table, case, "pyfuzzylite", 0, 0.0, fl["skipped"])
    else:
        row(table, case, f"pyfuzzylite {fl['version']} (TSK)", 1, fl["seconds"])
    mamdani = full_grid(2, 3)
    sim = skfuzzy_simulation(mamdani, cache=False)

    def skfuzzy_one() -> float:
        sim.input["x0"], sim.input["x1"] = 0.37, 0.81
        sim.compute()
        return sim.output["y"]

    row(
        table,
        case,
        "scikit-fuzzy (Mamdani)",
        1,
        seconds(skfuzzy_one, repeat, max(1, number // 100)),
    )
    mfis = CompiledFIS(mamdani)
    row(table, case, "fuzzyrl (Mamdani)", 1, seconds(lambda: mfis(x), repeat, number))
    return {"tsk_value": float(fis(x)[0]), "pyfuzzylite_value": fl.get("value")}


def case_large(table: list, n_rows: int, repeat: int) -> dict:
    info = {}
    X = np.random.default_rng(1).uniform(0.0, 1.0, (n_rows, 5))
    for defuzzifier in ("centroid", "wavg"):
        rb = full_grid(5, 7, defuzzifier)
        t = clock()
        fis = CompiledFIS(rb)
        compile_s = clock() - t
        case = f"5x7 grid, {len(rb.rules)} rules"
        row(
            table,
            case,
            f"fuzzyrl ({defuzzifier})",
            n_rows,
            seconds(lambda f=fis: f(X), repeat),
            f"compile {compile_s:.3f} s",
        )
        info[f"compile_seconds_{defuzzifier}"] = compile_s
    return info


# -- report ---------------------------------------------------------------------------------------
TARGETS = (
    ("fuzzyrl / pyfuzzylite (batch)", ">= 2"),
    ("fuzzyrl / scikit-fuzzy (batch)", ">= 100"),
    ("fuzzyrl / simpful (batch)", ">= 100"),
    ("numba kernel / fuzzyrl (batch)", "<= 3"),
    ("fuzzyrl single TSK call (us)", "<= 10"),
    ("5x7 compile (s)", "< 1"),
    ("5x7 centroid rows/s", ">= 10000"),
)


def ratios(table: list, extra: dict) -> dict[str, float | None]:
    def rate(case: str, prefix: str) -> float | None:
        for e in table:
            if e["case"] == case and e["engine"].startswith(prefix) and e["rows_per_s"]:
                return e["rows_per_s"]
        return None

    batch = "mamdani 2x3, 9 rules"
    ours = rate(batch, "fuzzyrl")
    out: dict[str, float | None] = {}
    for peer in ("pyfuzzylite", "scikit-fuzzy", "simpful"):
        theirs = rate(batch, peer)
        out[f"fuzzyrl / {peer} (batch)"] = ours / theirs if ours and theirs else None
    kernel = rate(batch, "numba")
    out["numba kernel / fuzzyrl (batch)"] = kernel / ours if kernel and ours else None
    single = rate("single state", "fuzzyrl (TSK")
    out["fuzzyrl single TSK call (us)"] = 1e6 / single if single else None
    out["5x7 compile (s)"] = extra.get("compile_seconds_centroid")
    out["5x7 centroid rows/s"] = rate("5x7 grid, 16807 rules", "fuzzyrl (centroid")
    return out


def print_table(table: list, summary: dict[str, float | None]) -> None:
    print(f"{'case':<24} {'engine':<34} {'rows':>6} {'rows/s':>12} {'us/row':>10}  note")
    for e in table:
        if not e["rows"]:
            print(f"{e['case']:<24} {e['engine']:<34} {'-':>6} {'-':>12} {'-':>10}  {e['note']}")
            continue
        print(
            f"{e['case']:<24} {e['engine']:<34} {e['rows']:>6} {e['rows_per_s']:>12,.0f} "
            f"{1e6 / e['rows_per_s']:>10.2f}  {e['note']}"
        )
    print()
    print(f"{'measure':<34} {'value':>12}  target")
    for name, target in TARGETS:
        value = summary.get(name)
        shown = "-" if value is None else f"{value:,.2f}"
        print(f"{name:<34} {shown:>12}  {target}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", metavar="DIR", required=True, help="where results.json goes")
    parser.add_argument("--quick", action="store_true", help="fewer rows and repeats")
    parser.add_argument(
        "--clock", choices=CLOCKS, default="wall", help="wall time (default) or CPU time"
    )
    args = parser.parse_args(argv)
    global clock
    clock = getattr(time, CLOCKS[args.clock])
    if any(v in os.environ for v in OPENBLAS_VARS):
        env = {k: v for k, v in os.environ.items() if k not in OPENBLAS_VARS}
        print(f"unsetting {', '.join(OPENBLAS_VARS)} for this benchmark run", flush=True)
        return subprocess.call([sys.executable, __file__, *(argv or sys.argv[1:])], env=env)
    repeat = 3 if args.quick else 7
    table: list[dict] = []
    extra = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
    }
    extra["cores"] = os.cpu_count()
    extra["clock"] = args.clock
    if hasattr(os, "getloadavg"):
        extra["load_average"] = os.getloadavg()
    extra["batch"] = case_batch(
        table, 2000 if args.quick else 10_000, repeat, 100 if args.quick else 500
    )
    extra["single"] = case_single(table, 2000 if args.quick else 20_000, repeat)
    extra.update(case_large(table, 200 if args.quick else 2000, max(2, repeat // 2)))
    summary = ratios(table, extra)
    print(f"clock: {args.clock}; load average: {extra.get('load_average', '?')}\n")
    print_table(table, summary)
    print("\nmax |output - fuzzyrl's| on the batch case:")
    for name, diff in extra["batch"]["max_abs_difference_to_fuzzyrl"].items():
        print(f"  {name:<14} {diff:.2e}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(
        json.dumps({"table": table, "summary": summary, "info": extra}, indent=2, default=float)
    )
    print(f"\nwritten {out / 'results.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

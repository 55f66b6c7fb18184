"""The packages' import structure: every module imports alone, and the layers import downwards.

Layers, each importing only those below it (docs/architecture.md)::

    errors -> fuzzy -> io -> agents -> train -> cli

``fuzzyrl`` itself (the package's ``__init__``: the model, the errors and the YAML loader under
one roof) sits with ``io``; ``plot`` with ``cli``, whose figures it draws. ``envs`` imports
nothing from fuzzyrl, and of fuzzyrl only ``train`` and ``cli`` know it (a learner knows spaces,
not environments).

The static check reads every import statement — at the top, inside functions, under
``TYPE_CHECKING`` — because an import a function makes, or one made only for the type checker,
binds the two modules just as much as one at the top does: it is a circle waiting for the day it
moves up.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("fuzzyrl", "envs")

#: the layer of each part of fuzzyrl (the longest matching dotted prefix decides).
LAYERS = {
    "fuzzyrl.errors": 0,
    "fuzzyrl.fuzzy": 1,
    "fuzzyrl": 2,
    "fuzzyrl.io": 2,
    "fuzzyrl.agents": 3,
    "fuzzyrl.train": 4,
    "fuzzyrl.plot": 5,
    "fuzzyrl.cli": 5,
    "fuzzyrl.__main__": 5,
}
#: the lowest fuzzyrl layer that may import ``envs``.
KNOWS_ENVS = LAYERS["fuzzyrl.train"]

#: Edges (importer, imported) that break the layers or close a circle and are being removed by
#: the rewrite of the learner contract and the loop (issue 13). Each must still exist and still be
#: a violation — the test fails otherwise — so delete an entry as soon as its import goes.
KNOWN_VIOLATIONS: set[tuple[str, str]] = set()


# -- the modules and what they import -----------------------------------------------------------
def modules(root: Path, packages: tuple[str, ...]) -> dict[str, Path]:
    """Every module of the packages under ``root``, by dotted name (a package by its own)."""
    found = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = path.relative_to(root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join(parts)] = path
    return found


MODULES = modules(ROOT, PACKAGES)


def imports_in(source: str, name: str, is_package: bool, known: set[str]) -> set[str]:
    """The modules of ``known`` that module ``name`` imports anywhere in ``source``."""
    package = name if is_package else name.rpartition(".")[0]
    targets = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:  # `from package import module` imports the module
                sub = f"{base}.{alias.name}"
                targets.add(sub if sub in known else base)
    roots = {m.split(".")[0] for m in known}
    ours = {t for t in targets if t.split(".")[0] in roots}
    unknown = ours - known
    assert not unknown, f"{name} imports modules that do not exist: {sorted(unknown)}"
    return ours - {name}


GRAPH = {
    name: imports_in(path.read_text(encoding="utf-8"), name, path.name == "__init__.py", {*MODULES})
    for name, path in MODULES.items()
}
EDGES = {(a, b) for a, targets in GRAPH.items() for b in targets}


def others_at_the_top(paths: list[Path], packages: tuple[str, ...]) -> list[str]:
    """The modules not of ``packages`` that these files import at their top (for `from m import
    x`, both m and m.x: x may be a module)."""
    names = set()
    for path in paths:
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names.add(node.module)
                names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return sorted(n for n in names if n.split(".")[0] not in (*packages, "__future__"))


def layer(name: str) -> int | None:
    """The module's layer; None for ``envs``."""
    if name.split(".")[0] == "envs":
        return None
    parts = name.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in LAYERS:
            return LAYERS[".".join(parts[:n])]
    raise AssertionError(f"{name} has no layer: add it to LAYERS")


def breaks_layers(edge: tuple[str, str]) -> bool:
    importer, target = (layer(m) for m in edge)
    if importer is None:  # envs: nothing from fuzzyrl
        return target is not None
    if target is None:
        return importer < KNOWS_ENVS
    return target > importer


def circles(edges: set[tuple[str, str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    succ: dict[str, list[str]] = {}
    for a, b in sorted(edges):
        succ.setdefault(a, []).append(b)
        succ.setdefault(b, [])
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in succ[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = stack[stack.index(v) :]
            del stack[stack.index(v) :]
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(succ):
        if v not in index:
            visit(v)
    return sorted(found)


# -- the static check -------------------------------------------------------------------------
def test_the_walk_finds_every_kind_of_import() -> None:
    known = {"p", "p.a", "p.b", "p.c", "p.d", "p.sub", "p.sub.e", "q"}
    source = """
from __future__ import annotations
import os
from typing import TYPE_CHECKING
import p.a
if TYPE_CHECKING:
    from p.b import B
def f():
    from . import e
    from .. import c
    from p import sub
    from q import thing
"""
    found = imports_in(source, "p.sub.x", False, known)
    assert found == {"p.a", "p.b", "p.sub.e", "p.c", "p.sub", "q"}
    assert imports_in("from . import c\nfrom p import d", "p", True, known) == {"p.c", "p.d"}
    with pytest.raises(AssertionError, match="p.nothing"):
        imports_in("import p.nothing", "p.a", False, known)


def test_circles_and_layers_are_recognised() -> None:
    ring = {("a", "b"), ("b", "c"), ("c", "a"), ("c", "d"), ("d", "e"), ("e", "d")}
    assert circles(ring) == [["a", "b", "c"], ["d", "e"]]
    assert circles({("a", "b"), ("b", "c"), ("a", "c")}) == []
    assert breaks_layers(("fuzzyrl.fuzzy.model", "fuzzyrl.io.yaml_io"))
    assert breaks_layers(("fuzzyrl.errors", "fuzzyrl.fuzzy.model"))
    assert breaks_layers(("envs.tileworld_v0", "fuzzyrl.errors"))
    assert breaks_layers(("fuzzyrl.agents.garic", "envs"))
    assert not breaks_layers(("fuzzyrl.train.experiment", "envs"))
    assert not breaks_layers(("fuzzyrl.agents.garic", "fuzzyrl"))
    assert not breaks_layers(("fuzzyrl.cli", "fuzzyrl.plot"))


def test_every_module_has_a_layer() -> None:
    assert {"fuzzyrl.errors", "fuzzyrl.fuzzy.rule_grammar", "envs"} <= MODULES.keys()
    for name in MODULES:
        layer(name)  # raises for a module no layer holds


def test_layers_import_downwards() -> None:
    upward = sorted(e for e in EDGES - KNOWN_VIOLATIONS if breaks_layers(e))
    assert not upward, "imports of a higher layer (importer -> imported):\n" + "\n".join(
        f"  {a} -> {b}" for a, b in upward
    )


def test_no_import_circles() -> None:
    found = circles(EDGES - KNOWN_VIOLATIONS)
    assert not found, "import circles:\n" + "\n".join("  " + " <-> ".join(c) for c in found)


def test_known_violations_are_still_violations() -> None:
    """An entry whose import has gone, or that no longer breaks anything, must leave the list."""
    on_circles = {(a, b) for c in circles(EDGES) for a in c for b in c}
    stale = sorted(
        e for e in KNOWN_VIOLATIONS if e not in EDGES or not (breaks_layers(e) or e in on_circles)
    )
    assert not stale, f"remove from KNOWN_VIOLATIONS: {stale}"


# -- every module imports alone -------------------------------------------------------------------
#: Run in one subprocess: import the other libraries our modules import at their top (those that
#: import; for speed only: a child imports what is missing), then fork a child a module, which
#: imports just that module and reports its traceback if that fails. A child is a fresh
#: interpreter as far as our code goes — no module of ours has ever been imported in it (checked),
#: so a circle fails there exactly as in `python -c "import MODULE"`. (Clearing sys.modules
#: between imports in one interpreter would not do: the packages' attributes, the registries our
#: imports fill, such as Gymnasium's env ids, and every module object handed out would survive.)
#: Python imports a module's package before the module, so a module's child is forked from its
#: package's child, just after the package was imported, which is the state in which a fresh
#: `import MODULE` starts loading it; a module its package's import loaded needs no child.
FORK_IMPORTS = r"""
import importlib, json, os, sys, traceback
root, packages, preload, names = json.loads(sys.stdin.read())
for lib in preload:
    try:
        importlib.import_module(lib)
    except ImportError:
        pass
ours = sorted(m for m in sys.modules if m.split(".")[0] in packages)
assert not ours, f"the preloaded libraries imported {ours}"

def serve(package):
    # import the modules of `package` (already imported here), each in a child of this process
    failed, children = {}, 0
    for name in names:
        if name.rpartition(".")[0] != package:
            continue
        if name in sys.modules:  # the package's import loaded it: its modules are served here
            more, n = serve(name)
            failed.update(more)
            children += n
            continue
        read, write = os.pipe()
        if os.fork() == 0:
            os.close(read)
            try:
                module = importlib.import_module(name)
                if not module.__file__.startswith(root):
                    raise ImportError(f"imported {module.__file__}, not the one under {root}")
                report = serve(name)
            except BaseException:
                report = ({name: traceback.format_exc()}, 0)
            os.write(write, json.dumps(report).encode())
            os._exit(0)
        os.close(write)
        chunks = []
        while chunk := os.read(read, 65536):
            chunks.append(chunk)
        os.close(read)
        os.wait()
        more, n = json.loads(b"".join(chunks) or json.dumps([{name: "the child died"}, 0]))
        failed.update(more)
        children += n + 1
    return failed, children

print(json.dumps(serve("")))
"""


def import_each_alone(
    root: Path, packages: tuple[str, ...], names: list[str], preload: list[str] | None = None
) -> tuple[dict[str, str], int]:
    """module → traceback of the modules under ``root`` that fail to import alone; and the
    number of fresh interpreters that took."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]),
        "OPENBLAS_NUM_THREADS": "1",  # no BLAS thread pool to fork
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "MPLBACKEND": "Agg",
    }
    out = subprocess.run(
        [sys.executable, "-c", FORK_IMPORTS],
        input=json.dumps([str(root), packages, preload or [], sorted(names)]),
        capture_output=True,
        text=True,
        cwd=root,
        env=env,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    failed, children = json.loads(out.stdout.splitlines()[-1])
    return failed, children


needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


@needs_fork
def test_a_circle_fails_to_import_alone(tmp_path: Path) -> None:
    (tmp_path / "ring").mkdir()
    (tmp_path / "ring" / "__init__.py").write_text("")
    (tmp_path / "ring" / "a.py").write_text("from ring.b import B\nA = 1\n")
    (tmp_path / "ring" / "b.py").write_text("from ring.a import A\nB = 2\n")
    (tmp_path / "ring" / "c.py").write_text("import ring.a\n")
    (tmp_path / "ring" / "d.py").write_text("C = 3\n")
    (tmp_path / "ring" / "e.py").write_text("import ring.f\n")
    (tmp_path / "ring" / "f.py").write_text("F = 4\n")
    names = ["ring", "ring.a", "ring.b", "ring.c", "ring.d", "ring.e", "ring.f"]
    failed, children = import_each_alone(tmp_path, ("ring",), names)
    assert sorted(failed) == ["ring.a", "ring.b", "ring.c"]
    assert "partially initialized module" in failed["ring.a"]
    assert children == 7  # the package loads none of its modules: each has a child of its own
    (tmp_path / "ring" / "__init__.py").write_text("import ring.e\n")
    assert import_each_alone(tmp_path, ("ring",), names) == (failed, 5)  # ring loads e and f


@needs_fork
def test_every_module_imports_alone_in_a_fresh_interpreter() -> None:
    names = sorted(m for m in MODULES if not m.endswith(".__main__"))  # that one runs the CLI
    preload = others_at_the_top(list(MODULES.values()), PACKAGES)
    assert {"numpy", "gymnasium.spaces", "scipy.stats"} <= set(preload)
    failed, _ = import_each_alone(ROOT, PACKAGES, names, preload)
    assert not failed, "\n\n".join(f"import {name}:\n{text}" for name, text in failed.items())

"""fuzzyrl — fuzzy reinforcement learning.

Declarative YAML rulebases, a vectorised inference engine with analytic gradients, and the
published fuzzy RL learners.
"""

from fuzzyrl.errors import FuzzyRLError, InputError, Location, Problem, RulebaseError
from fuzzyrl.fuzzy.model import (
    Antecedent,
    Consequent,
    Operators,
    Rule,
    RuleBase,
    Term,
    Variable,
)

__version__ = "0.1.0"


def load_rulebase(source: str, *, text: str | None = None) -> RuleBase:
    """Load and validate a rulebase YAML file (see :func:`fuzzyrl.io.yaml_io.load_rulebase`)."""
    from fuzzyrl.io.yaml_io import load_rulebase as _load

    return _load(source, text=text)


def dump_rulebase(rb: RuleBase, path: str | None = None) -> str:
    """The YAML text of ``rb``, written to ``path`` if given (see
    :func:`fuzzyrl.io.yaml_io.dump_rulebase`)."""
    from fuzzyrl.io.yaml_io import dump_rulebase as _dump

    return _dump(rb, path)


def rulebase_path(name: str) -> str:
    """Path of a shipped rulebase by name (``"cartpole_garic"``), installed or in a checkout."""
    from importlib.resources import files

    fname = name if name.endswith(".yaml") else f"{name}.yaml"
    path = files("fuzzyrl") / "rulebases" / fname
    if not path.is_file():
        shipped = sorted(p.name for p in (files("fuzzyrl") / "rulebases").iterdir())
        raise FileNotFoundError(f"no shipped rulebase '{fname}'; shipped: {', '.join(shipped)}")
    return str(path)


__all__ = [
    "Antecedent",
    "Consequent",
    "FuzzyRLError",
    "InputError",
    "Location",
    "Operators",
    "Problem",
    "Rule",
    "RuleBase",
    "RulebaseError",
    "Term",
    "Variable",
    "dump_rulebase",
    "load_rulebase",
    "rulebase_path",
]

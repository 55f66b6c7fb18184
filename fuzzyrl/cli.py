"""The ``fuzzyrl`` command line: a thin layer over the library.

Each subcommand is one function taking the parsed arguments and returning the exit status,
registered with :func:`command` together with a function that declares its arguments::

    def _plot_arguments(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("file")

    @command("plot", "draw the terms of a rulebase", _plot_arguments)
    def plot(args: argparse.Namespace) -> int:
        ...
        return 0

Import what a subcommand needs (matplotlib, the learners) inside its function, so that the other
subcommands start fast.

Bad input never shows a traceback: a :class:`~fuzzyrl.errors.RulebaseError` raised anywhere is
printed as ``file:line:column: message`` lines, an unreadable file as one clear line, and the
status is 2 (as for a usage error).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from fuzzyrl import __version__
from fuzzyrl.errors import Location, Problem, RulebaseError

#: exit status: success, bad input (or bad usage), interrupted (Ctrl-C, as a shell reports it).
OK, BAD_INPUT, INTERRUPTED = 0, 2, 130

Run = Callable[[argparse.Namespace], int]
Configure = Callable[[argparse.ArgumentParser], None]


@dataclass(frozen=True)
class Subcommand:
    """A registered subcommand: its name, one-line help, arguments and the function it runs."""

    name: str
    help: str
    configure: Configure
    run: Run


COMMANDS: dict[str, Subcommand] = {}


def command(name: str, help: str, configure: Configure) -> Callable[[Run], Run]:
    """Register the decorated function as the subcommand ``name``."""

    def register(run: Run) -> Run:
        COMMANDS[name] = Subcommand(name, help, configure, run)
        return run

    return register


def _print_problems(err: RulebaseError) -> None:
    for problem in err.problems:
        print(problem)


# -- validate -----------------------------------------------------------------------------------
def _validate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files",
        nargs="+",
        metavar="FILE",
        help="rulebase or payoff-table YAML files (a directory stands for the *.yaml files in it)",
    )


def _expand(paths: Sequence[str]) -> Iterator[str]:
    for path in paths:
        if Path(path).is_dir():
            yield from sorted(str(p) for p in Path(path).iterdir() if p.suffix in (".yaml", ".yml"))
        else:
            yield path


@command(
    "validate",
    "check rulebase (or payoff-table) files; exit 0 if all are valid, 2 otherwise",
    _validate_arguments,
)
def validate(args: argparse.Namespace) -> int:
    """Load every file, print ``FILE: ok (...)`` or its problems; 2 if any file is not valid."""
    from fuzzyrl.io.payoff_io import is_payoff_file, load_payoff_table
    from fuzzyrl.io.yaml_io import load_rulebase

    status = OK
    for path in _expand(args.files):
        try:
            if is_payoff_file(path):
                table = load_payoff_table(path)
                shape = "×".join(str(len(a)) for a in table.actions)
                print(f"{path}: ok (payoff table: {len(table.players)} players, {shape} actions)")
            else:
                rb = load_rulebase(path)
                print(
                    f"{path}: ok ({len(rb.inputs)} inputs, {len(rb.outputs)} outputs, "
                    f"{len(rb.rules)} rules)"
                )
        except RulebaseError as err:
            _print_problems(err)
            status = BAD_INPUT
        except OSError as err:
            print(f"{path}: cannot read: {err.strerror or err}")
            status = BAD_INPUT
    return status


# -- plot ---------------------------------------------------------------------------------------
def _plot_arguments(parser: argparse.ArgumentParser) -> None:
    from fuzzyrl.plot import plot_arguments

    plot_arguments(parser)


@command(
    "plot",
    "draw a rulebase as a PNG: its terms, control surface, or rule activity for --input",
    _plot_arguments,
)
def plot(args: argparse.Namespace) -> int:
    """Write the figure ``--kind`` (or ``--input``) asks for to ``--out``."""
    from fuzzyrl.plot import plot_command

    return plot_command(args)


# -- sweep --------------------------------------------------------------------------------------
def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _sweep_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="SWEEP.yaml", help="the sweep file")
    parser.add_argument(
        "--backend", choices=("local", "ray"), help="where trials run (default: the file's, local)"
    )
    parser.add_argument(
        "--address",
        metavar="ADDR",
        help="join the running Ray cluster at ADDR (implies --backend ray; default: start a "
        "local Ray instance)",
    )
    parser.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="trials run at a time (default: the file's, else the machine's cores)",
    )


@command(
    "sweep",
    "grid or random search over an experiment's hyper-parameters × seeds (resumable)",
    _sweep_arguments,
)
def sweep(args: argparse.Namespace) -> int:
    """Run the sweep's unfinished trials and print the summary; 1 if a trial failed."""
    from fuzzyrl.train.sweep import sweep_command

    return sweep_command(args.file, args.backend, args.address, args.workers)


# -- train / evaluate ---------------------------------------------------------------------------
def _train_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="EXPERIMENT.yaml", help="the experiment file")
    parser.add_argument("--out", metavar="DIR", help="run folder (default: the file's 'out')")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the earlier run in the run folder (a folder fuzzyrl train wrote only)",
    )


@command(
    "train", "train an agent as an experiment file describes; writes a run folder", _train_arguments
)
def train(args: argparse.Namespace) -> int:
    """Run every seed of the experiment and print a one-line summary."""
    from fuzzyrl.train.experiment import train_command

    return train_command(
        args.file, args.out, progress_bar=not args.no_progress, overwrite=args.overwrite
    )


def _evaluate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", metavar="RUN_DIR", help="a run folder written by 'train'")
    parser.add_argument(
        "--episodes", type=_positive_int, default=3, metavar="N", help="episodes a seed (3)"
    )
    parser.add_argument(
        "--max-steps", type=_positive_int, metavar="N", help="cut episodes at N steps"
    )
    parser.add_argument(
        "--stochastic", action="store_true", help="explore (default: deterministic policy)"
    )


@command("evaluate", "run the trained agents of a run folder without learning", _evaluate_arguments)
def evaluate(args: argparse.Namespace) -> int:
    """Evaluate each seed's final agent and print its mean return and episode length."""
    from fuzzyrl.train.experiment import evaluate_command

    return evaluate_command(args.run_dir, args.episodes, args.max_steps, not args.stochastic)


# -- convert ------------------------------------------------------------------------------------
#: file formats by extension: the rulebase YAML and fuzzylite's FLL.
_FORMATS = {".yaml": "yaml", ".yml": "yaml", ".fll": "fll"}


def _convert_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", metavar="IN", help="a rulebase .yaml or a fuzzylite .fll file")
    parser.add_argument("target", metavar="OUT", help="the file to write: .yaml or .fll")


def _format(path: str) -> str:
    fmt = _FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        known = ", ".join(sorted(_FORMATS))
        raise RulebaseError(
            Problem(Location(path), f"unknown file format '{Path(path).suffix}' (expected {known})")
        )
    return fmt


@command("convert", "convert a rulebase between YAML and fuzzylite's FLL", _convert_arguments)
def convert(args: argparse.Namespace) -> int:
    """Read IN (validated, with located errors) and write it as OUT, atomically."""
    from fuzzyrl.io.atomic import atomic_write
    from fuzzyrl.io.fll import dump_fll, load_fll
    from fuzzyrl.io.yaml_io import dump_rulebase, load_rulebase

    source, target = _format(args.source), _format(args.target)
    rb = load_rulebase(args.source) if source == "yaml" else load_fll(args.source)
    if target == "yaml":
        dump_rulebase(rb, args.target)
    else:
        atomic_write(args.target, dump_fll(rb))
    print(f"{args.source} -> {args.target} ({len(rb.inputs)} inputs, {len(rb.rules)} rules)")
    return OK


# -- the program --------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(prog="fuzzyrl", description="Fuzzy reinforcement learning.")
    parser.add_argument("--version", action="version", version=f"fuzzyrl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help)
        cmd.configure(p)
        p.set_defaults(run=cmd.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input or usage).

    Parameters
    ----------
    argv
        The arguments after the program name (default: ``sys.argv[1:]``).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help, --version, usage errors
        return exit_.code if isinstance(exit_.code, int) else BAD_INPUT
    if getattr(args, "run", None) is None:
        parser.print_help(sys.stderr)
        return BAD_INPUT
    try:
        return args.run(args)
    except RulebaseError as err:
        _print_problems(err)
    except OSError as err:
        where = f"{err.filename}: " if err.filename else ""
        print(f"fuzzyrl: {where}{err.strerror or err}", file=sys.stderr)
    except KeyboardInterrupt:
        print("fuzzyrl: interrupted", file=sys.stderr)
        return INTERRUPTED
    return BAD_INPUT

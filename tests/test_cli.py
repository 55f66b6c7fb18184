"""The command line: ``fuzzyrl validate`` on good and broken files, exit codes, no tracebacks."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzyrl import cli
from fuzzyrl.errors import Location, Problem, RulebaseError

ROOT = Path(__file__).resolve().parents[1]
BROKEN = sorted((ROOT / "tests" / "io" / "broken").glob("*.yaml"))
SHIPPED = sorted((ROOT / "fuzzyrl" / "rulebases").glob("*.yaml"))
EXPECT = re.compile(r"# expect: (\d+): (.+)")


def _expectation(path: Path) -> tuple[int, str]:
    first = path.read_bytes().split(b"\n", 1)[0].decode()
    m = EXPECT.fullmatch(first)
    assert m, f"{path.name} lacks its '# expect: LINE: message' first line"
    return int(m.group(1)), m.group(2)


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    status = cli.main(argv)
    out, err = capsys.readouterr()
    return status, out + err


def test_corpus_is_large_enough() -> None:
    assert len(BROKEN) >= 30


@pytest.mark.parametrize("path", BROKEN, ids=lambda p: p.stem)
def test_broken_rulebase_gives_its_error(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    line, fragment = _expectation(path)
    status, out = _run(["validate", str(path)], capsys)
    assert status == 2
    assert "Traceback" not in out
    located = [ln for ln in out.splitlines() if ln.startswith(f"{path}:{line}:")]
    assert any(fragment in ln for ln in located), out
    # every line of the output is a located problem
    assert all(re.match(rf"{re.escape(str(path))}:\d+:\d+: ", ln) for ln in out.splitlines()), out


def test_whole_corpus_in_a_subprocess_never_shows_a_traceback(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzyrl", "validate", *map(str, BROKEN)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stdout + proc.stderr
    assert "executed" not in proc.stdout + proc.stderr  # python_tag.yaml / not_yaml_python.yaml
    for path in BROKEN:
        line, _ = _expectation(path)
        assert f"{path}:{line}:" in proc.stdout, path.name
    assert " ok (" not in proc.stdout


def test_object_tag_does_not_execute(tmp_path: Path) -> None:
    flag = tmp_path / "pwned"
    evil = tmp_path / "evil.yaml"
    evil.write_text(
        f"name: !!python/object/apply:os.system ['touch {flag}']\n"
        "inputs: !!python/object/new:subprocess.Popen [['touch', '" + str(flag) + "']]\n"
    )
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzyrl", "validate", str(evil)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert f"{evil}:1:7: YAML tags such as '!!python/object/apply:os.system'" in proc.stdout
    assert f"{evil}:2:9: YAML tags such as '!!python/object/new:subprocess.Popen'" in proc.stdout
    assert not flag.exists()


def test_shipped_rulebases_are_ok(capsys: pytest.CaptureFixture[str]) -> None:
    status, out = _run(["validate", *map(str, SHIPPED)], capsys)
    assert status == 0
    assert (
        f"{ROOT / 'fuzzyrl/rulebases/cartpole_garic.yaml'}: ok (4 inputs, 1 outputs, 13 rules)"
        in out
    )
    assert len(out.splitlines()) == len(SHIPPED)


def test_directory_stands_for_its_yaml_files(capsys: pytest.CaptureFixture[str]) -> None:
    status, out = _run(["validate", str(ROOT / "fuzzyrl" / "rulebases")], capsys)
    assert status == 0
    assert out.count(": ok (") == len(SHIPPED)


def test_one_bad_file_among_good_ones(capsys: pytest.CaptureFixture[str]) -> None:
    bad = ROOT / "tests" / "io" / "broken" / "unknown_term.yaml"
    status, out = _run(["validate", str(SHIPPED[0]), str(bad), str(SHIPPED[-1])], capsys)
    assert status == 2
    assert out.count(": ok (") == 2
    assert f"{bad}:25:17: unknown term 'PO4' of 'theta'" in out


def test_missing_file_is_a_clear_message(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    missing = tmp_path / "nope.yaml"
    status, out = _run(["validate", str(missing)], capsys)
    assert status == 2
    assert out.strip() == f"{missing}: cannot read: No such file or directory"


def test_usage_errors_exit_2_and_help_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main([]) == 2
    assert "validate" in capsys.readouterr().err
    assert cli.main(["validate"]) == 2
    assert "required" in capsys.readouterr().err
    assert cli.main(["frobnicate"]) == 2
    assert cli.main(["--help"]) == 0
    assert cli.main(["validate", "--help"]) == 0


def test_errors_from_any_subcommand_are_printed_not_raised(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def failing(args: argparse.Namespace) -> int:
        if args.kind == "rulebase":
            raise RulebaseError(Problem(Location("exp.yaml", 3, 4), "unknown agent 'garik'"))
        raise FileNotFoundError(2, "No such file or directory", "runs/missing.zip")

    def configure(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("kind")

    monkeypatch.setitem(cli.COMMANDS, "fail", cli.Subcommand("fail", "fails", configure, failing))
    status, out = _run(["fail", "rulebase"], capsys)
    assert (status, out.strip()) == (2, "exp.yaml:3:4: unknown agent 'garik'")
    status, out = _run(["fail", "file"], capsys)
    assert (status, out.strip()) == (
        2,
        "fuzzyrl: runs/missing.zip: No such file or directory",
    )


def test_command_decorator_registers(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cli, "COMMANDS", {})

    @cli.command("hello", "say hello", lambda p: p.add_argument("who"))
    def hello(args: argparse.Namespace) -> int:
        return 0 if args.who == "world" else 1

    assert cli.main(["hello", "world"]) == 0
    assert cli.main(["hello", "moon"]) == 1


def test_console_script_entry_point_runs(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzyrl", "validate", str(SHIPPED[0])],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"{SHIPPED[0]}: ok (")

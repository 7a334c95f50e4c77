"""Bad specs and scenarios: each fixture is rejected with exactly one `Error:` line.

Every file of tests/fixtures/bad/ is a small variation of specs/stop_sign.yaml
with one fault, every file of tests/fixtures/bad_scenarios/ one of
scenarios/yield_sign.yaml; its first line, ``# expect: Error: FILE:LINE:
key.path: message``, is the exact line the CLI must print on stderr (exit 2,
nothing on stdout, no traceback, nothing written).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.cli import main

ROOT = Path(__file__).resolve().parent.parent
BAD_DIR = ROOT / "tests" / "fixtures" / "bad"
BAD = sorted(BAD_DIR.glob("*.yaml"))
BAD_SCENARIOS = sorted((ROOT / "tests" / "fixtures" / "bad_scenarios").glob("*.yaml"))
PREFIX = b"# expect: "


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def _expected(path: Path) -> str:
    """The `# expect:` line of `path` (read as bytes: one fixture is not UTF-8)."""
    first = path.read_bytes().split(b"\n", 1)[0].rstrip(b"\r")
    assert first.startswith(PREFIX), f"{_rel(path)}: line 1 must be '# expect: Error: ...'"
    return first[len(PREFIX):].decode("utf-8")


def _synth(args: list[str], tmp_path: Path) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, [*args, "--out", str(tmp_path / "out")])
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


def test_corpus_is_complete() -> None:
    assert len(BAD) >= 30
    names = {p.stem for p in BAD}
    for needed in ("yaml_syntax", "empty", "top_level_list", "unknown_top_key",
                   "missing_actions", "unknown_symbol", "tree_cycle", "max_objects_zero"):
        assert needed in names


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_expect_line_names_file_and_line(path: Path) -> None:
    assert re.match(rf"Error: {re.escape(_rel(path))}:[1-9][0-9]*: \S", _expected(path))


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_synth_rejects_with_the_expected_line(
    path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(ROOT)
    code, out, err = _synth(["synth", _rel(path)], tmp_path)
    assert "Traceback" not in out + err
    assert code == 2, err
    assert out == ""
    assert err.rstrip("\n") == _expected(path)
    assert not (tmp_path / "out").exists()


def test_spec_command_gives_the_same_message(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    path = BAD_DIR / "unknown_symbol.yaml"
    r = CliRunner().invoke(main, ["spec", _rel(path)])
    assert r.exit_code == 2
    assert r.stdout == ""
    assert r.stderr.rstrip("\n") == _expected(path)


@pytest.mark.parametrize("name", ["yaml_python_tag", "tree_cycle"])
def test_subprocess_exit_code_and_no_traceback(name: str, tmp_path: Path) -> None:
    path = BAD_DIR / f"{name}.yaml"
    proc = subprocess.run(
        [sys.executable, "-m", "incsym.cli", "synth", _rel(path), "--out", str(tmp_path)],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False,
    )
    assert "Traceback" not in proc.stdout + proc.stderr
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert proc.stderr.rstrip("\n") == _expected(path)


def test_scenario_corpus_is_complete() -> None:
    names = {p.stem for p in BAD_SCENARIOS}
    assert {"level_by_name_and_depth", "level_by_depth_and_name", "distance_twice",
            "depth_arabic_digit", "depth_fullwidth_digit", "spec_empty",
            "spec_folder"} <= names


@pytest.mark.parametrize("path", BAD_SCENARIOS, ids=lambda p: p.stem)
def test_compare_rejects_a_bad_scenario_with_the_expected_line(path: Path,
                                                               tmp_path: Path) -> None:
    assert re.match(rf"Error: {re.escape(_rel(path))}:[1-9][0-9]*: \S", _expected(path))
    r = CliRunner().invoke(main, ["compare", _rel(path), "--trials", "2", "--out",
                                  str(tmp_path / "out")])
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert (r.exit_code, r.stdout) == (2, "")
    assert r.stderr.rstrip("\n") == _expected(path)
    assert not (tmp_path / "out").exists()

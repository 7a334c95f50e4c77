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


# Indentation mistakes: the line, how far it is indented and how far the blocks above are,
# never PyYAML's parser terms (<block end>, <block mapping start>, "mapping values").
INDENTATION = [
    ("name: x\ntrees:\n  - name: sign\n    root: a\n   levels: [p]\n", 5,
     "this line is indented 3 spaces, which matches no block above it: those are indented "
     "4 (line 4), 2 (line 3) or 0 (line 2); indent it like the block it belongs to"),
    ("name: x\nperception:\n  horizon: 4\n rules: {}\n", 4,
     "this line is indented 1 space, which matches no block above it: those are indented "
     "2 (line 3) or 0 (line 2); indent it like the block it belongs to"),
    ("actions:\n  names: [a, b]\n    exclusive: exactly_one\n", 3,
     "this line is indented 4 spaces, more than line 2 above it (2), whose value is "
     "complete; indent it 2 spaces for another key beside line 2's, or fewer to end that "
     "block"),
    ("name: x\ntrees:\n  - name: sign\n      root: a\n", 4,
     "this line is indented 6 spaces, more than line 3 above it (4), so YAML reads it as "
     "the rest of line 3's value; indent it 4 spaces for another key beside line 3's, or "
     'end line 3 with ":" if it belongs under it'),
    ("actions:\n  names: [a]\n  - b\n", 3,
     'this line starts a list item ("- ") among the keys of the mapping of line 2; put '
     'the list under a key ("key:" with the items indented below it) or remove the "- "'),
    ("rules:\n  sys_safety:\n    - name: a\n      formula: b\n    name: c\n", 5,
     'this line has a key where the list of line 3 expects an item; start it with "- " '
     "for a new item, or indent it like the keys of the item above it"),
    ("name: stop: now\n", 1,
     'this line has a second ": " in one value; quote the value ("stop: now") if it is '
     "text"),
    ("name: x\nperception\n  horizon: 4\n", 2,
     '"perception" has no ":", but the line below it is indented as if it belonged under '
     'it; write "perception:" for a key'),
]


@pytest.mark.parametrize(("text", "line", "message"), INDENTATION)
def test_an_indentation_mistake_is_told_in_words(text: str, line: int, message: str,
                                                  tmp_path: Path) -> None:
    (tmp_path / "spec.yaml").write_text(text)
    r = CliRunner().invoke(main, ["synth", str(tmp_path / "spec.yaml"),
                                  "--out", str(tmp_path / "out")])
    assert (r.exit_code, r.stdout) == (2, "")
    assert r.stderr == f"Error: {tmp_path / 'spec.yaml'}:{line}: not valid YAML: {message}\n"

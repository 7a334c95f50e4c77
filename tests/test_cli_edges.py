"""Command-line edges of issue 23: -o onto an input (row 8), --timeout values (row 10),
--out names (row 12), the play/verify/table time limit (row 15) and --seed's range (row 16).

Each test fails on the behaviour the issue measured: `spec S.yaml -o S.yaml` replaced
its input, `--timeout inf` was "internal error (OverflowError)", `--out ''` wrote into
the working folder, a non-UTF-8 name was "internal error (UnicodeEncodeError)", and
`--seed 2**63` was taken while a scenario's `seed:` refuses it.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.cli import main

STOP = "specs/stop_sign.yaml"
YIELD_SC = "scenarios/yield_sign.yaml"
TRACE = "specs/traces/stop_sign_approach.yaml"


def cli(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args))
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


def error_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("Error:")]


# --- row 8: -o onto the command's own input ----------------------------------------------
def _scenario(tmp_path: Path) -> Path:
    sc = tmp_path / "sc.yaml"
    sc.write_text(Path(YIELD_SC).read_text().replace(
        "spec: ../specs/yield_sign.yaml", f"spec: {Path('specs/yield_sign.yaml').resolve()}"))
    return sc


@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_o_never_replaces_the_commands_own_input(how: str, tmp_path: Path) -> None:
    spec = tmp_path / "s.yaml"
    shutil.copy(STOP, spec)
    before = spec.read_bytes()
    target = {"same": spec, "symlink": tmp_path / "l.yaml",
              "hardlink": tmp_path / "h.yaml"}[how]
    if how == "symlink":
        target.symlink_to("s.yaml")
    elif how == "hardlink":
        os.link(spec, target)
    code, out, err = cli("spec", str(spec), "-o", str(target))
    assert (code, out) == (2, "")
    assert err == (f"Error: cannot write {target}: it is an input of this command; write "
                   "the output to another file\n")
    assert spec.read_bytes() == before


def test_simulate_refuses_o_onto_its_scenario_before_any_trial(tmp_path: Path) -> None:
    sc = _scenario(tmp_path)
    before = sc.read_bytes()
    code, out, err = cli("simulate", str(sc), "--trials", "2", "-o", str(sc))
    assert (code, out) == (2, ""), "refused before the trials ran and printed"
    assert err == (f"Error: cannot write {sc}: it is an input of this command; write the "
                   "output to another file\n")
    assert sc.read_bytes() == before
    spec = Path("specs/yield_sign.yaml").resolve()
    copy = tmp_path / "spec_copy.yaml"
    shutil.copy(spec, copy)
    code, out, err = cli("simulate", str(sc), "--trials", "2", "-o",
                         str(spec.with_name("yield_sign.yaml")))
    assert (code, out) == (2, "")
    assert "it is an input of this command" in err
    assert spec.read_bytes() == copy.read_bytes()


def test_o_onto_another_existing_file_still_replaces_it(tmp_path: Path) -> None:
    out = tmp_path / "old.txt"
    out.write_text("old\n")
    assert cli("spec", STOP, "-o", str(out))[0] == 0
    assert out.read_text() == cli("spec", STOP)[1]


# --- row 10: --timeout values -------------------------------------------------------------
@pytest.mark.parametrize("value", ["inf", "-inf", "1e308", "nan", "NaN", "0", "-1", "1e-400",
                                   "31536001"])
@pytest.mark.parametrize("command", [["synth", STOP], ["batch", "specs"],
                                     ["play", STOP, "--trace", TRACE]])
def test_a_timeout_that_is_no_time_limit_is_one_error_exit_2(command: list[str], value: str,
                                                             tmp_path: Path) -> None:
    code, out, err = cli(*command, "--out" if command[0] == "synth" else "-q",
                         *([str(tmp_path / "o")] if command[0] == "synth" else []),
                         "--timeout", value)
    assert (code, out) == (2, "")
    assert error_lines(err) == [
        f"Error: Invalid value for '--timeout': '{value}' is not a time limit: give seconds "
        "above 0 and at most 31536000 (a year); leave the option out for no limit"], err
    assert "internal error" not in err


def test_a_timeout_that_is_not_a_number_is_refused() -> None:
    code, _, err = cli("synth", STOP, "--timeout", "soon")
    assert code == 2
    assert error_lines(err) == ["Error: Invalid value for '--timeout': 'soon' is not a number "
                                "of seconds"]


# --- row 15: play, verify and table take --timeout ----------------------------------------
@pytest.mark.parametrize("command", [["play", STOP, "--trace", TRACE], ["verify", STOP],
                                     ["table", STOP]])
def test_play_verify_and_table_stop_at_their_time_limit(command: list[str],
                                                        tmp_path: Path) -> None:
    if command[0] == "verify":
        assert cli("synth", STOP, "--out", str(tmp_path / "o"), "-q")[0] == 0
        command = [*command, "--out", str(tmp_path / "o")]
    code, _, err = cli(*command, "--timeout", "1e-6")
    assert code == 124, err
    assert error_lines(err) == ["Error: time limit reached: stopped after 1e-06 s "
                                "(--timeout); files not completed were discarded, finished "
                                "and earlier outputs are intact"]
    assert cli(*command, "--timeout", "600")[0] == 0


# --- row 12: --out names --------------------------------------------------------------------
@pytest.mark.parametrize("command", [["synth", STOP], ["compare", YIELD_SC, "--trials", "2"],
                                     ["explain", STOP], ["verify", STOP]])
def test_an_empty_out_is_refused(command: list[str], tmp_path: Path,
                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # --out '' used to write here
    shutil.copytree(Path(__file__).parents[1] / "incsym" / "examples", tmp_path / "ex")
    os.symlink("ex/specs", tmp_path / "specs")
    os.symlink("ex/scenarios", tmp_path / "scenarios")
    before = sorted(p.name for p in tmp_path.iterdir())
    code, out, err = cli(*command, "--out", "")
    assert (code, out) == (2, "")
    assert error_lines(err) == ["Error: Invalid value for '--out': an empty folder name; give "
                                "a folder (leave --out out for incsym-out)"]
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_o_with_an_empty_name_is_refused() -> None:
    code, out, err = cli("spec", STOP, "-o", "")
    assert (code, out) == (2, "")
    assert error_lines(err) == ["Error: Invalid value for '-o' / '--output': an empty file "
                                "name; give a file"]


@pytest.mark.parametrize("where", ["out", "input", "o"])
def test_a_name_that_is_not_utf8_is_one_error_exit_2(where: str, tmp_path: Path) -> None:
    raw = os.fsencode(str(tmp_path)) + b"/n\xff"
    name = os.fsdecode(raw)
    if where == "out":
        args = ["synth", STOP, "--out", name]
    elif where == "input":
        os.makedirs(raw + b".d")
        shutil.copy(STOP, raw + b".yaml")
        args = ["synth", name + ".yaml", "--out", str(tmp_path / "o")]
    else:
        args = ["spec", STOP, "-o", name]
    code, out, err = cli(*args)
    assert (code, out) == (2, "")
    shown = raw.decode("utf-8", "backslashreplace") + (".yaml" if where == "input" else "")
    assert err == (f"Error: the argument '{shown}' is not valid UTF-8 (byte 0xff); incsym "
                   "writes the names it is given into UTF-8 outputs: rename the file or "
                   "folder\n")
    assert not os.path.exists(raw), "nothing written"


# --- row 16: --seed takes what a scenario's seed: takes ----------------------------------
SWEEP_PARAM = "resolution.sign.sign_present.4=0.3,0.5"


@pytest.mark.parametrize("command", [["compare", YIELD_SC], ["simulate", YIELD_SC],
                                     ["sweep", YIELD_SC, "--param", SWEEP_PARAM]])
def test_seed_above_2_63_is_refused_like_a_scenario_seed(command: list[str],
                                                         tmp_path: Path) -> None:
    args = [*command, "--trials", "2", "-q"]
    if command[0] != "simulate":
        args += ["--out", str(tmp_path / "o")]
    code, _, err = cli(*args, "--seed", str(2**63))
    assert code == 2
    assert error_lines(err) == [f"Error: Invalid value for '--seed': {2**63} is not in the "
                                f"range 0<=x<={2**63 - 1}."]
    sc = tmp_path / "sc.yaml"
    sc.write_text(_scenario(tmp_path).read_text().replace("seed: 2023", f"seed: {2**63}"))
    code, _, err = cli("simulate", str(sc), "--trials", "2")
    assert code == 2 and "seed" in err
    if command[0] == "simulate":  # the largest seed is taken (one run is enough)
        assert cli(*args, "--seed", str(2**63 - 1))[0] == 0


def test_batch_skips_found_names_that_are_not_utf8(tmp_path: Path) -> None:
    """Found in a folder (not given as an argument), such a name reached batch's report as
    "internal error (UnicodeEncodeError)" in the item, exit 3."""
    root = os.fsencode(str(tmp_path / "rb"))
    os.makedirs(root + b"/d\xfe")
    for name in (b"/ok.yaml", b"/x\xff.yaml", b"/d\xfe/y.yaml"):
        shutil.copy(STOP, root + name)
    code, out, err = cli("batch", str(tmp_path / "rb"), "-v", "--junit",
                         str(tmp_path / "j.xml"), "--json", str(tmp_path / "r.json"))
    assert code == 0, err
    assert "2 of 2 testcases as expected (1 of 1 items)" in out
    why = "the name is not valid UTF-8; incsym writes item names into UTF-8 reports: rename it"
    for shown in ("d\\xfe", "x\\xff.yaml"):
        assert f"{tmp_path / 'rb'}/{shown}: {why}" in err + out, err + out
    assert (tmp_path / "j.xml").read_text().count("<testcase") == 2


def test_examples_force_replaces_regular_files_only(tmp_path: Path) -> None:
    """`examples DIR --force` wrote the shipped spec into a FIFO in its place (or waited for a
    reader); now anything but a regular file in the way is refused before a file is copied."""
    (tmp_path / "specs").mkdir()
    fifo = tmp_path / "specs" / "stop_sign.yaml"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a reader is there to take bytes
    try:
        code, out, err = cli("examples", str(tmp_path), "--force")
        got = os.read(reader, 65536)
    finally:
        os.close(reader)
    assert (code, out, got) == (2, "", b"")
    assert err == (f"Error: {fifo}: a FIFO (named pipe) is in the way; nothing was copied "
                   "(remove it, or choose an empty folder)\n")
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["specs", "stop_sign.yaml"]

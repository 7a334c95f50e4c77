"""Issue 8's reproducers: bounds, exit codes, messages, output sets, controller integrity.

Each test is one probe of the issue with its exact expected message. The
subprocess tests run the installed console script path (`python -m incsym`),
where the process ends with `os._exit`.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from helpers import ROOT
from incsym import atomic
from incsym.cli import EXIT_CODES, main
from incsym.errors import ControllerFault, OutputError
from incsym.model import load_spec
from incsym.synth.controller import Controller, seal, synthesize
from incsym.translate import translate

STOP = "specs/stop_sign.yaml"
WORK = "specs/work_zone.yaml"
CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"


def run(*args: str, cwd: Path | None = None, env: dict[str, str] | None = None,
        timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "incsym", *args], cwd=cwd or ROOT,
                          capture_output=True, text=True, timeout=timeout, check=False,
                          env={**os.environ, **(env or {})})


def cli(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args))
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


def one_error(stderr: str) -> str:
    """The single `Error:` line, which must be the last line and the only one."""
    lines = stderr.rstrip("\n").split("\n")
    assert [ln for ln in lines if ln.startswith("Error:")] == [lines[-1]], stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    return lines[-1]


# --- bounds ---------------------------------------------------------------------------
def test_dev_zero_is_refused_at_once() -> None:
    t0 = time.perf_counter()
    for fmt in ("yaml", "gr1c", "slugsin", "structuredslugs"):
        code, out, err = cli("spec", "/dev/zero", "--from", fmt)
        assert (code, out) == (2, "")
        assert err == ("Error: /dev/zero: is a character device, not a regular file; incsym "
                       "reads its inputs from regular files only\n")
    assert time.perf_counter() - t0 < 10


def _must_not_run(monkeypatch: pytest.MonkeyPatch, module: object, name: str) -> None:
    """Make `module.name` fail the test if it is called (work that must not start)."""
    def refuse(*_: object, **__: object) -> None:
        raise AssertionError(f"{name} ran")

    monkeypatch.setattr(module, name, refuse)


def test_a_huge_rules_file_is_refused_before_parsing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import incsym.model.loader

    text = Path(STOP).read_text()
    rule = '    - {name: r%d, formula: "X(sign_red@1..5) -> X(slow_down)"}\n'
    big = tmp_path / "big.yaml"
    with big.open("w") as fh:
        fh.write(text)
        fh.write("  # padding\n" * 10)
        for i in range(160_000):
            fh.write(rule % i)
    assert big.stat().st_size > 8 * 1024 * 1024
    _must_not_run(monkeypatch, incsym.model.loader, "load_located_text")
    code, _, err = cli("synth", str(big), "--out", str(tmp_path / "o"))
    assert code == 2 and err.startswith(f"Error: {big}: larger than the input limit of 8 MiB")


def test_the_input_limit_can_be_lowered_and_raised(tmp_path: Path) -> None:
    code, _, err = cli("--max-input-size", "1k", "spec", STOP)
    assert code == 2
    assert err.startswith(f"Error: {STOP}: larger than the input limit of 1 KiB; ")
    assert cli("--max-input-size", "1M", "spec", STOP)[0] == 0
    r = CliRunner().invoke(main, ["spec", STOP], env={"INCSYM_MAX_INPUT_SIZE": "100"})
    assert r.exit_code == 2 and "larger than the input limit of 100 bytes" in r.stderr
    code, _, err = cli("--max-input-size", "lots", "spec", STOP)
    assert code == 2 and '"lots" is not a size' in err


def _many_actions(tmp_path: Path, n: int, exclusive: str = "exactly_one") -> Path:
    doc = yaml.safe_load(Path(STOP).read_text())
    doc["actions"]["names"] += [f"a{i}" for i in range(n - len(doc["actions"]["names"]))]
    doc["actions"]["exclusive"] = exclusive
    p = tmp_path / "many.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def test_a_thousand_actions_exceed_the_state_budget_with_the_contributors(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import incsym.model.loader

    p = _many_actions(tmp_path, 1000)
    lines = p.read_text().splitlines()
    actions = lines.index("actions:") + 2  # the mapping starts on the line after its key
    straight = next(i for i, ln in enumerate(lines, 1) if ln.startswith("  straight:"))
    tree = next(i for i, ln in enumerate(lines, 1) if ln.startswith("- name: sign"))
    _must_not_run(monkeypatch, incsym.model.loader, "read_rules")  # refused before the rules
    code, out, err = cli("synth", str(p), "--out", str(tmp_path / "o"))
    assert (code, out) == (2, "")
    assert err == (
        f"Error: {p}:{actions}: actions: the game needs 1006 state bits, more than the budget "
        f"of 256; biggest contributors: actions 1000 (1000 actions, line {actions}); tree "
        f'"sign" 3 (1 slot x 3 bits for 4 symbols, line {tree}); layout 3 for tree "sign" (1 '
        f"slot x 3 bits for the 6 cells within the horizon 5, line {straight}); simplify the "
        "spec or raise the budget with `incsym --max-state-bits N ...` (or "
        "INCSYM_MAX_STATE_BITS)\n")
    monkeypatch.undo()
    q = _many_actions(tmp_path, 1000, "none")
    assert cli("--max-state-bits", "2000", "spec", str(q))[0] == 0
    assert not (tmp_path / "o").exists()


def test_state_bits_at_load_equal_the_translation() -> None:
    from incsym.model.loader import state_bits

    for p in sorted(Path("specs").rglob("*.yaml")):
        if "traces" in p.parts:
            continue
        sp = load_spec(p)
        for variant in ("incremental", "baseline"):
            assert state_bits(sp) == translate(sp, variant).bits(), p  # type: ignore[arg-type]


def test_timeout_stops_with_124_and_one_line(tmp_path: Path) -> None:
    # in processes of their own, as users run them: inside pytest, a SIGALRM that lands
    # in a gc or weakref callback is reported by pytest as an unraisable exception even
    # though the repeated alarm then stops the command
    p = run("analyze", "specs/traffic_signs.yaml", "--timeout", "0.2")
    assert p.returncode == 124, p.stderr
    assert p.stderr == ("Error: time limit reached: stopped after 0.2 s (--timeout); files "
                        "not completed were discarded, finished and earlier outputs are "
                        "intact\n")
    # far more work than a second (no cache: both controllers are synthesized first)
    p = run("compare", "--trials", "1000000", "--no-cache", "--jobs", "1",
            "--out", str(tmp_path / "o"), "--timeout", "1")
    assert p.returncode == 124, p.stderr
    assert one_error(p.stderr) == ("Error: time limit reached: stopped after 1 s (--timeout); "
                                   "files not completed were discarded, finished and earlier "
                                   "outputs are intact")
    assert not (tmp_path / "o").exists()


def test_timeout_ends_a_run_stuck_in_c_code(tmp_path: Path) -> None:
    # SIGALRM blocked and a sleep: what a CUDD call that never returns looks like to Python
    code = ("import signal, sys, time\n"
            "import incsym.assess as r\n"
            "def stuck(*a, **k):\n"
            "    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})\n"
            "    time.sleep(120)\n"
            "r.assess = stuck\n"
            "import incsym.cli\n"
            "incsym.cli.entry()\n")
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code, "synth", STOP, "--out", str(tmp_path),
                        "--timeout", "1"], cwd=ROOT, capture_output=True, text=True,
                       timeout=60, check=False)
    assert time.perf_counter() - t0 < 20
    assert p.returncode == 124
    assert p.stderr == ("Error: time limit reached: stopped after 1 s (--timeout); files not "
                        "completed were discarded, finished and earlier outputs are "
                        "intact\n")


# --- exit codes -----------------------------------------------------------------------
def test_help_and_the_reference_list_every_exit_code() -> None:
    code, out, _ = cli("--help")
    assert code == 0 and "Exit codes:" in out
    readme = (ROOT / "docs" / "cli.md").read_text()
    for c, _what in EXIT_CODES:
        assert f"\n  {c} " in out.replace(f"  {c}    ", f"  {c} ").replace(
            f"  {c}  ", f"  {c} "), c
        assert f"\n| {c} | " in readme, c


def test_an_internal_error_is_one_line_exit_3(monkeypatch: pytest.MonkeyPatch) -> None:
    import incsym.translate

    def broken(*_a: object, **_k: object) -> None:
        raise RuntimeError("something\nunexpected")

    monkeypatch.setattr(incsym.translate, "translate", broken)
    code, out, err = cli("spec", STOP)
    assert (code, out) == (3, "")
    assert err == ("Error: internal error (RuntimeError: something); this is a bug in incsym "
                   "0.1.0: please report it with the command line and its input files "
                   "(INCSYM_DEBUG=1 shows the traceback)\n")
    monkeypatch.setenv("INCSYM_DEBUG", "1")
    code, _, err = cli("spec", STOP)
    assert code == 3 and err.startswith("Traceback (most recent call last):")
    assert err.rstrip("\n").split("\n")[-1].startswith("Error: internal error (RuntimeError")


def test_ctrl_c_is_130(monkeypatch: pytest.MonkeyPatch) -> None:
    import incsym.translate

    def interrupted(*_a: object, **_k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(incsym.translate, "translate", interrupted)
    code, _, err = cli("spec", STOP)
    assert code == 130
    assert err == ("Error: interrupted; nothing half-written was kept, finished and earlier "
                   "outputs are intact\n")


def _group(pgid: int) -> list[int]:
    """The live processes of process group `pgid` (zombies aside), from /proc."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            state, _ppid, group = stat.rsplit(")", 1)[1].split()[:3]
            if int(group) == pgid and state != "Z":
                pids.append(int(entry.name))
    return pids


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize(("sig", "code", "word", "timeout"), [
    (signal.SIGINT, 130, "interrupted", []),
    (signal.SIGTERM, 143, "terminated", ["--timeout", "300"])])
def test_signals_keep_the_previous_results(tmp_path: Path, sig: int, code: int, word: str,
                                           timeout: list[str]) -> None:
    # signalled while its two trial workers run (seen in /proc, not guessed by a sleep):
    # the exit code, one line, at once, no process of the run left, the old set intact
    out = tmp_path / "o"
    assert run("compare", "--trials", "3", "--out", str(out), "-q").returncode == 0
    before = (out / "results.json").read_bytes()
    p = subprocess.Popen([sys.executable, "-m", "incsym", "compare", "--trials", "100000",
                          "--jobs", "2", "--out", str(out), "-q", *timeout], cwd=ROOT,
                         text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         start_new_session=True)
    try:
        busy = 3 + len(timeout) // 2  # this run, its 2 workers, and the --timeout supervisor
        deadline = time.monotonic() + 120
        while len(_group(p.pid)) < busy:
            assert p.poll() is None and time.monotonic() < deadline, "no trial workers seen"
            time.sleep(0.02)
        t0 = time.monotonic()
        p.send_signal(sig)
        _, stderr = p.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
    assert p.returncode == code, stderr
    assert one_error(stderr).startswith(f"Error: {word}")
    assert took < 5, took
    assert _group(p.pid) == []
    assert (out / "results.json").read_bytes() == before
    assert sorted(x.name for x in (out / ".incsym" / "compare").iterdir() if
                  x.name.startswith("run-")) == [os.readlink(out / ".incsym/compare/current")]


@pytest.mark.parametrize(("raised", "code", "line"), [
    ("KeyboardInterrupt", 130, "Error: interrupted; nothing half-written was kept, finished "
     "and earlier outputs are intact"),
    ("incsym.cli.Terminated", 143, "Error: terminated (SIGTERM); nothing half-written was "
     "kept, finished and earlier outputs are intact")])
def test_a_stop_swallowed_in_a_finalizer_still_stops(raised: str, code: int, line: str) -> None:
    # a signal handler that runs in a finalizer raises there; Python prints "Exception
    # ignored" and drops it, and the run went on (a signalled compare exited 0)
    prog = ("import time\n"
            "import incsym.cli, incsym.translate\n"
            "class Finalized:\n"
            "    def __del__(self):\n"
            f"        raise {raised}\n"
            "def translate(*a, **k):\n"
            "    Finalized()\n"
            "    time.sleep(30)\n"
            "    raise AssertionError('the stop was lost')\n"
            "incsym.translate.translate = translate\n"
            "incsym.cli.entry()\n")
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-c", prog, "spec", STOP], cwd=ROOT, text=True,
                       capture_output=True, timeout=60, check=False)
    assert time.monotonic() - t0 < 20
    assert (p.returncode, p.stderr) == (code, line + "\n")


@pytest.mark.parametrize(("raised", "code"), [("KeyboardInterrupt", 130),
                                              ("incsym.cli.Terminated", 143)])
def test_a_stop_sent_again_while_the_hook_still_runs_still_stops(raised: str, code: int
                                                                 ) -> None:
    """The swallowed stop was sent again once, 10 ms later; under load the main thread was
    still in the unraisable hook then, where the handler's exception was dropped too
    (about 1 run in 18, then exit 3 after the sleep). Here the hook is made slow on
    purpose: the stop must be sent until it is raised outside the hook."""
    prog = ("import sys, time\n"
            "import incsym.cli, incsym.translate\n"
            "m = sys.modules['incsym.cli.main']\n"
            "real = m._on_unraisable\n"
            "def slow(info):\n"
            "    real(info)\n"
            "    end = time.monotonic() + 0.3\n"
            "    while time.monotonic() < end:\n"
            "        pass\n"
            "m._on_unraisable = slow\n"
            "class Finalized:\n"
            "    def __del__(self):\n"
            f"        raise {raised}\n"
            "def translate(*a, **k):\n"
            "    Finalized()\n"
            "    time.sleep(30)\n"
            "    raise AssertionError('the stop was lost')\n"
            "incsym.translate.translate = translate\n"
            "incsym.cli.entry()\n")
    p = subprocess.run([sys.executable, "-c", prog, "spec", STOP], cwd=ROOT, text=True,
                       capture_output=True, timeout=60, check=False)
    assert p.returncode == code, p.stderr
    assert len(p.stderr.splitlines()) == 1, p.stderr


def test_a_stop_while_publishing_leaves_a_complete_set(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    # a signal just after `current` moved to the new run folder: the caller used to
    # discard that folder, and every link of the output folder dangled
    class Stop(Exception):
        pass

    def stop(_sig: int, _frame: object) -> None:
        raise Stop

    out = tmp_path / "o"
    first = atomic.OutputSet(out, "compare")
    first.write_text("results.json", "old")
    first.publish()
    second = atomic.OutputSet(out, "compare")
    second.write_text("results.json", "new")
    real = atomic._fsync

    def fsync(path: Path) -> None:
        real(path)
        if path == second.base:  # right after the swap of `current`
            os.kill(os.getpid(), signal.SIGALRM)

    monkeypatch.setattr(atomic, "_fsync", fsync)
    old = signal.signal(signal.SIGALRM, stop)
    try:
        with pytest.raises(Stop), second:
            second.publish()
    finally:
        signal.signal(signal.SIGALRM, old)
    assert (out / "results.json").read_text() == "new"


def test_a_closed_pipe_ends_quietly() -> None:
    p = subprocess.Popen([sys.executable, "-m", "incsym", "spec", "specs/traffic_signs.yaml"],
                         cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.readline()
    p.stdout.close()
    err = p.stderr.read()
    p.stderr.close()
    p.wait(timeout=60)
    assert p.returncode in (0, 141) and err == b""


def test_no_teardown_message_follows_an_error(tmp_path: Path) -> None:
    # a BDD file with a matching hash but a bad node: refused after the game is built,
    # while its BDD managers are alive (dd.cudd used to print "Still N nodes referenced")
    out = tmp_path / "o"
    assert run("synth", STOP, "--out", str(out)).returncode == 0
    header = out / "stop_sign.incremental.controller.json"
    bdd = out / "stop_sign.incremental.controller.bdd.json"
    text = bdd.resolve().read_text().replace('"nodes":[', '"nodes":[[0,0,99],', 1)
    bdd.resolve().write_text(text)
    h = json.loads(header.resolve().read_text())
    h["bdd_sha256"] = hashlib.sha256(text.encode()).hexdigest()
    header.resolve().write_text(json.dumps(seal(h)))
    p = run("verify", STOP, "--out", str(out))
    assert p.returncode == 2
    assert one_error(p.stderr) == (
        f"Error: {bdd}: not a strategy BDD of this spec: node 0 refers to a variable or node "
        f"that does not exist before it; run `incsym synth {STOP} --out {out}` again")
    assert p.stderr.count("\n") == 1


# --- messages -------------------------------------------------------------------------
def test_a_dangling_link_as_out(tmp_path: Path) -> None:
    link = tmp_path / "gone"
    link.symlink_to(tmp_path / "nowhere")
    code, out, err = cli("synth", STOP, "--out", str(link))
    assert (code, out) == (2, "")
    assert err == (f"Error: output folder {link}: a symbolic link to {tmp_path / 'nowhere'}, "
                   "which does not exist; remove the link or give another folder\n")


def test_an_unwritable_out_fails_before_the_first_trial(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import incsym.sim.compare

    def no_trials(*_: object, **__: object) -> None:
        raise AssertionError("trials were drawn before the output folder was checked")

    monkeypatch.setattr(incsym.sim.compare, "draw_worlds", no_trials)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, out, err = cli("compare", "--trials", "1000000", "--out", str(blocker / "o"))
    assert (code, out) == (2, "")
    assert err == (f"Error: output folder {blocker / 'o'}: cannot create it: {blocker} is not "
                   "a folder\n")


def test_unrealizable_into_an_unwritable_out_is_refused_before_solving(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, out, err = cli("synth", CONTRA, "--out", str(blocker / "o"))
    assert (code, out) == (2, "")
    assert err == (f"Error: output folder {blocker / 'o'}: cannot create it: {blocker} is not "
                   "a folder\n")


def test_a_write_error_names_the_target_not_the_temporary_file(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "tree.svg"
    target.mkdir()
    with pytest.raises(OutputError, match=rf"^cannot write {re.escape(str(target))}: it is a "
                       "folder$"):
        atomic.atomic_write_text(target, "x")

    def disk_full(src: str, _dst: str) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", src)

    monkeypatch.setattr(atomic.os, "replace", disk_full)
    dot = tmp_path / "tree.dot"
    code, _, err = cli("tree", STOP, "-o", str(dot))
    assert (code, err) == (2, f"Error: cannot write {dot}: No space left on device\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tree.svg"], "no temporary file left"


def test_synth_prints_each_failure_once_at_the_end(tmp_path: Path) -> None:
    code, out, err = cli("synth", STOP, CONTRA, WORK, "--out", str(tmp_path / "o"))
    assert code == 1
    assert err == (f"Error: {CONTRA}: unrealizable (incremental): no controller meets the "
                   "guarantees against every admissible environment\n")
    assert "spec        work_zone" in out


# --- working folder and concurrency ---------------------------------------------------
def test_nothing_is_written_into_the_working_folder(tmp_path: Path) -> None:
    work = tmp_path / "work"
    work.mkdir()
    (work / "__shelve__").mkdir()  # what a killed dd dump left behind
    out = tmp_path / "o"
    for args in (["synth", str(ROOT / STOP), "--out", str(out)],
                 ["verify", str(ROOT / STOP), "--out", str(out)],
                 ["play", str(ROOT / STOP), "--trace",
                  str(ROOT / "specs/traces/stop_sign_approach.yaml"),
                  "--controller", str(out / "stop_sign.incremental.controller.json")]):
        p = run(*args, cwd=work)
        assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in work.iterdir()) == ["__shelve__"]
    assert list((work / "__shelve__").iterdir()) == []


def test_outputs_of_synth_and_compare_share_one_out(tmp_path: Path) -> None:
    out = tmp_path / "incsym-out"
    (out).mkdir()
    (out / "notes.txt").write_text("mine")
    assert cli("synth", STOP, "--out", str(out))[0] == 0
    assert cli("compare", "--trials", "3", "--out", str(out), "-q")[0] == 0
    assert cli("compare", "scenarios/yield_sign.yaml", "--trials", "3", "--out", str(out),
               "-q")[0] == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".incsym", "notes.txt", "results.json",
                     "stop_sign.incremental.controller.bdd.json",
                     "stop_sign.incremental.controller.json", "trials.csv", "yield_sign.png",
                     "yield_sign.svg"], "the traffic light figures of the first compare go"
    assert (out / "notes.txt").read_text() == "mine"
    assert cli("verify", STOP, "--out", str(out))[0] == 0


# --- output sets ----------------------------------------------------------------------
def test_an_unpublished_set_leaves_the_previous_one(tmp_path: Path) -> None:
    with atomic.OutputSet(tmp_path, "demo") as s:
        s.write_text("a.txt", "1")
        s.write_text("b.txt", "1")
        s.publish()
    with pytest.raises(RuntimeError), atomic.OutputSet(tmp_path, "demo") as s:
        s.write_text("a.txt", "2")
        raise RuntimeError("crash before publishing")
    assert (tmp_path / "a.txt").read_text() == (tmp_path / "b.txt").read_text() == "1"
    runs = [p for p in (tmp_path / ".incsym" / "demo").iterdir() if p.name.startswith("run-")]
    assert len(runs) == 1


def test_a_killed_publisher_leaves_nothing_that_breaks_the_next(tmp_path: Path) -> None:
    with atomic.OutputSet(tmp_path, "demo") as s:
        s.write_text("a.txt", "1")
        s.publish()
    base = tmp_path / ".incsym" / "demo"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = base / f"run-{atomic._host()}-{dead.pid}-abcdefgh"
    stale.mkdir()
    (stale / "a.txt").write_text("half")
    (tmp_path / ".a.txt.link-1-2").symlink_to("nowhere")
    with atomic.OutputSet(tmp_path, "demo") as s:
        s.write_text("a.txt", "2")
        s.write_text("c.txt", "2")
        s.publish()
    assert (tmp_path / "a.txt").read_text() == "2"
    assert not stale.exists()
    with atomic.OutputSet(tmp_path, "demo") as s:
        s.write_text("a.txt", "3")
        s.publish()
    assert not (tmp_path / "c.txt").exists() and not (tmp_path / "c.txt").is_symlink()
    assert len([p for p in base.iterdir() if p.name.startswith("run-")]) == 2


def test_a_set_never_removes_files_it_did_not_make(tmp_path: Path) -> None:
    (tmp_path / "b.txt").write_text("user")
    with atomic.OutputSet(tmp_path, "one") as s:
        s.write_text("a.txt", "1")
        s.publish()
    with atomic.OutputSet(tmp_path, "two") as s:
        s.write_text("x.txt", "1")
        s.publish()
    with atomic.OutputSet(tmp_path, "one") as s:
        s.write_text("c.txt", "2")
        s.publish()
    assert (tmp_path / "b.txt").read_text() == "user"
    assert (tmp_path / "x.txt").read_text() == "1"
    assert not (tmp_path / "a.txt").exists() and (tmp_path / "c.txt").read_text() == "2"


# --- controller integrity -------------------------------------------------------------
def _saved(tmp_path: Path, spec: str, name: str) -> tuple[Path, Path]:
    out = tmp_path / name
    assert cli("synth", spec, "--out", str(out))[0] == 0
    stem = Path(spec).stem
    return (out / f"{stem}.incremental.controller.json",
            out / f"{stem}.incremental.controller.bdd.json")


def _edited_stop_sign(tmp_path: Path) -> Path:
    """The stop sign with one rule changed: same variables, different game."""
    p = tmp_path / "edited" / "stop_sign.yaml"
    p.parent.mkdir()
    p.write_text(Path(STOP).read_text().replace('formula: "X(stop_sign@0) & !stop_sign@0 -> '
                                                'X(stop)"', 'formula: "true"'))
    return p


def test_a_bdd_from_another_spec_is_refused_in_verify_and_play(tmp_path: Path) -> None:
    header, bdd = _saved(tmp_path, STOP, "a")
    _, other = _saved(tmp_path, str(_edited_stop_sign(tmp_path)), "b")
    bdd.resolve().write_bytes(other.read_bytes())
    msg = (f"Error: {bdd}: does not match its header {header} (the SHA-256 differs: the two "
           "files come from different runs or one was edited); run `incsym synth "
           f"{STOP} --out {header.parent}` again\n")
    code, _, err = cli("verify", STOP, "--controller", str(header))
    assert (code, err) == (2, msg)
    code, _, err = cli("play", STOP, "--trace", "specs/traces/stop_sign_approach.yaml",
                       "--controller", str(header))
    assert (code, err) == (2, msg)


def test_a_bdd_file_naming_another_specs_bdd_is_refused(tmp_path: Path) -> None:
    header, _ = _saved(tmp_path, STOP, "a")
    _, work_bdd = _saved(tmp_path, WORK, "b")
    real = header.resolve()
    shutil.copy(work_bdd, real.parent / "work.bdd.json")
    h = json.loads(real.read_text())
    h["bdd_file"] = "work.bdd.json"
    h["bdd_sha256"] = hashlib.sha256(work_bdd.read_bytes()).hexdigest()
    real.write_text(json.dumps(seal(h)))
    code, _, err = cli("verify", STOP, "--controller", str(header))
    assert code == 2
    assert err.startswith(f"Error: {header.parent / 'work.bdd.json'}: not a strategy BDD of this "
                          "spec: it uses the variable ")
    h["bdd_file"] = "../b/stop.bdd.json"
    real.write_text(json.dumps(seal(h)))
    code, _, err = cli("verify", STOP, "--controller", str(header))
    assert (code, err) == (2, f"Error: {header}: damaged controller header (bdd_file must name "
                              f"a file beside the header); run `incsym synth {STOP} --out "
                              f"{header.parent}` again\n")


def test_a_controller_that_breaks_the_spec_is_blamed_not_the_trace(tmp_path: Path) -> None:
    gr1 = translate(load_spec(STOP))
    good = synthesize(gr1).controller
    assert good is not None
    trace = "specs/traces/stop_sign_approach.yaml"
    # its initial relation negated: it answers, but against the initial guarantees
    neg = Controller(good.game, good.impl, ~good.init)
    neg.save(tmp_path / "neg.controller.json")
    code, _, err = cli("play", STOP, "--trace", trace, "--controller",
                       str(tmp_path / "neg.controller.json"))
    assert code == 1
    assert err == (f"Error: step 0: the controller {tmp_path / 'neg.controller.json'} answers "
                   "{sign=none, do=-}, which breaks the guarantee actions exactly_one: "
                   "exclusivity of actions (specs/stop_sign.yaml:25); rule start_moving: move "
                   "(specs/stop_sign.yaml:33): the controller is at fault, not the trace "
                   "(`incsym verify` checks a saved controller)\n")
    # no initial answer at all
    mute = Controller(good.game, good.impl, good.game.aut.false)
    mute.save(tmp_path / "mute.controller.json")
    code, _, err = cli("play", STOP, "--trace", trace, "--controller",
                       str(tmp_path / "mute.controller.json"))
    assert code == 1
    assert err == (f"Error: step 0: the controller {tmp_path / 'mute.controller.json'} has no "
                   "answer to the admissible initial perception {sign=none}: the controller is "
                   "at fault, not the perception (a controller of a realizable spec answers "
                   "every admissible initial perception)\n")
    assert cli("verify", STOP, "--controller", str(tmp_path / "neg.controller.json"))[0] == 1
    # answers with any exclusive choice of actions: no rule respected
    wrong = Controller(good.game, good.game.aut.action["env"] & _sys_moves(good), good.init)
    wrong.save(tmp_path / "wrong.controller.json")
    code, _, err = cli("play", STOP, "--trace", "specs/traces/stop_sign_approach.yaml",
                       "--controller", str(tmp_path / "wrong.controller.json"))
    assert code == 1, err
    assert err.startswith(f"Error: step 1: the controller {tmp_path / 'wrong.controller.json'} "
                          "answers {sign=none, do=")
    assert "which breaks the guarantee" in err and "the controller is at fault, not the " \
        "trace (`incsym verify` checks a saved controller)" in err
    from incsym.play.trace import load_trace, run_trace

    with pytest.raises(ControllerFault):
        run_trace(wrong, load_trace(Path("specs/traces/stop_sign_approach.yaml"), gr1))


def _sys_moves(ctrl: Controller) -> object:
    """Every next action that keeps exclusivity, and any goal counter: no rule respected."""
    aut = ctrl.game.aut
    keep = aut.true
    for t, u in ctrl.game.conjuncts:
        if t.part == "sys_safety" and t.origin.kind in ("actions", "domain"):
            keep &= u
    return keep


def test_a_controller_of_format_1_asks_for_synth_again(tmp_path: Path) -> None:
    header, _ = _saved(tmp_path, STOP, "a")
    real = header.resolve()
    h = json.loads(real.read_text())
    h["format"] = "incsym-controller/1"
    real.write_text(json.dumps(h))
    code, _, err = cli("verify", STOP, "--controller", str(header))
    assert (code, err) == (2, f"Error: {header}: made by an older incsym (format "
                              "incsym-controller/1, which does not hash its BDD); run "
                              f"`incsym synth {STOP} --out {header.parent}` again\n")


def test_saved_controllers_round_trip_exactly() -> None:
    from incsym.synth import bddio

    for spec in (STOP, WORK, "specs/traffic_light.yaml"):
        for variant in ("incremental", "baseline"):
            gr1 = translate(load_spec(spec), variant)  # type: ignore[arg-type]
            ctrl = synthesize(gr1).controller
            assert ctrl is not None
            table = bddio.dump({"impl": ctrl.impl, "init": ctrl.init})
            back = bddio.load(json.loads(json.dumps(table)), ctrl.game.aut.bdd)
            assert back["impl"] == ctrl.impl and back["init"] == ctrl.init


def test_a_gr1c_file_over_the_state_budget_names_its_widest_variables(tmp_path: Path) -> None:
    p = tmp_path / "wide.spc"
    p.write_text("ENV: a b;\nSYS: c x [0,1000];\nSYSGOAL: []<> c;\n")
    code, out, err = cli("--max-state-bits", "8", "synth", str(p), "--out", str(tmp_path / "o"))
    assert (code, out) == (2, "")
    assert err == (f"Error: {p}: the game needs 13 state bits, more than the budget of 8, over "
                   "4 variables (widest: x 10, a 1, b 1); raise the budget with `incsym "
                   "--max-state-bits N ...` (or INCSYM_MAX_STATE_BITS)\n")
    assert cli("--max-state-bits", "13", "spec", str(p))[0] == 0


def test_the_time_limit_fires_again_after_a_swallowed_alarm() -> None:
    from incsym.errors import TimeLimitReached
    from incsym.limits import time_limit

    fired = 0
    with pytest.raises(TimeLimitReached), time_limit(0.05):
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            try:
                while time.monotonic() < deadline:
                    pass
            except TimeLimitReached:  # as Python does in a weakref or gc callback
                fired += 1
                if fired > 1:
                    raise
    assert fired == 2
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


# --- issue 23: the whole header is bound (rows 13 and 16) -----------------------------
def _controller_header(tmp_path: Path) -> tuple[Path, dict[str, object]]:
    ctrl = synthesize(translate(load_spec(STOP))).controller
    assert ctrl is not None
    path = tmp_path / "c" / "stop_sign.incremental.controller.json"
    ctrl.save(path)
    return path, json.loads(path.resolve().read_text())


def _edited(value: object) -> object:
    """`value` changed but of the same JSON kind."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int | float):
        return value + 1
    if isinstance(value, str):
        return value + "x"
    if isinstance(value, list):
        return [*value, value[-1] if value else 0]
    assert isinstance(value, dict)
    k = next(iter(value))
    return {**value, k: _edited(value[k])}


def test_every_header_field_is_bound_by_the_seal(tmp_path: Path) -> None:
    """Row 16: `variables`, `settings`, `spec_sha256` and `variant` could be edited and the
    file was still accepted; every field now is inside the header's hash."""
    path, header = _controller_header(tmp_path)
    gr1 = translate(load_spec(STOP))
    assert Controller.load(path, gr1).size() > 0
    fields = [k for k in header if k != "header_sha256"]
    assert {"variables", "settings", "spec_sha256", "variant", "goal_range"} <= set(fields)
    from incsym.errors import ControllerFileError

    for key in fields:
        path.resolve().write_text(json.dumps({**header, key: _edited(header[key])}))
        with pytest.raises(ControllerFileError) as caught:
            Controller.load(path, gr1)
        msg = str(caught.value)
        if key != "format":
            assert msg == (f"{path}: damaged controller header (its fields do not match its "
                           "header_sha256: edited or damaged); run `incsym synth` again"), key


def test_an_edited_goal_range_is_the_refusal_of_a_damaged_controller(tmp_path: Path) -> None:
    """Row 13: "internal error (ValueError: attempted to redeclare _goal)", exit 3."""
    path, header = _controller_header(tmp_path)
    for goals in ([0, 5], [3, 1], ["a", 0], [0, 2**40]):
        edited = {**header, "goal_range": goals}
        for text in (json.dumps(edited), json.dumps(seal(edited))):
            path.resolve().write_text(text)
            code, out, err = cli("verify", STOP, "--controller", str(path))
            assert (code, out) == (2, ""), err
            assert one_error(err).startswith(f"Error: {path}: damaged controller header ("), err
    path.resolve().write_text(json.dumps(seal({**header, "goal_range": [0, 5]})))
    assert cli("verify", STOP, "--controller", str(path))[2] == (
        f"Error: {path}: damaged controller header (goal_range is not this spec's 0..0); run "
        f"`incsym synth {STOP} --out {path.parent}` again\n")


def test_a_resealed_header_of_other_variables_is_another_specs(tmp_path: Path) -> None:
    path, header = _controller_header(tmp_path)
    variables = dict(header["variables"])  # type: ignore[call-overload]
    variables["move"] = {**variables["move"], "owner": "env"}
    path.resolve().write_text(json.dumps(seal({**header, "variables": variables})))
    assert cli("verify", STOP, "--controller", str(path))[2].startswith(
        f"Error: {path}: was synthesized for a different spec or variant (stop_sign, "
        "incremental)")


def test_a_controller_of_format_2_asks_for_synth_again(tmp_path: Path) -> None:
    path, header = _controller_header(tmp_path)
    old = {k: v for k, v in header.items() if k != "header_sha256"}
    path.resolve().write_text(json.dumps({**old, "format": "incsym-controller/2"}))
    assert cli("verify", STOP, "--controller", str(path))[2] == (
        f"Error: {path}: made by an older incsym (format incsym-controller/2, whose header "
        f"fields are not bound by a hash); run `incsym synth {STOP} --out {path.parent}` "
        "again\n")

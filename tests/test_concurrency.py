"""Concurrent runs from one working folder, into the default `incsym-out`, never interfere.

Each round starts 8 `synth`, 8 `verify` and 2 `compare` processes at once
(ten rounds; INCSYM_CONCURRENCY_ROUNDS changes that), then checks every
process's exit code and output, that the folder holds only `incsym-out`, that
`incsym-out` holds only the published files of the sets, and that the compare
set is consistent (trials.csv and the figures belong to the results.json).
"""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import ROOT

ROUNDS = int(os.environ.get("INCSYM_CONCURRENCY_ROUNDS", "10"))
SPECS = ["stop_sign", "work_zone", "yield_sign", "traffic_light"]


def _start(args: list[str], cwd: Path) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "incsym", *args], cwd=cwd, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _spec(name: str) -> str:
    return str(ROOT / "specs" / f"{name}.yaml")


def _check_compare_set(out: Path, seeds: set[int]) -> None:
    data = json.loads((out / "results.json").read_text())
    assert data["seed"] in seeds
    rows = list(csv.DictReader(io.StringIO((out / "trials.csv").read_text())))
    for ev in data["events"]:
        for system, d in ev["systems"].items():
            mine = [r for r in rows if r["event"] == ev["name"] and r["system"] == system]
            assert [float(r["s"]) for r in mine] == d["s"], "trials.csv from another run"
        for ext in ("png", "svg"):
            assert (out / f"{ev['name']}.{ext}").stat().st_size > 0


@pytest.mark.slow
def test_eight_synth_eight_verify_two_compare_at_once(tmp_path: Path) -> None:
    work = tmp_path / "work"
    work.mkdir()
    out = work / "incsym-out"
    for name in SPECS:
        p = subprocess.run([sys.executable, "-m", "incsym", "synth", _spec(name)], cwd=work,
                           capture_output=True, text=True, timeout=600, check=False)
        assert p.returncode == 0, p.stderr
    controllers = {f"{n}.incremental.controller.json" for n in SPECS} | \
        {f"{n}.incremental.controller.bdd.json" for n in SPECS}
    figures = {f"{e}.{x}" for e in ("traffic_light", "yield_sign") for x in ("png", "svg")}
    for rnd in range(ROUNDS):
        seeds = {100 * rnd + 1, 100 * rnd + 2}
        jobs = [("synth", n, _start(["synth", _spec(n)], work)) for n in SPECS * 2]
        jobs += [("verify", n, _start(["verify", _spec(n)], work)) for n in SPECS * 2]
        jobs += [("compare", str(s), _start(["compare", "--trials", "5", "--seed", str(s)],
                                            work)) for s in sorted(seeds)]
        for kind, what, proc in jobs:
            stdout, stderr = proc.communicate(timeout=900)
            assert proc.returncode == 0, (rnd, kind, what, stderr)
            assert stderr == "", (rnd, kind, what, stderr)
            if kind == "synth":
                assert f"saved       incsym-out/{what}.incremental.controller.json\n" in stdout
            elif kind == "verify":
                assert stdout.endswith(f"verified        incsym-out/{what}.incremental."
                                       f"controller.json satisfies {_spec(what)} "
                                       "(incremental)\n"), stdout
            else:
                assert "wrote incsym-out/results.json, incsym-out/trials.csv" in stdout
        assert sorted(p.name for p in work.iterdir()) == ["incsym-out"]
        top = {p.name for p in out.iterdir()}
        assert top == {".incsym", "results.json", "trials.csv"} | controllers | figures, rnd
        _check_compare_set(out, seeds)
        for base in (out / ".incsym").iterdir():
            if base.is_dir():
                runs = [p for p in base.iterdir() if p.name.startswith("run-")]
                assert 1 <= len(runs) <= 2, (rnd, base.name, runs)
    for name in SPECS:
        p = subprocess.run([sys.executable, "-m", "incsym", "verify", _spec(name)], cwd=work,
                           capture_output=True, text=True, timeout=600, check=False)
        assert p.returncode == 0, p.stderr


@pytest.mark.slow
def test_runs_killed_at_random_moments_leave_a_complete_set(tmp_path: Path) -> None:
    import random
    import signal
    import time

    work = tmp_path / "work"
    work.mkdir()
    out = work / "incsym-out"
    rnd = random.Random(8)
    seeds = {0}
    assert subprocess.run([sys.executable, "-m", "incsym", "compare", "--trials", "5",
                           "--seed", "0", "-q"], cwd=work, timeout=600,
                          check=False).returncode == 0
    assert subprocess.run([sys.executable, "-m", "incsym", "synth", _spec("stop_sign")],
                          cwd=work, capture_output=True, timeout=600,
                          check=False).returncode == 0
    for k in range(1, 11):
        seeds.add(k)
        jobs = [_start(["compare", "--trials", "20", "--seed", str(k), "-q"], work),
                _start(["synth", _spec("stop_sign")], work)]
        time.sleep(rnd.uniform(0.5, 6.0))
        for proc in jobs:
            proc.send_signal(signal.SIGKILL)
            proc.communicate(timeout=60)
        _check_compare_set(out, seeds)
        p = subprocess.run([sys.executable, "-m", "incsym", "verify", _spec("stop_sign")],
                           cwd=work, capture_output=True, text=True, timeout=600, check=False)
        assert p.returncode == 0, (k, p.stderr)
    p = subprocess.run([sys.executable, "-m", "incsym", "compare", "--trials", "5", "--seed",
                        "99", "-q"], cwd=work, capture_output=True, text=True, timeout=600,
                       check=False)
    assert p.returncode == 0 and p.stderr == ""
    _check_compare_set(out, {99})
    leftovers = [p for p in (out / ".incsym" / "compare").iterdir() if p.name.startswith("run-")]
    assert len(leftovers) <= 2, "a later publish removes the runs that were killed"

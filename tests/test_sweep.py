"""`incsym sweep`: parameters, invalid points, statistics, files, and identical numbers for any
number of jobs and on a Dask LocalCluster."""

from __future__ import annotations

import csv
import io
import json
import random
import statistics
import tempfile
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from incsym.cli import main
from incsym.examples import root
from incsym.scenario import load_scenario
from incsym.sim.compare import controller_for
from incsym.sim.simulate import Simulator, draw_world
from incsym.sweep.work import trial_seed

SC = root() / "scenarios" / "yield_sign.yaml"
KEY = "resolution.sign.sign_present.4"
FILES = ("sweep.csv", "sweep.json", f"sweep-{KEY}.png", f"sweep-{KEY}.svg")


def _sweep(out: Path, *extra: str) -> str:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", f"{KEY}=0.2,0.6,0.9",
                                  "--trials", "60", "--seed", "5", "--out", str(out), *extra])
    assert r.exit_code == 0, r.output
    return r.stdout


def test_sweep_files_are_identical_for_one_and_two_jobs(tmp_path: Path) -> None:
    text = _sweep(tmp_path / "j1", "--jobs", "1")
    _sweep(tmp_path / "j2", "--jobs", "2")
    for f in FILES:
        assert (tmp_path / "j1" / f).read_bytes() == (tmp_path / "j2" / f).read_bytes(), f
    assert sorted(p.name for p in (tmp_path / "j1").iterdir()) == sorted([*FILES, ".incsym"])
    assert text.splitlines()[0] == ("sweep yield_sign: 1 parameter, 3 points, 60 paired trials "
                                    "each, seed 5")


def test_sweep_numbers_are_the_paired_trials_with_the_derived_seeds(tmp_path: Path) -> None:
    _sweep(tmp_path, "--jobs", "1")
    rows = list(csv.DictReader(io.StringIO((tmp_path / "sweep.csv").read_text())))
    assert [(r["point"], r[KEY], r["status"], r["system"]) for r in rows] == [
        ("0", "0.2", "ok", "baseline"), ("0", "0.2", "ok", "incremental"),
        ("1", "0.6", "ok", "baseline"), ("1", "0.6", "ok", "incremental"),
        ("2", "0.9", "invalid", "")]
    # recompute point 1 trial by trial: its own scenario, trial i drawn from trial_seed(5, i)
    sc = load_scenario(SC, 60, 5, {KEY: 0.6})
    sims = {v: Simulator(sc, controller_for(sc, v)) for v in ("baseline", "incremental")}
    s: dict[str, list[float]] = {"baseline": [], "incremental": []}
    for i in range(60):
        w = draw_world(sc, random.Random(trial_seed(5, i)))
        for v, sim in sims.items():
            s[v].append(float(sim.run(i, w).s or 0.0))
    for r in rows[2:4]:
        assert float(r["mean_s"]) == pytest.approx(statistics.fmean(s[r["system"]]), abs=1e-6)
        assert int(r["trials"]) == 60
    diff = statistics.fmean(a - b for a, b in zip(s["incremental"], s["baseline"], strict=True))
    assert float(rows[2]["paired_difference"]) == pytest.approx(diff, abs=1e-6)
    # the baseline sees only the exact sign: the same numbers at every point (same seeds)
    assert rows[0]["mean_s"] == rows[2]["mean_s"] and rows[0]["actions"] == rows[2]["actions"]
    data = json.loads((tmp_path / "sweep.json").read_text())
    assert data["params"] == [{"key": KEY, "values": [0.2, 0.6, 0.9]}]
    bad = data["points"][2]
    assert bad["status"] == "invalid"
    assert bad["reason"] == (f"{SC}:28: resolution.sign.sign_present: P(resolved) must not "
                             "fall as the car gets closer (persistence): 0.9 at distance 4 but "
                             "0.85 at 3")
    assert rows[4]["reason"] == bad["reason"]


def test_spec_parameters_synthesize_once_per_distinct_spec(tmp_path: Path) -> None:
    spec = (root() / "specs" / "yield_sign.yaml").read_text().replace("straight: 4",
                                                                       "straight: 5")
    (tmp_path / "yield_sign.yaml").write_text(spec)
    sc = tmp_path / "sc.yaml"
    sc.write_text(SC.read_text().replace("../specs/yield_sign.yaml", "yield_sign.yaml"))
    r = CliRunner().invoke(main, ["sweep", str(sc), "--param", "spec.perception.horizon=4,5",
                                  "--param", f"{KEY}=0.3,0.6", "--trials", "40", "--out",
                                  str(tmp_path / "out"), "-v", "--jobs", "1"])
    assert r.exit_code == 0, r.output
    assert [ln for ln in r.stderr.splitlines() if ln.startswith("synthesized")] == [
        "synthesized yield_sign (baseline)", "synthesized yield_sign (incremental)"] * 2
    assert "2 distinct specs synthesized" in r.stdout
    data = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert [p["status"] for p in data["points"]] == ["ok"] * 4
    # horizon 5 sees nothing more (nothing is resolvable at 5), so the same s
    assert data["points"][0]["systems"] == data["points"][2]["systems"]
    assert data["points"][2]["s_range"] == [0.0, 5.0]


def test_coupling_can_be_swept(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", "coupling=nested,independent",
                                  "--trials", "40", "--out", str(tmp_path), "-q", "--jobs",
                                  "1"])
    assert r.exit_code == 0, r.output
    assert r.output == ""
    rows = list(csv.DictReader(io.StringIO((tmp_path / "sweep.csv").read_text())))
    assert [r["coupling"] for r in rows] == ["nested", "nested", "independent", "independent"]
    assert (tmp_path / "sweep-coupling.png").stat().st_size > 1000


@pytest.mark.parametrize(("param", "message"), [
    ("resolution.sign.sign_presnt.4=0.5",
     'no key "sign_presnt" under resolution.sign ({sc}); keys there: sign_present, sign_type, '
     "sign_shape, exact_sign"),
    ("resolution.sign.sign_present.4=0.5,x",
     '"x" is not a number; give numbers separated by commas (e.g. '
     "resolution.sign.sign_present.4=0.4,0.6,0.8)"),
    ("resolution.sign.sign_present.4=",
     '"(empty)" is not a number; give numbers separated by commas (e.g. '
     "resolution.sign.sign_present.4=0.4,0.6,0.8)"),
    ("resolution.sign=0.5",
     "resolution.sign ({sc}:28) is a mapping, not a number; keys below it: "
     "resolution.sign.sign_present, resolution.sign.sign_type, resolution.sign.sign_shape, "
     "resolution.sign.exact_sign"),
    ("trials=5", "trials is not swept; set it with --trials"),
    ("nothing", "expected KEY=V1,V2,... (e.g. resolution.sign.sign_present.4=0.4,0.6,0.8)"),
    ("spec.perception.horizn=3",
     'no key "horizn" under spec.perception ({spec}); keys there: horizon, resolution, '
     "guaranteed"),
    ("coupling=nested,loose", '"loose" is not a value of coupling; valid: nested, independent'),
    ("resolution.sign.sign_present.4=0.5,0.5", "the value 0.5 is given twice; give each value "
     "once"),
])
def test_bad_params_are_one_error_line_and_exit_2(tmp_path: Path, param: str,
                                                  message: str) -> None:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", param, "--out", str(tmp_path)])
    assert r.exit_code == 2
    spec = root() / "specs" / "yield_sign.yaml"
    assert r.stderr == f"Error: --param {param}: {message.format(sc=SC, spec=spec)}\n"
    assert r.stdout == "" and not tmp_path.joinpath("sweep.csv").exists()


def test_a_grid_without_a_valid_point_is_refused(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", f"{KEY}=0.9,0.95",
                                  "--out", str(tmp_path / "o"), "--jobs", "1"])
    assert r.exit_code == 2
    assert r.stderr.splitlines()[-1].startswith(f"Error: {SC}: no valid point in the grid; "
                                                f"the first: {SC}:28: resolution.sign")
    assert not (tmp_path / "o").exists()


def test_a_bad_scheduler_is_a_usage_error(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", f"{KEY}=0.5", "--scheduler",
                                  "nowhere"])
    assert r.exit_code == 2
    assert r.stderr.splitlines()[-1] == ("Error: Invalid value for '--scheduler': \"nowhere\": "
                                         "give local or a scheduler address such as "
                                         "tcp://127.0.0.1:8786")


@pytest.mark.slow
def test_a_local_dask_cluster_gives_the_same_bytes(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))  # dask's scratch space must not outlive the run
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    _sweep(tmp_path / "local", "--jobs", "1")
    _sweep(tmp_path / "dask", "--jobs", "2", "--scheduler", "local")
    for f in FILES:
        assert (tmp_path / "local" / f).read_bytes() == (tmp_path / "dask" / f).read_bytes(), f
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dask", "local", "tmp"]
    assert list(tmp.iterdir()) == []


def test_a_complement_keeps_a_ground_truth_tree_summing_to_one(tmp_path: Path) -> None:
    tl = root() / "scenarios" / "traffic_light.yaml"
    key, rest = "ground_truth.traction.reduced_traction", "ground_truth.traction.absent"
    r = CliRunner().invoke(main, ["sweep", str(tl), "--param", f"{key}=0.3,0.7,1.2",
                                  "--complement", rest, "--trials", "40", "--jobs", "1",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(io.StringIO((tmp_path / "sweep.csv").read_text())))
    assert [(x[key], x[rest], x["status"]) for x in rows] == [
        ("0.3", "0.7", "ok"), ("0.3", "0.7", "ok"), ("0.7", "0.3", "ok"), ("0.7", "0.3", "ok"),
        ("1.2", "-0.2", "invalid")]
    assert rows[4]["reason"] == (f"{tl}:21: ground_truth.traction.reduced_traction: expected "
                                 "a probability in [0, 1]; got 1.2")
    data = json.loads((tmp_path / "sweep.json").read_text())
    assert data["complements"] == [rest]
    assert data["points"][0]["complements"] == {rest: 0.7}


@pytest.mark.parametrize(("complement", "message"), [
    ("resolution.sign.sign_present.4", "expected ground_truth.TREE.ENTRY (an entry of a "
     "tree's ground truth, e.g. ground_truth.traction.absent)"),
    ("ground_truth.sign.yield_sign", "it is also swept with --param; give it once"),
    ("ground_truth.sign.stop", 'no key "stop" under ground_truth.sign ({sc}); keys there: '
     "yield_sign, stop_sign, no_entry, priority_road, mandatory_direction"),
])
def test_bad_complements_are_one_error_line(tmp_path: Path, complement: str,
                                            message: str) -> None:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", "ground_truth.sign.yield_sign=0.5",
                                  "--complement", complement, "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert r.stderr == f"Error: --complement {complement}: {message.format(sc=SC)}\n"


@pytest.mark.slow
def test_a_timeout_stops_a_dask_sweep_promptly_and_leaves_nothing(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys
    import time

    # Dask's default HTTP port held, as by another cluster on the machine: the sweep must
    # not fall back to it with a warning on stderr (it did while dashboard_address=None)
    held = _hold_port(8787)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    t0 = time.monotonic()
    # a process of its own, as users run it (the console script's supervisor kills a run
    # still going 2 s after the limit, which would leave Dask's scratch folder behind)
    p = subprocess.run([sys.executable, "-m", "incsym", "sweep", str(SC), "--param",
                        f"{KEY}=0.2,0.5", "--trials", "1000000", "--scheduler", "local",
                        "--jobs", "2", "--timeout", "6", "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=120, check=False,
                       env={**os.environ, "TMPDIR": str(tmp)})
    assert p.returncode == 124, p.stderr
    assert time.monotonic() - t0 < 6 + 2 + 1.5  # imports, then the limit, before the kill
    assert p.stderr == ("Error: time limit reached: stopped after 6 s (--timeout); files not "
                        "completed were discarded, finished and earlier outputs are "
                        "intact\n")
    assert not (tmp_path / "out").exists() and list(tmp.iterdir()) == []
    if held is not None:
        held.close()


def _hold_port(port: int) -> Any:
    """A listening socket on `port` (None when something else already holds it)."""
    import socket

    s = socket.socket()
    try:
        s.bind(("0.0.0.0", port))
        s.listen()
    except OSError:
        s.close()
        return None
    return s


def _dask_cli(*args: str, cwd: Path, env: dict[str, str]) -> Any:
    import subprocess
    import sys

    return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd, env=env,
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


class _Lines:
    """The stderr lines of a process, read by a thread until the process ends."""

    def __init__(self, proc: Any) -> None:
        import queue
        import threading

        self.proc = proc
        self.lines: queue.Queue[str] = queue.Queue()
        self.thread = threading.Thread(target=self._pump, daemon=True)
        self.thread.start()

    def _pump(self) -> None:
        for line in self.proc.stderr:
            self.lines.put(line)

    def wait_for(self, marker: str, seconds: float, count: int = 1) -> str:
        """The `count`-th line (from now) that contains `marker`."""
        import queue
        import time

        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            try:
                line = self.lines.get(timeout=left)
            except queue.Empty:
                break
            if marker in line:
                count -= 1
                if not count:
                    return line
        raise AssertionError(f"no {marker!r} line from {self.proc.args} within {seconds} s")

    def close(self) -> None:
        self.thread.join(timeout=10)
        self.proc.stderr.close()


@pytest.mark.slow
def test_a_dask_scheduler_at_a_tcp_address_gives_the_same_bytes(tmp_path: Path) -> None:
    """`--scheduler tcp://HOST:PORT` as docs/sweep.md runs it: Dask's own `dask scheduler`
    and `dask worker` commands on loopback, then `incsym sweep` in a process of its own."""
    import os
    import re
    import subprocess
    import sys

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    env = {**os.environ, "TMPDIR": str(scratch)}
    sched = _dask_cli("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                      cwd=scratch, env=env)
    readers = [_Lines(sched)]
    try:
        line = readers[0].wait_for("Scheduler at:", 60)
        m = re.search(r"tcp://127\.0\.0\.1:\d+", line)
        assert m, line
        address = m.group(0)
        worker = _dask_cli("worker", address, "--nworkers", "2", "--nthreads", "1",
                           "--no-dashboard", "--local-directory", str(scratch), cwd=scratch,
                           env=env)
        readers.append(_Lines(worker))
        readers[0].wait_for("Register worker", 60, count=2)  # both workers are there
        runs = {}
        for name, how in (("local", ["--jobs", "1"]), ("tcp", ["--scheduler", address])):
            runs[name] = subprocess.run(
                [sys.executable, "-m", "incsym", "sweep", str(SC), "--param",
                 f"{KEY}=0.2,0.6,0.9", "--trials", "60", "--seed", "5", *how, "--out",
                 str(tmp_path / name), "-v"], capture_output=True, text=True, timeout=300,
                check=False, cwd=tmp_path, env=env)
            assert runs[name].returncode == 0, runs[name].stderr
        assert f"ran on dask {address} (2 workers)" in runs["tcp"].stdout
        for f in FILES:
            assert (tmp_path / "local" / f).read_bytes() == (tmp_path / "tcp" / f).read_bytes(), f
        assert sorted(x.name for x in tmp_path.iterdir()) == ["local", "scratch", "tcp"]
    finally:
        for r in reversed(readers):
            r.proc.terminate()
        for r in reversed(readers):
            try:
                r.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                r.proc.kill()
                r.proc.wait()
            r.close()


@pytest.mark.slow
def test_a_scheduler_address_that_does_not_answer_is_one_error_line(tmp_path: Path) -> None:
    import socket
    import subprocess
    import sys

    with socket.socket() as s:  # a loopback port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    p = subprocess.run([sys.executable, "-m", "incsym", "sweep", str(SC), "--param",
                        f"{KEY}=0.2", "--trials", "10", "--scheduler", address, "--out",
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=120,
                       check=False, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    [line] = p.stderr.splitlines()
    assert line.startswith(f"Error: --scheduler {address}: cannot connect to a Dask scheduler "
                           "there (")
    assert line.endswith("); start one with `dask scheduler` and give its tcp://host:port, "
                         "or use --scheduler local")
    assert not (tmp_path / "out").exists()


def test_a_two_parameter_figure_keeps_every_series_visible(tmp_path: Path) -> None:
    """Equal series of two groups are shifted apart, each group has its own marker, and the
    legend stands outside the axes (before, it hid the series and they hid each other)."""
    import matplotlib.pyplot as plt

    from incsym.present.sweep import param_figure
    from incsym.sweep.params import parse_params
    from incsym.sweep.run import run_sweep

    params = parse_params((f"{KEY}=0.3,0.6", "coupling=nested,independent"), SC)
    res = run_sweep(SC, params, trials=20, seed=3, jobs=1)
    fig = param_figure(res, KEY)
    try:
        (ax,) = fig.axes
        fig.canvas.draw()
        lines = {ln.get_gid(): ln for ln in ax.get_lines()}
        base0, base1 = lines["line-baseline-0"], lines["line-baseline-1"]
        # the baseline sees only exact signs: its numbers do not depend on this key's
        # coupling, yet both groups stay visible: shifted apart, with other markers
        assert list(base0.get_xdata()) != list(base1.get_xdata())
        shift = abs(base0.get_xdata()[0] - base1.get_xdata()[0])
        assert 0 < shift <= 0.2 * 0.3 + 1e-9
        assert base0.get_marker() != base1.get_marker()
        legend = ax.get_legend().get_window_extent()
        assert not legend.overlaps(ax.get_window_extent()), "legend over the plot"
        assert "s: distance to the target" in ax.get_title()
    finally:
        plt.close(fig)

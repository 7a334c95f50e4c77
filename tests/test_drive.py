"""`incsym drive`: both controllers driven in real Eclipse SUMO (the dev install has it).

Every test here runs SUMO itself (netconvert builds the network, libsumo runs
the episodes): a controller that ignores the red light is counted as a
violation, a car that never brakes collides with crossing traffic and SUMO's
collision is counted, SUMO's own failures (a network netconvert refuses, a
teleport) are counted per episode, and the same seed gives the same bytes
for every --jobs. The bad drive: blocks are in tests/fixtures/bad_drive.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import ROOT
from incsym.cli import main
from incsym.drive import network
from incsym.drive.metrics import Run, system_summary
from incsym.drive.network import build_network
from incsym.drive.run import DriveResult, run_drive, run_episodes, simulators
from incsym.drive.world import DriveWorld, load_drive
from incsym.errors import ScenarioError
from incsym.present.drive import report_text
from incsym.sim.simulate import Simulator

BAD_DRIVES = sorted((ROOT / "tests" / "fixtures" / "bad_drive").glob("*.yaml"))
LIGHT = "scenarios/traffic_light.yaml"
YIELD = "scenarios/yield_sign.yaml"


def _expected(path: Path) -> str:
    first = path.read_text().split("\n", 1)[0]
    assert first.startswith("# expect: Error: "), path
    return first.removeprefix("# expect: ")


@pytest.mark.parametrize("path", BAD_DRIVES, ids=lambda p: p.stem)
def test_a_bad_drive_block_prints_its_located_error(path: Path, tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["drive", str(path.relative_to(ROOT)), "--out",
                                  str(tmp_path / "out")])
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr.rstrip("\n") == _expected(path)
    assert not (tmp_path / "out").exists()


def test_without_the_sumo_extra_one_error_line_says_how_to_install_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "libsumo", None)  # import libsumo raises ImportError
    r = CliRunner().invoke(main, ["drive", LIGHT, "--out", str(tmp_path / "out")])
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == ("Error: incsym drive needs Eclipse SUMO, an optional extra that is "
                        "not installed (no module 'libsumo', from libsumo); install it with: "
                        'pip install "incsym[sumo]"\n')
    assert not (tmp_path / "out").exists()


def test_real_sumo_episodes_give_the_same_bytes_for_every_jobs(tmp_path: Path) -> None:
    outs = {jobs: tmp_path / f"j{jobs}" for jobs in (1, 2)}
    r = CliRunner().invoke(main, ["drive", LIGHT, "--episodes", "4", "--seed", "5",
                                  "--jobs", "1", "--out", str(outs[1])])
    assert r.exit_code == 0, r.output
    # --json prints the results.json it writes
    two = CliRunner().invoke(main, ["drive", LIGHT, "--episodes", "4", "--seed", "5",
                                    "--jobs", "2", "--json", "--no-figures", "--out",
                                    str(outs[2])])
    assert two.exit_code == 0, two.output
    a, b = ((outs[j] / "results.json").read_bytes() for j in (1, 2))
    assert a == b == two.stdout.encode()
    assert (outs[1] / "episodes.csv").read_bytes() == (outs[2] / "episodes.csv").read_bytes()
    res = json.loads(a)
    assert res["episodes"] == 4 and res["seed"] == 5 and res["backend"] == "libsumo"
    for system in ("baseline", "incremental"):
        counts = res["systems"][system]["counts"]
        assert counts["passed"] == 4
        assert counts["collisions"] == counts["red_violations"] == counts["sumo_error"] == 0
    # the same draws for both cars: SUMO decided each episode's light once for both
    rows = (outs[1] / "episodes.csv").read_text().splitlines()[1:]
    assert len(rows) == 8
    truths = [row.split(",")[2] for row in rows]
    assert truths[0::2] == truths[1::2]
    # the incremental car perceives the event earlier, in metres, in every episode
    assert res["paired_difference"]["s_m"]["behind"] == 0
    assert res["paired_difference"]["s_m"]["mean"] > 0
    names = sorted(p.name for p in outs[1].iterdir() if not p.name.startswith("."))
    assert names == ["episodes.csv", "results.json", "traffic_light-metrics.png",
                     "traffic_light-metrics.svg", "traffic_light-speed.png",
                     "traffic_light-speed.svg"]
    assert sorted(p.name for p in outs[2].iterdir() if not p.name.startswith(".")) == \
        ["episodes.csv", "results.json"]


class Reckless:
    """A controller that answers `action` at every step, whatever it perceives (it ignores
    lights, signs and crossing traffic); everything else is the real simulator's."""

    def __init__(self, sim: Simulator, action: str) -> None:
        self._sim = sim
        self._mem = tuple(int(a == action) for a in sim.sys_vars)

    def react(self, before: Any, env: Any, trial: int, step: int, world: Any) -> tuple[int, ...]:
        return self._mem

    def __getattr__(self, name: str) -> Any:
        return getattr(self._sim, name)


def _drive(dw: DriveWorld, folder: Path, reckless: str | None = None
           ) -> tuple[dict[str, list[Run]], DriveResult]:
    sims: dict[str, Any] = simulators(dw)
    if reckless is not None:
        sims["incremental"] = Reckless(sims["incremental"], reckless)
    net = build_network(dw, folder)
    runs = run_episodes(dw, net, sims, list(range(dw.episodes)))
    return runs, DriveResult(dw, runs, "libsumo", "test", net.error)


def test_a_controller_that_ignores_the_red_light_is_counted(tmp_path: Path) -> None:
    dw = load_drive(LIGHT, episodes=6)
    runs, res = _drive(dw, tmp_path, reckless="proceed")
    red = [r for r in runs["incremental"] if r.truth["light"] == "red_light"]
    assert red  # the seed gives red at the car's arrival in some episodes
    for r in runs["incremental"]:
        # it drives on at the limit, so it reaches the line while the light is what it was
        assert r.red_violation == (r.truth["light"] == "red_light") == (r.crossed_on == "red")
    counts = {v: system_summary(rs, dw.horizon_m)["counts"] for v, rs in runs.items()}
    assert counts["incremental"]["red_violations"] == len(red)
    assert counts["baseline"]["red_violations"] == 0  # the real controller stops
    row = next(ln for ln in report_text(res).splitlines()
               if ln.startswith("red-light violations"))
    assert row.split()[-2:] == ["0", str(len(red))]


def test_a_car_that_never_brakes_collides_and_is_counted(tmp_path: Path) -> None:
    text = (ROOT / YIELD).read_text().replace("spec: ../specs/", f"spec: {ROOT}/specs/")
    text = text.replace("vehs_per_hour: 300", "vehs_per_hour: 1800").replace(
        "  cell_length: 25\n", "  cell_length: 25\n  max_time: 60\n")  # the baseline waits
    (tmp_path / "busy.yaml").write_text(text)
    dw = load_drive(tmp_path / "busy.yaml", episodes=3)
    runs, res = _drive(dw, tmp_path / "net", reckless="proceed")
    hit = [r for r in runs["incremental"] if r.collisions]
    assert hit, [r.row() for r in runs["incremental"]]
    counts = {v: system_summary(rs, dw.horizon_m)["counts"] for v, rs in runs.items()}
    assert counts["incremental"]["collisions"] == len(hit)
    assert counts["baseline"]["collisions"] == 0
    assert all(r.min_gap == 0.0 and r.conflict for r in hit)
    row = next(ln for ln in report_text(res).splitlines() if ln.startswith("collisions"))
    assert row.split()[-2:] == ["0", str(len(hit))]


def test_a_network_netconvert_refuses_fails_every_episode_and_is_counted(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write = network._write

    def broken(path: Path, root: str, lines: list[str]) -> None:
        if path.name == "world.edg.xml":  # an edge from a node that does not exist
            lines = [ln.replace('from="west"', 'from="nowhere"') for ln in lines]
        write(path, root, lines)

    monkeypatch.setattr(network, "_write", broken)
    res = run_drive(LIGHT, episodes=3)
    assert "nowhere" in res.net_error and res.net_error.startswith("netconvert failed: Error")
    for v in ("baseline", "incremental"):
        assert [r.outcome for r in res.runs[v]] == ["sumo_error"] * 3
        assert system_summary(res.runs[v], res.world.horizon_m)["counts"]["sumo_error"] == 3
    text = report_text(res)
    assert "warning: the network could not be built, so no episode ran: netconvert" in text
    assert "episode 2 (incremental): sumo_error: netconvert failed" in text


def test_a_car_that_sumo_teleports_is_a_counted_failure(tmp_path: Path) -> None:
    # a light that is red for 1000 s: the controller waits, SUMO teleports the car
    # standing at the line after its time-to-teleport (300 s)
    text = (ROOT / LIGHT).read_text().replace("spec: ../specs/", f"spec: {ROOT}/specs/")
    start = text.index("    program:")
    end = text.index("    gap:")
    text = (text[:start] + "    program:\n      - {approach: red, cross: green, duration: "
            "1000}\n      - {approach: yellow, duration: 1}\n      - {approach: green, "
            "duration: 1}\n" + text[end:]).replace("  cell_length: 25\n",
                                                    "  cell_length: 25\n  max_time: 600\n")
    (tmp_path / "long_red.yaml").write_text(text)
    dw = load_drive(tmp_path / "long_red.yaml", episodes=1)
    runs, _ = _drive(dw, tmp_path / "net")
    for r in runs.values():
        assert r[0].truth["light"] == "red_light"
        assert r[0].outcome == "sumo_error" and "teleported the car" in r[0].reason
        assert system_summary(r, dw.horizon_m)["counts"]["sumo_error"] == 1


def test_a_stationary_action_must_stop_the_car(tmp_path: Path) -> None:
    text = (ROOT / "scenarios/stop_sign.yaml").read_text().replace(
        "spec: ../specs/", f"spec: {ROOT}/specs/").replace(
        "stop: {stop: line, decel: 2.5}", "stop: {speed: 5.0}")
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(ScenarioError, match=r"s\.yaml:\d+: drive\.actions\.stop: the spec "
                       r'makes "stop" stationary .* add stop: line'):
        simulators(load_drive(tmp_path / "s.yaml"))


# --- incsym sweep over drive parameters ---------------------------------------------------
def _sweep(tmp_path: Path, name: str, *extra: str) -> Any:
    return CliRunner().invoke(main, ["sweep", YIELD, "--param",
                                     "drive.traffic.0.vehs_per_hour=100,900", "--param",
                                     "drive.cell_length=25,60", "--episodes", "3",
                                     "--out", str(tmp_path / name), *extra])


def test_a_drive_sweep_runs_every_point_in_sumo(tmp_path: Path) -> None:
    one = _sweep(tmp_path, "j2", "--jobs", "2")
    assert one.exit_code == 0, one.output
    data = json.loads((tmp_path / "j2" / "sweep.json").read_text())
    assert (data["kind"], data["episodes"], data["s_unit"]) == ("drive", 3, "m")
    by = {(p["values"]["drive.traffic.0.vehs_per_hour"], p["values"]["drive.cell_length"]): p
          for p in data["points"]}
    # 60 m cells: 5 cells (300 m) do not fit the 200 m approach; the loader's words
    for vph in (100, 900):
        assert by[(vph, 60)]["status"] == "invalid"
        assert "do not fit the approach road of 200 m" in by[(vph, 60)]["reason"]
    quiet, busy = by[(100, 25)], by[(900, 25)]
    for p in (quiet, busy):
        for v in ("baseline", "incremental"):
            c = p["systems"][v]["counts"]
            assert c["passed"] == 3 and c["collisions"] == c["sumo_error"] == 0
        assert p["paired_difference"]["mean"] > 0  # s in metres
    # the same episodes (same seeds) in heavier crossing traffic: the cars wait longer
    for v in ("baseline", "incremental"):
        assert busy["systems"][v]["time_to_pass"]["mean"] > \
            quiet["systems"][v]["time_to_pass"]["mean"]
    # s does not depend on the traffic: the same perception draws at every point
    assert busy["systems"]["incremental"]["mean_s"] == quiet["systems"]["incremental"]["mean_s"]
    header = (tmp_path / "j2" / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header[-7:] == ["collisions", "red_violations", "stop_violations", "conflicts",
                           "failures", "mean_time_to_pass", "reason"]
    assert "2 of 4 points invalid" in one.stdout


def test_a_drive_sweep_takes_episodes_and_a_compare_sweep_trials(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["sweep", YIELD, "--param", "drive.cell_length=20,25",
                                  "--trials", "5", "--out", str(tmp_path / "a")])
    assert r.exit_code == 2 and "a drive sweep runs SUMO episodes: give --episodes" in r.stderr
    r = CliRunner().invoke(main, ["sweep", YIELD, "--param",
                                  "resolution.sign.sign_present.4=0.2,0.4", "--episodes", "5",
                                  "--out", str(tmp_path / "b")])
    assert r.exit_code == 2 and "--episodes is for a drive sweep" in r.stderr
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


@pytest.mark.slow
def test_a_drive_sweep_gives_the_same_bytes_for_every_jobs_and_on_dask(tmp_path: Path) -> None:
    runs = {"j1": ("--jobs", "1"), "j2": ("--jobs", "2"),
            "dask": ("--scheduler", "local", "--jobs", "2")}
    for name, extra in runs.items():
        r = _sweep(tmp_path, name, *extra)
        assert r.exit_code == 0, r.output
    for f in ("sweep.json", "sweep.csv"):
        assert (tmp_path / "j1" / f).read_bytes() == (tmp_path / "j2" / f).read_bytes() == \
            (tmp_path / "dask" / f).read_bytes()

"""The paired experiment: scenarios, common random numbers, s, results files."""

from __future__ import annotations

import csv
import io
import json
import math
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from incsym.cli import main
from incsym.errors import ScenarioError
from incsym.scenario import load_scenario
from incsym.sim.compare import (
    action_order,
    event_figure,
    report_text,
    run_compare,
    run_event,
    save_figure,
)
from incsym.sim.simulate import draw_worlds

SCENARIOS = [Path("scenarios/traffic_light.yaml"), Path("scenarios/yield_sign.yaml")]

# `incsym compare` on the shipped default (100 paired trials, seed 2023), as measured
DEFAULT_REPORT = """\
== traffic_light  (100 paired trials, seed 2023; spec specs/traffic_light.yaml)
action               baseline      s  incremental      s
infeasible                 11   0.00            0      -
hard_stop                  37   1.43            0      -
proceed                    46   1.46            0      -
stop_in_2                   6   2.00            0      -
stop_in_3                   0      -           21   3.00
stop_in_4                   0      -           79   4.00
baseline     mean s 1.32  median 1  95% CI [1.15, 1.49]
incremental  mean s 3.79  median 4  95% CI [3.71, 3.87]
paired difference (incremental - baseline): mean 2.47  95% CI [2.35, 2.59]; incremental \
ahead in 100, equal in 0, behind in 0 trials
hard_stop / infeasible: baseline 48, incremental 0

== yield_sign  (100 paired trials, seed 2023; spec specs/yield_sign.yaml)
action               baseline      s  incremental      s
infeasible                 33   0.00            0      -
proceed                    18   0.83            0      -
yield_in_1                 49   1.00            0      -
yield_in_2                  0      -           21   2.00
yield_in_3                  0      -           26   3.00
yield_in_4                  0      -           53   4.00
baseline     mean s 0.64  median 1  95% CI [0.54, 0.74]
incremental  mean s 3.32  median 4  95% CI [3.16, 3.48]
paired difference (incremental - baseline): mean 2.68  95% CI [2.59, 2.77]; incremental \
ahead in 100, equal in 0, behind in 0 trials
yield_in_1 / infeasible: baseline 82, incremental 0
"""

# results.json of that run: per event and system the counts, mean, median and interval
DEFAULT_SUMMARY = {
    "traffic_light": {
        "baseline": ({"proceed": 46, "stop_in_2": 6, "hard_stop": 37, "infeasible": 11},
                     1.32, 1.0, [1.153438, 1.486562]),
        "incremental": ({"stop_in_4": 79, "stop_in_3": 21}, 3.79, 4.0, [3.708774, 3.871226]),
        "paired_difference": {"mean": 2.47, "ci95": [2.352173, 2.587827]},
        "bad_counts": {"baseline": 48, "incremental": 0},
    },
    "yield_sign": {
        "baseline": ({"proceed": 18, "yield_in_1": 49, "infeasible": 33}, 0.64, 1.0,
                     [0.544278, 0.735722]),
        "incremental": ({"yield_in_4": 53, "yield_in_3": 26, "yield_in_2": 21}, 3.32, 4.0,
                        [3.160762, 3.479238]),
        "paired_difference": {"mean": 2.68, "ci95": [2.586975, 2.773025]},
        "bad_counts": {"baseline": 82, "incremental": 0},
    },
}


@pytest.fixture(scope="module")
def default_run(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    out = tmp_path_factory.mktemp("cmp")
    events, _written = run_compare(SCENARIOS, out_dir=out)
    return events, out


def test_incremental_never_senses_later_than_baseline(default_run) -> None:  # type: ignore[no-untyped-def]
    events, _ = default_run
    for e in events:
        for inc, base in zip(e.trials["incremental"], e.trials["baseline"], strict=True):
            assert inc.truth == base.truth, "both systems see the same world"
            assert inc.s is not None and base.s is not None
            assert inc.s >= base.s


def test_shipped_case_study_shows_the_incremental_car_ahead(default_run) -> None:  # type: ignore[no-untyped-def]
    _events, out = default_run
    data = json.loads((out / "results.json").read_text())
    for ev in data["events"]:
        inc, base = ev["systems"]["incremental"], ev["systems"]["baseline"]
        assert inc["mean_s"] > base["mean_s"]
        assert inc["ci95_s"][0] > base["ci95_s"][1], "separated confidence intervals"
        assert ev["bad_counts"]["incremental"] < ev["bad_counts"]["baseline"]
    light = next(ev for ev in data["events"] if ev["name"] == "traffic_light")
    # the baseline only reacts once the colour is read: never 3 or 4 cells ahead
    assert set(light["systems"]["baseline"]["chosen"]) <= {"proceed", "stop_in_2",
                                                            "hard_stop", "infeasible"}
    assert light["systems"]["incremental"]["actions"].get("stop_in_4", 0) > 50


def test_the_default_report_prints_exactly_these_numbers(default_run) -> None:  # type: ignore[no-untyped-def]
    events, _ = default_run
    assert report_text(events) == DEFAULT_REPORT


def test_the_default_results_json_holds_exactly_these_numbers(default_run) -> None:  # type: ignore[no-untyped-def]
    _, out = default_run
    data = json.loads((out / "results.json").read_text())
    for ev in data["events"]:
        want = DEFAULT_SUMMARY[ev["name"]]
        for v in ("baseline", "incremental"):
            sysd = ev["systems"][v]
            assert (sysd["actions"], sysd["mean_s"], sysd["median_s"], sysd["ci95_s"]) == want[v]
        assert ev["paired_difference"] == want["paired_difference"]
        assert ev["bad_counts"] == want["bad_counts"]
        assert ev["s_range"] == [0.0, 4.0] and ev["warnings"] == []


def test_results_json_intervals_are_student_t_intervals_of_the_listed_s(default_run) -> None:  # type: ignore[no-untyped-def]
    stats = pytest.importorskip("scipy.stats")
    _, out = default_run
    for ev in json.loads((out / "results.json").read_text())["events"]:
        lo_s, hi_s = ev["s_range"]
        inc, base = (ev["systems"][v]["s"] for v in ("incremental", "baseline"))
        samples = [(ev["systems"]["baseline"]["ci95_s"], base, lo_s, hi_s),
                   (ev["systems"]["incremental"]["ci95_s"], inc, lo_s, hi_s),
                   (ev["paired_difference"]["ci95"], [a - b for a, b in zip(inc, base,
                                                                            strict=True)],
                    -hi_s, hi_s)]
        for got, xs, lo, hi in samples:
            n, m = len(xs), sum(xs) / len(xs)
            sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
            a, b = stats.t.interval(0.95, n - 1, loc=m, scale=sd / math.sqrt(n))
            assert got == pytest.approx([max(lo, a), min(hi, b)], abs=1e-6)


def test_fewer_than_30_trials_warn_and_keep_intervals_within_the_range_of_s(
        tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["compare", "--trials", "3", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    warning = ("warning: only 3 trials (fewer than 30): the 95% intervals assume a roughly "
               "normal mean and are approximate; use --trials 30 or more")
    assert lines[1] == warning and lines.count(warning) == 2
    # the normal approximation printed [-0.13, 2.13] here (issue 12)
    assert "baseline     mean s 1.00  median 1  95% CI [0.00, 3.48]" in lines
    data = json.loads((tmp_path / "results.json").read_text())
    for ev in data["events"]:
        assert ev["warnings"] == [warning.removeprefix("warning: ")]
        for sysd in ev["systems"].values():
            assert 0.0 <= sysd["ci95_s"][0] <= sysd["mean_s"] <= sysd["ci95_s"][1] <= 4.0
    # the traffic light's paired differences are 3, 2, 3: mean 8/3, sd sqrt(1/3), and
    # t(0.975, 2) = 4.302652730 (t tables); 8/3 + 1.43 = 4.10 is cut to s_max = 4
    light = data["events"][0]
    assert _diffs(light) == [3.0, 2.0, 3.0]
    half = 4.302652730 * math.sqrt(1 / 3) / math.sqrt(3)
    assert light["paired_difference"]["mean"] == pytest.approx(8 / 3, abs=1e-6)
    assert light["paired_difference"]["ci95"] == pytest.approx([8 / 3 - half, 4.0], abs=1e-6)
    assert ("paired difference (incremental - baseline): mean 2.67  95% CI [1.23, 4.00]; "
            "incremental ahead in 3, equal in 0, behind in 0 trials") in lines
    r = CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml", "--trials", "4",
                                  "--baseline"])
    assert r.stdout.splitlines()[1] == warning.replace("3 trials", "4 trials")
    assert r.stdout.splitlines()[-1] == "  mean s 0.75  median s 1  95% CI [0.00, 1.55]"


def _diffs(ev: dict) -> list[float]:  # type: ignore[type-arg]
    """s(incremental) - s(baseline) per trial, from an event of results.json."""
    inc, base = (ev["systems"][v]["s"] for v in ("incremental", "baseline"))
    return [a - b for a, b in zip(inc, base, strict=True)]


def test_paired_differences_of_two_trials_are_cut_to_plus_minus_s_max(tmp_path: Path) -> None:
    # seed 2: differences 2 and 3, mean 2.5, sd sqrt(1/2), t(0.975, 1) = 12.706204736;
    # the t interval [-3.85, 8.85] is cut to [-s_max, s_max] = [-4, 4] (not to [0, 4])
    r = CliRunner().invoke(main, ["compare", "scenarios/yield_sign.yaml", "--trials", "2",
                                  "--seed", "2", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    (ev,) = json.loads((tmp_path / "results.json").read_text())["events"]
    assert ev["s_range"] == [0.0, 4.0] and _diffs(ev) == [2.0, 3.0]
    half = 12.706204736 * math.sqrt(1 / 2) / math.sqrt(2)
    assert ev["paired_difference"]["ci95"] == pytest.approx([2.5 - half, 4.0], abs=1e-6)
    assert ("paired difference (incremental - baseline): mean 2.50  95% CI [-3.85, 4.00]; "
            "incremental ahead in 2, equal in 0, behind in 0 trials") in r.stdout.splitlines()


def test_no_spread_in_a_small_sample_reports_the_whole_range(tmp_path: Path) -> None:
    # seed 4: s is 1 and 1 (baseline), 4 and 4 (incremental), so both differences are 3;
    # two equal values say nothing about the spread
    r = CliRunner().invoke(main, ["compare", "scenarios/yield_sign.yaml", "--trials", "2",
                                  "--seed", "4", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    (ev,) = json.loads((tmp_path / "results.json").read_text())["events"]
    assert [ev["systems"][v]["s"] for v in ("baseline", "incremental")] == [[1.0, 1.0],
                                                                           [4.0, 4.0]]
    assert ev["paired_difference"] == {"mean": 3.0, "ci95": [-4.0, 4.0]}
    assert [ev["systems"][v]["ci95_s"] for v in ("baseline", "incremental")] == [[0.0, 4.0],
                                                                                [0.0, 4.0]]
    lines = r.stdout.splitlines()
    note = "(no spread in 2 trials: the whole range)"
    assert f"baseline     mean s 1.00  median 1  95% CI [0.00, 4.00] {note}" in lines
    assert f"incremental  mean s 4.00  median 4  95% CI [0.00, 4.00] {note}" in lines
    assert (f"paired difference (incremental - baseline): mean 3.00  95% CI [-4.00, 4.00] "
            f"{note}; incremental ahead in 2, equal in 0, behind in 0 trials") in lines


def test_simulate_reports_one_system_with_the_same_statistics(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml", "--trials", "2",
                                  "--seed", "1", "-o", str(tmp_path / "t.json")])
    assert r.exit_code == 0, r.output
    trials = json.loads((tmp_path / "t.json").read_text())["trials"]
    assert sorted(t["s"] for t in trials) == [3.0, 4.0]
    assert r.stdout.splitlines() == [
        "yield_sign (incremental): 2 trials, seed 1",
        "warning: only 2 trials (fewer than 30): the 95% intervals assume a roughly normal "
        "mean and are approximate; use --trials 30 or more",
        *sorted(f"  {t['chosen']:<16}{1:>5}" for t in trials),
        "  mean s 3.50  median s 3.5  95% CI [0.00, 4.00]",
        f"wrote {tmp_path / 't.json'}"]
    # seed 3: the baseline car senses the sign 1 cell ahead in both trials
    r = CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml", "--trials", "2",
                                  "--seed", "3", "--baseline"])
    assert r.stdout.splitlines()[-1] == ("  mean s 1.00  median s 1  95% CI [0.00, 4.00] "
                                         "(no spread in 2 trials: the whole range)")
    # the old form, SPEC --scenario SC, still works (SPEC must be the scenario's own)
    r = CliRunner().invoke(main, ["simulate", "specs/stop_sign.yaml", "--scenario",
                                  "scenarios/yield_sign.yaml"])
    assert r.exit_code == 2
    assert r.stderr == ("Note: `incsym simulate SPEC --scenario SC` is now `incsym simulate SC` "
                        "(the scenario names its spec); the old form works until the next "
                        "release\n"
                        'Error: scenarios/yield_sign.yaml: spec: the scenario names spec '
                        '"specs/yield_sign.yaml", not "specs/stop_sign.yaml"\n')


def test_results_json_contract(default_run) -> None:  # type: ignore[no-untyped-def]
    _, out = default_run
    data = json.loads((out / "results.json").read_text())
    assert set(data) >= {"incsym_version", "seed", "trials", "events"}
    assert data["trials"] == 100 and data["seed"] == 2023
    assert [e["name"] for e in data["events"]] == ["traffic_light", "yield_sign"]
    for ev in data["events"]:
        assert set(ev) >= {"name", "spec", "scenario", "systems"}
        assert set(ev["systems"]) == {"baseline", "incremental"}
        for sysd in ev["systems"].values():
            assert set(sysd) >= {"actions", "s", "chosen", "mean_s", "median_s", "ci95_s"}
            assert len(sysd["s"]) == len(sysd["chosen"]) == 100
            assert sum(sysd["actions"].values()) == 100
            lo, hi = sysd["ci95_s"]
            assert lo <= sysd["mean_s"] <= hi
            assert all(isinstance(x, float) for x in sysd["s"])


def test_trials_csv_has_one_row_per_trial_and_system(default_run) -> None:  # type: ignore[no-untyped-def]
    _, out = default_run
    rows = list(csv.DictReader(io.StringIO((out / "trials.csv").read_text())))
    assert len(rows) == 2 * 2 * 100
    assert set(rows[0]) == {"event", "trial", "system", "ground_truth", "first_cell", "s",
                            "chosen"}
    data = json.loads((out / "results.json").read_text())
    light = data["events"][0]["systems"]["incremental"]
    inc_rows = [r for r in rows if r["event"] == "traffic_light" and r["system"] == "incremental"]
    assert [float(r["s"]) for r in inc_rows] == light["s"]
    assert [r["chosen"] for r in inc_rows] == light["chosen"]


@pytest.mark.parametrize("index", [0, 1], ids=["traffic_light", "yield_sign"])
def test_figure_bars_show_the_counts_of_results_json(default_run, index: int) -> None:  # type: ignore[no-untyped-def]
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgba

    events, out = default_run
    e = events[index]
    ev = json.loads((out / "results.json").read_text())["events"][index]
    fig = event_figure(e)
    try:
        (ax,) = fig.axes
        order = [a for a, _ in action_order(e)]
        assert [t.get_text() for t in ax.get_xticklabels()] == order
        assert ax.get_title() == f"{e.name}: 100 trials"
        assert [t.get_text() for t in ax.get_legend().get_texts()] == [
            "incremental", "baseline (exact symbols only)"]
        assert ax.get_ylabel() == "trials (count)"  # bars count trials: not a "frequency"
        assert "s: distance to the target when the event is first sensed" in ax.get_xlabel()
        bars = {p.get_gid(): p for p in ax.patches if (p.get_gid() or "").startswith("bar-")}
        assert len(bars) == 2 * len(order)
        texts = {t.get_gid(): t for t in ax.texts}
        for v in ("incremental", "baseline"):
            counts = ev["systems"][v]["actions"]
            for x, a in enumerate(order):
                bar = bars[f"bar-{v}-{a}"]
                n = counts.get(a, 0)
                assert bar.get_height() == n, (v, a)
                centre = bar.get_x() + bar.get_width() / 2
                assert (centre < x) == (v == "incremental"), "incremental on the left"
                if v == "incremental":
                    assert bar.get_facecolor() == to_rgba("#1f77b4") and not bar.get_hatch()
                else:
                    assert bar.get_facecolor() == to_rgba("white") and bar.get_hatch() == "///"
                label = texts.get(f"label-{v}-{a}")
                if n == 0:
                    assert label is None
                    continue
                assert label is not None
                xs = [s_ for s_, c in zip(ev["systems"][v]["s"], ev["systems"][v]["chosen"],
                                          strict=True) if c == a]
                mean = f"{sum(xs) / len(xs):.2f}".rstrip("0").rstrip(".")
                assert label.get_text() == f"{n}\ns={mean}"
                assert label.get_position() == pytest.approx((centre, n))
    finally:
        plt.close(fig)


def _drawn(fig):  # type: ignore[no-untyped-def]
    """The figure's axes, drawn, and its bars and bar labels by gid (pixels known)."""
    fig.canvas.draw()
    (ax,) = fig.axes
    bars = {p.get_gid(): p for p in ax.patches if (p.get_gid() or "").startswith("bar-")}
    labels = {t.get_gid(): t for t in ax.texts if (t.get_gid() or "").startswith("label-")}
    return ax, bars, labels


def test_figure_ticks_sit_under_their_bars_and_the_axes_hold_every_bar_and_label(
        default_run) -> None:  # type: ignore[no-untyped-def]
    import matplotlib.pyplot as plt

    events, _ = default_run
    for e in events:
        fig = event_figure(e)
        try:
            ax, bars, labels = _drawn(fig)
            order = [a for a, _ in action_order(e)]
            centres = [[bars[f"bar-{v}-{a}"].get_x() + bars[f"bar-{v}-{a}"].get_width() / 2
                        for v in ("incremental", "baseline")] for a in order]
            assert list(ax.get_xticks()) == pytest.approx([sum(c) / 2 for c in centres])
            assert [t.get_text() for t in ax.get_xticklabels()] == order
            tallest = max(b.get_height() for b in bars.values())
            assert ax.get_ylim()[0] == 0 and ax.get_ylim()[1] > tallest
            inside = ax.get_window_extent(fig.canvas.get_renderer())
            assert labels
            for gid, t in labels.items():
                box = t.get_window_extent(fig.canvas.get_renderer())
                assert (inside.x0 <= box.x0 and box.x1 <= inside.x1 and inside.y0 <= box.y0
                        and box.y1 <= inside.y1), f"{gid} leaves the axes"
        finally:
            plt.close(fig)


def test_each_bar_shows_its_own_systems_mean_s_for_a_shared_action() -> None:
    import matplotlib.pyplot as plt

    from incsym.sim.compare import EventResult
    from incsym.sim.simulate import TrialResult

    sc = load_scenario("scenarios/yield_sign.yaml", trials=4, seed=0)

    def trials(system: str, picks: list[tuple[str, float]]) -> list[TrialResult]:
        return [TrialResult(i, system, {"sign": "yield_sign"}, "c1", s, a)  # type: ignore[arg-type]
                for i, (a, s) in enumerate(picks)]

    # both systems choose yield_in_1 twice, at different s: baseline 1 and 1, incremental 3, 4
    e = EventResult(sc, draw_worlds(sc), {
        "baseline": trials("baseline", [("yield_in_1", 1.0), ("yield_in_1", 1.0),
                                        ("proceed", 0.0), ("infeasible", 0.0)]),
        "incremental": trials("incremental", [("yield_in_1", 3.0), ("yield_in_1", 4.0),
                                              ("yield_in_4", 4.0), ("yield_in_3", 3.0)])})
    fig = event_figure(e)
    try:
        _, bars, labels = _drawn(fig)
        assert bars["bar-baseline-yield_in_1"].get_height() == 2
        assert bars["bar-incremental-yield_in_1"].get_height() == 2
        assert labels["label-baseline-yield_in_1"].get_text() == "2\ns=1"
        assert labels["label-incremental-yield_in_1"].get_text() == "2\ns=3.5"
        assert labels["label-incremental-yield_in_4"].get_text() == "1\ns=4"
    finally:
        plt.close(fig)
    # the report's rows give the same per-system mean s
    rows = report_text([e]).splitlines()
    assert "yield_in_1                  2   1.00            2   3.50" in rows


def test_the_written_figures_are_that_figure(default_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import matplotlib.pyplot as plt

    events, out = default_run
    for e in events:
        assert (out / f"{e.name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        svg = (out / f"{e.name}.svg").read_text()
        for ext in ("png", "svg"):  # no date and no tool version (the same bytes every run)
            data = (out / f"{e.name}.{ext}").read_bytes()
            for word in (b"Matplotlib v", b"matplotlib.org", b"<dc:date>", b"Software"):
                assert word not in data, (ext, word)
        for v in ("incremental", "baseline"):
            for a, _ in action_order(e):
                assert f'<g id="bar-{v}-{a}">' in svg
        fig = event_figure(e)
        try:
            for ext in ("png", "svg"):
                save_figure(fig, tmp_path / f"again.{ext}")
                assert (tmp_path / f"again.{ext}").read_bytes() == \
                    (out / f"{e.name}.{ext}").read_bytes()
        finally:
            plt.close(fig)


def test_same_seed_gives_byte_identical_files(tmp_path: Path) -> None:
    a, b = tmp_path / "a", tmp_path / "b"
    run_compare(SCENARIOS, trials=30, seed=11, out_dir=a, figures=False)
    run_compare(SCENARIOS, trials=30, seed=11, out_dir=b, figures=False)
    for f in ("results.json", "trials.csv"):
        assert (a / f).read_bytes() == (b / f).read_bytes()
    run_compare(SCENARIOS, trials=30, seed=12, out_dir=tmp_path / "c", figures=False)
    assert (a / "trials.csv").read_bytes() != (tmp_path / "c" / "trials.csv").read_bytes()


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32), st.sampled_from(SCENARIOS))
def test_paired_property_over_seeds(seed: int, path: Path) -> None:
    sc = load_scenario(path, trials=10, seed=seed)
    e = run_event(sc)
    for inc, base in zip(e.trials["incremental"], e.trials["baseline"], strict=True):
        assert inc.s is not None and base.s is not None and inc.s >= base.s


def test_derived_probabilities_by_total_probability() -> None:
    sc = load_scenario("scenarios/traffic_light.yaml")
    light = sc.spec.trees[0]
    p = sc.node_probability(light)
    assert p["traffic_light"] == pytest.approx(0.45 + 0.05 + 0.40)
    assert p["intersection"] == pytest.approx(1.0)


def test_worlds_follow_the_ground_truth_distribution() -> None:
    sc = load_scenario("scenarios/yield_sign.yaml", trials=4000, seed=1)
    worlds = draw_worlds(sc)
    share = sum(w.truth["sign"] == "yield_sign" for w in worlds) / len(worlds)
    assert abs(share - 0.60) < 0.03


def test_cli_compare_report_and_files(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["compare", "--trials", "20", "--seed", "3", "--out",
                                  str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "== traffic_light  (20 paired trials, seed 3" in r.stdout
    assert "paired difference (incremental - baseline)" in r.stdout
    assert "hard_stop / infeasible: baseline" in r.stdout
    assert (tmp_path / "results.json").exists()
    r = CliRunner().invoke(main, ["compare", "--trials", "5", "--seed", "3", "--json",
                                  "--out", str(tmp_path)])
    assert json.loads(r.stdout)["trials"] == 5


def _write_scenario(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "sc.yaml"
    spec = Path("specs/yield_sign.yaml").absolute()
    p.write_text(f"name: t\nspec: {spec}\n" + body)
    return p


GT = "ground_truth:\n  sign: {yield_sign: 1.0}\n"


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("ground_truth:\n  sign: {yield_sign: 0.5}\n", "probabilities of sign sum to 0.5"),
        ("ground_truth:\n  sign: {octagon: 1.0}\n", '"octagon" is a derived symbol'),
        ("ground_truth:\n  sign: {yield: 1.0}\n", 'unknown ground symbol "yield"'),
        ("ground_truth:\n  sign: {yield_sign: 0.5, absent: 0.5}\n",
         "must have its object in every trial"),
        (GT + "resolution:\n  sign:\n    sign_present: {4: 0.9, 3: 0.5}\n",
         "must not fall as the car gets closer"),
        (GT + "resolution:\n  sign:\n    sign_present: {4: 0.5}\n    sign_type: {4: 0.9}\n",
         "more likely resolved than sign_present"),
        (GT + "resolution:\n  sign:\n    colour: {4: 0.5}\n", 'unknown level "colour"'),
        (GT + "trials: 0\n", "expected an integer 1..1000000"),
        (GT + "colour: 3\n", 'unknown key "colour"'),
    ],
)
def test_bad_scenarios_exit_2_with_location(tmp_path: Path, body: str, message: str) -> None:
    p = _write_scenario(tmp_path, body)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(p)
    r = CliRunner().invoke(main, ["compare", str(p), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"Error: {p}:") and message in r.stderr
    assert "Traceback" not in r.output


def test_perception_the_spec_forbids_is_a_scenario_error(tmp_path: Path) -> None:
    # the spec cannot resolve the exact sign 3 cells ahead; this scenario does
    body = GT + ("resolution:\n  sign:\n    sign_present: {4: 1.0}\n    sign_type: {3: 1.0}\n"
                 "    sign_shape: {3: 1.0}\n    exact_sign: {3: 1.0}\n")
    p = _write_scenario(tmp_path, body)
    r = CliRunner().invoke(main, ["compare", str(p), "--trials", "3", "--out",
                                  str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"Error: {p}:9: resolution.sign.sign_shape: ")
    assert ("P(sign_shape resolved by distance 3) = 1, but the spec (specs/yield_sign.yaml) "
            "cannot resolve sign_shape at distance 3; it must be 0 there") in r.stderr


def test_guaranteed_levels_must_be_certain_in_the_scenario(tmp_path: Path) -> None:
    body = GT + ("resolution:\n  sign:\n    sign_present: {1: 1.0}\n    sign_type: {1: 1.0}\n"
                 "    sign_shape: {1: 1.0}\n    exact_sign: {1: 0.7, 0: 0.9}\n")
    p = _write_scenario(tmp_path, body)
    with pytest.raises(ScenarioError, match="guarantees exact_sign at distance 0; it must be 1"):
        load_scenario(p)


@pytest.mark.parametrize(("name", "message"), [("../escaped", "name must be an identifier"),
                                              ("''", "name must be an identifier")])
def test_scenario_names_are_identifiers(tmp_path: Path, name: str, message: str) -> None:
    p = tmp_path / "sc.yaml"
    spec = Path("specs/yield_sign.yaml").absolute()
    p.write_text(f"name: {name}\nspec: {spec}\n" + GT)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(p)


def test_a_second_run_from_the_cli_writes_the_same_bytes(default_run, tmp_path: Path  # type: ignore[no-untyped-def]
                                                         ) -> None:
    _events, out = default_run
    r = CliRunner().invoke(main, ["compare", *map(str, SCENARIOS), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    names = ["results.json", "trials.csv", "traffic_light.png", "traffic_light.svg",
             "yield_sign.png", "yield_sign.svg"]
    # the published set (links) and the private folder it is published from
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*names, ".incsym"])
    for name in names:
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name
    lines = r.stdout.splitlines()
    assert lines[-2] == "wrote " + ", ".join(str(tmp_path / n) for n in names)
    assert re.fullmatch(r"time \d+\.\d\ds", lines[-1])
    assert "\n".join(lines[:-2]) + "\n" == DEFAULT_REPORT


def test_listed_resolution_probabilities_are_marginals() -> None:
    from incsym.sim.compare import controller_for
    from incsym.sim.simulate import Simulator

    sc = load_scenario("scenarios/yield_sign.yaml", trials=4000, seed=5)
    sim = Simulator(sc, controller_for(sc, "incremental"))
    tree = sc.spec.trees[0]
    worlds = draw_worlds(sc)
    for level, distance, listed in (("sign_type", 3, 0.55), ("sign_shape", 2, 0.50),
                                    ("exact_sign", 1, 0.70)):
        depth = tree.levels.index(level)
        hits = 0
        for w in worlds:
            node = sim._knowledge(w, "sign", distance)
            hits += node is not None and tree.depth[node] >= min(depth, tree.depth[
                w.truth["sign"]])
        assert abs(hits / len(worlds) - listed) < 0.03, level


def test_missed_detections_hide_the_object_until_the_spec_forces_it(tmp_path: Path) -> None:
    p = _write_scenario(tmp_path, GT + "faults: {missed_detection: {sign: 0.5}}\n")
    sc = load_scenario(p, trials=200, seed=4)
    e = run_event(sc)
    worlds = draw_worlds(sc)
    missed = [w.missed["sign"] for w in worlds]
    assert 0.4 < sum(missed) / len(missed) < 0.6
    for w, inc, base in zip(worlds, e.trials["incremental"], e.trials["baseline"], strict=True):
        assert inc.s is not None and base.s is not None and inc.s >= base.s
        if w.missed["sign"]:
            # yield_sign guarantees the sign only at the sign itself
            assert inc.s == base.s == 0 and inc.chosen == "infeasible"


def test_placement_puts_objects_one_behind_the_other(tmp_path: Path) -> None:
    spec = Path("specs/traffic_light.yaml").absolute()
    p = tmp_path / "sc.yaml"
    p.write_text(f"name: later_traction\nspec: {spec}\nevent: light\n"
                 "ground_truth:\n  light: {red_light: 1.0}\n  traction: {reduced_traction: 1.0}\n"
                 "placement: {traction: 3}\n")
    sc = load_scenario(p, trials=3)
    from incsym.sim.compare import controller_for
    from incsym.sim.simulate import Simulator

    sim = Simulator(sc, controller_for(sc, "incremental"))
    res = sim.run(0, draw_worlds(sc)[0], keep_steps=True)
    cells = [(s["perception"]["light"], s["perception"]["traction"]) for s in res.steps]
    assert ("red_light@c1", "reduced_traction@c4") in cells
    assert res.first_cell == "c4" and res.chosen == "stop_in_4"


def test_a_scenario_may_embed_its_spec(tmp_path: Path) -> None:
    import yaml

    spec = yaml.safe_load(Path("specs/yield_sign.yaml").read_text())
    doc = {"name": "embedded", "spec": spec,
           "ground_truth": {"sign": {"yield_sign": 1.0}}}
    p = tmp_path / "sc.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    sc = load_scenario(p, trials=5)
    assert sc.spec.name == "yield_sign" and sc.spec.file == str(p)
    assert all(t.s == 1.0 for t in run_event(sc).trials["baseline"])
    bad = dict(doc, spec={**spec, "actions": {"names": ["go"]}})
    p.write_text(yaml.safe_dump(bad, sort_keys=False))
    with pytest.raises(ScenarioError.__mro__[1],
                       match=r'spec\.actions: missing required key "stationary"'):
        load_scenario(p)


# --- long runs: progress lines and --summary-only -----------------------------------
def test_a_long_compare_reports_progress_on_stderr_when_it_is_not_a_terminal(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from incsym.present import progress

    monkeypatch.setattr(progress, "INTERVAL", 0.0)  # every update is "long enough"
    r = CliRunner().invoke(main, ["compare", "scenarios/yield_sign.yaml", "--trials", "40",
                                  "--out", str(tmp_path), "--jobs", "1"])
    assert r.exit_code == 0, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("compare: ")]
    assert lines, r.stderr
    assert re.fullmatch(r"compare: \d+/40 trials \(\d+%\), \d+ s(, about \d+ (s|min) left)?",
                        lines[0])
    done = [int(ln.split()[1].split("/")[0]) for ln in lines]
    assert done == sorted(done) and done[-1] < 40
    assert "compare: " not in r.stdout
    q = CliRunner().invoke(main, ["compare", "scenarios/yield_sign.yaml", "--trials", "40",
                                  "--out", str(tmp_path), "-q"])
    assert q.stderr == "" and q.stdout == ""


def test_progress_lines_wait_for_the_interval() -> None:
    from incsym.present.progress import ProgressLines

    now = [0.0]
    out = io.StringIO()
    p = ProgressLines(1000, "compare", "trials", out, interval=10.0, clock=lambda: now[0])
    for _ in range(9):
        now[0] += 1.0
        p.update(10)
    assert out.getvalue() == ""  # a run shorter than the interval prints nothing
    now[0] += 1.0
    p.update(10)
    assert out.getvalue() == "compare: 100/1000 trials (10%), 10 s, about 2 min left\n"
    now[0] += 5.0
    p.update(100)
    assert out.getvalue().count("\n") == 1
    now[0] += 5.0
    p.update(900)  # the end: the report follows, no line
    assert out.getvalue().count("\n") == 1


def test_summary_only_leaves_out_the_per_trial_data(tmp_path: Path) -> None:
    full, short = tmp_path / "full", tmp_path / "short"
    runs = {}
    for out, extra in ((full, []), (short, ["--summary-only", "--json"])):
        r = CliRunner().invoke(main, ["compare", "scenarios/yield_sign.yaml", "--trials", "30",
                                      "--out", str(out), "--jobs", "1", *extra])
        assert r.exit_code == 0, r.output
        runs[out] = r.stdout
    assert (full / "trials.csv").is_file() and not (short / "trials.csv").exists()
    a = json.loads((full / "results.json").read_text())
    b = json.loads((short / "results.json").read_text())
    assert json.loads(runs[short]) == b  # --json prints the same summary-only document
    sa, sb = a["events"][0]["systems"], b["events"][0]["systems"]
    for v in ("baseline", "incremental"):
        assert len(sa[v]["s"]) == len(sa[v]["chosen"]) == 30
        assert "s" not in sb[v] and "chosen" not in sb[v]
        assert {k: x for k, x in sa[v].items() if k not in ("s", "chosen")} == sb[v]
    assert a["events"][0]["paired_difference"] == b["events"][0]["paired_difference"]

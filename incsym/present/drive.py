"""`incsym drive`'s files and report: results.json, episodes.csv, the figures, the text.

The same shape as `compare`'s: per system counts, and mean, median and 95%
interval (`incsym.sim.stats`) of each measure; the paired differences
(incremental - baseline) episode by episode. Nothing in the files depends on
the run's timing or parallelism, so the same seed gives the same bytes.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.drive.metrics import MEASURES, OUTCOMES, paired, system_summary, values
from incsym.drive.run import SYSTEMS, DriveResult
from incsym.sim.stats import small_sample_warning

#: Paired differences reported (measure, the bound of its interval or None).
PAIRED = ("s_m", "time_to_pass", "wait", "peak_decel", "peak_jerk")
COLOURS = {"incremental": "#1f77b4", "baseline": "0.45"}
LABELS = {"incremental": "incremental (ours)", "baseline": "baseline"}


def warnings(res: DriveResult) -> list[str]:
    """What a reader of the statistics should be told."""
    out = []
    w = small_sample_warning(res.world.episodes)
    if w:
        out.append(w.replace("trials", "episodes").replace("--trials", "--episodes"))
    if res.net_error:
        out.append(f"the network could not be built, so no episode ran: {res.net_error}")
    return out


def failures(res: DriveResult) -> list[dict[str, Any]]:
    """Every run that did not pass, with its reason (never dropped)."""
    return [{"episode": r.episode, "system": v, "outcome": r.outcome, "reason": r.reason}
            for i in range(len(res.runs[SYSTEMS[0]])) for v in SYSTEMS
            if (r := res.runs[v][i]).outcome != "passed"]


def results_json(res: DriveResult) -> str:
    """The results.json of a drive (docs/drive.md lists its keys)."""
    dw = res.world
    h = dw.horizon_m
    systems = {v: system_summary(res.runs[v], h) | {"s_m_values": values(res.runs[v], "s_m")}
               for v in SYSTEMS}
    diff = {k: paired(res.runs["incremental"], res.runs["baseline"], k,
                      h if k == "s_m" else math.inf) for k in PAIRED}
    payload = {
        "incsym_version": __version__,
        "sumo_version": res.sumo_version,
        "backend": res.backend,
        "name": dw.name,
        "scenario": dw.file,
        "spec": dw.scenario.spec.file,
        "episodes": dw.episodes,
        "seed": dw.seed,
        "world": {"cell_length_m": dw.cell_length, "step_length_s": dw.step_length,
                  "junction": dw.junction.type, "speed_limit_mps": dw.road.speed_limit,
                  "cells": [{"name": c.name, "from_m": c.lo, "to_m": c.hi} for c in dw.cells],
                  "flows_vehs_per_hour": [f.vehs_per_hour for f in dw.traffic]},
        "s_range_m": [0.0, h],
        "warnings": warnings(res),
        "systems": systems,
        "paired_difference": diff,
        "failures": failures(res),
        "figure_episode": res.figure_episode,
    }
    from incsym.jsondoc import dumps

    return dumps("drive", payload)


CSV_FIELDS = ("episode", "system", "truth", "outcome", "reason", "collisions", "red_violation",
              "stop_violation", "crossed_on", "min_gap", "conflict", "time_to_pass", "wait",
              "s_m", "s_cells", "first_cell", "chosen", "peak_decel", "peak_jerk", "decisions",
              "steps")


def episodes_csv(res: DriveResult) -> str:
    """One row per episode and system."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_FIELDS)
    for i in range(len(res.runs[SYSTEMS[0]])):
        for v in SYSTEMS:
            row = res.runs[v][i].row()
            row["truth"] = ";".join(f"{k}={val}" for k, val in row["truth"].items())
            w.writerow(["" if row[k] is None else _cell(row[k]) for k in CSV_FIELDS])
    return buf.getvalue()


def _cell(v: Any) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return f"{v:g}" if abs(v) >= 1e-4 or v == 0 else f"{v:.6f}"
    return str(v)


def _fmt(x: float | None, digits: int = 2) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _ci(ci: list[float | None] | None) -> str:
    if ci is None:
        return "-"
    lo, hi = ci
    return f"[{'-inf' if lo is None else _fmt(lo)}, {'inf' if hi is None else _fmt(hi)}]"


def report_text(res: DriveResult, every_failure: bool = False) -> str:
    """The terminal report (the first 10 failed runs, or every one)."""
    dw = res.world
    lines = [f"== {dw.name}  ({dw.episodes} paired episodes in SUMO {res.sumo_version}, seed "
             f"{dw.seed}; {dw.junction.type}, cells of {dw.cell_length:g} m; spec "
             f"{dw.scenario.spec.file})"]
    lines += [f"warning: {w}" for w in warnings(res)]
    summ = {v: system_summary(res.runs[v], dw.horizon_m) for v in SYSTEMS}
    lines.append(f"{'':<24}" + "".join(f"{v:>14}" for v in SYSTEMS))
    rows = [("passed", "passed"), ("collisions", "collisions"),
            ("red-light violations", "red_violations"),
            ("stop-sign violations", "stop_violations"),
            (f"conflicts (gap < {dw.conflict_gap:g} s)", "conflicts"),
            ("no answer", "no_answer"), ("SUMO failures", "sumo_error"),
            ("timeouts", "timeout")]
    for label, key in rows:
        lines.append(f"{label:<24}" + "".join(f"{summ[v]['counts'][key]:>14}" for v in SYSTEMS))
    lines.append(f"{'measure':<24}{'system':>14}{'mean':>9}{'median':>9}  95% CI")
    for key, unit in MEASURES:
        for v in SYSTEMS:
            st = summ[v][key]
            name = f"{key} ({unit})" if v == SYSTEMS[0] else ""
            lines.append(f"{name:<24}{v:>14}{_fmt(st['mean']):>9}{_fmt(st['median']):>9}  "
                         f"{_ci(st['ci95'])}{'' if st['n'] else '  (none)'}")
    h = dw.horizon_m
    for key in PAIRED:
        d = paired(res.runs["incremental"], res.runs["baseline"], key,
                   h if key == "s_m" else math.inf)
        if not d["n"]:
            continue
        unit = dict(MEASURES)[key]
        line = (f"paired {key} (incremental - baseline): mean {_fmt(d['mean'])} {unit}  "
                f"95% CI {_ci(d['ci95'])}")
        if key == "s_m":
            line += (f"; incremental ahead in {d['ahead']}, equal in {d['equal']}, behind in "
                     f"{d['behind']} episodes")
        lines.append(line)
    failed = failures(res)
    shown = failed if every_failure else failed[:10]
    for f in shown:
        lines.append(f"episode {f['episode']} ({f['system']}): {f['outcome']}: {f['reason']}")
    more = len(failed) - len(shown)
    if more > 0:
        lines.append(f"... and {more} more failed runs (episodes.csv lists them all)")
    return "\n".join(lines) + "\n"


# --- figures ---------------------------------------------------------------------------
def speed_figure(res: DriveResult) -> Any:
    """Speed against distance to the line, both cars of one episode, the knowledge shaded.

    One panel per car (incremental on top); the background of each is shaded
    by the depth of its knowledge of the event tree at that distance; the
    other car's speed is drawn thin for comparison; a dashed line marks `s`.
    Artists carry gids (``speed-<system>``, ``s-<system>``, ``level-<system>-<i>``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dw = res.world
    tree = next(t for t in dw.scenario.spec.trees if t.name == dw.event)
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 4.8), sharex=True)
    shades = plt.get_cmap("Blues")
    right = -(dw.vehicle.length + 10.0)
    left = dw.horizon_m + dw.cell_length
    for ax, v in zip(axes, ("incremental", "baseline"), strict=True):
        run = res.traces[v]
        rows = [r for r in run.trace if right <= r[1] <= left]
        xs = [r[1] for r in rows]
        # knowledge: spans of equal depth
        start = 0
        for i in range(1, len(rows) + 1):
            if i == len(rows) or rows[i][4] != rows[start][4]:
                node = rows[start][4]
                if node:
                    depth = tree.depth[node]
                    end = rows[i][1] if i < len(rows) else rows[i - 1][1]
                    ax.axvspan(rows[start][1], end, color=shades(
                        0.08 + 0.4 * depth / max(1, tree.height)), lw=0, zorder=0,
                        gid=f"level-{v}-{start}", label=tree.levels[depth])
                start = i
        other = "baseline" if v == "incremental" else "incremental"
        orows = [r for r in res.traces[other].trace if right <= r[1] <= left]
        ax.plot([r[1] for r in orows], [r[2] for r in orows], color="0.6", lw=0.8, ls=":",
                label=LABELS[other])
        ax.plot(xs, [r[2] for r in rows], color=COLOURS[v], lw=1.8, gid=f"speed-{v}",
                label=LABELS[v], zorder=3)
        if run.s_m is not None:
            ax.axvline(run.s_m, color=COLOURS[v], ls="--", lw=1, gid=f"s-{v}")
            ax.text(run.s_m, dw.road.speed_limit * 1.12, f" s = {run.s_m:.1f} m",
                    fontsize=7, va="top", ha="left")
        for c in dw.cells:
            ax.axvline(c.lo, color="0.85", lw=0.6, zorder=0)
        ax.axvline(0.0, color="0.2", lw=1.2)
        ax.set_ylim(0, dw.road.speed_limit * 1.18)
        ax.set_ylabel("speed (m/s)")
        ax.set_title(f"{LABELS[v]}: {run.chosen} (episode {run.episode})", fontsize=9)
        handles, labels = ax.get_legend_handles_labels()
        seen: dict[str, Any] = {}
        for hd, lb in zip(handles, labels, strict=True):
            seen.setdefault(lb, hd)
        ax.legend(seen.values(), seen.keys(), fontsize=7, frameon=False, loc="lower left",
                  ncol=3)
        ax.spines[["top", "right"]].set_visible(False)
    axes[1].set_xlim(left, right)
    axes[1].set_xlabel("distance to the stop line (m); the car drives to the right")
    top = axes[0].secondary_xaxis("top")
    top.set_xticks([(c.lo + c.hi) / 2 for c in dw.cells], [c.name for c in dw.cells],
                   fontsize=7)
    truth = ", ".join(f"{k} = {val}" for k, val in res.traces["baseline"].truth.items())
    fig.suptitle(f"{dw.name} in SUMO, the knowledge of {tree.name} shaded ({truth})",
                 fontsize=10)
    fig.tight_layout()
    return fig


def metrics_figure(res: DriveResult) -> Any:
    """The distribution of each measure per system (box plots with every episode's point)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = [(k, u) for k, u in MEASURES]
    fig, axes = plt.subplots(1, len(keys), figsize=(2.0 * len(keys) + 1.0, 3.2))
    for ax, (k, unit) in zip(axes, keys, strict=True):
        data = [values(res.runs[v], k) for v in SYSTEMS]
        for i, (v, xs) in enumerate(zip(SYSTEMS, data, strict=True)):
            if xs:
                box = ax.boxplot([xs], positions=[i], widths=0.5, patch_artist=True,
                                 showfliers=False)
                box["boxes"][0].set(facecolor="white" if v == "baseline" else COLOURS[v],
                                    edgecolor=COLOURS[v], alpha=0.6,
                                    gid=f"box-{k}-{v}")
                jitter = [i + 0.18 * (((j * 7919) % 13) / 12 - 0.5) for j in range(len(xs))]
                ax.scatter(jitter, xs, s=5, color=COLOURS[v], zorder=3, gid=f"points-{k}-{v}")
        ax.set_xticks(range(len(SYSTEMS)), [s[:4] + "." for s in SYSTEMS], fontsize=7)
        ax.set_title(f"{k} ({unit})", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.spines[["top", "right"]].set_visible(False)
    fig.suptitle(f"{res.world.name} in SUMO: {res.world.episodes} paired episodes",
                 fontsize=10)
    fig.tight_layout()
    return fig


def write_figures(res: DriveResult, out_dir: Path) -> list[Path]:
    """`<name>-speed` and `<name>-metrics`, each as .png and .svg, into `out_dir`."""
    import matplotlib.pyplot as plt

    from incsym.figures import save_figure

    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    figs = [("metrics", metrics_figure(res))] if any(res.runs.values()) else []
    if res.traces:
        figs.insert(0, ("speed", speed_figure(res)))
    for tag, fig in figs:
        try:
            for ext in ("png", "svg"):
                final = out_dir / f"{res.world.name}-{tag}.{ext}"
                save_figure(fig, final)
                paths.append(final)
        finally:
            plt.close(fig)
    return paths


def write_outputs(res: DriveResult, out_dir: Path, figures: bool = True) -> list[Path]:
    """results.json, episodes.csv and the figures, published as one output set."""
    from incsym.atomic import OutputSet

    out = OutputSet(out_dir, "drive")
    try:
        out.write_text("results.json", results_json(res))
        out.write_text("episodes.csv", episodes_csv(res))
        if figures:
            for p in write_figures(res, out.run):
                out.path(p.name)
        return out.publish()
    finally:
        if not out.published:
            out.discard()


__all__ = ["OUTCOMES", "episodes_csv", "report_text", "results_json", "write_outputs"]

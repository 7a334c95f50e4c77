"""The sweep's files (sweep.csv, sweep.json, one figure per parameter) and its report.

Nothing in them depends on the executor, the number of workers or the time
taken (those go to the terminal only), so two runs with the same arguments
give the same bytes.
"""

from __future__ import annotations

import csv
import io
import itertools
import re
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import OutputSet
from incsym.figures import S_MEANING, save_figure
from incsym.sweep.params import show, show_value
from incsym.sweep.points import PointResult
from incsym.sweep.run import SweepResult
from incsym.sweep.work import SYSTEMS

CSV_COLUMNS = ("point", "status", "system", "trials", "mean_s", "ci95_low", "ci95_high",
               "median_s", "paired_difference", "paired_ci95_low", "paired_ci95_high",
               "actions", "reason")


#: The extra columns of a drive sweep (before `reason`): per system, runs with a collision,
#: a red-light or stop-sign violation, a conflict, a failure (SUMO, no answer, timeout),
#: and the mean time to pass.
DRIVE_COLUMNS = ("collisions", "red_violations", "stop_violations", "conflicts", "failures",
                 "mean_time_to_pass")


def _drive_cells(sy: dict[str, Any]) -> list[str]:
    c = sy["counts"]
    ttp = sy["time_to_pass"]["mean"]
    return [str(c["collisions"]), str(c["red_violations"]), str(c["stop_violations"]),
            str(c["conflicts"]), str(c["no_answer"] + c["sumo_error"] + c["timeout"]),
            "" if ttp is None else _num(ttp)]


#: The columns on the time waited at the line, for a scenario with a world that changes.
WAIT_COLUMNS = ("mean_wait", "wait_ci95_low", "wait_ci95_high", "max_wait")


def _waits(res: SweepResult) -> bool:
    """Whether the sweep's files carry the time waited (a scenario with dynamics)."""
    return res.kind != "drive" and any(p.ok and p.scenario is not None and p.scenario.dynamics
                                       for p in res.points)


def _num(x: float) -> str:
    return f"{x:.6f}".rstrip("0").rstrip(".") if x != int(x) else f"{int(x)}"


def sweep_csv(res: SweepResult) -> str:
    """One row per point and system (one row for an invalid point), the parameters first."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    keys = [p.key for p in res.params]
    drive = res.kind == "drive"
    waits = _waits(res)
    extra = (*(DRIVE_COLUMNS if drive else ()), *(WAIT_COLUMNS if waits else ()))
    w.writerow([CSV_COLUMNS[0], *keys, *res.complements, *CSV_COLUMNS[1:-1], *extra,
                CSV_COLUMNS[-1]])
    for p in res.points:
        vals = [v if isinstance(v, str) else _num(float(v))
                for v in (*(p.values[k] for k in keys), *(p.derived[k] for k in res.complements))]
        if not p.ok:
            w.writerow([p.index, *vals, "invalid", *[""] * (10 + len(extra)), p.reason])
            continue
        st = p.stats()
        d = st["paired_difference"]
        for v in SYSTEMS:
            sy = st[v]
            acts = ";".join(f"{a}={n}" for a, n in sy["actions"].items())
            n = sy["episodes"] if drive else len(p.s[v])
            w.writerow([p.index, *vals, "ok", v, n, _num(sy["mean_s"]),
                        _num(sy["ci95_s"][0]), _num(sy["ci95_s"][1]), _num(sy["median_s"]),
                        _num(d["mean"]), _num(d["ci95"][0]), _num(d["ci95"][1]), acts,
                        *(_drive_cells(sy) if drive else ()),
                        *([_num(sy["mean_wait"]), _num(sy["ci95_wait"][0]),
                           _num(sy["ci95_wait"][1]), sy["max_wait"]] if waits else []), ""])
    return buf.getvalue()


def _point_json(p: PointResult) -> dict[str, Any]:
    out: dict[str, Any] = {"point": p.index, "values": dict(p.values),
                           "status": "ok" if p.ok else "invalid"}
    if p.derived:
        out["complements"] = dict(p.derived)
    if not p.ok:
        out["reason"] = p.reason
        return out
    st = p.stats()
    out["systems"] = {v: st[v] for v in SYSTEMS}
    out["paired_difference"] = st["paired_difference"]
    out["s_range"] = st["s_range"]
    return out


def sweep_json(res: SweepResult) -> str:
    """The sweep.json contract: the run's settings and every point (see docs/sweep.md)."""
    if res.kind == "drive":
        runs: dict[str, Any] = {
            "kind": "drive", "episodes": res.trials,
            "seed": res.seed, "s_unit": "m",
            "seeds": "episode i of every point draws from random.Random(episode_seed(seed, "
                     "i)), episode_seed = first 8 bytes of SHA-256(\"incsym-drive/<seed>/"
                     "<i>\"); both cars of an episode share its draws"}
    else:
        runs = {"trials": res.trials, "seed": res.seed,
                "seeds": "trial i of every point draws from random.Random(trial_seed(seed, "
                         "i)), trial_seed = first 8 bytes of SHA-256(\"incsym-sweep/<seed>/"
                         "<i>\")"}
    payload = {
        "incsym_version": __version__,
        "scenario": res.scenario_file,
        "name": res.name,
        **runs,
        "params": [{"key": p.key, "values": list(p.values)} for p in res.params],
        "complements": list(res.complements),
        "points": [_point_json(p) for p in res.points],
    }
    from incsym.jsondoc import dumps

    return dumps("sweep", payload)


def report_text(res: SweepResult) -> str:
    """The terminal table: per point, each system's mean s and interval, the difference."""
    drive = res.kind == "drive"
    each = f"{res.trials} paired episodes each in SUMO, s in metres" if drive else \
        f"{res.trials} paired trials each"
    lines = [f"sweep {res.name}: {len(res.params)} parameter"
             f"{'s' if len(res.params) != 1 else ''}, {len(res.points)} points, "
             f"{each}, seed {res.seed}"]
    for p in res.points:
        head = f"  {p.index:>3}  {show(p.values)}"
        if p.derived:
            head += f" ({show(p.derived)})"
        if not p.ok:
            lines.append(f"{head}  invalid: {p.reason}")
            continue
        st = p.stats()
        cells = [f"{v} {st[v]['mean_s']:.2f} [{st[v]['ci95_s'][0]:.2f}, "
                 f"{st[v]['ci95_s'][1]:.2f}]" for v in SYSTEMS]
        d = st["paired_difference"]
        tail = ""
        if drive:
            unsafe = [_drive_cells(st[v])[:3] for v in SYSTEMS]
            tail = "  collisions/red/stop " + "  ".join(
                f"{v} {'/'.join(u)}" for v, u in zip(SYSTEMS, unsafe, strict=True))
        waited = "".join(f"  {v} waited {st[v]['mean_wait']:.2f}" for v in SYSTEMS
                         if "mean_wait" in st[v])
        lines.append(f"{head}  {'  '.join(cells)}  difference {d['mean']:.2f} "
                     f"[{d['ci95'][0]:.2f}, {d['ci95'][1]:.2f}]{waited}{tail}")
    bad = sum(not p.ok for p in res.points)
    if bad:
        lines.append(f"{bad} of {len(res.points)} points invalid (see above)")
    return "\n".join(lines) + "\n"


STYLE: dict[str, dict[str, Any]] = {
    "incremental": {"color": "#1f77b4", "marker": "o", "linestyle": "-"},
    "baseline": {"color": "0.35", "marker": "s", "linestyle": "--"},
}


def figure_name(key: str) -> str:
    """The figure file's stem for parameter `key`."""
    return "sweep-" + re.sub(r"[^A-Za-z0-9_.-]", "_", key)


#: Markers of the series of one system, one per value of the other parameters.
GROUP_MARKERS = ("o", "^", "s", "D", "v", "P", "X", "*")


def param_figure(res: SweepResult, key: str) -> Any:
    """Mean s against one parameter, with 95% bands, one line per system (and per value
    of the other parameters).

    With other parameters, each of their values is a group of series: its own
    marker, and its points shifted sideways a little (at most a fifth of the
    smallest gap between two x values, in all), so series with equal values
    do not hide each other; the legend stands outside the axes, right of them.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    others = [p.key for p in res.params if p.key != key]
    groups: dict[tuple[Any, ...], list[PointResult]] = {}
    for p in res.points:
        groups.setdefault(tuple(p.values[k] for k in others), []).append(p)
    prm = next(p for p in res.params if p.key == key)
    words = any(isinstance(v, str) for v in prm.values)  # categories, in the order given

    def x_of(v: Any) -> float:
        return float(prm.values.index(v)) if words else float(v)

    xs_all = sorted({x_of(v) for v in prm.values})
    gaps = [b - a for a, b in itertools.pairwise(xs_all) if b > a]
    spread = 0.2 * min(gaps) if gaps and len(groups) > 1 else 0.0
    fig, ax = plt.subplots(figsize=(5.6 + (2.4 if others else 0.0), 3.8))
    if words:
        ax.set_xticks(range(len(prm.values)), [str(v) for v in prm.values])
    n = len(groups)
    for gi, (gkey, pts) in enumerate(groups.items()):
        good = [p for p in pts if p.ok]
        if not good:
            continue
        shift = spread * (gi / (n - 1) - 0.5) if n > 1 else 0.0
        xs = [x_of(p.values[key]) + shift for p in good]
        sts = [p.stats() for p in good]
        suffix = (" (" + ", ".join(f"{k}={show_value(v)}"
                                   for k, v in zip(others, gkey, strict=True))
                  + ")") if others else ""
        marker = GROUP_MARKERS[gi % len(GROUP_MARKERS)] if others else None
        for v in SYSTEMS:
            ys = [st[v]["mean_s"] for st in sts]
            lo = [st[v]["ci95_s"][0] for st in sts]
            hi = [st[v]["ci95_s"][1] for st in sts]
            style = dict(STYLE[v], **({"marker": marker} if marker else {}))
            line, = ax.plot(xs, ys, label=f"{v}{suffix}", **style)
            line.set_gid(f"line-{v}-{gi}")
            band = ax.fill_between(xs, lo, hi, color=STYLE[v]["color"],
                                   alpha=0.18 / (1 + 0.5 * gi), linewidth=0)
            band.set_gid(f"band-{v}-{gi}")
    ax.set_xlabel(key)
    drive = res.kind == "drive"
    ax.set_ylabel("mean s in metres (95% CI)" if drive else "mean s (95% CI)")
    what = "paired episodes in SUMO" if drive else "paired trials"
    ax.set_title(f"{res.name}: {res.trials} {what} per point, seed {res.seed}\n"
                 f"{S_MEANING}", fontsize=8)
    if others:
        ax.legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  borderaxespad=0.0)
    else:
        ax.legend(fontsize=7, frameon=False)
    ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    return fig


def write_outputs(res: SweepResult, out_dir: Path) -> list[Path]:
    """sweep.csv, sweep.json and the figures, published together as the output set `sweep`."""
    import matplotlib.pyplot as plt

    with OutputSet(out_dir, "sweep") as out:
        out.write_text("sweep.csv", sweep_csv(res))
        out.write_text("sweep.json", sweep_json(res))
        for prm in res.params:
            fig = param_figure(res, prm.key)
            try:
                for ext in ("png", "svg"):
                    save_figure(fig, out.path(f"{figure_name(prm.key)}.{ext}"))
            finally:
                plt.close(fig)
        return out.publish()

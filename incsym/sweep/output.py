"""The sweep's files (sweep.csv, sweep.json, one figure per parameter) and its report.

Nothing in them depends on the executor, the number of workers or the time
taken (those go to the terminal only), so two runs with the same arguments
give the same bytes.
"""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import OutputSet
from incsym.figures import save_figure
from incsym.sweep.params import show, show_value
from incsym.sweep.run import PointResult, SweepResult
from incsym.sweep.work import SYSTEMS

CSV_COLUMNS = ("point", "status", "system", "trials", "mean_s", "ci95_low", "ci95_high",
               "median_s", "paired_difference", "paired_ci95_low", "paired_ci95_high",
               "actions", "reason")


#: The columns on the time waited at the line, for a scenario with a world that changes.
WAIT_COLUMNS = ("mean_wait", "wait_ci95_low", "wait_ci95_high", "max_wait")


def _waits(res: SweepResult) -> bool:
    """Whether the sweep's files carry the time waited (a scenario with dynamics)."""
    return any(p.ok and p.scenario is not None and p.scenario.dynamics for p in res.points)


def _num(x: float) -> str:
    return f"{x:.6f}".rstrip("0").rstrip(".") if x != int(x) else f"{int(x)}"


def sweep_csv(res: SweepResult) -> str:
    """One row per point and system (one row for an invalid point), the parameters first."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    keys = [p.key for p in res.params]
    waits = _waits(res)
    w.writerow([CSV_COLUMNS[0], *keys, *res.complements, *CSV_COLUMNS[1:-1],
                *(WAIT_COLUMNS if waits else ()), CSV_COLUMNS[-1]])
    for p in res.points:
        vals = [v if isinstance(v, str) else _num(float(v))
                for v in (*(p.values[k] for k in keys), *(p.derived[k] for k in res.complements))]
        if not p.ok:
            w.writerow([p.index, *vals, "invalid", "", "", "", "", "", "", "", "", "", "",
                        *([""] * len(WAIT_COLUMNS) if waits else []), p.reason])
            continue
        st = p.stats()
        d = st["paired_difference"]
        for v in SYSTEMS:
            sy = st[v]
            acts = ";".join(f"{a}={n}" for a, n in sy["actions"].items())
            w.writerow([p.index, *vals, "ok", v, len(p.s[v]), _num(sy["mean_s"]),
                        _num(sy["ci95_s"][0]), _num(sy["ci95_s"][1]), _num(sy["median_s"]),
                        _num(d["mean"]), _num(d["ci95"][0]), _num(d["ci95"][1]), acts,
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
    payload = {
        "incsym_version": __version__,
        "scenario": res.scenario_file,
        "name": res.name,
        "trials": res.trials,
        "seed": res.seed,
        "seeds": "trial i of every point draws from random.Random(trial_seed(seed, i)), "
                 "trial_seed = first 8 bytes of SHA-256(\"incsym-sweep/<seed>/<i>\")",
        "params": [{"key": p.key, "values": list(p.values)} for p in res.params],
        "complements": list(res.complements),
        "points": [_point_json(p) for p in res.points],
    }
    return json.dumps(payload, indent=2) + "\n"


def report_text(res: SweepResult) -> str:
    """The terminal table: per point, each system's mean s and interval, the difference."""
    lines = [f"sweep {res.name}: {len(res.params)} parameter"
             f"{'s' if len(res.params) != 1 else ''}, {len(res.points)} points, "
             f"{res.trials} paired trials each, seed {res.seed}"]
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
        waited = "".join(f"  {v} waited {st[v]['mean_wait']:.2f}" for v in SYSTEMS
                         if "mean_wait" in st[v])
        lines.append(f"{head}  {'  '.join(cells)}  difference {d['mean']:.2f} "
                     f"[{d['ci95'][0]:.2f}, {d['ci95'][1]:.2f}]{waited}")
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


def param_figure(res: SweepResult, key: str) -> Any:
    """Mean s against one parameter, with 95% bands, one line per system (and per value
    of the other parameters)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    others = [p.key for p in res.params if p.key != key]
    groups: dict[tuple[Any, ...], list[PointResult]] = {}
    for p in res.points:
        groups.setdefault(tuple(p.values[k] for k in others), []).append(p)
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    shades = [1.0, 0.6, 0.35, 0.2]
    prm = next(p for p in res.params if p.key == key)
    words = any(isinstance(v, str) for v in prm.values)  # categories, in the order given

    def x_of(v: Any) -> float:
        return float(prm.values.index(v)) if words else float(v)

    if words:
        ax.set_xticks(range(len(prm.values)), [str(v) for v in prm.values])
    for gi, (gkey, pts) in enumerate(groups.items()):
        good = [p for p in pts if p.ok]
        if not good:
            continue
        xs = [x_of(p.values[key]) for p in good]
        sts = [p.stats() for p in good]
        suffix = (" (" + ", ".join(f"{k}={show_value(v)}"
                                   for k, v in zip(others, gkey, strict=True))
                  + ")") if others else ""
        alpha = shades[gi % len(shades)]
        for v in SYSTEMS:
            ys = [st[v]["mean_s"] for st in sts]
            lo = [st[v]["ci95_s"][0] for st in sts]
            hi = [st[v]["ci95_s"][1] for st in sts]
            line, = ax.plot(xs, ys, label=f"{v}{suffix}", alpha=max(alpha, 0.5), **STYLE[v])
            line.set_gid(f"line-{v}-{gi}")
            band = ax.fill_between(xs, lo, hi, color=STYLE[v]["color"], alpha=0.18 * alpha,
                                   linewidth=0)
            band.set_gid(f"band-{v}-{gi}")
    ax.set_xlabel(key)
    ax.set_ylabel("mean s (95% CI)")
    ax.set_title(f"{res.name}: {res.trials} paired trials per point, seed {res.seed}",
                 fontsize=9)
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

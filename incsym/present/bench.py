"""What `incsym bench` writes: results.json, the table (RESULTS.md) and the plot (time
against reachable states, log-log), from the measurements of `incsym.bench.run`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from incsym.bench.measure import STAGES


def _s(x: float | None) -> str:
    return "-" if x is None else f"{x:.3f}"


def _ms(x: float | None) -> str:
    return "-" if x is None else f"{1000 * x:.1f}"


def _bytecode_line(m: dict[str, Any]) -> str:
    bc = m.get("bytecode")
    if not bc:
        return ""
    return (f" New processes load incsym from up-to-date bytecode for {bc['fresh']} of its "
            f"{bc['modules']} modules (a wheel install ships bytecode for all).")


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            *("| " + " | ".join(r) + " |" for r in rows)]


def _family_rows(rows: list[dict[str, Any]]) -> list[str]:
    head = ["case", "nodes", "bits", "reachable", "strategy", *(f"{s} ms" for s in STAGES),
            "synthesis ms (CPU)", "vacuity+verify ms (CPU)", "CLI s (CPU)", "peak RSS MB",
            "slugs s (CPU)", "CLI / slugs (CPU)"]
    body = []
    for c in rows:
        sl = c.get("slugs")
        ratio = "-" if not sl or not sl["cpu_s"] else f"{c['cli']['cpu_s'] / sl['cpu_s']:.2f}"
        body.append([
            c["name"], str(c["tree_nodes"]), str(c["bits"]), str(c["reachable_states"]),
            str(c["strategy_nodes"]), *(_ms(c["stages"][s]["wall_s"]) for s in STAGES),
            f"{_ms(c['synthesis']['wall_s'])} ({_ms(c['synthesis']['cpu_s'])})",
            f"{_ms(c['checks']['wall_s'])} ({_ms(c['checks']['cpu_s'])})",
            f"{_s(c['cli']['wall_s'])} ({_s(c['cli']['cpu_s'])})", f"{c['peak_rss_mb']:.0f}",
            "-" if not sl else f"{_s(sl['wall_s'])} ({_s(sl['cpu_s'])})", ratio])
    return _table(head, body)


def _exponent_line(what: str, exps: dict[str, Any]) -> str:
    return (f"Fitted exponents of CPU time in {what} (least squares of log t on log x): " +
            ", ".join(f"{k} {v:.2f}" for k, v in exps.items() if v is not None))


def markdown(r: dict[str, Any], plot_name: str) -> str:
    """RESULTS.md: the targets first, then every measurement."""
    m = r["machine"]
    lines = [
        f"# incsym bench ({r['plan']} plan), incsym {r['incsym_version']}",
        "",
        f"Run {r['started']} on {m['cores']} cores ({m['platform']}, Python {m['python']}); "
        f"load average at start {m['load_average_start'][0]:.2f}, at end "
        f"{m['load_average_end'][0]:.2f}. Times are medians; wall time with CPU time "
        "beside it, measured side by side in this one run. On a shared machine wall "
        "times are noisy: compare CPU times and ratios." + _bytecode_line(m),
        "",
        "In process: a fresh worker process per case, one warm-up run, then the median of "
        "the repeats. `synthesis` = translate + build + solve + strategy; `CLI` = `incsym "
        "synth FILE` in a new process (load, translate, solve, strategy, vacuity, verify, "
        "save).",
        "",
        "## Targets (issues 9 and 22)",
        "",
        *_table(["#", "target", "measured", "met"],
                [[t["id"], t["target"], t["measured"],
                  {True: "yes", False: "**no**", None: "n/a"}[t["met"]]]
                 for t in r["targets"]]),
        "",
        "## Family cases P(H, L, b, K)",
        "",
        *_family_rows(r["cases"]),
        "",
    ]
    if r.get("tulip"):
        lines += ["## TuLiP's enumerated path (tulip.synth.synthesize to a MealyMachine)", "",
                  "In a fresh process after a warm-up synthesis (TuLiP's parser tables built), "
                  "against incsym's in-process synthesis of the same spec.", ""]
        body = []
        for t in r["tulip"]:
            if t["finished"]:
                body.append([t["name"], f"{t['wall_s']:.2f} ({t['cpu_s']:.2f})",
                             str(t["mealy_states"]), _ms(t["incsym_synthesis_s"]),
                             f"{t['ratio']:g}x"])
            else:
                body.append([t["name"], f"> {t['cap_s']:g} (cap)", "-",
                             _ms(t["incsym_synthesis_s"]), f"> {t['ratio_at_least']:g}x"])
        lines += [*_table(["case", "TuLiP s (CPU)", "Mealy states", "incsym synthesis ms",
                           "ratio"], body), ""]
    hs = r["h_series"]
    f = hs["family"]
    lines += [f"## H series (L{f['L']} b{f['b']} K{f['K']})", "", *_family_rows(hs["rows"]), "",
              "Fitted exponents of time in H (least squares of log t on log H): " +
              ", ".join(f"{k} {v:.2f}" for k, v in hs["exponents"].items() if v is not None),
              ""]
    ls = r["l_series"]
    f = ls["family"]
    lines += [f"## L series (H{f['H']} b{f['b']} K{f['K']})", "", *_family_rows(ls["rows"]), ""]
    if ls.get("exponents_in_tree_nodes"):
        lines += [_exponent_line("the number of tree nodes", ls["exponents_in_tree_nodes"]),
                  ""]
    for ks in r.get("k_series", []):
        f = ks["family"]
        lines += [f"## Crowded series P({f['H']}, {f['L']}, {f['b']}, K)", "",
                  "K objects of the tree in view at once. `incsym synth` and slugs "
                  "`--symbolicStrategy` on the same game in new processes, by turns.", "",
                  *_family_rows(ks["rows"]), "", _exponent_line("K", ks["exponents"]) +
                  (f"; fastest stage: {ks['fastest_stage']}" if ks.get("fastest_stage")
                   else ""), ""]
    lines += ["## Controller steps", "",
              "`Controller.step` on distinct (state, perception) pairs from random walks of "
              "the closed loop; every call is a real evaluation (compiled strategy, no memo). "
              "`BDD path` is the same step through CUDD operations (the fallback).", "",
              *_table(["controller", "distinct inputs", "median us", "p99 us",
                       "BDD path median us", "strategy nodes"],
                      [[s["controller"], str(s["distinct_inputs"]), f"{s['median_us']:.2f}",
                        f"{s['p99_us']:.2f}", f"{s['bdd_path_median_us']:.1f}",
                        str(s["strategy_nodes"])] for s in r["steps"]]), ""]
    coded = [s for s in r["steps"] if s.get("code")]
    if coded:
        lines += ["Exported code (`incsym export`) on the same pairs: the C step "
                  "(`cc -std=c99 -O2`; blocks of up to 32 steps in a shuffled order timed "
                  "with `clock_gettime`, per step) and the Python module's step (each call "
                  "timed alone, as `Controller.step`).", "",
                  *_table(["controller", "Controller.step median us", "C median ns",
                           "C p99 ns", "Python median us", "Python p99 us"],
                          [[s["controller"], f"{s['median_us']:.2f}",
                            *_code_cells(s["code"])] for s in coded]), ""]
    tr = r["trials"]
    jobs = [k for k in tr if k.startswith("plain_jobs_")]
    lines += [f"## Paired trials in process ({tr['trials']} trials, {tr['scenario']})", "",
              "Plain stepping (every step evaluated and checked) on one and on all cores, and "
              "the simulator with its exact memos; CPU includes the worker processes.", "",
              *_table(["run", "wall s", "CPU s", "us per trial (wall)"],
                      [[k, _s(tr[k]["wall_s"]), _s(tr[k]["cpu_s"]),
                        f"{1e6 * tr[k]['wall_s'] / tr['trials']:.1f}"]
                       for k in [*jobs, "memo_jobs_1"]]),
              f"Same results on every run: {'yes' if tr['same_results'] else 'NO'}.", ""]
    cmp = r["compare"]
    lines += ["## incsym compare (both default events)", "",
              *_table(["trials", "--jobs", "cache", "wall s", "CPU s", "peak RSS MB",
                       "results.json sha256"],
                      [[str(c["trials"]), str(c["jobs"]), "off" if c.get("no_cache") else "on",
                        _s(c["cli"]["wall_s"]), _s(c["cli"]["cpu_s"]),
                        f"{c.get('peak_rss_mb', 0):.0f}" if "peak_rss_mb" in c else "-",
                        c["results_sha256"][:16]] for c in cmp["rows"]]),
              f"results.json identical for every --jobs and with --no-cache: "
              f"{'yes' if cmp['identical_for_every_jobs'] else 'NO'}; controllers in the "
              f"cache: {cmp['cached_controllers']}.", ""]
    d = r.get("drive")
    if d:
        lines += [f"## incsym drive in Eclipse SUMO {d['sumo']} ({d['backend']})", "",
                  f"{d['episodes']} paired episodes (both cars) per world in this process on "
                  "one worker: SUMO steps over the episodes' CPU time, the controller stepped "
                  "on every cell (synthesis and netconvert excluded).", "",
                  *_table(["world", "steps", "wall s", "CPU s", "steps/s per core",
                           "ms per paired episode"],
                          [[w["scenario"], str(w["steps"]), _s(w["wall_s"]), _s(w["cpu_s"]),
                            f"{w['steps_per_s_per_core']:,}",
                            f"{w['ms_per_paired_episode']:.1f}"] for w in d["worlds"]]), "",
                  *_table(["incsym drive traffic_light.yaml", "wall s", "CPU s",
                           "peak RSS MB", "results.json sha256"],
                          [[f"--episodes {d['episodes']} --jobs {x['jobs']}",
                            _s(x["cli"]["wall_s"]), _s(x["cli"]["cpu_s"]),
                            f"{x['peak_rss_mb']:.0f}", x["results_sha256"][:16]]
                           for x in d["rows"]]),
                  f"results.json identical for every --jobs: "
                  f"{'yes' if d['identical_for_every_jobs'] else 'NO'}.", ""]
    p = r["play"]
    st = r["startup"]
    lines += ["## Start-up, play and the shipped specs", "",
              f"- `incsym --help`: {_s(st['help']['wall_s'])} s wall "
              f"({_s(st['help']['cpu_s'])} s CPU)",
              f"- `python -c 'import incsym.assess, incsym.verify.check; "
              f"incsym.lazyimport.import_cudd()'` (the fixed cost of a synth process): "
              f"{_s(st['imports']['wall_s'])} s wall ({_s(st['imports']['cpu_s'])} s CPU)",
              f"- `incsym play` of a {p['steps']}-step trace: {_s(p['cli']['wall_s'])} s wall "
              f"({_s(p['cli']['cpu_s'])} s CPU)", ""]
    if r.get("shipped"):
        lines += _table(["shipped spec (incsym synth)", "exit", "wall s", "CPU s",
                         "peak RSS MB"],
                        [[s["spec"], str(s["exit"]), _s(s["cli"]["wall_s"]),
                          _s(s["cli"]["cpu_s"]), f"{s['peak_rss_mb']:.0f}"]
                         for s in r["shipped"]])
        lines.append("")
    if r.get("resilience"):
        lines += ["## The cost of resilience (K-resilient synthesis, issue 19)", "",
                  "In a fresh process after a warm-up: `synthesize(gr1, resilience=K)` (build, "
                  "solve, strategy of the game with the glitch counter), median of the repeats; "
                  "`search` is the layered search for the largest K up to the last K "
                  "(docs/semantics.md, section 14).", ""]
        body = []
        for s in r["resilience"]:
            for row in s["rows"]:
                body.append([s["spec"], s.get("glitches", "all"), str(row["k"]), str(row["bits"]),
                             "yes" if row["realizable"] else "no",
                             f"{_ms(row['wall_s'])} ({_ms(row['cpu_s'])})",
                             "-" if row["strategy_nodes"] is None else str(row["strategy_nodes"])])
        lines += [*_table(["spec", "glitches of", "K", "state bits", "realizable",
                           "synthesis ms (CPU)", "strategy nodes"], body), ""]
        lines += [f"- {s['spec']} (glitches of {s.get('glitches', 'all')}): "
                  f"{s['search']['verdict']} (search {_ms(s['search']['wall_s'])} ms)"
                  for s in r["resilience"]]
        lines.append("")
    if r.get("notes"):
        lines += ["## Notes", "", *(f"- {n}" for n in r["notes"]), ""]
    lines += [f"![time against reachable states]({plot_name})", ""]
    return "\n".join(lines)


def plot(r: dict[str, Any], path: Path) -> None:
    """Log-log: seconds against reachable closed-loop states, per stage and CLI wall."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [*r["cases"], *r["h_series"]["rows"], *r["l_series"]["rows"],
            *(row for ks in r.get("k_series", []) for row in ks["rows"])]
    seen: dict[str, dict[str, Any]] = {c["name"]: c for c in rows}
    pts = sorted(seen.values(), key=lambda c: c["reachable_states"])
    xs = [c["reachable_states"] for c in pts]
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for stage in STAGES:
        ys = [max(c["stages"][stage]["wall_s"], 1e-6) for c in pts]
        ax.plot(xs, ys, marker=".", linewidth=0.8, label=stage)
    ax.plot(xs, [c["synthesis"]["wall_s"] for c in pts], marker="o", linewidth=1.6,
            label="synthesis (translate..strategy)")
    ax.plot(xs, [c["cli"]["wall_s"] for c in pts], marker="s", linewidth=1.6, color="black",
            label="incsym synth (new process)")
    theirs = [c for c in pts if c.get("slugs")]
    if theirs:
        ax.plot([c["reachable_states"] for c in theirs], [c["slugs"]["wall_s"] for c in theirs],
                marker="x", linewidth=1.2, linestyle="--", color="gray",
                label="slugs --symbolicStrategy (new process)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("reachable closed-loop states")
    ax.set_ylabel("seconds (wall, median)")
    ax.set_title("incsym bench: the family P(H, L, b, K)", fontsize=10)
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=7, ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=120, metadata={"Software": None})
    plt.close(fig)


def _code_cells(code: dict[str, Any]) -> list[str]:
    if "error" in code:
        return ["not exported", "", "", ""]
    c = [f"{code['c_median_ns']:.1f}", f"{code['c_p99_ns']:.1f}"] if "c_median_ns" in code \
        else ["no cc", ""]
    return [*c, f"{code['python_median_us']:.2f}", f"{code['python_p99_us']:.2f}"]


def write_outputs(results: dict[str, Any], out_dir: Path) -> list[Path]:
    """results.json, RESULTS.md and the plot in `out_dir`, each written atomically."""
    from incsym.atomic import atomic_path, atomic_write_text

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "results.json", out_dir / "RESULTS.md", out_dir / "time_vs_states.png"]
    with atomic_path(paths[2], suffix=".png") as tmp:
        plot(results, tmp)
    atomic_write_text(paths[1], markdown(results, paths[2].name))
    from incsym.jsondoc import dumps

    atomic_write_text(paths[0], dumps("bench", results, indent=1))
    return paths

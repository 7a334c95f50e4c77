"""The targets of `incsym bench` (issues 9, 20, 21, 22): each with what was measured
and whether it is met, read from the bench's results."""

from __future__ import annotations

from typing import Any

from incsym.bench.family import family_name
from incsym.bench.measure import STAGES


# --- targets -------------------------------------------------------------------
def targets(r: dict[str, Any]) -> list[dict[str, Any]]:
    """Each target of issue 9 with what was measured and whether it is met."""
    out: list[dict[str, Any]] = []

    def add(tid: str, what: str, measured: str, met: bool | None) -> None:
        out.append({"id": tid, "target": what, "measured": measured, "met": met})

    cases = {c["name"]: c for c in r.get("cases", [])}
    big = cases.get(family_name(128, 5, 4, 1))
    if big:
        add("1a", "incsym synth CLI wall on P(128,5,4,1) <= 1.0 s",
            f"{big['cli']['wall_s']:.3f} s wall, {big['cli']['cpu_s']:.3f} s CPU",
            big["cli"]["wall_s"] <= 1.0)
    if r.get("shipped"):
        worst = max(r["shipped"], key=lambda s: s["cli"]["wall_s"])
        add("1b", "every shipped spec: incsym synth CLI wall <= 0.35 s",
            f"slowest {worst['spec']} {worst['cli']['wall_s']:.3f} s wall "
            f"({worst['cli']['cpu_s']:.3f} s CPU)",
            all(s["cli"]["wall_s"] <= 0.35 for s in r["shipped"]))
    h = r["startup"]["help"]
    add("1c", "incsym --help <= 0.1 s", f"{h['wall_s']:.3f} s wall, {h['cpu_s']:.3f} s CPU",
        h["wall_s"] <= 0.1)
    if big:
        s = big["synthesis"]["wall_s"]
        sl = big.get("slugs")
        if sl:
            add("2", "in-process synthesis on P(128,5,4,1) <= 2x slugs --symbolicStrategy "
                "(and <= 0.4 s)", f"{s:.3f} s vs slugs {sl['wall_s']:.3f} s "
                f"(ratio {s / sl['wall_s']:.2f})", s <= 2 * sl["wall_s"] and s <= 0.4)
        else:
            add("2", "in-process synthesis on P(128,5,4,1) <= 2x slugs (and <= 0.4 s)",
                f"{s:.3f} s; slugs not measured (see notes)", None if s <= 0.4 else False)
    rows = [*r.get("cases", []), *r.get("h_series", {}).get("rows", []),
            *r.get("l_series", {}).get("rows", [])]
    if rows:
        worst = max(rows, key=lambda c: c["checks"]["wall_s"] / max(1e-9,
                                                                     c["synthesis"]["wall_s"]))
        add("3a", "vacuity + verify <= synthesis (every family member)",
            f"worst {worst['name']}: checks {worst['checks']['wall_s']:.3f} s vs synthesis "
            f"{worst['synthesis']['wall_s']:.3f} s",
            all(c["checks"]["wall_s"] <= c["synthesis"]["wall_s"] for c in rows))
    exps = r.get("h_series", {}).get("exponents", {})
    stage_exps = {k: v for k, v in exps.items() if k in STAGES and v is not None}
    if stage_exps:
        top = max(stage_exps, key=lambda k: stage_exps[k])
        add("3b", "every stage's fitted exponent in H <= 1.1 (H series)",
            ", ".join(f"{k} {v:.2f}" for k, v in stage_exps.items()) + f" (max: {top})",
            all(v <= 1.1 for v in stage_exps.values()))
    if r.get("steps"):
        worst = max(r["steps"], key=lambda s: s["median_us"])
        add("4a", "Controller.step <= 10 us median in process (distinct inputs)",
            f"worst {worst['controller']}: median {worst['median_us']:.1f} us, p99 "
            f"{worst['p99_us']:.1f} us", all(s["median_us"] <= 10 for s in r["steps"]))
    coded = [s for s in r.get("steps", []) if s.get("code") and "error" not in s["code"]]
    shipped = [s for s in coded if not s["controller"].startswith("p_h")]
    with_c = [s for s in shipped if "c_median_ns" in s["code"]]
    if with_c:
        worst = max(with_c, key=lambda s: s["code"]["c_median_ns"])
        add("4c", "exported C step <= 100 ns median (shipped specs, `incsym export --to c`)",
            f"worst {worst['controller']}: median {worst['code']['c_median_ns']:.1f} ns, p99 "
            f"{worst['code']['c_p99_ns']:.1f} ns (Controller.step {worst['median_us']:.2f} us)",
            all(s["code"]["c_median_ns"] <= 100 for s in with_c))
    if shipped:
        worst = max(shipped, key=lambda s: s["code"]["python_median_us"])
        add("4d", "exported Python step <= 3 us median (shipped specs, `--to python`)",
            f"worst {worst['controller']}: median {worst['code']['python_median_us']:.2f} us, "
            f"p99 {worst['code']['python_p99_us']:.2f} us (Controller.step "
            f"{worst['median_us']:.2f} us)",
            all(s["code"]["python_median_us"] <= 3 for s in shipped))
    if r.get("play"):
        p = r["play"]
        add("4b", f"incsym play of a {p['steps']}-step trace <= 1.0 s",
            f"{p['cli']['wall_s']:.3f} s wall, {p['cli']['cpu_s']:.3f} s CPU",
            p["cli"]["wall_s"] <= 1.0 if p["steps"] >= 9000 else None)
    cmp_rows = r.get("compare", {}).get("rows", [])
    big_cmp = [x for x in cmp_rows if x["trials"] >= 10000 and not x.get("no_cache")]
    if big_cmp:
        allc = max(big_cmp, key=lambda x: x["jobs"])
        add("5a", "incsym compare --trials 10000 <= 10 s wall with --jobs all cores",
            f"{allc['cli']['wall_s']:.2f} s wall ({allc['cli']['cpu_s']:.2f} s CPU) with "
            f"--jobs {allc['jobs']}", allc["cli"]["wall_s"] <= 10)
    if cmp_rows:
        same = r["compare"]["identical_for_every_jobs"]
        add("5b", "results.json byte-identical for every --jobs (and with --no-cache)",
            "identical" if same else "DIFFERENT", same)
        add("6", "controller cache: compare, play, simulate reuse checked controllers",
            f"{r['compare']['cached_controllers']} controllers cached",
            r["compare"]["cached_controllers"] > 0)
    if big:
        add("7", "peak RSS on P(128,5,4,1) <= 300 MB", f"{big['peak_rss_mb']:.1f} MB",
            big["peak_rss_mb"] <= 300)
    crowded = [row for fam in r.get("k_series", []) for row in fam["rows"]]
    timed = [c for c in crowded if c.get("slugs")]
    if timed:
        def ratio(c: dict[str, Any], key: str) -> float:
            return float(c[key]["cpu_s"]) / max(1e-9, float(c["slugs"]["cpu_s"]))

        worst = max(timed, key=lambda c: ratio(c, "cli"))
        add("22-1a", "crowded series: incsym synth CLI <= 1.5x slugs --symbolicStrategy "
            "(CPU, process against process, interleaved)",
            f"worst {worst['name']}: {worst['cli']['cpu_s']:.3f} s vs slugs "
            f"{worst['slugs']['cpu_s']:.3f} s ({ratio(worst, 'cli'):.2f}x); "
            f"{sum(ratio(c, 'cli') <= 1.5 for c in timed)} of {len(timed)} within",
            all(ratio(c, "cli") <= 1.5 for c in timed))
        worst = max(timed, key=lambda c: ratio(c, "synthesis"))
        add("22-1b", "crowded series: in-process synthesis <= 1.0x slugs (CPU)",
            f"worst {worst['name']}: {worst['synthesis']['cpu_s']:.3f} s vs slugs "
            f"{worst['slugs']['cpu_s']:.3f} s ({ratio(worst, 'synthesis'):.2f}x)",
            all(ratio(c, "synthesis") <= 1.0 for c in timed))
    if crowded:
        fams = [f for f in r["k_series"] if f.get("fastest_stage")]
        add("22-1c", "crowded series: the stage that grows fastest in K, fitted exponent",
            "; ".join(f"P({f['family']['H']},{f['family']['L']},{f['family']['b']},K): "
                      f"{f['fastest_stage']} K^{f['exponents'][f['fastest_stage']]:.2f}"
                      + (f" (slugs K^{f['exponents']['slugs']:.2f})"
                         if f["exponents"].get("slugs") is not None else "")
                      for f in fams), None)
        worst = max(crowded, key=lambda c: c["peak_rss_mb"])
        add("22-4", "crowded series: peak RSS of incsym synth <= 300 MB on every case",
            f"largest {worst['name']}: {worst['peak_rss_mb']:.1f} MB",
            all(c["peak_rss_mb"] <= 300 for c in crowded))
    finished = [c for c in r.get("tulip", []) if c["finished"]]
    capped = [c for c in r.get("tulip", []) if not c["finished"]]
    if finished or capped:
        add("8", "where TuLiP's enumerated path finishes under the cap, incsym >= 300x faster",
            "; ".join(f"{c['name']} {c['wall_s']:.1f} s = {c['ratio']:g}x" for c in finished)
            + (f"; {len(capped)} over the {capped[0]['cap_s']:g} s cap (ratios above "
               f"{min(c['ratio_at_least'] for c in capped):g}x)" if capped else ""),
            all(c["ratio"] >= 300 for c in finished) if finished else None)
    d = r.get("drive")
    if d:
        slow = min(d["worlds"], key=lambda w: w["steps_per_s_per_core"])
        add("20a", "incsym drive: SUMO steps/s per core with the controller in the loop "
            "(measured, no target)", ", ".join(f"{w['scenario'].removesuffix('.yaml')} "
                                               f"{w['steps_per_s_per_core']:,}"
                                               for w in d["worlds"])
            + f" (slowest {slow['scenario']})", None)
        add("20b", f"incsym drive: {d['episodes']} paired episodes wall (measured, no target)",
            "; ".join(f"--jobs {x['jobs']} {x['cli']['wall_s']:.2f} s wall "
                      f"({x['cli']['cpu_s']:.2f} s CPU)" for x in d["rows"]), None)
        add("20c", "incsym drive: results.json byte-identical for every --jobs",
            "identical" if d["identical_for_every_jobs"] else "DIFFERENT",
            d["identical_for_every_jobs"])
    return out

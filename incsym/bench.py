"""`python -m incsym.bench`: time the pipeline on generated trees; write a table.

Times are medians over repeats, measured side by side in one process, so the
ratios (omega path versus the tulip reference path) are what to compare.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import yaml

from incsym.atomic import atomic_write_text
from incsym.model import load_spec_text
from incsym.synth import tulip_engine
from incsym.synth.controller import synthesize
from incsym.translate import translate


def generated_spec(depth: int, branching: int, horizon: int, objects: int = 1) -> str:
    """A full tree of the given depth and branching, seen over `horizon` cells."""
    children: dict[str, list[str]] = {}
    level = ["n"]
    for _ in range(depth):
        nxt = []
        for p in level:
            kids = [f"{p}_{i}" for i in range(branching)]
            children[p] = kids
            nxt.extend(kids)
        level = nxt
    leaf = level[0]
    res = {max(horizon - i, 0): i for i in range(depth + 1)}
    doc = {
        "name": f"bench_d{depth}_b{branching}_h{horizon}",
        "trees": [{"name": "obj", "root": "n", "children": children, "max_objects": objects}],
        "perception": {"horizon": horizon, "resolution": res},
        "actions": {"names": ["go", "slow", "halt"], "exclusive": "exactly_one",
                    "stationary": "halt"},
        "rules": {
            "env_prog": [{"name": "clear", "formula": "!n"}],
            "sys_safety": [
                {"name": "slow_near", "formula": "X(n@1..3) -> X(!go)"},
                {"name": "halt_at_leaf", "formula": f"X({leaf}@0) & !{leaf}@0 -> X(halt)"},
                {"name": "go_after_halt", "formula": f"{leaf}@0 & halt -> X(go)"},
                {"name": "brake", "formula": "X(halt) -> slow | halt"},
            ],
            "sys_prog": [{"name": "progress", "formula": "go"}],
        },
    }
    return yaml.safe_dump(doc, sort_keys=False)


def _median(f: object, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


CASES = [(2, 2, 5), (3, 3, 5), (4, 3, 10), (5, 4, 40)]
STAGES = ("translate", "build", "solve", "strategy", "verify")


def _one_run(spec: object) -> dict[str, float]:
    from incsym.verify.check import verify

    t0 = time.perf_counter()
    gr1 = translate(spec)  # type: ignore[arg-type]
    out = {"translate": time.perf_counter() - t0}
    res = synthesize(gr1)
    out.update(res.timings)
    if res.controller is not None:
        out["verify"] = verify(res.controller).seconds
    return out


def run(repeats: int, tulip_limit: int) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = []
    # warm up: first imports of omega and tulip are not part of any timing
    warm = translate(load_spec_text(generated_spec(1, 1, 1), "<warm-up>"))
    synthesize(warm)
    tulip_engine.is_realizable(warm)
    for depth, branching, horizon in CASES:
        spec = load_spec_text(generated_spec(depth, branching, horizon), "<bench>")
        gr1 = translate(spec)
        res = synthesize(gr1)
        runs = [_one_run(spec) for _ in range(repeats)]
        med = {k: statistics.median(r.get(k, 0.0) for r in runs) for k in STAGES}
        total = statistics.median(sum(r.get(k, 0.0) for k in STAGES if k != "verify")
                                  for r in runs)
        row: dict[str, object] = {
            "tree": f"d{depth} b{branching}", "nodes": len(spec.trees[0].nodes),
            "horizon": horizon, "bits": gr1.bits(), "formulas": len(gr1.formulas),
            "realizable": res.solution.realizable,
            "strategy_nodes": res.controller.size() if res.controller else 0,
            **{f"{k}_s": v for k, v in med.items()}, "omega_s": total,
        }
        if len(spec.trees[0].nodes) <= tulip_limit:
            t_tu = _median(lambda g=gr1: tulip_engine.is_realizable(g),  # type: ignore[misc]
                           max(1, repeats // 2))
            row["tulip_s"] = t_tu
            row["ratio"] = t_tu / total
        rows.append(row)
    return rows


def to_markdown(rows: list[dict[str, object]], repeats: int) -> str:
    head = ["tree", "nodes", "horizon", "bits", "formulas", "realizable", "strategy_nodes",
            *[f"{k}_s" for k in STAGES], "omega_s", "tulip_s", "ratio"]
    lines = [f"# incsym bench (median of {repeats} runs, seconds)", "",
             "omega_s = translate + build + solve + strategy (incsym's path, controller "
             "included); verify_s = the independent check; tulip_s = "
             "tulip.synth.is_realizable on the emitted GRSpec (realizability only); "
             "ratio = tulip_s / omega_s, measured side by side in one process.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = []
        for h in head:
            v = r.get(h, "-")
            cells.append(f"{v:.4f}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="bench/results.md")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tulip-limit", type=int, default=150,
                    help="run the tulip reference only on trees up to this many nodes")
    args = ap.parse_args()
    rows = run(args.repeats, args.tulip_limit)
    text = to_markdown(rows, args.repeats)
    atomic_write_text(Path(args.out), text)
    print(text, end="")


if __name__ == "__main__":
    main()

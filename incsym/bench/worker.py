"""The bench's measurements that run inside one fresh process each (JSON on stdout).

``python -m incsym.bench.worker stages FILE OUT_DIR REPEATS``: one untimed
warm-up run of the pipeline, then REPEATS timed runs (`measure.run_stages`).
``... steps FILE COUNT [SCENARIO]``: `Controller.step` times on COUNT distinct
inputs of the controller of FILE, and the exported C and Python steps on the
same inputs (`incsym.export.timing`). ``... trials SCENARIO TRIALS JOBS``: plain
stepping (no memo) of TRIALS paired trials on 1 and on JOBS processes, and the
memoised simulator's time per trial. ``... resilience FILE KMAX REPEATS [KINDS]``: for
each glitch budget K = 0..KMAX, the synthesis of the K-resilient game (build,
solve, strategy; `synthesize(gr1, resilience=K)`; KINDS: the comma-separated
kinds a glitch may break, default all), its verdict and strategy
size, and the layered search for the largest K (docs/semantics.md, section
14). ``... tulip FILE``: TuLiP's enumerated
path, ``tulip.synth.synthesize`` to a ``MealyMachine``, after one warm-up on a
one-cell spec (so TuLiP's parser tables are built before the clock starts).

A worker per measurement keeps the bench's own process small: BDD managers
live until their process ends.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any


def stages(path: str, out_dir: str, repeats: int) -> dict[str, Any]:
    from incsym.bench.measure import run_stages

    run_stages(Path(path), Path(out_dir))
    runs = [run_stages(Path(path), Path(out_dir)) for _ in range(repeats)]
    return {"wall": [r.wall for r in runs], "cpu": [r.cpu for r in runs],
            "facts": runs[0].facts}


def steps(path: str, count: int, variant: str = "incremental") -> dict[str, Any]:
    from incsym.assess import controller_of
    from incsym.bench.measure import distinct_inputs, step_times
    from incsym.model import load_spec
    from incsym.translate import translate

    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    ctrl = controller_of(gr1, path, cache=False)
    pairs = distinct_inputs(ctrl, count)
    out: dict[str, Any] = dict(step_times(ctrl, pairs))
    out["strategy_nodes"] = ctrl.size()
    rel = ctrl.stepper.step_rel
    out["compiled_nodes"] = rel.size if rel is not None else None
    from incsym.export import ExportError
    from incsym.export.timing import code_step_times

    try:  # the exported C and Python code on the same pairs (`incsym export`)
        out["code"] = code_step_times(ctrl, pairs)
    except ExportError as exc:
        out["code"] = {"error": str(exc)}
    return out


def trials(scenario: str, n: int, jobs: int) -> dict[str, Any]:
    import resource

    from incsym.scenario import load_scenario
    from incsym.sim.compare import controller_for
    from incsym.sim.simulate import Simulator, draw_worlds, run_trials

    sc = load_scenario(scenario, trials=n)
    worlds = draw_worlds(sc)
    ctrls = {v: controller_for(sc, v, cache=False) for v in ("baseline", "incremental")}
    out: dict[str, Any] = {"trials": n}
    for label, memo, j in (("plain_jobs_1", False, 1), (f"plain_jobs_{jobs}", False, jobs),
                           ("memo_jobs_1", True, 1)):
        sims = {v: Simulator(sc, c, memo=memo) for v, c in ctrls.items()}
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0, c0 = time.perf_counter(), time.process_time()
        res = run_trials(sims, worlds, False, j)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        kids = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        out[label] = {"wall_s": time.perf_counter() - t0,
                      "cpu_s": time.process_time() - c0 + kids, "jobs": j,
                      "chosen": [t.chosen for v in sorted(res) for t in res[v]]}
    first = out["plain_jobs_1"]["chosen"]
    out["same_results"] = all(out[k]["chosen"] == first for k in out
                              if isinstance(out[k], dict) and "chosen" in out[k])
    for k in list(out):
        if isinstance(out[k], dict):
            out[k].pop("chosen", None)
    return out


def resilience(path: str, kmax: int, repeats: int, kinds: str = "") -> dict[str, Any]:
    import statistics

    from incsym.model import load_spec
    from incsym.synth.controller import synthesize
    from incsym.synth.resilience import search
    from incsym.translate import translate
    from incsym.translate.resilience import resilient

    gr1 = translate(load_spec(path))
    glitches = tuple(k for k in kinds.split(",") if k)
    synthesize(gr1)  # warm-up
    rows = []
    for k in range(kmax + 1):
        wall, cpu = [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            res = synthesize(resilient(gr1, k, glitches))
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        ctrl = res.controller
        rows.append({"k": k, "bits": res.game.gr1.bits(), "realizable": res.solution.realizable,
                     "wall_s": statistics.median(wall), "cpu_s": statistics.median(cpu),
                     "strategy_nodes": ctrl.size() if ctrl is not None else None})
    t0 = time.perf_counter()
    found = search(resilient(gr1, 1, glitches), kmax)
    return {"rows": rows, "search": {"largest": found.largest, "every": found.every,
                                     "wall_s": time.perf_counter() - t0,
                                     "verdict": found.describe()}}


def tulip(path: str) -> dict[str, Any]:
    import threading

    from incsym.bench.family import family_spec
    from incsym.model import load_spec, load_spec_text
    from incsym.quiet import deep_recursion, import_tulip, silenced
    from incsym.translate import translate
    from incsym.translate.tulip_out import to_grspec

    _, tsynth = import_tulip()
    warm = translate(load_spec_text(family_spec(1, 0, 1, 1), "<warm-up>"))
    gr1 = translate(load_spec(path))
    res: dict[str, Any] = {}

    def work() -> None:
        try:
            with deep_recursion(), silenced():
                tsynth.synthesize(to_grspec(warm))
                spec = to_grspec(gr1)
                t0, c0 = time.perf_counter(), time.process_time()
                machine = tsynth.synthesize(spec)
                res["wall_s"] = time.perf_counter() - t0
                res["cpu_s"] = time.process_time() - c0
                res["mealy_states"] = None if machine is None else len(machine.states)
        except BaseException as exc:  # reported, not raised, across the thread
            res["error"] = repr(exc)

    old = threading.stack_size()
    threading.stack_size(512 * 1024 * 1024)
    try:
        th = threading.Thread(target=work)
        th.start()
        th.join()
    finally:
        threading.stack_size(old)
    return res


def main(argv: list[str]) -> None:
    kind, *args = argv
    if kind == "stages":
        out = stages(args[0], args[1], int(args[2]))
    elif kind == "steps":
        out = steps(args[0], int(args[1]), *args[2:])
    elif kind == "trials":
        out = trials(args[0], int(args[1]), int(args[2]))
    elif kind == "tulip":
        out = tulip(args[0])
    elif kind == "resilience":
        out = resilience(args[0], int(args[1]), int(args[2]), *args[3:])
    else:
        raise SystemExit(f"unknown measurement {kind!r}")
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1:])

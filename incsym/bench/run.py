"""`incsym bench`: measure what users run, against the targets of issue 9.

Everything is measured side by side in one run on this machine: in-process
stage times (a fresh worker process per case, one warm-up, then medians),
`incsym` commands in new processes (wall, CPU, peak RSS), controller step
times on distinct inputs, paired trials on one and on all cores, TuLiP's
enumerated path under a time cap and, when a ``slugs`` binary is on PATH and
a slugsin export exists, slugs' symbolic strategy on the same emitted spec.
Each family member is checked first (realizable, no vacuity error,
verified); the bench refuses to time one that is not.

Commands run with a private ``INCSYM_CACHE_DIR`` inside the bench's
temporary folder, warmed by one untimed run, so they see the rule parser's
cached tables as users do after their first run.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.bench.family import family_name, family_spec
from incsym.bench.measure import (
    STAGES,
    SYNTHESIS,
    BenchError,
    Timed,
    cli,
    fit_exponent,
    incsym_command,
    median_of,
    run_process,
)
from incsym.bench.targets import targets

Params = tuple[int, int, int, int]


@dataclass(frozen=True)
class Plan:
    """What to measure, and how often."""

    cases: tuple[Params, ...]
    h_series: tuple[int, ...]
    h_family: tuple[int, int, int] = (5, 3, 1)  # depth, branching, objects
    l_series: tuple[int, ...] = (3, 4, 5, 6, 7)
    l_family: tuple[int, int, int] = (32, 3, 1)  # horizon, branching, objects
    # the crowded series: (horizon, depth, branching) and the numbers of objects K
    k_series: tuple[tuple[tuple[int, int, int], tuple[int, ...]], ...] = ()
    repeats: int = 5  # in-process runs per case
    cli_repeats: int = 5  # new processes per command
    series_repeats: int = 3
    tulip_cap: float = 60.0  # seconds; 0: no TuLiP column
    tulip_cases: tuple[Params, ...] = ()
    step_inputs: int = 2000
    step_specs: tuple[str, ...] = ("stop_sign.yaml", "traffic_light.yaml", "yield_sign.yaml")
    step_cases: tuple[Params, ...] = ((128, 5, 4, 1),)
    compare_trials: tuple[int, ...] = (100, 10000)
    compare_repeats: int = 3
    plain_trials: int = 10000
    play_steps: int = 9000
    drive_episodes: int = 100  # incsym drive (issue 20); 0: no drive rows
    drive_repeats: int = 3
    shipped: bool = True
    # the cost of resilience (issue 19): K-resilient synthesis for K = 0..resilience_k
    resilience_cases: tuple[Params, ...] = ((32, 4, 3, 1), (8, 3, 2, 2))
    resilience_specs: tuple[str, ...] = ("traffic_light.yaml", "yield_sign.yaml")
    resilience_k: int = 3
    resilience_glitches: tuple[str, ...] = ("", "persistence")  # "": every kind may break
    name: str = "full"


MAIN = ((32, 4, 3, 1), (64, 5, 3, 1), (128, 5, 4, 1), (8, 3, 2, 2), (16, 3, 3, 2))
CROWDED = (((32, 4, 3), (1, 2, 3, 4, 5, 6)), ((16, 3, 3), (1, 2, 3, 4, 5, 6)),
           ((64, 5, 3), (1, 2, 3, 4)))
FULL = Plan(cases=MAIN, h_series=(16, 32, 64, 128, 256, 512),
            tulip_cases=((16, 3, 2, 1), (16, 3, 3, 1), *MAIN), k_series=CROWDED)
QUICK = Plan(cases=((32, 4, 3, 1), (8, 3, 2, 2)), h_series=(16, 32, 64), l_series=(3, 4),
             repeats=2, cli_repeats=2, series_repeats=1, tulip_cap=10.0,
             tulip_cases=((16, 3, 2, 1), (32, 4, 3, 1)), step_inputs=300,
             step_cases=((32, 4, 3, 1),), compare_trials=(100, 1000), compare_repeats=1,
             plain_trials=2000, play_steps=900, drive_episodes=20, drive_repeats=1,
             k_series=(((16, 3, 3), (1, 2, 3)),), name="quick")


@dataclass
class Bench:
    """The running measurement: a temporary folder, the environment, results."""

    plan: Plan
    tmp: Path
    log: Callable[[str], None]
    env: dict[str, str] = field(default_factory=dict)
    out: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    slugsin_dir: Path | None = None

    def spec_file(self, p: Params) -> Path:
        path = self.tmp / "specs" / f"{family_name(*p)}.yaml"
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(family_spec(*p))
        return path

    def worker(self, *args: str, timeout: float | None = None) -> dict[str, Any]:
        cmd = [sys.executable, "-m", "incsym.bench.worker", *args]
        r = subprocess.run(cmd, capture_output=True, text=True, env=self.env, timeout=timeout,
                           check=False)
        if r.returncode != 0:
            last = (r.stderr.strip().splitlines() or ["(no message)"])[-1]
            raise BenchError(f"bench worker {' '.join(args)}: {last}")
        data: dict[str, Any] = json.loads(r.stdout)
        return data


def _examples() -> Path:
    from incsym.examples import root

    return Path(str(root()))


def run_bench(plan: Plan = FULL, log: Callable[[str], None] = lambda s: None,
              slugsin_dir: Path | None = None) -> dict[str, Any]:
    """Run `plan`; return the results (the content of results.json).

    `slugsin_dir` holds ``<case>.slugsin`` files for slugs when this incsym
    cannot export slugsin itself (`incsym.interchange.slugsin`).
    """
    tmp = Path(tempfile.mkdtemp(prefix="incsym-bench-"))
    try:
        env = dict(os.environ)
        env["INCSYM_CACHE_DIR"] = str(tmp / "cache")
        b = Bench(plan, tmp, log, env, slugsin_dir=slugsin_dir)
        b.out = {"incsym_version": __version__, "plan": plan.name, "machine": _machine(),
                 "started": time.strftime("%Y-%m-%d %H:%M:%S")}
        bc = b.out["machine"]["bytecode"]
        if bc["fresh"] < bc["modules"]:
            _note(b, f"{bc['modules'] - bc['fresh']} of {bc['modules']} incsym modules have no "
                  "up-to-date bytecode" + (" and PYTHONDONTWRITEBYTECODE is set" if
                                           bc["dont_write_bytecode"] else "")
                  + ": every new process compiles them from source, which a wheel install "
                  "never does (`make bench` compiles them first)")
        _startup(b)
        if plan.shipped:
            _shipped(b)
        b.out["cases"] = [_case(b, p, plan.repeats, plan.cli_repeats) for p in plan.cases]
        _tulip_rows(b)
        _series(b)
        _steps(b)
        _trials(b)
        _play(b)
        _compare(b)
        _drive(b)
        _resilience(b)
        b.out["machine"]["load_average_end"] = list(os.getloadavg())
        b.out["notes"] = b.notes
        b.out["targets"] = targets(b.out)
        return b.out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _machine() -> dict[str, Any]:
    from incsym.sim.simulate import available_cores

    return {"cores": available_cores(), "python": platform.python_version(),
            "platform": platform.platform(), "load_average_start": list(os.getloadavg()),
            "bytecode": bytecode_status()}


def bytecode_status() -> dict[str, Any]:
    """How many of incsym's modules a new process can load from up-to-date bytecode.

    A wheel install ships bytecode; an editable checkout on a machine that sets
    PYTHONDONTWRITEBYTECODE has none unless it is compiled (`make bench` does),
    and then every new process compiles incsym from source.
    """
    import importlib.util

    import incsym

    files = sorted(Path(incsym.__file__).parent.rglob("*.py"))
    fresh = 0
    for f in files:
        try:
            head = Path(importlib.util.cache_from_source(str(f))).read_bytes()[:16]
        except (OSError, NotImplementedError):
            continue
        st = f.stat()
        flags = int.from_bytes(head[4:8], "little")
        mtime = int.from_bytes(head[8:12], "little")
        size = int.from_bytes(head[12:16], "little")
        if (flags == 0 and mtime == int(st.st_mtime) & 0xFFFFFFFF
                and size == st.st_size & 0xFFFFFFFF):
            fresh += 1
    return {"modules": len(files), "fresh": fresh,
            "dont_write_bytecode": bool(os.environ.get("PYTHONDONTWRITEBYTECODE"))}


def _startup(b: Bench) -> None:
    b.log("startup: incsym --help, imports")
    t, _ = cli(["--help"], b.plan.cli_repeats, env=b.env)
    code = ("import incsym.assess, incsym.verify.check; "
            "from incsym.lazyimport import import_cudd; import_cudd()")
    samples = []
    for _ in range(b.plan.cli_repeats):
        p = run_process([sys.executable, "-c", code], env=b.env)
        samples.append((p.wall, p.cpu))
    b.out["startup"] = {"help": t.to_json(), "imports": median_of(samples).to_json()}


def _shipped(b: Bench) -> None:
    b.log("shipped specs: incsym synth in new processes")
    specs = _examples() / "specs"
    rows = []
    for path in sorted([*specs.glob("*.yaml"), *(specs / "unrealizable").glob("*.yaml")]):
        rel = path.relative_to(specs.parent)
        args = ["synth", str(path), "--out", str(b.tmp / "out")]
        expect = (1,) if "unrealizable" in path.parts else (0,)
        cli(args, 1, env=b.env, ok=expect)  # warm-up: the page cache
        t, rss = cli(args, b.plan.cli_repeats, env=b.env, ok=expect)
        rows.append({"spec": str(rel), "exit": expect[0], "cli": t.to_json(),
                     "peak_rss_mb": round(rss / 1024, 1)})
    b.out["shipped"] = rows


def _case(b: Bench, p: Params, repeats: int, cli_repeats: int) -> dict[str, Any]:
    name = family_name(*p)
    b.log(f"{name}: in process ({repeats}), incsym synth ({cli_repeats})")
    path = b.spec_file(p)
    data = b.worker("stages", str(path), str(b.tmp / "out"), str(repeats))
    wall = {s: _med([r[s] for r in data["wall"]]) for s in STAGES}
    cpu = {s: _med([r[s] for r in data["cpu"]]) for s in STAGES}
    synth = (_med([sum(r[s] for s in SYNTHESIS) for r in data["wall"]]),
             _med([sum(r[s] for s in SYNTHESIS) for r in data["cpu"]]))
    checks = (_med([r["vacuity"] + r["verify"] for r in data["wall"]]),
              _med([r["vacuity"] + r["verify"] for r in data["cpu"]]))
    args = ["synth", str(path), "--out", str(b.tmp / "out")]
    cli(args, 1, env=b.env)
    t, rss, slugs = _interleaved(b, path, args, cli_repeats)
    row: dict[str, Any] = {
        "name": name, "params": dict(zip(("H", "L", "b", "K"), p, strict=True)),
        **data["facts"],
        "stages": {s: {"wall_s": round(wall[s], 6), "cpu_s": round(cpu[s], 6)} for s in STAGES},
        "synthesis": {"wall_s": round(synth[0], 6), "cpu_s": round(synth[1], 6)},
        "checks": {"wall_s": round(checks[0], 6), "cpu_s": round(checks[1], 6)},
        "cli": t.to_json(), "peak_rss_mb": round(rss / 1024, 1),
        "slugs": slugs,
    }
    return row


def _interleaved(b: Bench, path: Path, args: list[str],
                 repeats: int) -> tuple[Timed, int, dict[str, Any] | None]:
    """`incsym args` and slugs on the same game, run by turns (process against process,
    so a change of the machine's load falls on both): incsym's median and peak RSS,
    and slugs' row (None without slugs)."""
    exe, src = _slugs_input(b, path)
    mine: list[tuple[float, float]] = []
    theirs: list[tuple[float, float]] = []
    rss = slugs_rss = 0
    answer = ""
    for _ in range(repeats):
        p = run_process([*incsym_command(), *args], env=b.env)
        if p.returncode != 0:
            raise BenchError(f"incsym {' '.join(args)}: exit {p.returncode}")
        mine.append((p.wall, p.cpu))
        rss = max(rss, p.max_rss_kb)
        if exe is not None and src is not None:
            q = run_process([exe, "--symbolicStrategy", str(src), str(b.tmp / "slugs.bdd")])
            theirs.append((q.wall, q.cpu))
            slugs_rss = max(slugs_rss, q.max_rss_kb)
            answer = "realizable" if "is realizable" in q.stdout else q.stdout.strip()[-80:]
    slugs = None
    if theirs:
        slugs = {**median_of(theirs).to_json(), "result": answer,
                 "peak_rss_mb": round(slugs_rss / 1024, 1)}
    return median_of(mine), rss, slugs


def _med(xs: list[float]) -> float:
    import statistics

    return float(statistics.median(xs))


def _slugs_input(b: Bench, path: Path) -> tuple[str | None, Path | None]:
    """slugs' binary and the slugsin file of `path` (None, None when slugs is absent)."""
    exe = shutil.which("slugs")
    if exe is None:
        _note(b, "slugs: no `slugs` binary on PATH; the slugs column is left out")
        return None, None
    from incsym.model import load_spec
    from incsym.translate import translate

    gr1 = translate(load_spec(path))
    src = b.tmp / f"{path.stem}.slugsin"
    try:
        from incsym.interchange.slugsin import to_slugsin  # type: ignore[import-not-found]
    except ImportError:
        given = b.slugsin_dir / f"{path.stem}.slugsin" if b.slugsin_dir else None
        if given is None or not given.is_file():
            _note(b, "slugs: incsym.interchange.slugsin (issue 11) is not in this incsym and "
                  "no --slugsin file was given; the slugs column is left out")
            return None, None
        text = given.read_text()
        _note(b, "slugs: slugsin files read from the --slugsin folder (this incsym cannot "
              "export slugsin itself); each is checked to declare the spec's bits")
        if _slugs_bits(text) != sum(1 if v.kind == "bool" else (v.hi - v.lo).bit_length()
                                    for v in gr1.variables.values()):
            raise BenchError(f"{given}: its variables are not those of {path.name}") from None
    else:
        text = to_slugsin(gr1)
    src.write_text(text)
    return exe, src


def _slugs_bits(text: str) -> int:
    """Number of variables the [INPUT] and [OUTPUT] sections of a slugsin declare."""
    n = 0
    section = ""
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("["):
            section = line
        elif line and not line.startswith("#") and section in ("[INPUT]", "[OUTPUT]"):
            n += 1
    return n


def _note(b: Bench, text: str) -> None:
    if text not in b.notes:
        b.notes.append(text)


def _tulip_rows(b: Bench) -> None:
    """TuLiP's enumerated path beside incsym's in-process synthesis, under a cap."""
    rows: list[dict[str, Any]] = []
    if b.plan.tulip_cap <= 0:
        b.out["tulip"] = rows
        return
    cases = {c["name"]: c for c in b.out["cases"]}
    for p in b.plan.tulip_cases:
        name = family_name(*p)
        path = b.spec_file(p)
        if name in cases:
            synth = cases[name]["synthesis"]["wall_s"]
        else:
            data = b.worker("stages", str(path), str(b.tmp / "out"), str(b.plan.repeats))
            synth = _med([sum(r[s] for s in SYNTHESIS) for r in data["wall"]])
        b.log(f"{name}: TuLiP's enumerated path (cap {b.plan.tulip_cap:g} s)")
        row: dict[str, Any] = {"name": name, "incsym_synthesis_s": round(synth, 6),
                               "cap_s": b.plan.tulip_cap}
        try:
            r = b.worker("tulip", str(path), timeout=b.plan.tulip_cap + 15)
        except subprocess.TimeoutExpired:
            r = {}
        if "wall_s" in r and r["wall_s"] <= b.plan.tulip_cap:
            row.update(finished=True, wall_s=round(r["wall_s"], 3), cpu_s=round(r["cpu_s"], 3),
                       mealy_states=r["mealy_states"], ratio=round(r["wall_s"] / synth, 1))
        else:
            row.update(finished=False, error=r.get("error"),
                       ratio_at_least=round(b.plan.tulip_cap / synth, 1))
        rows.append(row)
    b.out["tulip"] = rows


def _series(b: Bench) -> None:
    pl = b.plan
    d, br, k = pl.h_family
    rows = [_case(b, (h, d, br, k), pl.series_repeats, pl.series_repeats)
            for h in pl.h_series]
    keys = [*STAGES, "synthesis", "checks", "cli"]
    exps = {key: fit_exponent([r["params"]["H"] for r in rows], [_t(r, key) for r in rows])
            for key in keys}
    b.out["h_series"] = {"family": {"L": d, "b": br, "K": k}, "rows": rows,
                         "exponents": {k2: (round(v, 3) if v is not None else None)
                                       for k2, v in exps.items()}}
    h, br, k = pl.l_family
    lrows = [_case(b, (h, d2, br, k), pl.series_repeats, pl.series_repeats)
             for d2 in pl.l_series]
    b.out["l_series"] = {"family": {"H": h, "b": br, "K": k}, "rows": lrows,
                         "exponents_in_tree_nodes": _exponents(lrows, "tree_nodes")}
    crowded = []
    for (h, d, br), ks in pl.k_series:
        krows = [_case(b, (h, d, br, k2), pl.series_repeats, pl.series_repeats) for k2 in ks]
        exps = _exponents(krows, "K")
        stage_exps = {s: v for s, v in exps.items() if s in STAGES and v is not None}
        crowded.append({"family": {"H": h, "L": d, "b": br}, "rows": krows, "exponents": exps,
                        "fastest_stage": max(stage_exps, key=lambda s: stage_exps[s])
                        if stage_exps else None})
    b.out["k_series"] = crowded


def _exponents(rows: list[dict[str, Any]], x: str) -> dict[str, float | None]:
    """Fitted exponent of each stage's (and synthesis', checks', the CLI's and slugs')
    CPU time in `x` (a parameter, or ``tree_nodes``)."""
    xs = [r["params"][x] if x in r["params"] else r[x] for r in rows]
    out: dict[str, float | None] = {}
    for key in [*STAGES, "synthesis", "checks", "cli", "slugs"]:
        if key == "slugs" and not all(r.get("slugs") for r in rows):
            continue
        v = fit_exponent(xs, [_cpu(r, key) for r in rows])
        out[key] = round(v, 3) if v is not None else None
    return out


def _cpu(row: dict[str, Any], key: str) -> float:
    if key in ("synthesis", "checks", "cli", "slugs"):
        return float(row[key]["cpu_s"])
    return float(row["stages"][key]["cpu_s"])


def _t(row: dict[str, Any], key: str) -> float:
    if key in ("synthesis", "checks"):
        return float(row[key]["wall_s"])
    if key == "cli":
        return float(row["cli"]["wall_s"])
    return float(row["stages"][key]["wall_s"])


def _steps(b: Bench) -> None:
    b.log("controller steps on distinct inputs")
    rows = []
    for spec in b.plan.step_specs:
        path = _examples() / "specs" / spec
        r = b.worker("steps", str(path), str(b.plan.step_inputs))
        rows.append({"controller": f"{Path(spec).stem} (incremental)", **r})
    for p in b.plan.step_cases:
        r = b.worker("steps", str(b.spec_file(p)), str(b.plan.step_inputs))
        rows.append({"controller": family_name(*p), **r})
    b.out["steps"] = rows


def _trials(b: Bench) -> None:
    from incsym.sim.simulate import available_cores

    b.log("paired trials in process: plain stepping on 1 and all cores, memoised")
    sc = _examples() / "scenarios" / "traffic_light.yaml"
    b.out["trials"] = {"scenario": "scenarios/traffic_light.yaml",
                       **b.worker("trials", str(sc), str(b.plan.plain_trials),
                                  str(available_cores()))}


def _play(b: Bench) -> None:
    import yaml

    b.log(f"incsym play of a {b.plan.play_steps}-step trace")
    src = _examples() / "specs" / "traces" / "stop_sign_approach.yaml"
    steps = yaml.safe_load(src.read_text())["steps"]
    reps = -(-b.plan.play_steps // len(steps))
    trace = b.tmp / "long_trace.yaml"
    trace.write_text(yaml.safe_dump({"steps": (steps * reps)[:b.plan.play_steps]}))
    args = ["play", str(_examples() / "specs" / "stop_sign.yaml"), "--trace", str(trace)]
    cli(args, 1, env=b.env)
    t, _ = cli(args, b.plan.cli_repeats, env=b.env)
    b.out["play"] = {"steps": b.plan.play_steps, "cli": t.to_json()}


def _resilience(b: Bench) -> None:
    """Synthesis time and strategy size of the K-resilient game, K = 0..resilience_k."""
    rows: list[dict[str, Any]] = []
    targets = [(family_name(*p), b.spec_file(p)) for p in b.plan.resilience_cases]
    targets += [(f"{Path(s).stem} (shipped)", _examples() / "specs" / s)
                for s in b.plan.resilience_specs]
    for name, path in targets:
        for kinds in b.plan.resilience_glitches:
            b.log(f"{name}: K-resilient synthesis, K = 0..{b.plan.resilience_k}"
                  + (f", glitches of {kinds}" if kinds else ""))
            r = b.worker("resilience", str(path), str(b.plan.resilience_k), str(b.plan.repeats),
                         kinds)
            rows.append({"spec": name, "glitches": kinds or "all", **r})
    b.out["resilience"] = rows


def _compare(b: Bench) -> None:
    from incsym.sim.simulate import available_cores

    cores = available_cores()
    rows: list[dict[str, Any]] = []
    digests: dict[int, set[str]] = {}
    for n in b.plan.compare_trials:
        for jobs in sorted({1, cores}):
            b.log(f"incsym compare --trials {n} --jobs {jobs}")
            out = b.tmp / f"compare_{n}_{jobs}"
            args = ["compare", "--trials", str(n), "--jobs", str(jobs), "--out", str(out), "-q"]
            cli(args, 1, env=b.env)  # warm: the controller cache
            t, rss = cli(args, b.plan.compare_repeats, env=b.env)
            sha = hashlib.sha256((out / "results.json").read_bytes()).hexdigest()
            digests.setdefault(n, set()).add(sha)
            rows.append({"trials": n, "jobs": jobs, "cli": t.to_json(),
                         "peak_rss_mb": round(rss / 1024, 1), "results_sha256": sha})
        out = b.tmp / f"compare_{n}_nocache"
        t, _ = cli(["compare", "--trials", str(n), "--jobs", "1", "--out", str(out), "-q",
                    "--no-cache"], b.plan.compare_repeats, env=b.env)
        sha = hashlib.sha256((out / "results.json").read_bytes()).hexdigest()
        rows.append({"trials": n, "jobs": 1, "no_cache": True, "cli": t.to_json(),
                     "results_sha256": sha})
        digests[n].add(sha)
    cache = Path(b.env["INCSYM_CACHE_DIR"]) / "controllers"
    b.out["compare"] = {"rows": rows,
                        "identical_for_every_jobs": all(len(v) == 1 for v in digests.values()),
                        "cached_controllers": len(list(cache.glob("*"))) if cache.exists()
                        else 0}


#: The worlds of `incsym drive` that the bench drives (the shipped scenarios).
DRIVE_WORLDS = ("traffic_light.yaml", "yield_sign.yaml", "stop_sign.yaml")


def _drive(b: Bench) -> None:
    """SUMO's throughput with the controller in the loop, and `incsym drive`'s wall time.

    Per world, in this process with one worker: SUMO steps over the CPU time of
    the episodes (the controller stepped on every cell, the perception drawn,
    the metrics kept; synthesis and netconvert excluded). Then `incsym drive`
    on the traffic light in new processes with --jobs 1 and all cores (wall,
    CPU with the workers), and whether results.json is the same for both.
    """
    from incsym.errors import IncsymError
    from incsym.sim.simulate import available_cores

    n = b.plan.drive_episodes
    if n <= 0:
        return
    try:
        from incsym.drive import sumo
        from incsym.drive.run import run_drive

        sumo.require()
    except IncsymError as exc:
        _note(b, f"incsym drive not measured: {exc}")
        return
    worlds = []
    for name in DRIVE_WORLDS:
        b.log(f"incsym drive {name}: {n} paired episodes in process, one worker")
        res = run_drive(_examples() / "scenarios" / name, episodes=n, jobs=1, cache=False)
        per_core = res.steps / res.cpu_seconds if res.cpu_seconds > 0 else 0.0
        worlds.append({"scenario": name, "episodes": n, "steps": res.steps,
                       "wall_s": round(res.seconds, 4), "cpu_s": round(res.cpu_seconds, 4),
                       "steps_per_s_per_core": round(per_core),
                       "ms_per_paired_episode": round(1000 * res.seconds / n, 2)})
    cores = available_cores()
    rows: list[dict[str, Any]] = []
    digests: set[str] = set()
    sc = str(_examples() / "scenarios" / DRIVE_WORLDS[0])
    for jobs in sorted({1, cores}):
        b.log(f"incsym drive {DRIVE_WORLDS[0]} --episodes {n} --jobs {jobs}")
        out = b.tmp / f"drive_{jobs}"
        args = ["drive", sc, "--episodes", str(n), "--jobs", str(jobs), "--no-figures",
                "--out", str(out), "-q"]
        cli(args, 1, env=b.env)  # warm: the controller cache
        t, rss = cli(args, b.plan.drive_repeats, env=b.env)
        sha = hashlib.sha256((out / "results.json").read_bytes()).hexdigest()
        digests.add(sha)
        rows.append({"jobs": jobs, "cli": t.to_json(), "peak_rss_mb": round(rss / 1024, 1),
                     "results_sha256": sha})
    b.out["drive"] = {"sumo": sumo.version(), "backend": "libsumo", "episodes": n,
                      "worlds": worlds, "rows": rows, "identical_for_every_jobs":
                      len(digests) == 1}

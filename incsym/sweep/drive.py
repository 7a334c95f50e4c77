"""`incsym sweep` over SUMO worlds: every grid point a paired `incsym drive` run.

A sweep is a drive sweep when a `--param` key is in the `drive:` block
(``drive.cell_length``, ``drive.traffic.0.vehs_per_hour``,
``drive.junction.program.0.duration``) or with `--drive`. Each point's world
is `incsym.drive.world.load_drive` of the scenario with the point's values
(a point it refuses is invalid, with its words); the controllers are
synthesized once per distinct game as for any sweep (`run.synthesize`), and a
`DriveChunk` is a range of episodes of one point. A worker builds the
point's network with netconvert in a private temporary folder (so a remote
Dask worker needs only incsym[sumo], no shared files), reloads the
controllers from their blobs (`work._controller`) and drives both cars of
each episode (`drive.episode.run_pair`). Episode i of every point uses
`drive.episode.episode_seed(seed, i)`: the same draws at every point (common
random numbers), whatever the executor or the chunking.

`DrivePoint.stats()` has the keys of a compare point (`mean_s`, `ci95_s`,
`median_s`, `actions` per system, `paired_difference`, `s_range`), with `s`
in metres, so sweep.csv, sweep.json, the report and the figures work as for
any sweep; it adds per system the counts (`incsym.drive.metrics`) and the
mean time to pass.
"""

from __future__ import annotations

import shutil
import statistics
import tempfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.drive.metrics import Run, paired, system_summary
from incsym.drive.world import DriveWorld
from incsym.errors import IncsymError
from incsym.sweep.params import Param, Value
from incsym.sweep.points import PointResult
from incsym.sweep.work import _LOCK, SYSTEMS, Blob

#: At most this many episodes per chunk (a chunk builds its own network, about 0.3 s).
CHUNK_EPISODES = 50


def is_drive(params: list[Param]) -> bool:
    """Whether a swept key is in the `drive:` block."""
    return any(p.key.startswith("drive.") for p in params)


@dataclass
class DrivePoint(PointResult):
    """A grid point of a drive sweep: its world and both systems' runs."""

    world: DriveWorld | None = None
    runs: dict[str, list[Run]] = field(default_factory=dict)

    def _compute_stats(self) -> dict[str, Any]:
        from incsym.sim.stats import ci95

        assert self.world is not None and self.ok
        h = self.world.horizon_m
        out: dict[str, Any] = {}
        names = list(self.world.scenario.spec.actions.names)
        for v in SYSTEMS:
            runs = self.runs[v]
            summ = system_summary(runs, h)
            xs = self.s[v]
            counts = Counter(r.chosen for r in runs)
            order = [a for a in names if counts.get(a)] + sorted(a for a in counts
                                                                 if a not in names)
            if xs:
                lo, hi = ci95(xs, 0.0, h)
                mean, median = _r(statistics.fmean(xs)), _r(statistics.median(xs))
            else:  # no run perceived the event (every run failed)
                lo, hi, mean, median = 0.0, h, 0.0, 0.0
            out[v] = {"mean_s": mean, "median_s": median, "ci95_s": [_r(lo), _r(hi)],
                      "actions": {a: counts[a] for a in order}, "s_unit": "m",
                      "episodes": len(runs), "with_s": len(xs), "counts": summ["counts"],
                      "time_to_pass": summ["time_to_pass"]}
        d = paired(self.runs["incremental"], self.runs["baseline"], "s_m", h)
        lo_d, hi_d = d["ci95"] if d["ci95"] is not None else (-h, h)
        out["paired_difference"] = {
            "mean": d["mean"] if d["mean"] is not None else 0.0,
            "ci95": [-h if lo_d is None else lo_d, h if hi_d is None else hi_d],
            "n": d["n"], "ahead": d["ahead"], "equal": d["equal"], "behind": d["behind"]}
        out["s_range"] = [0.0, h]
        return out


def _r(x: float) -> float:
    return round(x, 6)


def build_points(scenario: Path, params: list[Param], episodes: int | None,
                 seed: int | None, complements: list[str] | None = None) -> list[DrivePoint]:
    """Every grid point's world; a point `load_drive` refuses gets its reason."""
    from incsym.drive.world import load_drive
    from incsym.sweep.params import complete, grid

    out = []
    for i, values in enumerate(grid(params)):
        full = complete(values, complements or [], scenario)
        p = DrivePoint(i, values, derived={k: full[k] for k in complements or []})
        try:
            p.world = load_drive(scenario, episodes, seed, full)
            p.scenario = p.world.scenario
        except IncsymError as exc:
            p.reason = str(exc)
        out.append(p)
    return out


def check_points(points: list[DrivePoint]) -> None:
    """Refuse (make invalid) a point whose stationary action does not stop the car."""
    from incsym.drive.run import check_commands
    from incsym.sim.simulate import Simulator
    from incsym.sweep.work import _CONTROLLERS
    from incsym.translate.gr1 import translate

    for p in points:
        if not p.ok:
            continue
        assert p.world is not None
        digest = translate(p.world.scenario.spec, "incremental").digest()
        ctrl = _CONTROLLERS.get(digest)
        if ctrl is None:  # pragma: no cover - synthesize keeps every controller it made
            continue
        try:
            check_commands(p.world, Simulator(p.world.scenario, ctrl))
        except IncsymError as exc:
            p.reason = str(exc)


@dataclass(frozen=True)
class DriveChunk:
    """Episodes `lo` .. `hi`-1 of grid point `point`."""

    run: str
    point: int
    world: DriveWorld
    digests: dict[str, str]
    seed: int
    lo: int
    hi: int


@dataclass
class DriveChunkResult:
    """Each system's runs of the chunk's episodes, or the first error."""

    point: int
    lo: int
    hi: int
    runs: dict[str, list[Run]] = field(default_factory=dict)
    error: str = ""


def chunks(points: list[DrivePoint], digests: dict[int, dict[str, str]], seed: int,
           workers: int, run: str) -> list[DriveChunk]:
    """The episodes, split so that every worker gets several chunks."""
    import math

    valid = [p for p in points if p.ok and p.world is not None]
    total = sum(p.world.episodes for p in valid if p.world is not None)
    size = max(1, min(CHUNK_EPISODES, math.ceil(total / max(1, 4 * workers))))
    out = []
    for p in valid:
        assert p.world is not None
        for lo in range(0, p.world.episodes, size):
            out.append(DriveChunk(run, p.index, p.world, digests[p.index], seed, lo,
                                  min(p.world.episodes, lo + size)))
    return out


def run_drive_chunk(chunk: DriveChunk, blobs: dict[str, Blob]) -> DriveChunkResult:
    """Drive both cars of the chunk's episodes in SUMO (one chunk at a time per process:
    libsumo holds one simulation per process); errors become `error`."""
    with _LOCK:
        return _run(chunk, blobs)


def _run(chunk: DriveChunk, blobs: dict[str, Blob]) -> DriveChunkResult:
    from incsym.drive import sumo
    from incsym.drive.episode import run_pair
    from incsym.drive.network import build_network
    from incsym.sim.simulate import Simulator
    from incsym.sweep.work import _controller

    out = DriveChunkResult(chunk.point, chunk.lo, chunk.hi, {v: [] for v in SYSTEMS})
    folder = Path(tempfile.mkdtemp(prefix="incsym-drive-"))
    try:
        sumo.require()
        sc = chunk.world.scenario
        sims = {v: Simulator(sc, _controller(sc, v, blobs[chunk.digests[v]]))
                for v in SYSTEMS}
        net = build_network(chunk.world, folder)
        for i in range(chunk.lo, chunk.hi):
            pair = run_pair(chunk.world, net, sims, i, seed=chunk.seed)
            for v in SYSTEMS:
                out.runs[v].append(pair[v])
    except IncsymError as exc:
        out.error = str(exc)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return out


def finish(p: DrivePoint, parts: list[DriveChunkResult]) -> None:
    """Put a point's chunks back in episode order (an error makes the point invalid)."""
    parts.sort(key=lambda c: c.lo)
    bad = next((c for c in parts if c.error), None)
    if bad is not None:
        p.reason = bad.error
        p.runs, p.s, p.chosen = {}, {}, {}
        return
    p.runs = {v: [r for c in parts for r in c.runs[v]] for v in SYSTEMS}
    p.s = {v: [float(r.s_m) for r in p.runs[v] if r.s_m is not None] for v in SYSTEMS}
    p.chosen = {v: [r.chosen for r in p.runs[v]] for v in SYSTEMS}


def point_line(p: DrivePoint, total: int) -> str:
    """The progress line of a finished (or invalid) point."""
    from incsym.sweep.params import point_head

    head = point_head(p.index, total, p.values, p.derived)
    if not p.ok:
        return f"{head}: invalid: {p.reason}"
    st = p.stats()
    bad = {v: _unsafe(st[v]["counts"]) for v in SYSTEMS}
    return (f"{head}: s (m) baseline {st['baseline']['mean_s']:.2f}, incremental "
            f"{st['incremental']['mean_s']:.2f}; collisions or violations baseline "
            f"{bad['baseline']}, incremental {bad['incremental']}")


def _unsafe(counts: dict[str, int]) -> int:
    return counts["collisions"] + counts["red_violations"] + counts["stop_violations"]


__all__ = ["CHUNK_EPISODES", "DriveChunk", "DriveChunkResult", "DrivePoint", "Value",
           "build_points", "check_points", "chunks", "finish", "is_drive", "point_line",
           "run_drive_chunk"]

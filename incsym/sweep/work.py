"""The sweep's unit of work: a chunk of trials of one grid point, runnable anywhere.

A `Chunk` carries everything a worker needs and pickles small: the point's
`Scenario` (a few kB) and, per system, the GR(1) digest of its controller.
The controllers themselves travel once per worker as `Blob`s: the two files of
the saved controller (format ``incsym-controller/3``, header and node table),
which the worker writes into a private temporary folder and reloads with
`Controller.load` (it checks the digest and the BDD's SHA-256). Loaded
controllers and simulators are kept per process (a few, most recent first).

Trial i of every point draws its world from its own generator, seeded with
`trial_seed(seed, i)`: the results do not depend on how the trials are split
into chunks, on the number of workers or on where they run. Every point uses
the same seeds (common random numbers), so the differences between points are
the parameters' effect, not different luck.
"""

from __future__ import annotations

import hashlib
import random
import shutil
import tempfile
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.errors import IncsymError
from incsym.scenario.loader import Scenario

SYSTEMS = ("baseline", "incremental")
_KEEP = 8  # controllers and simulators kept per worker process


@dataclass(frozen=True)
class Blob:
    """A saved controller as bytes: its header (JSON) and its BDD node table."""

    digest: str  # GR1Spec.digest() of the controller's game
    header: bytes
    bdd_name: str
    bdd: bytes


@dataclass(frozen=True)
class Chunk:
    """Trials `lo` .. `hi`-1 of grid point `point`."""

    run: str  # the sweep's token (workers may outlive one sweep)
    point: int
    scenario: Scenario
    digests: dict[str, str]  # system -> controller digest
    seed: int
    lo: int
    hi: int


@dataclass
class ChunkResult:
    """Each trial's s, chosen action and wait per system, or the first error."""

    point: int
    lo: int
    hi: int
    s: dict[str, list[float]] = field(default_factory=dict)
    chosen: dict[str, list[str]] = field(default_factory=dict)
    error: str = ""
    waited: dict[str, list[int]] = field(default_factory=dict)  # steps waited at the line


def trial_seed(seed: int, trial: int) -> int:
    """The seed of trial `trial` of a sweep run with `--seed seed` (64 bits of SHA-256)."""
    digest = hashlib.sha256(f"incsym-sweep/{seed}/{trial}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def blob_of(ctrl: Any, scratch: Path) -> Blob:
    """`ctrl` saved into `scratch` and read back as bytes."""
    import json

    from incsym.atomic import resolve_member

    header_path = scratch / f"{ctrl.gr1.name}.{ctrl.gr1.variant}.controller.json"
    ctrl.save(header_path)
    header = resolve_member(header_path).read_bytes()
    bdd_name = json.loads(header)["bdd_file"]
    bdd = resolve_member(scratch / bdd_name).read_bytes()
    return Blob(ctrl.gr1.digest(), header, bdd_name, bdd)


_CONTROLLERS: OrderedDict[str, Any] = OrderedDict()
_SIMULATORS: OrderedDict[tuple[str, int, str], Any] = OrderedDict()


def _remember(cache: OrderedDict[Any, Any], key: Any, value: Any) -> None:
    cache[key] = value
    cache.move_to_end(key)
    while len(cache) > _KEEP:
        cache.popitem(last=False)


def keep_controller(ctrl: Any) -> None:
    """Make `ctrl` this process's controller for its digest (forked workers inherit it)."""
    _remember(_CONTROLLERS, ctrl.gr1.digest(), ctrl)


def _controller(sc: Scenario, system: str, blob: Blob) -> Any:
    from incsym.synth.controller import Controller
    from incsym.translate.gr1 import translate

    if blob.digest in _CONTROLLERS:
        _CONTROLLERS.move_to_end(blob.digest)
        return _CONTROLLERS[blob.digest]
    gr1 = translate(sc.spec, system)  # type: ignore[arg-type]
    folder = Path(tempfile.mkdtemp(prefix="incsym-sweep-"))
    try:
        header = folder / "controller.json"
        header.write_bytes(blob.header)
        (folder / blob.bdd_name).write_bytes(blob.bdd)
        ctrl = Controller.load(header, gr1)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    _remember(_CONTROLLERS, blob.digest, ctrl)
    return ctrl


def _simulator(chunk: Chunk, system: str, blobs: dict[str, Blob]) -> Any:
    from incsym.sim.simulate import Simulator

    key = (chunk.run, chunk.point, system)
    if key in _SIMULATORS:
        _SIMULATORS.move_to_end(key)
        return _SIMULATORS[key]
    ctrl = _controller(chunk.scenario, system, blobs[chunk.digests[system]])
    sim = Simulator(chunk.scenario, ctrl)
    _remember(_SIMULATORS, key, sim)
    return sim


def run_chunk(chunk: Chunk, blobs: dict[str, Blob]) -> ChunkResult:
    """Run the chunk's trials for both systems (same worlds); errors become `error`.

    One chunk at a time per process (`_LOCK`): a Dask worker with several
    threads would otherwise share the CUDD managers and the simulators'
    memos between threads, and the GIL gives threads no speed here anyway.
    """
    with _LOCK:
        return _run_chunk(chunk, blobs)


_LOCK = threading.Lock()


def _run_chunk(chunk: Chunk, blobs: dict[str, Blob]) -> ChunkResult:
    from incsym.sim.simulate import draw_world

    out = ChunkResult(chunk.point, chunk.lo, chunk.hi, {v: [] for v in SYSTEMS},
                      {v: [] for v in SYSTEMS}, waited={v: [] for v in SYSTEMS})
    try:
        sims = {v: _simulator(chunk, v, blobs) for v in SYSTEMS}
        for i in range(chunk.lo, chunk.hi):
            world = draw_world(chunk.scenario, random.Random(trial_seed(chunk.seed, i)))
            for v in SYSTEMS:
                r = sims[v].run(i, world)
                out.s[v].append(float(r.s))
                out.chosen[v].append(r.chosen)
                out.waited[v].append(r.waited)
    except IncsymError as exc:
        out.error = str(exc)
    return out

"""Save and load a counter-strategy: a JSON header plus a BDD node table, with hashes.

``DIR/<name>.<variant>.counterstrategy.json`` is the header (format, spec,
its SHA-256 and the GR(1) digest it was computed for, settings, variables,
memory, the SHA-256 of the node table); ``...counterstrategy.bdd.json`` holds
the node table of `init`, `move` and `update` (`incsym.certify.bddio`). The
two are one output set (`incsym.atomic.OutputSet`), published together, and
are read back from one published set.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import OutputSet, locked, resolve_member
from incsym.certify import bddio
from incsym.certify.counter import CounterStrategy, declare_memory
from incsym.errors import ControllerFileError, IncsymError
from incsym.quiet import silenced
from incsym.synth.controller import seal
from incsym.synth.omega_engine import Game, build_game
from incsym.translate.gr1 import GR1Spec

FORMAT = "incsym-counterstrategy/2"
#: The format before every header field was bound by the header's hash.
OLD_FORMAT = "incsym-counterstrategy/1"


class CertificateFileError(IncsymError):
    """A counter-strategy file that cannot be used with this spec (exit 2)."""


@dataclass
class LoadedCertificate:
    """A certificate read back into a fresh game of its spec."""

    game: Game
    init: Any
    move: Any
    update: Any
    memory: dict[str, tuple[int, int]]
    empty_init: bool
    path: Path


def counter_path(out_dir: Path, gr1: GR1Spec) -> Path:
    """Where `incsym synth` saves the counter-strategy of `gr1`."""
    return out_dir / f"{gr1.name}.{gr1.variant}.counterstrategy.json"


def _table(cs: CounterStrategy) -> dict[str, Any]:
    with silenced():
        return bddio.dump(cs.game.aut.bdd, {"init": cs.init, "move": cs.move,
                                             "update": cs.update})


def reload(cs: CounterStrategy) -> LoadedCertificate:
    """`cs` written to its node table and read back into a fresh game of its spec."""
    game = build_game(cs.gr1)
    declare_memory(game.aut, cs.memory)
    roots = bddio.load(game.aut.bdd, json.loads(json.dumps(_table(cs))))
    return LoadedCertificate(game, roots["init"], roots["move"], roots["update"],
                             dict(cs.memory), cs.empty_init, Path())


def _variables(gr1: GR1Spec) -> dict[str, Any]:
    """The header's record of `gr1`'s variables."""
    return {k: {"owner": v.owner, "type": v.kind, "lo": v.lo, "hi": v.hi, "label": v.shown}
            for k, v in gr1.variables.items()}


def save(cs: CounterStrategy, path: Path) -> None:
    """Write the certificate (node table, then header) atomically."""
    gr1 = cs.gr1
    bdd_path = path.with_suffix(".bdd.json")
    table = _table(cs)
    table_text = json.dumps(table, separators=(",", ":")) + "\n"
    header = seal({
        "format": FORMAT,
        "incsym_version": __version__,
        **gr1.file_identity(),
        "init_rule": gr1.init_rule,
        "variables": _variables(gr1),
        "memory": {k: list(r) for k, r in cs.memory.items()},
        "empty_init": cs.empty_init,
        "bdd_file": bdd_path.name,
        "bdd_sha256": hashlib.sha256(table_text.encode()).hexdigest(),
        "bdd_nodes": len(table["nodes"]),
        "ranks": cs.stats.get("ranks"),
    })
    with OutputSet(path.parent, path.name.removesuffix(".json")) as out:
        out.write_text(bdd_path.name, table_text)
        out.write_text(path.name, json.dumps(header, indent=2) + "\n")
        out.publish()


def load(path: Path, gr1: GR1Spec) -> LoadedCertificate:
    """Read a certificate for `gr1` into a fresh game (no solving)."""
    try:
        return _load(path, gr1)
    except ControllerFileError as exc:  # the bounded readers' messages
        raise CertificateFileError(str(exc)) from None


def _load(path: Path, gr1: GR1Spec) -> LoadedCertificate:
    def bad(msg: str) -> CertificateFileError:
        return CertificateFileError(f"{path}: {msg}; run `incsym synth` again")

    from incsym.synth.controller import BDD_MAX_BYTES, HEADER_MAX_BYTES, read_bounded, sealed

    with locked(path.parent, exclusive=False):  # header and table from one published set
        real = resolve_member(path)
        try:
            header = json.loads(read_bounded(real, HEADER_MAX_BYTES, "counter-strategy"))
        except ValueError as exc:
            raise CertificateFileError(f"{path}: cannot read the counter-strategy: {exc}"
                                       ) from None
        name = header.get("bdd_file") if isinstance(header, dict) else None
        raw = None
        if isinstance(name, str) and name and Path(name).name == name and \
                not name.startswith("."):
            raw = read_bounded(real.parent / name, BDD_MAX_BYTES, "counter-strategy BDD")
    if isinstance(header, dict) and header.get("format") == OLD_FORMAT:
        raise bad(f"made by an older incsym (format {OLD_FORMAT}, whose header fields are not "
                  "bound by a hash)")
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        got = header.get("format") if isinstance(header, dict) else None
        raise CertificateFileError(f"{path}: not an incsym counter-strategy (format {got!r}, "
                                   f"expected {FORMAT!r})")
    if not sealed(header):
        raise bad("damaged header (its fields do not match its header_sha256: edited or "
                  "damaged)")
    ident = gr1.file_identity()
    if header.get("gr1_sha256") != gr1.digest() or header.get("variant") != ident["variant"] \
            or header.get("settings") != ident["settings"] or \
            header.get("variables") != _variables(gr1):
        raise bad(f"was computed for a different spec or variant ({header.get('spec')}, "
                  f"{header.get('variant')})")
    try:
        memory = {str(k): (int(r[0]), int(r[1])) for k, r in dict(header["memory"]).items()}
        bdd_file = path.parent / str(header["bdd_file"])
        empty = bool(header["empty_init"])
        want = str(header["bdd_sha256"])
    except (KeyError, TypeError, ValueError, IndexError):
        raise bad("damaged header (memory, bdd_file, empty_init, bdd_sha256)") from None
    for k, (lo, hi) in memory.items():
        if not k.startswith("_") or not k[1:].isidentifier() or k in gr1.variables or \
                not 0 <= lo <= hi:
            raise bad(f"damaged header (memory variable {k!r} with range {lo}..{hi})")
    if raw is None:
        raise bad("damaged header (bdd_file must name a file beside the header)")
    text = raw.decode("utf-8", errors="replace")
    if hashlib.sha256(text.encode()).hexdigest() != want:
        raise bad(f"the node table {bdd_file.name} does not match its hash in the header")
    game = build_game(gr1)
    try:
        declare_memory(game.aut, memory)
        roots = bddio.load(game.aut.bdd, json.loads(text))
        return LoadedCertificate(game, roots["init"], roots["move"], roots["update"], memory,
                                 empty, path)
    except (ValueError, KeyError, TypeError) as exc:
        raise bad(f"damaged node table {bdd_file.name} ({exc})") from None

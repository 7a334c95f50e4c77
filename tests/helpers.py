"""Test helpers: repo paths and building games from YAML text."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from incsym.model import load_spec_text
from incsym.synth.omega_engine import Game, build_game
from incsym.translate import translate

ROOT = Path(__file__).resolve().parent.parent
SPECS = sorted((ROOT / "specs").glob("*.yaml"))
UNREALIZABLE = sorted((ROOT / "specs" / "unrealizable").glob("*.yaml"))
# The peers' own test specifications, read in place (never copied into the repository).
PEER_SPECS = Path(os.environ.get("INCSYM_PEER_SPECS", str(ROOT.parent / "shared" / "peer-specs")))


def peer_manifest() -> list[dict[str, Any]]:
    """The entries of the peer suite's manifest.json, or [] when the folder is absent."""
    path = PEER_SPECS / "manifest.json"
    if not path.is_file():
        return []
    entries: list[dict[str, Any]] = json.loads(path.read_text())
    return entries


def peer_id(entry: dict[str, Any]) -> str:
    return f"{Path(entry['file']).name}[{entry['options']}]"


def gr1c_init_of(entry: dict[str, Any]) -> list[str]:
    """The --gr1c-init option that matches the entry's gr1c command line."""
    return ["--gr1c-init", "ALL_INIT"] if "-n ALL_INIT" in entry["options"] else []


def game_of(text: str, variant: str = "incremental") -> Game:
    return build_game(translate(load_spec_text(text, "<test>"), variant))  # type: ignore[arg-type]


def holds(game: Game, part: str, values: dict[str, Any]) -> bool:
    """Whether every conjunct of `part` holds at the full assignment `values`."""
    aut = game.aut
    u = aut.true
    for _, b in game.of_part(part):
        u &= b
    r = aut.let(values, u)
    assert r in (aut.true, aut.false), f"assignment does not fix {part}: {values}"
    return bool(r == aut.true)


def step_values(game: Game, now: dict[str, Any], nxt: dict[str, Any]) -> dict[str, Any]:
    """Merge a current and a next assignment (primed), filling actions with False."""
    vals: dict[str, Any] = {}
    for v, info in game.gr1.variables.items():
        default: Any = False if info.kind == "bool" else 0
        vals[v] = now.get(v, default)
        vals[f"{v}'"] = nxt.get(v, default)
    return vals

"""Interchange with gr1c and slugs: writing slugsin, reading it back, same game."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from helpers import SPECS, UNREALIZABLE
from incsym.interchange.foreign import build
from incsym.interchange.slugsin import export_names, parse_slugsin, to_slugsin
from incsym.model import load_spec
from incsym.model.spec import PARTS
from incsym.synth.controller import synthesize
from incsym.synth.omega_engine import build_game
from incsym.translate import translate
from incsym.translate.formula import to_bdd
from incsym.translate.gr1 import GR1Spec

ALL_YAML = [*SPECS, *UNREALIZABLE]


def _linked(gr1: GR1Spec, back: GR1Spec) -> tuple[Any, Any]:
    """One automaton with `gr1`'s integers and `back`'s bits, and the link between them."""
    game = build_game(gr1)
    aut = game.aut
    bits = {info.shown: name for name, info in back.variables.items()}
    aut.declare_variables(**{v: "bool" for v in bits.values()})
    link = aut.true
    names = export_names(gr1)
    for v, info in gr1.variables.items():
        if info.kind == "bool":
            for p in ("", "'"):
                link &= aut.add_expr(f"{v}{p} <=> {bits[v]}{p}")
            continue
        for p in ("", "'"):
            u = aut.false
            for val in range(info.lo, info.hi + 1):
                c = val - info.lo
                term = aut.add_expr(f"{v}{p} = {val}")
                for i, b in enumerate(names[v]):
                    bit = aut.add_expr(f"{bits[b]}{p}")
                    term &= bit if (c >> i) & 1 else ~bit
                u |= term
            link &= u
    return aut, link


@pytest.mark.parametrize("path", ALL_YAML, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_slugsin_of_every_shipped_spec_is_the_same_game(path: Path, variant: str) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    back = build(parse_slugsin(to_slugsin(gr1), "exported.slugsin"))
    ours = [t for p in PARTS for t in gr1.part(p)]
    theirs = [t for t in back.formulas if t.origin.kind == "source"]
    assert [t.part for t in theirs] == [t.part for t in ours]
    aut, link = _linked(gr1, back)
    cache: dict[Any, Any] = {}
    for t, u in zip(ours, theirs, strict=True):
        a = to_bdd(t.formula, aut, cache)
        b = to_bdd(u.formula, aut, cache)
        assert link & ~a.equiv(b) == aut.false, t.origin
    assert synthesize(back).solution.realizable == synthesize(gr1).solution.realizable == \
        (path not in UNREALIZABLE)


def test_slugsin_bit_blasts_integers_as_slugs_does() -> None:
    text = to_slugsin(translate(load_spec(Path("specs/stop_sign.yaml"))))
    head = text[:text.index("[ENV_INIT]")]
    assert "[INPUT]\nsign@0.0.4\nsign@1\nsign@2\nsign_cell@0.0.6\nsign_cell@1\nsign_cell@2\n" \
        in head
    assert "[OUTPUT]\nmove\nattention\nslow_down\nprepare_to_stop\nstop\n" in head
    # the domain bound sign <= 4 on the bits of sign - 0: !b2 | (!b1 & !b0)
    assert "# env_init: domain sign: 0..4\n| ! sign@2 & ! sign@1 & ! sign@0.0.4 1\n" in text
    assert "# env_safety: domain sign: 0..4\n| ! sign@2' & ! sign@1' & ! sign@0.0.4' 1\n" in text
    sections = [line for line in text.splitlines() if line.startswith("[")]
    assert sections == ["[INPUT]", "[OUTPUT]", "[ENV_INIT]", "[ENV_TRANS]", "[ENV_LIVENESS]",
                        "[SYS_INIT]", "[SYS_TRANS]", "[SYS_LIVENESS]"]


def test_slugsin_refuses_semantics_slugs_lacks() -> None:
    import dataclasses

    from incsym.interchange.errors import ExportError
    from incsym.model.spec import Settings

    gr1 = translate(load_spec(Path("specs/work_zone.yaml")))
    moore = dataclasses.replace(gr1, settings=Settings(moore=True))
    with pytest.raises(ExportError) as exc:
        to_slugsin(moore)
    assert str(exc.value) == (
        "work_zone: slugs solves Mealy games in which the system wins once the environment "
        "breaks its safety (moore=False, plus_one=False); this spec has moore=True, "
        "plus_one=False")
    ea = dataclasses.replace(gr1, settings=Settings(qinit="\\E \\A"))
    with pytest.raises(ExportError) as exc:
        to_slugsin(ea)
    assert str(exc.value).endswith("this spec has qinit '\\E \\A'")

"""Writing a `GR1Spec` for slugs or gr1c: what both targets need (`export` dispatches).

Both peers solve the Mealy game in which the system wins once the
environment breaks its safety (moore=False, plus_one=False), so other
settings are refused. The initial-condition rules differ in one case
(`incsym.synth.initial.coincides_with_qinit`): when ``SYSINIT`` cannot hold,
gr1c's default ALL_ENV_EXIST_SYS_INIT calls a spec realizable (no initial
state at all) while slugs' rule (qinit '\\A \\E') calls it unrealizable
unless ``ENV_INIT`` cannot hold either. The writers keep the verdict:

- to slugsin, a gr1c-rule spec whose SYSINIT cannot hold gets ``ENV_INIT``
  ``0`` (no initial state in slugs either: the same game, realizable);
- to gr1c, a qinit spec whose SYSINIT cannot hold while ENV_INIT can is
  refused: gr1c's default rule has no unrealizable game without an initial
  state, so no gr1c file says what the spec says.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from incsym.interchange.errors import ExportError

if TYPE_CHECKING:
    from incsym.model.spec import Part
    from incsym.translate.gr1 import GR1Spec

MAX_NODES = 2_000_000  # nodes a written formula may have (gr1c text has no shared parts)


def check_exportable(gr1: GR1Spec, tool: str) -> None:
    """Refuse settings the peer tools do not have (both are Mealy, plus_one=False)."""
    s = gr1.settings
    if s.moore or s.plus_one:
        raise ExportError(f"{gr1.name}: {tool} solves Mealy games in which the system wins once "
                          f"the environment breaks its safety (moore=False, plus_one=False); "
                          f"this spec has moore={s.moore}, plus_one={s.plus_one}")


def part_name(gr1: GR1Spec, part: Part) -> str:
    """The source's own name of a part: SYSINIT (gr1c), SYS_INIT (slugs), sys_init (YAML)."""
    if gr1.source_format == "gr1c":
        return part.replace("_", "").upper().replace("SAFETY", "TRANS").replace("PROG", "GOAL")
    if gr1.source_format in ("slugsin", "structuredslugs"):
        return {"env_safety": "ENV_TRANS", "sys_safety": "SYS_TRANS", "env_prog": "ENV_LIVENESS",
                "sys_prog": "SYS_LIVENESS"}.get(part, part.upper())
    return part


def refuse_gr1c_default(gr1: GR1Spec) -> None:
    """Refuse a qinit spec whose sys_init cannot hold while its env_init can (module doc)."""
    from incsym.synth.initial import satisfiable

    if gr1.init_rule != "qinit" or satisfiable(gr1, "sys_init") or \
            not satisfiable(gr1, "env_init"):
        return
    origins = "; ".join(str(t.origin) for t in gr1.part("sys_init")[:3])
    sys_init, env_init = part_name(gr1, "sys_init"), part_name(gr1, "env_init")
    raise ExportError(f"{gr1.name}: {sys_init} cannot hold ({origins}) while {env_init} can, so "
                      "the spec is unrealizable (an initial input has no initial answer); "
                      "gr1c's default ALL_ENV_EXIST_SYS_INIT calls such a file realizable (it "
                      "has no initial state at all), so no gr1c file has this verdict")

"""Name the fairness assumption a spec with a dynamic level is missing (`missing_fairness`).

A dynamic level without `eventually` lets the world keep a state for ever (a
light red while the car waits). When such a spec is unrealizable, or
realizable only vacuously, `missing_fairness` tries every fairness set the
loader would accept, smallest first, and names those that make the spec
realizable without vacuity errors. See docs/semantics.md, section 8.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

from incsym.model.dynamic import NONE, unreachable
from incsym.model.spec import Dynamic, Spec, Symbol, Tree
from incsym.synth.vacuity import Finding
from incsym.translate.gr1 import GR1Spec, Variant

MAX_CANDIDATES = 64  # fairness sets tried per tree


def candidates(dyn: Dynamic) -> list[tuple[Symbol | None, ...]]:
    """The `eventually` sets the loader accepts for `dyn`, smallest first, in member order.

    ``None`` stands for ``none`` (offered when some change leads to it).
    """
    pool: list[Symbol | None] = list(dyn.members)
    if any(b is None for _, b in dyn.changes):
        pool.append(None)
    out: list[tuple[Symbol | None, ...]] = []
    for size in range(1, len(pool) + 1):
        for combo in itertools.combinations(pool, size):
            if set(dyn.members) <= set(combo):
                continue  # names every member: it assumes nothing (the loader refuses it)
            if not unreachable(dyn.members, dyn.changes, combo):
                out.append(combo)
                if len(out) >= MAX_CANDIDATES:
                    return out
    return out


def _shown(combo: tuple[Symbol | None, ...]) -> str:
    names = [NONE if b is None else b for b in combo]
    return names[0] if len(names) == 1 else f"[{', '.join(names)}]"


def _with_fairness(spec: Spec, tree: Tree, combo: tuple[Symbol | None, ...]) -> Spec:
    """`spec` with `eventually: combo` on `tree`'s dynamic level."""
    assert tree.dynamic is not None
    new = replace(tree, dynamic=replace(tree.dynamic, eventually=combo,
                                        eventually_loc=tree.dynamic.loc))
    return replace(spec, trees=tuple(new if t is tree else t for t in spec.trees),
                   symbols={s: (new if t is tree else t) for s, t in spec.symbols.items()})


def _works(spec: Spec, variant: Variant) -> bool:
    """Whether `spec` is realizable with no vacuity error."""
    from incsym.synth.controller import synthesize
    from incsym.synth.vacuity import reported
    from incsym.translate.gr1 import translate

    res = synthesize(translate(spec, variant))
    if res.controller is None:
        return False
    return not any(f.severity == "error" for f in reported(res.game, res.controller))


def missing_fairness(gr1: GR1Spec) -> Finding | None:
    """The `missing_fairness` finding of an unrealizable or vacuous `gr1`, or None.

    Only YAML specs with a dynamic level lacking `eventually` are looked at;
    each such tree is tried on its own.
    """
    spec = gr1.spec
    if spec is None or gr1.variant not in ("incremental", "baseline"):
        return None
    variant: Variant = "incremental" if gr1.variant == "incremental" else "baseline"
    for tree in spec.trees:
        dyn = tree.dynamic
        if dyn is None or dyn.eventually:
            continue
        found: list[tuple[Symbol | None, ...]] = []
        for combo in candidates(dyn):
            if found and len(combo) > len(found[0]):
                break
            if _works(_with_fairness(spec, tree, combo), variant):
                found.append(combo)
        if not found:
            continue
        where = next(i for i, t in enumerate(spec.trees) if t is tree)
        kept = [m for m in dyn.members if m not in found[0]]
        options = " or ".join(f"eventually: {_shown(c)}" for c in found)
        message = (f"the world may keep {tree.name} at {_list(kept)} for ever; the spec is "
                   f"realizable with the fairness assumption {options} on the dynamic "
                   f'{dyn.describe()} of tree "{tree.name}": add it to trees[{where}].dynamic')
        origin = f"dynamic {tree.name}: {dyn.describe()} ({dyn.loc.file}:{dyn.loc.line})"
        return Finding("error", "missing_fairness", message, (origin,))
    return None


def _list(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]

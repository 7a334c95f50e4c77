"""The `faults:` block of a scenario: sensor fault models (docs/faults.md).

Each model applies to one tree and is drawn step by step, by the distance of
the tree's object (or, for a phantom, of the place where it would stand):

- ``missed_detection: {tree: p}``: per trial, the object goes unseen until the
  spec forces its perception (drawn once per trial);
- ``misclassification: {tree: {probability, level}}``: at each step the perceived
  node is replaced by a wrong one: a sibling of its ancestor at `level` (default:
  of the perceived node itself), as deep as the knowledge was;
- ``dropout: {tree: {probability, steps, to}}``: the knowledge falls back to its
  ancestor at level `to` (default: nothing) for `steps` steps;
- ``phantom: {tree: {probability, steps, level}}``: while nothing of the tree is
  perceived, an object that is not there is perceived at `level` (default the
  root's) for `steps` steps;
- ``latency: {tree: {steps, probability}}``: the tree's perception is `steps`
  steps old (at each step with `probability`, default 1).

A probability is a number in [0, 1] or a table ``{distance: p}``: at distance d
the entry of the nearest listed distance at or beyond d applies, 0 beyond the
farthest one (so ``{3: 0.2}`` means 0.2 from 3 cells on, 0 farther).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from incsym.errors import Location, ScenarioError
from incsym.model.perception import distance_key
from incsym.model.spec import Tree
from incsym.model.validate import suggest
from incsym.model.yamlsrc import Node

#: The step-by-step fault models, in the order they are applied to a perception.
MODELS = ("latency", "dropout", "misclassification", "phantom")
KINDS = ("missed_detection", *MODELS)
#: The keys of each model's mapping (`probability` everywhere).
MODEL_KEYS: dict[str, tuple[str, ...]] = {
    "misclassification": ("probability", "level"),
    "dropout": ("probability", "steps", "to"),
    "phantom": ("probability", "steps", "level"),
    "latency": ("probability", "steps"),
}
MAX_STEPS = 1000
NOTHING = "nothing"


@dataclass(frozen=True)
class FaultModel:
    """One fault model of one tree."""

    kind: str  # one of MODELS
    tree: str
    rows: tuple[tuple[float, float], ...]  # (distance, p), nearest first; see p_at
    level: int  # misclassification: the wrong branch's depth (-1: the knowledge's own);
    # dropout: the depth knowledge falls back to (-1: nothing); phantom: the depth seen
    steps: int  # dropout / phantom: duration; latency: the age of the perception

    def p_at(self, distance: float) -> float:
        """The probability at `distance`: the entry of the nearest listed distance at or
        beyond it, 0 beyond them all."""
        for d, p in self.rows:
            if d + 1e-9 >= distance:
                return p
        return 0.0


def _err(loc: Location, msg: str) -> ScenarioError:
    return ScenarioError(loc, msg)


def _prob(node: Node) -> float:
    v = node.value if node.kind == "scalar" else None
    if isinstance(v, bool) or not isinstance(v, int | float) or math.isnan(v) or \
            not 0.0 <= v <= 1.0:
        raise _err(node.loc, f"expected a probability in [0, 1]; got {node.plain()!r}")
    return float(v)


def _probability(node: Node, horizon: float) -> tuple[tuple[float, float], ...]:
    if not node.is_map():
        return ((math.inf, _prob(node)),)
    rows: list[tuple[float, float]] = []
    for dkey, pnode in node.items():
        dloc = node.child_loc(dkey)
        d = distance_key(dkey)
        if d is None or d < 0 or d > horizon + 1e-9:
            raise _err(dloc, f"distance must be a number 0..{horizon:g} (the spec's horizon); "
                       f"got {dkey!r}")
        if any(abs(d - e) < 1e-9 for e, _ in rows):
            raise _err(dloc, f"distance {d:g} is listed twice")
        rows.append((d, _prob(pnode)))
    if not rows:
        raise _err(node.loc, "expected a probability or a table {distance: probability}")
    return tuple(sorted(rows))


def _level(node: Node, tree: Tree, what: str, nothing: bool = False) -> int:
    v = node.value if node.kind == "scalar" else None
    text = str(v)
    if nothing and text == NOTHING:
        return -1
    if isinstance(v, str) and v in tree.levels:
        return tree.levels.index(v)
    if isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= tree.height:
        return v
    alts = (*tree.levels, NOTHING) if nothing else tree.levels
    raise _err(node.loc, f'{what}: tree "{tree.name}" has no level {node.plain()!r}'
               f"{suggest(text, alts)}; levels: {', '.join(tree.levels)} (or a depth "
               f"0..{tree.height}{', or nothing' if nothing else ''})")


def _steps(node: Node | None, default: int, lo: int) -> int:
    if node is None:
        return default
    v = node.value
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= MAX_STEPS:
        raise _err(node.loc, f"expected a whole number of steps {lo}..{MAX_STEPS}; got "
                   f"{node.plain()!r}")
    return v


def _has_sibling(tree: Tree, depth: int) -> bool:
    return any(len(kids) > 1 for n, kids in tree.children.items() if tree.depth[n] == depth - 1)


def parse_faults(node: Node | None, trees: dict[str, Tree], horizon: float
                 ) -> tuple[dict[str, float], tuple[FaultModel, ...]]:
    """The missed detections (tree -> p) and the step-by-step models of `faults:`."""
    if node is None:
        return {}, ()
    if not node.is_map():
        raise _err(node.loc, "faults must be a mapping, e.g. {missed_detection: {light: 0.05}}")
    missed: dict[str, float] = {}
    models: list[FaultModel] = []
    for key, val in node.items():
        kloc = node.child_loc(key)
        if key not in KINDS:
            raise _err(kloc, f'unknown fault "{key}"{suggest(key, KINDS)}; known: '
                       f"{', '.join(KINDS)}")
        if not val.is_map():
            raise _err(val.loc, f"{key} maps tree names to "
                       f"{'probabilities' if key == 'missed_detection' else 'a fault model'}")
        for tname, body in val.items():
            if tname not in trees:
                raise _err(val.child_loc(tname), f'unknown tree "{tname}"'
                           f"{suggest(tname, trees)}; trees: {', '.join(trees)}")
            if key == "missed_detection":
                missed[tname] = _prob(body)
                continue
            models.append(_model(key, trees[tname], body, horizon))
    return missed, tuple(models)


def _model(kind: str, tree: Tree, body: Node, horizon: float) -> FaultModel:
    keys = MODEL_KEYS[kind]
    if not body.is_map():
        raise _err(body.loc, f"{kind}.{tree.name} is a mapping with keys {', '.join(keys)}, "
                   "e.g. {probability: 0.1}")
    for k, _ in body.items():
        if k not in keys:
            raise _err(body.child_loc(k), f'unknown key "{k}"{suggest(k, keys)} of {kind}; '
                       f"valid keys: {', '.join(keys)}")
    pnode = body.get("probability")
    if pnode is None and kind != "latency":
        raise _err(body.loc, f'{kind}.{tree.name}: missing required key "probability"')
    rows = ((math.inf, 1.0),) if pnode is None else _probability(pnode, horizon)
    lnode = body.get("to" if kind == "dropout" else "level")
    level = -1
    if kind == "misclassification":
        if lnode is not None:
            level = _level(lnode, tree, f"{kind}.{tree.name}.level")
        depths = [level] if level >= 0 else list(range(1, tree.height + 1))
        if not any(_has_sibling(tree, d) for d in depths if d > 0):
            where = body.child_loc("level") if lnode is not None else body.loc
            lv = (f"level {tree.levels[level]}" if level >= 0 else "any level")
            raise _err(where, f'misclassification of tree "{tree.name}": no node at {lv} has '
                       "a sibling, so there is nothing to mistake it for")
    elif kind == "dropout":
        if lnode is not None:
            level = _level(lnode, tree, f"{kind}.{tree.name}.to", nothing=True)
    elif kind == "phantom":
        level = 0 if lnode is None else _level(lnode, tree, f"{kind}.{tree.name}.level")
    steps = _steps(body.get("steps"), 1, 1 if kind != "latency" else 0)
    return FaultModel(kind, tree.name, rows, level, steps)


def describe(models: tuple[FaultModel, ...]) -> list[dict[str, Any]]:
    """The models as plain data (results.json)."""
    out = []
    for m in models:
        p: Any = m.rows[0][1] if m.rows[0][0] == math.inf else {f"{d:g}": q for d, q in m.rows}
        out.append({"kind": m.kind, "tree": m.tree, "probability": p, "level": m.level,
                    "steps": m.steps})
    return out

"""Load and validate scenario YAML: ground-truth distributions and resolution models.

A scenario names a spec and says, for simulation only, how likely each ground
symbol is and how likely each tree level is to be resolved by each distance.
Synthesis never sees these numbers (Kamale et al., ICRA 2023, Sec. V-B).
"""

from __future__ import annotations

import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from incsym.errors import Location, ScenarioError, SpecError
from incsym.model import Spec
from incsym.model.perception import distance_key
from incsym.model.spec import Perception, Tree
from incsym.model.validate import identifier, suggest
from incsym.model.yamlsrc import (
    Node,
    decode_input,
    load_located_text,
    override,
    read_input,
    refuse_other_kind,
)
from incsym.scenario.dynamics import parse_dynamics
from incsym.scenario.dynamics import probability as _prob

ABSENT = "absent"
KEYS = ("name", "description", "spec", "event", "trials", "seed", "ground_truth", "resolution",
        "faults", "placement",
        "bad_actions", "coupling", "expect", "drive", "dynamics")
#: How a tree's levels become resolvable (`coupling:`): one draw per tree (a finer level
#: never before a coarser one), or one draw per level (docs/semantics.md, 10.2).
COUPLINGS = ("nested", "independent")
SYSTEM_NAMES = ("baseline", "incremental")
#: Keys `incsym sweep` may set although the file leaves them out (their default applies).
SWEEP_ADDABLE = ("coupling",)
#: What a scenario may declare it expects of its comparison (`expect:`; `incsym batch`).
EXPECT_KEYS = ("min_mean_s", "max_mean_s", "min_paired_difference", "max_count", "min_count",
               "min_mean_wait", "max_mean_wait")


@dataclass(frozen=True)
class Expectation:
    """One threshold of a scenario's `expect:` (checked by `incsym batch`)."""

    kind: str  # one of EXPECT_KEYS
    system: str | None  # baseline | incremental (None: the paired difference)
    action: str | None  # max_count / min_count only
    bound: float
    loc: Location

    def key(self) -> str:
        """The dotted key as written: `min_mean_s.incremental`, `max_count.baseline.x`."""
        return ".".join(x for x in (self.kind, self.system, self.action) if x)

    def holds(self, value: float) -> bool:
        if self.kind.startswith("min_"):
            return value >= self.bound - 1e-12
        return value <= self.bound + 1e-12

    def describe(self) -> str:
        op = ">=" if self.kind.startswith("min_") else "<="
        what = {"min_mean_s": "mean s", "max_mean_s": "mean s",
                "min_mean_wait": "mean steps waited at the line",
                "max_mean_wait": "mean steps waited at the line",
                "min_paired_difference": "mean paired difference (incremental - baseline)",
                "max_count": "count", "min_count": "count"}[self.kind]
        who = f"{self.system} " if self.system else ""
        act = f" of {self.action}" if self.action else ""
        return f"{who}{what}{act} {op} {self.bound:g}"


@dataclass(frozen=True)
class Scenario:
    """A validated scenario bound to its spec."""

    name: str
    file: str
    description: str
    spec_path: Path
    spec: Spec
    event: str  # tree name
    trials: int
    seed: int
    ground_truth: dict[str, dict[str, float]]  # tree -> leaf|absent -> probability
    resolution: dict[str, dict[int, tuple[tuple[float, float], ...]]]  # tree->depth->(d, p)
    bad_actions: tuple[str, ...]
    missed_detection: dict[str, float] = field(default_factory=dict)  # tree -> P(missed)
    placement: dict[str, int] = field(default_factory=dict)  # tree -> cells behind the first
    resolution_line: int = 0
    coupling: dict[str, str] = field(default_factory=dict)  # tree -> independent (else nested)
    expect: tuple[Expectation, ...] = ()
    #: the `drive:` block as read (incsym.drive.world validates it; compare ignores it)
    drive: Node | None = field(default=None, compare=False, repr=False)
    # tree -> how its dynamic level changes (incsym.scenario.dynamics: Phases or Markov)
    dynamics: dict[str, Any] = field(default_factory=dict)

    def coupling_of(self, tree: str) -> str:
        """`nested` (one draw per tree, the default) or `independent` (one per level)."""
        return self.coupling.get(tree, "nested")

    def p_resolved(self, tree: str, depth: int, distance: float) -> float:
        """P(depth resolved by the time the object is `distance` away)."""
        return _step(self.resolution[tree].get(depth, ()), distance)

    def node_probability(self, tree: Tree) -> dict[str, float]:
        """P(node) by total probability over the leaves below it (present objects)."""
        gt = self.ground_truth[tree.name]
        out: dict[str, float] = {}
        for n in reversed(tree.nodes):
            if tree.is_leaf(n):
                out[n] = gt.get(n, 0.0)
            else:
                out[n] = sum(out[c] for c in tree.children[n])
        return {n: out[n] for n in tree.nodes}


def _err(loc: Location, msg: str) -> ScenarioError:
    return ScenarioError(loc, msg)


def load_scenario(path: str | Path, trials: int | None = None,
                  seed: int | None = None, overrides: dict[str, Any] | None = None) -> Scenario:
    """Load `path`, its spec, and validate the probabilities against the trees.

    `overrides` sets values at dotted key paths before validation (`incsym
    sweep`): keys under ``spec.`` go to the spec (its file's or the embedded
    one), the others to the scenario; every key must exist.
    """
    p = Path(path)
    raw = read_input(p)
    root = load_located_text(decode_input(raw, str(p)), str(p))
    own = {k: v for k, v in (overrides or {}).items() if not k.startswith("spec.")}
    of_spec = {k[5:]: v for k, v in (overrides or {}).items() if k.startswith("spec.")}
    if own and root.is_map():
        override(root, own, addable=SWEEP_ADDABLE)
    if not root.is_map():
        raise _err(root.loc, f"a scenario is a mapping with keys {', '.join(KEYS)}")
    refuse_other_kind(root, "scenario")
    for key, _ in root.items():
        if key not in KEYS:
            raise _err(root.child_loc(key), f'unknown key "{key}"{suggest(key, KEYS)}; valid '
                       f"keys: {', '.join(KEYS)}")
    for key in ("name", "spec", "ground_truth"):
        if root.get(key) is None:
            raise _err(Location(root.loc.file, root.loc.line, key),
                       f'missing required key "{key}"')
    name_node = cast(Node, root.get("name"))
    try:
        name = identifier(name_node, "name")
    except SpecError as exc:
        raise _err(exc.loc, exc.message) from None
    spec_node = cast(Node, root.get("spec"))
    if spec_node.is_map():
        # an embedded spec: validated like a spec file, located in this file
        from incsym.model.loader import build_spec

        if of_spec:
            override(spec_node, of_spec)
        spec = build_spec(spec_node, raw + (repr(sorted(of_spec.items())).encode()
                                            if of_spec else b""))
        spec_path = Path(os.path.normpath(p))
    else:
        what = ("spec must be the path of a spec file (relative to this file) or an "
                "embedded spec mapping")
        if not isinstance(spec_node.value, str):
            raise _err(spec_node.loc, f"{what}; got {spec_node.plain()!r}")
        if not spec_node.value.strip():
            raise _err(spec_node.loc, f"{what}; got an empty string")
        spec_path = Path(os.path.normpath(p.parent / spec_node.value))
        if spec_path.is_dir():
            raise _err(spec_node.loc, f'spec "{spec_node.value}" is a folder ({spec_path}); '
                       "give the spec file")
        if not spec_path.exists() and not spec_path.is_symlink():
            raise _err(spec_node.loc, f'spec file "{spec_node.value}" not found (looked at '
                       f"{spec_path})")
        spec = _named_spec(spec_path, spec_node, of_spec)
    trees = {t.name: t for t in spec.trees}
    ev = root.get("event")
    if ev is not None and not isinstance(ev.value, str):
        raise _err(ev.loc, f"event must be a tree name; trees: {', '.join(trees)}")
    event = spec.trees[0].name if ev is None else str(ev.value)
    if event not in trees:
        assert ev is not None
        raise _err(ev.loc, f'unknown event tree "{event}"{suggest(event, trees)}; trees: '
                   f'{", ".join(trees)}')
    n_trials = _int(root.get("trials"), 100, 1, 1_000_000)
    n_seed = _int(root.get("seed"), 0, 0, 2**63 - 1)
    gt = _ground_truth(cast(Node, root.get("ground_truth")), trees, event)
    coupling = _coupling(root.get("coupling"), trees)
    res = _resolution(root.get("resolution"), trees, spec, coupling)
    bad = root.get("bad_actions")
    if bad is None:
        bad_actions = tuple(a for a in spec.actions.names if a in ("hard_stop", "infeasible"))
    else:
        if not bad.is_seq():
            raise _err(bad.loc, "bad_actions must be a list of action names")
        bad_actions = tuple(str(x.value) for x in bad.value)
        for x in bad.value:
            if x.value not in spec.actions.names:
                raise _err(x.loc, f'unknown action "{x.value}"'
                           f"{suggest(str(x.value), spec.actions.names)}; actions: "
                           f"{', '.join(spec.actions.names)}")
    desc = root.get("description")
    if desc is not None and not isinstance(desc.value, str):
        raise _err(desc.loc, "description must be a string")
    _check_against_spec(res, trees, spec, root.get("resolution"))
    missed = _faults(root.get("faults"), trees)
    placement = _placement(root.get("placement"), trees)
    expect = _expect(root.get("expect"), spec)
    dynamics: dict[str, Any] = {}
    if root.get("dynamics") is not None:
        dynamics = dict(parse_dynamics(root.get("dynamics"), spec, event, gt))
    return Scenario(
        name=name, file=_display(Path(os.path.normpath(p))),
        description=str(desc.value) if desc else "",
        spec_path=spec_path, spec=spec, event=event,
        trials=trials if trials is not None else n_trials,
        seed=seed if seed is not None else n_seed,
        ground_truth=gt, resolution=res, bad_actions=bad_actions,
        missed_detection=missed, placement=placement, coupling=coupling, expect=expect,
        drive=root.get("drive"),
        dynamics=dynamics,
        resolution_line=(root.child_loc("resolution").line if root.get("resolution")
                         else spec_node.loc.line),
    )


def _named_spec(path: Path, node: Node, overrides: dict[str, Any]) -> Spec:
    """The spec file `path` that the scenario's `spec:` (`node`) names.

    It must be a YAML file (``.yaml`` or ``.yml``, a regular file) whose top
    level is a mapping with ``trees:``; until it is known to be a spec, no
    refusal quotes anything from it (the scenario may name any readable file,
    ``/etc/shadow`` say). Faults inside a spec are located as `incsym spec`
    locates them.
    """
    from incsym.model.loader import build_spec

    named = f'spec "{node.value}" (looked at {path})'
    if path.suffix not in (".yaml", ".yml"):
        raise _err(node.loc, f"{named} is not a YAML file (the name ends in neither .yaml "
                   "nor .yml); give the path of an incsym spec")
    shown = _display(path)
    try:
        raw = read_input(path, shown)
    except SpecError as exc:
        raise _err(node.loc, f"{named}: {exc.message}") from None
    check = f"check it with `incsym spec {shown}`"
    try:
        root = load_located_text(decode_input(raw, shown), shown)
    except SpecError as exc:
        line = f" (line {exc.loc.line})" if exc.loc.line else ""
        raise _err(node.loc, f"{named} is not readable YAML{line}; {check}") from None
    if not root.is_map() or root.get("trees") is None:
        raise _err(node.loc, f"{named} is not an incsym spec (its top level is not a mapping "
                   "with trees:); give the path of a spec")
    if overrides:
        override(root, overrides)
        raw += ("\n# overrides " + json.dumps(overrides, sort_keys=True)).encode()
    return build_spec(root, raw)


def _display(path: Path) -> str:
    """`path` relative to the working folder when inside it (links kept), else absolute."""
    here = os.path.abspath(path)
    rel = os.path.relpath(here, os.getcwd())
    return here if rel.startswith("..") else rel


def _int(node: Node | None, default: int, lo: int, hi: int) -> int:
    if node is None:
        return default
    v = node.value
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise _err(node.loc, f"expected an integer {lo}..{hi}; got {node.plain()!r}")
    return v


def _ground_truth(node: Node, trees: dict[str, Tree], event: str) -> dict[str, dict[str, float]]:
    if not node.is_map():
        raise _err(node.loc, "ground_truth maps each tree to {leaf: probability}")
    out: dict[str, dict[str, float]] = {}
    for tname, dist in node.items():
        loc = node.child_loc(tname)
        if tname not in trees:
            raise _err(loc, f'unknown tree "{tname}"{suggest(tname, trees)}; trees: '
                       f'{", ".join(trees)}')
        tree = trees[tname]
        if not dist.is_map():
            raise _err(dist.loc, f"expected {{leaf: probability}}; leaves of {tname}: "
                       f"{', '.join(tree.leaves)}")
        probs: dict[str, float] = {}
        for leaf, pnode in dist.items():
            lloc = dist.child_loc(leaf)
            if leaf != ABSENT and leaf not in tree.leaves:
                hint = (f'"{leaf}" is a derived symbol; its probability follows from its '
                        "leaves. " if leaf in tree.nodes else "")
                raise _err(lloc, f'{hint}unknown ground symbol "{leaf}"'
                           f"{suggest(leaf, (*tree.leaves, ABSENT))}; leaves of {tname}: "
                           f"{', '.join(tree.leaves)} (or {ABSENT})")
            probs[leaf] = _prob(pnode)
        total = sum(probs.values())
        if abs(total - 1.0) > 1e-9:
            raise _err(dist.loc, f"probabilities of {tname} sum to {total:g}; they must sum "
                       "to 1")
        if tname == event and probs.get(ABSENT, 0.0) > 0:
            raise _err(dist.child_loc(ABSENT), f'the event tree "{tname}" must have its object '
                       "in every trial (absent must be 0)")
        out[tname] = probs
    for tname in trees:
        if tname not in out:
            raise _err(node.loc, f'ground_truth: missing tree "{tname}"; give its leaf '
                       f"probabilities (or {{{ABSENT}: 1}})")
    return out


def _resolution(node: Node | None, trees: dict[str, Tree], spec: Spec,
                coupling: dict[str, str]) -> dict[str, dict[int, tuple[tuple[float, float], ...]]]:
    out: dict[str, dict[int, tuple[tuple[float, float], ...]]] = {}
    given = {} if node is None else dict(node.items()) if node.is_map() else None
    if given is None:
        assert node is not None
        raise _err(node.loc, "resolution maps each tree to {level: {distance: probability}}")
    for tname in given:
        if tname not in trees:
            assert node is not None
            raise _err(node.child_loc(tname), f'unknown tree "{tname}"{suggest(tname, trees)}; '
                       f"trees: {', '.join(trees)}")
    for tname, tree in trees.items():
        if tname not in given:
            # deterministic: each level is resolved where the spec says it can be
            spec_table = spec.resolution(tree)
            out[tname] = {j: tuple((d, 1.0) for d, dep in spec_table if dep >= j)
                          for j in range(tree.height + 1)}
            continue
        tnode = given[tname]
        if not tnode.is_map():
            raise _err(tnode.loc, f"expected {{level: {{distance: probability}}}}; levels of "
                       f"{tname}: {', '.join(tree.levels)}")
        levels: dict[int, tuple[tuple[float, float], ...]] = {}
        level_keys: dict[int, tuple[str, Location]] = {}
        for lname, table in tnode.items():
            lloc = tnode.child_loc(lname)
            depth = _level_depth(lname, tree, lloc)
            if depth in level_keys:
                first, floc = level_keys[depth]
                raise _err(lloc, f'level {depth} ({tree.levels[depth]}) of tree "{tname}" is '
                           f'given twice: as "{first}" (line {floc.line}) and as "{lname}"; '
                           "give each level once, by name or by depth")
            level_keys[depth] = (lname, lloc)
            if not table.is_map():
                raise _err(table.loc, "expected {distance: probability resolved by then}")
            rows: list[tuple[float, float]] = []
            seen: dict[float, tuple[str, Location]] = {}
            for dkey, pnode in table.items():
                dloc = table.child_loc(dkey)
                dist = distance_key(dkey)
                if dist is None:
                    raise _err(dloc, "distance must be a number >= 0 in ASCII decimal digits "
                               f'without leading zeros (e.g. 4, 2.5 or .5); got "{_escape(dkey)}"')
                if dist < 0 or dist > spec.perception.horizon + 1e-9:
                    raise _err(dloc, f"distance must be within 0.."
                               f"{spec.perception.horizon:g} (the spec's horizon); got {dkey}")
                if dist in seen:
                    first, floc = seen[dist]
                    raise _err(dloc, f'distance {dist:g} is listed twice: as "{first}" (line '
                               f'{floc.line}) and as "{dkey}"; list each distance once')
                seen[dist] = (dkey, dloc)
                rows.append((dist, _prob(pnode)))
            rows.sort(key=lambda r: -r[0])
            for (d1, p1), (d2, p2) in itertools.pairwise(rows):
                if p2 < p1:
                    raise _err(table.loc, f"P(resolved) must not fall as the car gets closer "
                               f"(persistence): {p1:g} at distance {d1:g} but {p2:g} at {d2:g}")
            levels[depth] = tuple(rows)
        for j in range(tree.height + 1):
            levels.setdefault(j, ())
        out[tname] = levels
        if coupling.get(tname) == "independent":
            continue  # each level has its own draw: a finer one may be the likelier
        # a deeper level cannot be more likely resolved than a shallower one
        dists = sorted({d for rows in levels.values() for d, _ in rows}, reverse=True)
        for d in dists:
            for j in range(1, tree.height + 1):
                pj = _step(levels[j], d)
                pi = _step(levels[j - 1], d)
                if pj > pi + 1e-12:
                    raise _err(tnode.loc, f'tree "{tname}": level {tree.levels[j]} is more '
                               f"likely resolved than {tree.levels[j - 1]} at distance {d:g} "
                               f"({pj:g} > {pi:g})")
    return out


def _level_depth(lname: str, tree: Tree, loc: Location) -> int:
    """The depth that a `resolution` key names: a level name, or a depth in ASCII digits."""
    if lname in tree.levels:
        return tree.levels.index(lname)
    if lname.isascii() and lname.isdigit():
        depth = int(lname)
        if depth <= tree.height:
            return depth
        raise _err(loc, f'depth {depth} is deeper than tree "{tree.name}" (depths '
                   f"0..{tree.height}: {', '.join(tree.levels)})")
    if lname.isdigit():
        raise _err(loc, f'"{lname}" is not a depth: write depths with the ASCII digits 0..'
                   f'{tree.height}; levels of tree "{tree.name}": {", ".join(tree.levels)}')
    raise _err(loc, f'unknown level "{_escape(lname)}"{suggest(lname, tree.levels)} of tree '
               f'"{tree.name}"; levels: {", ".join(tree.levels)} (or a depth 0..{tree.height})')


def _escape(text: str) -> str:
    return text if text.isprintable() else "".join(
        c if c.isprintable() else repr(c)[1:-1] for c in text)


def _step(rows: tuple[tuple[float, float], ...], distance: float) -> float:
    """Step function over listed distances: the largest value listed at `distance` or
    farther (the last listed distance already passed), 0 beyond them all."""
    best = 0.0
    for d, p in rows:
        if d + 1e-9 >= distance:
            best = max(best, p)
    return best


def _check_against_spec(res: dict[str, dict[int, tuple[tuple[float, float], ...]]],
                        trees: dict[str, Tree], spec: Spec, node: Node | None) -> None:
    """Probabilities must respect the spec: 0 where a level is not resolvable, 1 where
    the spec guarantees it (otherwise sampled perceptions break its assumptions)."""
    dists = sorted({spec.layout.distance[c]
                    for c in spec.layout.cells_within(spec.perception.horizon)})
    for tname, tree in trees.items():
        rmax, rmin = spec.resolution(tree), spec.guaranteed(tree)
        for j in range(tree.height + 1):
            for d in dists:
                p = _step(res[tname][j], d)
                lvl = tree.levels[j]
                where = _level_loc(node, tname, lvl, j)
                if p > 0 and Perception.depth_at(rmax, d) < j:
                    raise _err(where, f"P({lvl} resolved by distance {d:g}) = {p:g}, but the "
                               f"spec ({spec.file}) cannot resolve {lvl} at distance {d:g}; "
                               "it must be 0 there")
                if p < 1 and Perception.depth_at(rmin, d) >= j:
                    raise _err(where, f"P({lvl} resolved by distance {d:g}) = {p:g}, but the "
                               f"spec ({spec.file}) guarantees {lvl} at distance {d:g}; it "
                               "must be 1 there")


def _level_loc(node: Node | None, tname: str, lvl: str, depth: int) -> Location:
    if node is None or not node.is_map() or node.get(tname) is None:
        base = node.loc if node is not None else Location("<scenario>", 0, "resolution")
        return Location(base.file, base.line, f"resolution.{tname}")
    tnode = cast(Node, node.get(tname))
    for key in (lvl, str(depth)):
        if tnode.is_map() and tnode.get(key) is not None:
            return tnode.child_loc(key)
    return Location(tnode.loc.file, tnode.loc.line, f"resolution.{tname}")


def _faults(node: Node | None, trees: dict[str, Tree]) -> dict[str, float]:
    """`faults: {missed_detection: {tree: p}}`: per trial, with probability p the tree's
    object goes unseen until the spec forces its perception."""
    if node is None:
        return {}
    if not node.is_map():
        raise _err(node.loc, "faults must be a mapping, e.g. {missed_detection: {light: 0.05}}")
    out: dict[str, float] = {}
    for key, val in node.items():
        if key != "missed_detection":
            raise _err(node.child_loc(key), f'unknown fault "{key}"; known: missed_detection')
        if not val.is_map():
            raise _err(val.loc, "missed_detection maps tree names to probabilities")
        for tname, pnode in val.items():
            if tname not in trees:
                raise _err(val.child_loc(tname), f'unknown tree "{tname}"; trees: '
                           f"{', '.join(trees)}")
            out[tname] = _prob(pnode)
    return out


def _placement(node: Node | None, trees: dict[str, Tree]) -> dict[str, int]:
    """`placement: {tree: k}`: the tree's object stands k cells behind the first one."""
    if node is None:
        return {}
    if not node.is_map():
        raise _err(node.loc, "placement maps tree names to a number of cells behind, "
                   "e.g. {sign: 3}")
    out: dict[str, int] = {}
    for tname, val in node.items():
        if tname not in trees:
            raise _err(node.child_loc(tname), f'unknown tree "{tname}"; trees: '
                       f"{', '.join(trees)}")
        v = val.value
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 1000:
            raise _err(val.loc, f"expected a whole number of cells 0..1000; got {val.plain()!r}")
        out[tname] = v
    return out


def _coupling(node: Node | None, trees: dict[str, Tree]) -> dict[str, str]:
    """`coupling: independent` (every tree) or `{tree: nested|independent}`; default nested."""
    if node is None:
        return {}
    valid = f"{' or '.join(COUPLINGS)}, or a mapping {{tree: {'|'.join(COUPLINGS)}}}"

    def mode(n: Node) -> str:
        if n.kind != "scalar" or n.value not in COUPLINGS or not isinstance(n.value, str):
            raise _err(n.loc, f"expected {valid}; got {n.plain()!r}")
        return str(n.value)

    if not node.is_map():
        m = mode(node)
        return {t: m for t in trees if m != "nested"}
    out: dict[str, str] = {}
    for tname, val in node.items():
        if tname not in trees:
            raise _err(node.child_loc(tname), f'unknown tree "{tname}"{suggest(tname, trees)}; '
                       f"trees: {', '.join(trees)}")
        m = mode(val)
        if m != "nested":
            out[tname] = m
    return out


def _number(node: Node, lo: float = -math.inf) -> float:
    v = node.value if node.kind == "scalar" else None
    if isinstance(v, bool) or not isinstance(v, int | float) or math.isnan(v) or v < lo:
        floor = "" if lo == -math.inf else f" >= {lo:g}"
        raise _err(node.loc, f"expected a number{floor}; got {node.plain()!r}")
    return float(v)


def _systems(node: Node, what: str) -> list[tuple[str, Node, Location]]:
    if not node.is_map() or not node.value:
        raise _err(node.loc, f"{what} maps systems ({', '.join(SYSTEM_NAMES)}) to a value, "
                   f"e.g. {{incremental: 3.0}}")
    out = []
    for sys_name, val in node.items():
        if sys_name not in SYSTEM_NAMES:
            raise _err(node.child_loc(sys_name), f'unknown system "{sys_name}"'
                       f"{suggest(sys_name, SYSTEM_NAMES)}; systems: {', '.join(SYSTEM_NAMES)}")
        out.append((sys_name, val, node.child_loc(sys_name)))
    return out


def _expect(node: Node | None, spec: Spec) -> tuple[Expectation, ...]:
    """`expect:` thresholds on the comparison (min_mean_s, max_count, ...)."""
    if node is None:
        return ()
    if not node.is_map():
        raise _err(node.loc, f"expect maps thresholds ({', '.join(EXPECT_KEYS)}) to values, "
                   "e.g. {min_mean_s: {incremental: 3.0}}")
    out: list[Expectation] = []
    for key, val in node.items():
        loc = node.child_loc(key)
        if key not in EXPECT_KEYS:
            raise _err(loc, f'unknown expectation "{key}"{suggest(key, EXPECT_KEYS)}; valid: '
                       f"{', '.join(EXPECT_KEYS)}")
        if key == "min_paired_difference":
            out.append(Expectation(key, None, None, _number(val), loc))
        elif key in ("min_mean_s", "max_mean_s", "min_mean_wait", "max_mean_wait"):
            out += [Expectation(key, s, None, _number(v, 0.0), sloc)
                    for s, v, sloc in _systems(val, key)]
        else:
            for s, acts, _ in _systems(val, key):
                if not acts.is_map() or not acts.value:
                    raise _err(acts.loc, f"{key}.{s} maps actions to a number of trials, e.g. "
                               f"{{{spec.actions.names[-1]}: 10}}")
                for a, v in acts.items():
                    if a not in spec.actions.names:
                        raise _err(acts.child_loc(a), f'unknown action "{a}"'
                                   f"{suggest(a, spec.actions.names)}; actions: "
                                   f"{', '.join(spec.actions.names)}")
                    n = _number(v, 0.0)
                    out.append(Expectation(key, s, a, n, acts.child_loc(a)))
    return tuple(out)

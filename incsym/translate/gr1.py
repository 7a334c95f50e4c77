"""Turn trees, perception, layout, actions and rules into one GR(1) spec.

Variables (all finite, bounds always enforced):

- per object slot ``s`` of a tree: ``s`` (knowledge: 0 = nothing, else the
  pre-order index of the most refined node known) and ``s_cell`` (0 = no
  object perceived, else the layout cell the object occupies, ego frame);
- one Boolean system variable per action.

Every formula carries an `Origin` naming the tree, perception entry, layout
cell or rule (with its YAML line) that produced it. See docs/semantics.md.

References: Kamale, Haesaert, Vasile, ICRA 2023, Sec. IV and V-A (eqs. 3-6);
Bloem et al., "Synthesis of Reactive(1) Designs", JCSS 78(3), 2012.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from incsym.expr.ast import And, Atom, Const, Expr, Iff, Implies, Next, Not, Or
from incsym.model.spec import GLITCH_KIND_OF, GLITCH_KINDS, Part, Perception, Settings, Spec, Tree
from incsym.translate.formula import (
    FALSE,
    TRUE,
    BVar,
    F,
    FIff,
    Same,
    conj,
    disj,
    eq,
    imp,
    in_set,
    neg,
    prime,
    to_text,
)
from incsym.translate.formula import Cmp as _Cmp
from incsym.translate.formula import variables as formula_variables
from incsym.translate.origin import Origin as Origin  # re-exported: modules name it here

Variant = Literal["incremental", "baseline"]

SLOT_ENCODING = "no object perceived iff nothing known"
"""The detail of the env_safety conjunct that ties a slot's cell to its knowledge."""


@dataclass(frozen=True)
class Tagged:
    """One GR(1) conjunct with its part and origin."""

    part: Part
    formula: F
    origin: Origin

    @property
    def text(self) -> str:
        return to_text(self.formula)


@dataclass(frozen=True)
class VarInfo:
    """A variable: owner, integer range (or bool) and value names for display."""

    name: str
    owner: Literal["env", "sys"]
    kind: Literal["bool", "int"]
    lo: int = 0
    hi: int = 1
    values: tuple[str, ...] = ()  # display names for lo..hi (ints only)
    slot_of: str | None = None  # tree name, for slot variables
    label: str = ""  # the name shown to users (an imported file's own name); "" = `name`
    aux: bool = False  # an auxiliary monitor variable (not shown in step tables)

    @property
    def shown(self) -> str:
        """The variable's name as the user wrote it."""
        return self.label or self.name

    def show(self, v: int | bool) -> str:
        if self.kind == "bool":
            return "1" if v else "0"
        assert isinstance(v, int)
        if self.values and self.lo <= v <= self.hi:
            return self.values[v - self.lo]
        return str(v)


InitRule = Literal["qinit", "gr1c", "gr1c_all_init"]
"""How the initial condition decides realizability (see `incsym.synth.initial`):
``qinit`` is omega's rule for `Settings.qinit`; ``gr1c`` and ``gr1c_all_init``
are gr1c's ALL_ENV_EXIST_SYS_INIT (its default) and ALL_INIT."""


@dataclass
class GR1Spec:
    """The neutral GR(1) specification that both engines consume.

    A spec translated from YAML has `spec`, `slots` and a variant
    ``incremental``/``baseline``. A spec read from a gr1c or slugs file has
    no `spec` and no `slots`; its variant names the source tool's semantics
    (``gr1c``, ``gr1c_all_init``, ``slugs``) and its variables carry the
    file's own names as labels.
    """

    name: str
    variant: str
    variables: dict[str, VarInfo]
    formulas: list[Tagged]
    settings: Settings
    spec: Spec | None = None
    slots: dict[str, Tree] = field(default_factory=dict)
    file: str = ""
    source_sha256: str = ""
    source_format: str = "yaml"  # yaml | gr1c | slugsin | structuredslugs
    init_rule: InitRule = "qinit"
    # the K-resilient game (`incsym.translate.resilience`): its budget K and the
    # spec without the glitch counter (0 and None for every other spec)
    resilience: int = 0
    glitches: tuple[str, ...] = ()  # the kinds of assumptions a glitch may break; () = all
    base: GR1Spec | None = field(default=None, repr=False, compare=False)

    def part(self, part: Part) -> list[Tagged]:
        return [t for t in self.formulas if t.part == part]

    @property
    def env_vars(self) -> list[str]:
        return [v for v, i in self.variables.items() if i.owner == "env"]

    @property
    def sys_vars(self) -> list[str]:
        return [v for v, i in self.variables.items() if i.owner == "sys"]

    @property
    def actions(self) -> list[str]:
        """The system variables shown to users: all but auxiliary ones (monitors,
        the glitch counter)."""
        return [v for v, i in self.variables.items() if i.owner == "sys" and not i.aux]

    def bits(self) -> int:
        """Number of BDD bits per (unprimed) state."""
        total = 0
        for info in self.variables.values():
            total += 1 if info.kind == "bool" else max(1, (info.hi - info.lo).bit_length())
        return total

    # --- display: slots and actions (YAML specs), or plain variables --------
    def label(self, var: str) -> str:
        """The user's name of variable `var` (an imported file's own name)."""
        info = self.variables.get(var)
        return info.shown if info is not None else var

    def show_slot(self, slot: str, values: dict[str, Any]) -> str:
        """`node@cell` or `none` for one object slot."""
        k = values.get(slot, 0)
        c = values.get(f"{slot}_cell", 0)
        if not k and not c:
            return "none"
        return f"{self.variables[slot].show(k)}@{self.variables[f'{slot}_cell'].show(c)}"

    def assignment(self, values: dict[str, Any], owner: str) -> str:
        """The true Booleans and the integer values of `owner`'s variables, or `-`."""
        parts = []
        for v, info in self.variables.items():
            if info.owner != owner or info.aux or v not in values:
                continue
            if info.kind == "bool":
                if values[v]:
                    parts.append(info.shown)
            else:
                parts.append(f"{info.shown}={values[v]}")
        return " ".join(parts) or "-"

    def columns(self) -> list[str]:
        """Step-table columns after `step`: each slot and `actions`, or `env` and `sys`."""
        return [*self.slots, "actions"] if self.slots else ["env", "sys"]

    def row(self, values: dict[str, Any]) -> list[str]:
        """One step-table row (without the step label), matching `columns`."""
        if not self.slots:
            return [self.assignment(values, "env"), self.assignment(values, "sys")]
        return [*(self.show_slot(s, values) for s in self.slots),
                "+".join(a for a in self.actions if values.get(a)) or "-"]

    def trace_step(self, values: dict[str, Any]) -> dict[str, Any]:
        """One step of an `incsym play` trace: each slot's `node@cell`, or each env value."""
        if self.slots:
            return {s: self.show_slot(s, values) for s in self.slots}
        return {info.shown: (bool(values[v]) if info.kind == "bool" else int(values[v]))
                for v, info in self.variables.items() if info.owner == "env"}

    def show(self, values: dict[str, Any]) -> str:
        """An assignment in the spec's own terms, e.g. `{sign=stop_sign@c0, do=stop}`."""
        parts = []
        if not self.slots:
            for v, info in self.variables.items():
                if v in values and not info.aux:
                    shown = (("1" if values[v] else "0") if info.kind == "bool"
                             else str(values[v]))
                    parts.append(f"{info.shown}={shown}")
            return "{" + ", ".join(parts) + "}"
        for slot in self.slots:
            if slot in values:
                parts.append(f"{slot}={self.show_slot(slot, values)}")
        acts = [a for a in self.actions if values.get(a)]
        if any(a in values for a in self.actions):
            parts.append("do=" + ("+".join(acts) if acts else "-"))
        return "{" + ", ".join(parts) + "}"

    def file_identity(self) -> dict[str, Any]:
        """What a saved controller or certificate header records of its game: the
        spec, its source's and the emitted game's SHA-256, the variant, the settings."""
        out: dict[str, Any] = {
            "spec": self.name, "spec_file": self.file, "spec_sha256": self.source_sha256,
            "gr1_sha256": self.digest(), "variant": self.variant,
            "settings": {"moore": self.settings.moore, "plus_one": self.settings.plus_one,
                         "qinit": self.settings.qinit}}
        if self.resilience:
            out["resilience"] = self.resilience
        if self.glitches:
            out["glitches"] = list(self.glitches)
        return out

    def digest(self) -> str:
        """SHA-256 of the emitted formulas, variables and settings."""
        payload: dict[str, object] = {
            "vars": {k: [v.owner, v.kind, v.lo, v.hi] for k, v in self.variables.items()},
            "formulas": [[t.part, t.text] for t in self.formulas],
            "settings": [self.settings.moore, self.settings.plus_one, self.settings.qinit],
        }
        if self.init_rule != "qinit":
            payload["init_rule"] = self.init_rule
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


# --- the translator ---------------------------------------------------------
class _Ctx:
    def __init__(self, spec: Spec, variant: Variant) -> None:
        self.spec = spec
        self.variant = variant
        self.horizon_cells = spec.layout.cells_within(spec.perception.horizon)
        self.cell_index = {c: i + 1 for i, c in enumerate(self.horizon_cells)}
        self.dist = spec.layout.distance
        self.slots: dict[str, Tree] = {s: t for t in spec.trees for s in t.slots()}
        self.out: list[Tagged] = []
        self.inside = set(self.horizon_cells)
        # admissible knowledge depends only on the two depths at a distance
        self._adm: dict[tuple[str, int, int], tuple[int, ...]] = {}

    def admissible_index(self, tree: Tree, distance: float) -> tuple[int, ...]:
        """Pre-order indices of `admissible(spec, tree, variant, distance)`."""
        dmax = Perception.depth_at(self.spec.resolution(tree), distance)
        dmin = Perception.depth_at(self.spec.guaranteed(tree), distance)
        key = (tree.name, dmax, dmin)
        out = self._adm.get(key)
        if out is None:
            idx = tree.index
            out = tuple(idx[n] for n in admissible(self.spec, tree, self.variant, distance))
            self._adm[key] = out
        return out

    def appear_index(self, tree: Tree, cell: str) -> tuple[int, ...]:
        """Indices of the admissible nodes at `cell` that `may_appear` there."""
        adm = self.admissible_index(tree, self.dist[cell])
        lay = self.spec.layout
        preds = lay.predecessors(cell)
        if not preds or any(p not in self.inside for p in preds):
            return adm
        # may_appear: some predecessor's guaranteed depth is below the first visible level
        gua = self.spec.guaranteed(tree)
        low = min(Perception.depth_at(gua, lay.distance[p]) for p in preds)
        if self.variant == "incremental":
            return adm if low < 0 else ()
        nodes = visible_nodes(tree, self.variant)
        depth = tree.depth
        ok = {tree.index[n] for n in nodes if depth[n] > low}
        return tuple(i for i in adm if i in ok)

    def add(self, part: Part, f: F, origin: Origin) -> None:
        if f == TRUE:
            return
        self.out.append(Tagged(part, f, origin))

    # cells with distance in [lo, hi]
    def cells_at(self, lo: float, hi: float) -> list[int]:
        return [
            self.cell_index[c]
            for c in self.horizon_cells
            if lo - 1e-9 <= self.dist[c] <= hi + 1e-9
        ]


def translate(spec: Spec, variant: Variant = "incremental") -> GR1Spec:
    """Return the GR(1) spec of `spec` for the incremental car or the baseline."""
    ctx = _Ctx(spec, variant)
    variables: dict[str, VarInfo] = {}
    cell_names = ("none", *ctx.horizon_cells)
    for slot, tree in ctx.slots.items():
        variables[slot] = VarInfo(slot, "env", "int", 0, len(tree.nodes), ("none", *tree.nodes),
                                  tree.name)
        variables[f"{slot}_cell"] = VarInfo(f"{slot}_cell", "env", "int", 0,
                                            len(ctx.horizon_cells), cell_names, tree.name)
        dwell = tree.dwell_var(slot)
        if dwell is not None:
            assert tree.dynamic is not None
            variables[dwell] = VarInfo(dwell, "env", "int", 0, tree.dynamic.dwell - 1, (),
                                       tree.name)
    for a in spec.actions.names:
        variables[a] = VarInfo(a, "sys", "bool")
    _domains(ctx, variables)
    for slot, tree in ctx.slots.items():
        _perception(ctx, slot, tree)
    _actions(ctx)
    for rule in spec.rules:
        f = lower(ctx, rule.expr)
        ctx.add(rule.part, f, Origin("rule", rule.name, rule.loc, rule.text))
    gr1 = GR1Spec(spec.name, variant, variables, ctx.out, spec.settings, spec, ctx.slots,
                  spec.file, spec.source_sha256)
    st = spec.settings
    return resilient(gr1, st.resilience, st.glitches) if st.resilience else gr1


def _domains(ctx: _Ctx, variables: dict[str, VarInfo]) -> None:
    for v in variables.values():
        if v.kind != "int":
            continue
        rng = conj([eq(v.name, v.lo) if v.lo == v.hi else
                    conj([_cmp(v.name, ">=", v.lo), _cmp(v.name, "<=", v.hi)])])
        o = Origin("domain", v.name, None, f"{v.lo}..{v.hi}")
        init: Part = "env_init" if v.owner == "env" else "sys_init"
        safe: Part = "env_safety" if v.owner == "env" else "sys_safety"
        ctx.add(init, rng, o)
        ctx.add(safe, prime(rng), o)


def _cmp(name: str, op: str, value: int, primed: bool = False) -> F:
    from incsym.translate.formula import Cmp

    return Cmp(name, op, value, primed)


def visible_nodes(tree: Tree, variant: Variant) -> list[str]:
    """Nodes the perception may report: every node, or only leaves (baseline)."""
    return list(tree.nodes) if variant == "incremental" else list(tree.leaves)


def admissible(spec: Spec, tree: Tree, variant: Variant, distance: float) -> list[str]:
    """Nodes that may be the knowledge of an object at `distance`.

    Deeper than resolvable is not possible; shallower than guaranteed is not
    allowed unless the node is a leaf (nothing finer exists).
    """
    dmax = Perception.depth_at(spec.resolution(tree), distance)
    dmin = Perception.depth_at(spec.guaranteed(tree), distance)
    out = []
    for n in visible_nodes(tree, variant):
        d = tree.depth[n]
        if d <= dmax and (d >= dmin or tree.is_leaf(n)):
            out.append(n)
    return out


def may_appear(spec: Spec, tree: Tree, variant: Variant, cell: str, node: str,
               inside: set[str] | None = None) -> bool:
    """Whether an object first perceived as `node` may first show up at `cell`.

    It may if `cell` is at the horizon edge (a predecessor lies outside the
    horizon, or there is none), or if at some predecessor it could still have
    gone unseen (its first visible level was not guaranteed there).
    """
    lay = spec.layout
    if inside is None:
        inside = set(lay.cells_within(spec.perception.horizon))
    preds = lay.predecessors(cell)
    if not preds or any(p not in inside for p in preds):
        return True
    first_visible = 0 if variant == "incremental" else tree.depth[node]
    gua = spec.guaranteed(tree)
    return any(Perception.depth_at(gua, lay.distance[p]) < first_visible for p in preds)


def _perception(ctx: _Ctx, slot: str, tree: Tree) -> None:
    spec = ctx.spec
    k, c = slot, f"{slot}_cell"
    stationary = lower(ctx, spec.actions.stationary)
    moving = neg(stationary)
    idx = tree.index
    tloc = tree.loc
    table = spec.table_loc(tree)  # the resolution table that holds for this tree
    # no object <-> no knowledge
    ctx.add("env_safety", FIff(eq(c, 0, True), eq(k, 0, True)),
            Origin("perception", slot, tloc, SLOT_ENCODING))
    # initial
    if spec.perception.initial == "empty":
        ctx.add("env_init", conj([eq(c, 0), eq(k, 0)]),
                Origin("perception", slot, spec.perception.initial_loc or spec.perception.loc,
                       "initially nothing perceived"))
    else:
        ctx.add("env_init", FIff(eq(c, 0), eq(k, 0)),
                Origin("perception", slot, spec.perception.initial_loc or spec.perception.loc,
                       "initial: any admissible"))
        for cell in ctx.horizon_cells:
            adm = ctx.admissible_index(tree, ctx.dist[cell])
            ctx.add("env_init", imp(eq(c, ctx.cell_index[cell]), in_set(k, adm)),
                    Origin("perception", slot, table, f"initial knowledge resolvable at {cell}"))
    dyn = None
    if tree.dynamic is not None:  # a world that changes (docs/semantics.md, 3.1)
        from incsym.translate.dynamic import SlotDynamics

        dyn = SlotDynamics(ctx, slot, tree)
    # stationary: nothing changes, no new information
    if dyn is None:
        ctx.add("env_safety", imp(stationary, conj([_same(c), _same(k)])),
                Origin("movement", slot, spec.actions.loc, "stationary: no new information"))
    else:
        dyn.stationary(stationary, Origin("movement", slot, spec.actions.loc,
                                          "stationary: no new information (static knowledge)"))
    # appearance only when moving, only where allowed
    appear: list[F] = [conj([eq(c, 0, True), eq(k, 0, True)])]
    for cell in ctx.horizon_cells:
        nodes = ctx.appear_index(tree, cell)
        if nodes:
            appear.append(conj([eq(c, ctx.cell_index[cell], True), in_set(k, nodes, True)]))
    ctx.add("env_safety", imp(conj([moving, eq(c, 0)]), disj(appear)),
            Origin("perception", slot, table,
                   "new objects appear only at the horizon edge (or where still unseen)"))
    # motion along the layout when moving
    lay = spec.layout
    inside = set(ctx.horizon_cells)
    for cell in ctx.horizon_cells:
        i = ctx.cell_index[cell]
        if cell == lay.target:
            nxt = eq(c, 0, True)
            detail = f"moving past the target {cell}: the object is passed"
        else:
            succ = [ctx.cell_index[s] for s in lay.successors(cell) if s in inside]
            nxt = in_set(c, succ, True)
            detail = f"moving from {cell}: the object gets one transition closer"
            if dyn is not None:
                nxt, detail = dyn.motion(nxt, detail)
        ctx.add("env_safety", imp(conj([moving, eq(c, i)]), nxt),
                Origin("layout", cell, lay.loc, detail))
    # persistence: knowledge stays or refines to a descendant
    for n in tree.nodes:
        if dyn is not None and dyn.persistence(n, moving):
            continue
        lo, hi = tree.subtree(n)
        ctx.add("env_safety",
                imp(conj([moving, eq(k, idx[n]), neg(eq(c, 0, True))]),
                    in_set(k, list(range(lo, hi + 1)), True)),
                Origin("tree", tree.name, tloc, f"persistence: {n} stays or refines"))
    # resolution by distance (deeper than resolvable impossible, guaranteed forced)
    for cell in ctx.horizon_cells:
        adm = ctx.admissible_index(tree, ctx.dist[cell])
        ctx.add("env_safety", imp(eq(c, ctx.cell_index[cell], True), in_set(k, adm, True)),
                Origin("perception", slot, table,
                       f"resolution at {cell} (distance {ctx.dist[cell]:g})"))
    if dyn is not None:
        dyn.extra()


def stationary_formula(spec: Spec) -> F:
    """The formula (over current actions) of "the car stands still"."""
    return lower(_Ctx(spec, "incremental"), spec.actions.stationary)


def _same(name: str) -> F:
    return Same(name)


def _actions(ctx: _Ctx) -> None:
    spec = ctx.spec
    acts = spec.actions
    names = [BVar(a) for a in acts.names]
    o = Origin("actions", acts.exclusive, acts.exclusivity_loc, "exclusivity of actions")
    if acts.exclusive in ("exactly_one", "at_most_one"):
        pairs = [neg(conj([a, b])) for i, a in enumerate(names) for b in names[i + 1:]]
        f = conj(pairs)
        if acts.exclusive == "exactly_one":
            f = conj([disj(names), f])
        ctx.add("sys_init", f, o)
        ctx.add("sys_safety", prime(f), o)
    for r in acts.constraints:
        f = lower(ctx, r.expr)
        oc = Origin("actions", r.name, r.loc, r.text)
        ctx.add("sys_init", f, oc)
        ctx.add("sys_safety", prime(f), oc)


def lower(ctx: _Ctx, e: Expr, primed: bool = False) -> F:
    """Lower a rule expression to a formula over the spec's variables."""
    spec = ctx.spec
    match e:
        case Const(value):
            return TRUE if value else FALSE
        case Not(arg):
            return neg(lower(ctx, arg, primed))
        case Next(arg):
            return lower(ctx, arg, True)
        case And(args):
            return conj([lower(ctx, a, primed) for a in args])
        case Or(args):
            return disj([lower(ctx, a, primed) for a in args])
        case Implies(left, right):
            return imp(lower(ctx, left, primed), lower(ctx, right, primed))
        case Iff(left, right):
            return FIff(lower(ctx, left, primed), lower(ctx, right, primed))
        case Atom(name=name):
            if name in spec.actions.names:
                return BVar(name, primed)
            if name == "stationary":
                return lower(ctx, spec.actions.stationary, primed)
            if name == "moving":
                return neg(lower(ctx, spec.actions.stationary, primed))
            return _symbol(ctx, e, primed)
    raise AssertionError(e)


def _symbol(ctx: _Ctx, a: Atom, primed: bool) -> F:
    tree = ctx.spec.tree_of(a.name)
    if a.exact:
        values = [tree.index[a.name]]
    else:
        lo, hi = tree.subtree(a.name)
        values = list(range(lo, hi + 1))
    parts = []
    for slot in tree.slots():
        f = in_set(slot, values, primed)
        if a.lo is not None:
            assert a.hi is not None
            f = conj([f, in_set(f"{slot}_cell", ctx.cells_at(a.lo, a.hi), primed)])
        parts.append(f)
    return disj(parts)


# --- the K-resilient game (`incsym.translate.resilience`; docs/semantics.md, section 14) ---
GLITCH = "_glitch"
"""The controller's glitch counter (names starting with _ belong to the solvers)."""


def glitch_kind(t: Tagged) -> str | None:
    """The `GLITCH_KINDS` entry of env_safety conjunct `t`; None: no glitch breaks it (a
    range, the slot encoding, a conjunct over next values only: one perception's)."""
    o = t.origin
    if o.kind == "domain" or (o.kind == "perception" and o.detail == SLOT_ENCODING) or \
            all(primed for _, primed in formula_variables(t.formula)):
        return None
    return GLITCH_KIND_OF.get(o.kind, "lines")


def essential(t: Tagged, kinds: tuple[str, ...] = ()) -> bool:
    """Whether env_safety conjunct `t` holds on glitch steps too (`kinds`: the
    `GLITCH_KINDS` a glitch may break; empty: every kind; section 14.1)."""
    kind = glitch_kind(t)
    return kind is None or (bool(kinds) and kind not in kinds)


def resilient(gr1: GR1Spec, k: int, glitches: tuple[str, ...] | None = None) -> GR1Spec:
    """The K-resilient game of `gr1` (`incsym.translate.resilience`); the spec without a
    counter for K = 0. `glitches`: the kinds a glitch may break (None: `gr1`'s)."""
    if k < 0:
        raise ValueError(f"resilience must be at least 0; got {k}")
    base = gr1.base if gr1.base is not None else gr1
    if k == 0:
        return base
    kinds = tuple(sorted(set(gr1.glitches if glitches is None else glitches),
                         key=GLITCH_KINDS.index))
    if gr1.resilience == k and gr1.glitches == kinds:
        return gr1
    g = GLITCH
    variables = {**base.variables, g: VarInfo(g, "sys", "int", 0, k, label="glitches", aux=True)}
    formulas, soft = [], []
    for t in base.formulas:
        if t.part == "env_safety" and not essential(t, kinds):
            soft.append(t.formula)
            t = Tagged("env_safety", disj([t.formula, _Cmp(g, "<=", k - 1)]), t.origin)
        formulas.append(t)
    what = Origin("resilience", "glitches", None, f"at most {k} steps break env_safety")
    dom = Origin("domain", g, None, f"0..{k}")
    up = disj([conj([eq(g, v), eq(g, v + 1, True)]) for v in range(k)])  # _glitch' = _glitch + 1
    formulas += [Tagged("sys_init", conj([_Cmp(g, ">=", 0), _Cmp(g, "<=", k)]), dom),
                 Tagged("sys_init", eq(g, 0), what),
                 Tagged("sys_safety", conj([_Cmp(g, ">=", 0, True), _Cmp(g, "<=", k, True)]), dom),
                 Tagged("sys_safety", conj([imp(conj(soft), Same(g)), imp(neg(conj(soft)), up)]),
                        what)]
    return replace(base, variables=variables, formulas=formulas, resilience=k, glitches=kinds,
                   base=base)

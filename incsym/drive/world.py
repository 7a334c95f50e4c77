"""The `drive:` block of a scenario: the SUMO world and how the abstraction maps onto it.

`load_drive(path)` loads the scenario (`incsym.scenario.load_scenario`) and
validates its `drive:` block once, against the spec: every fault is a
`ScenarioError` located as ``FILE:LINE: drive.key.path: what is wrong; what
is valid``. The block declares the road (lengths, speed limit), the junction
(its type, the leaf of the event tree it shows or the light's colours and
phase program, the gap the car accepts), the other traffic (flows on the
crossing road), the car, conditions that other trees' leaves impose (reduced
traction lowers the braking limit), the length of a cell in metres and what
each action commands. docs/drive.md gives the semantics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from incsym.errors import Location, ScenarioError
from incsym.model.validate import suggest
from incsym.model.yamlsrc import Node
from incsym.scenario.loader import Scenario, load_scenario

KEYS = ("cell_length", "step_length", "max_time", "episodes", "road", "junction", "traffic",
        "vehicle", "conditions", "actions", "conflict_gap")
ROAD_KEYS = ("approach", "exit", "cross", "speed_limit", "lane_width")
JUNCTION_KEYS = ("type", "sign", "colours", "program", "gap", "full_stop")
#: SUMO junction types (netconvert node types; `yield` is a priority junction whose
#: approach is the minor road, `priority` one whose approach is the major road).
JUNCTIONS = ("traffic_light", "priority_stop", "allway_stop", "yield", "priority")
STOP_JUNCTIONS = ("priority_stop", "allway_stop")
COLOURS = ("red", "yellow", "green")
PHASE_KEYS = ("approach", "cross", "duration")
FLOW_KEYS = ("from", "vehs_per_hour", "begin", "end", "speed")
#: Where a crossing flow comes from (it drives straight across the junction).
ORIGINS = ("south", "north")
VEHICLE_KEYS = ("length", "accel", "max_decel", "comfort_decel")
CONDITION_KEYS = ("when", "max_decel", "accel")
COMMAND_KEYS = ("speed", "decel", "stop")
#: The word a leaf's name holds when it fits a junction type (a stop junction shows a stop
#: sign, a yield junction a yield sign, ...) or a colour of the light (docs/drive.md).
FITS = {"priority_stop": ("stop",), "allway_stop": ("stop",), "yield": ("yield",),
        "priority": ("priority",), "red": ("red",), "yellow": ("yellow", "amber"),
        "green": ("green",)}
#: What an action does at the stop line: stop there (and wait for the junction's
#: release), or stop only if a crossing car would come within the gap.
STOPS = ("line", "if_conflict")


@dataclass(frozen=True)
class Road:
    """The approach (from the car's start to the stop line), the exit and the crossing arms."""

    approach: float  # m
    exit: float  # m
    cross: float  # m, each arm of the crossing road
    speed_limit: float  # m/s
    lane_width: float  # m


@dataclass(frozen=True)
class Phase:
    """One phase of the light's program: each direction's colour for `duration` seconds."""

    approach: str  # red | yellow | green
    cross: str
    duration: float


@dataclass(frozen=True)
class Junction:
    """The junction at the stop line and what it tells the event tree."""

    type: str  # one of JUNCTIONS
    sign: str | None  # the event tree's leaf this junction shows (all but traffic_light)
    colours: dict[str, str]  # traffic_light: colour -> leaf of the event tree
    program: tuple[Phase, ...]  # traffic_light: the phases, cycled
    gap: float  # s: the car enters only if no crossing car comes within this margin
    full_stop: float  # s: a full stop at a stop sign lasts at least this long

    @property
    def cycle(self) -> float:
        """The light's cycle time in seconds (0 without a light)."""
        return sum(p.duration for p in self.program)

    def colour_at(self, t: float) -> str:
        """The approach's colour `t` seconds into the program (cycled)."""
        assert self.program
        t %= self.cycle
        for p in self.program:
            if t < p.duration:
                return p.approach
            t -= p.duration
        return self.program[-1].approach


@dataclass(frozen=True)
class Flow:
    """Cars crossing the junction from `origin`, Poisson arrivals at `vehs_per_hour`."""

    origin: str  # south | north
    vehs_per_hour: float
    begin: float  # s
    end: float  # s
    speed: float | None  # m/s at departure (None: the road's limit)


@dataclass(frozen=True)
class Vehicle:
    """The controlled car."""

    length: float  # m
    accel: float  # m/s^2
    max_decel: float  # m/s^2: its braking limit on a dry road
    comfort_decel: float  # m/s^2: the deceleration of a command that names none


@dataclass(frozen=True)
class Condition:
    """What a leaf of another tree changes about the car (e.g. reduced traction)."""

    tree: str
    leaf: str
    max_decel: float | None
    accel: float | None


@dataclass(frozen=True)
class Command:
    """What an action commands the car's low-level controller."""

    action: str
    speed: float | None  # m/s target (a stop action: approach speed; None: hold)
    decel: float  # m/s^2 used to slow down or to stop
    stop: str | None  # None, line or if_conflict


@dataclass(frozen=True)
class Cell:
    """One cell of the approach path in metres: the object is in it while the car is
    `lo` <= x < `hi` metres before the stop line."""

    name: str
    distance: float  # the layout distance (what the scenario's resolution tables take)
    lo: float
    hi: float


@dataclass(frozen=True)
class DriveWorld:
    """A validated `drive:` block bound to its scenario."""

    scenario: Scenario
    file: str
    line: int  # of the drive: key
    cell_length: float
    step_length: float
    max_time: float
    episodes: int
    seed: int
    road: Road
    junction: Junction
    traffic: tuple[Flow, ...]
    vehicle: Vehicle
    conditions: tuple[Condition, ...]
    actions: dict[str, Command]
    conflict_gap: float
    cells: tuple[Cell, ...] = field(default=())  # the approach path, farthest first

    @property
    def name(self) -> str:
        return self.scenario.name

    @property
    def event(self) -> str:
        return self.scenario.event

    @property
    def depart(self) -> float:
        """When the car departs (s): once the crossing flows have filled their arms."""
        steps = math.ceil(self.road.cross / self.road.speed_limit / self.step_length)
        return round(steps * self.step_length, 6)

    @property
    def horizon_m(self) -> float:
        """Metres before the line at which the farthest cell begins (nothing is seen beyond)."""
        return self.cells[0].hi

    def position(self, x: float) -> int:
        """The path position of the object when the car is `x` metres before the line.

        -1: beyond the horizon; ``len(cells)``: the car has passed the line.
        """
        if x < 0:
            return len(self.cells)
        for i, c in enumerate(self.cells):
            if c.lo <= x < c.hi:
                return i
        return -1

    def limits(self, truth: dict[str, str]) -> tuple[float, float]:
        """The car's (accel, max_decel) under the episode's ground truth."""
        accel, decel = self.vehicle.accel, self.vehicle.max_decel
        for c in self.conditions:
            if truth.get(c.tree) == c.leaf:
                accel = c.accel if c.accel is not None else accel
                decel = c.max_decel if c.max_decel is not None else decel
        return accel, decel


def _err(loc: Location, msg: str) -> ScenarioError:
    return ScenarioError(loc, msg)


def _keys(node: Node, allowed: tuple[str, ...], what: str) -> None:
    if not node.is_map():
        raise _err(node.loc, f"{what} is a mapping with keys {', '.join(allowed)}; got "
                   f"{node.plain()!r}")
    for key, _ in node.items():
        if key not in allowed:
            raise _err(node.child_loc(key), f'unknown key "{key}"{suggest(key, allowed)}; '
                       f"valid keys: {', '.join(allowed)}")


def _number(node: Node | None, default: float | None, lo: float, hi: float = math.inf,
            unit: str = "", open_lo: bool = True, loc: Location | None = None) -> float:
    """A number in (lo, hi] (or [lo, hi] when not `open_lo`); `default` when absent."""
    if node is None:
        if default is None:
            assert loc is not None
            raise _err(loc, f"missing; give a number{f' in {unit}' if unit else ''}")
        return default
    v = node.value if node.kind == "scalar" else None
    bad = isinstance(v, bool) or not isinstance(v, int | float) or math.isnan(v) or \
        math.isinf(v)
    if not bad:
        assert isinstance(v, int | float)
        bad = v > hi or (v <= lo if open_lo else v < lo)
    if bad:
        rng = f"{'>' if open_lo else '>='} {lo:g}" + (f" and <= {hi:g}" if hi < math.inf
                                                       else "")
        units = f" ({unit})" if unit else ""
        raise _err(node.loc, f"expected a number {rng}{units}; got {node.plain()!r}")
    return float(cast(float, v))


def _word(node: Node, choices: tuple[str, ...], what: str) -> str:
    v = node.value
    if node.kind != "scalar" or not isinstance(v, str) or v not in choices:
        shown = v if isinstance(v, str) else node.plain()
        hint = suggest(v, choices) if isinstance(v, str) else ""
        raise _err(node.loc, f'unknown {what} "{shown}"{hint}; valid: {", ".join(choices)}')
    return v


def load_drive(path: str | Path, episodes: int | None = None, seed: int | None = None,
               overrides: dict[str, Any] | None = None) -> DriveWorld:
    """Load the scenario at `path` and validate its `drive:` block against the spec.

    `episodes` and `seed` override the block's `episodes` (default: the
    scenario's `trials`) and the scenario's `seed`; `overrides` sets dotted keys
    first (`incsym sweep`, e.g. ``drive.cell_length``).
    """
    sc = load_scenario(path, seed=seed, overrides=overrides)
    node = sc.drive
    if node is None:
        raise _err(Location(sc.file, 1, "drive"), "this scenario has no drive: block (the "
                   "road, junction and commands for SUMO); add one, see docs/drive.md, or "
                   "run it with `incsym compare`")
    return build_world(sc, node, episodes)


def build_world(sc: Scenario, node: Node, episodes: int | None = None) -> DriveWorld:
    """The `DriveWorld` of `sc`'s validated `drive:` block `node`."""
    from incsym.sim.simulate import approach_path
    from incsym.translate.gr1 import translate

    _keys(node, KEYS, "drive")
    spec = sc.spec
    trees = {t.name: t for t in spec.trees}
    road = _road(node)
    vehicle = _vehicle(node.get("vehicle"))
    junction = _junction(node.get("junction"), node.child_loc("junction"), sc)
    step = _number(node.get("step_length"), 0.1, 0.0, 1.0, "s")
    max_time = _number(node.get("max_time"), 300.0, 0.0, 86_400.0, "s")
    n_ep = _episodes(node.get("episodes"), sc.trials) if episodes is None else episodes
    cl_node = node.get("cell_length")
    cell = _number(cl_node, None, 0.0, 10_000.0, "m", loc=node.child_loc("cell_length"))
    gap = _number(node.get("conflict_gap"), 1.5, 0.0, 60.0, "s")
    path = approach_path(translate(spec, "incremental"))
    dist = [float(spec.layout.distance[c]) for c in path]
    first = (dist[0] - dist[1]) if len(dist) > 1 else 1.0
    cells: list[Cell] = []
    for i, (c, d) in enumerate(zip(path, dist, strict=True)):
        hi = (d + first) * cell if i == 0 else dist[i - 1] * cell
        cells.append(Cell(c, d, d * cell, hi))
    cl_loc = cl_node.loc if cl_node is not None else node.child_loc("cell_length")
    extent = cells[0].hi
    if extent >= road.approach:
        most = road.approach / (dist[0] + first)
        raise _err(cl_loc, f"{len(cells)} cells of {cell:g} m (the horizon plus the target "
                   f"cell: {extent:g} m) do not fit the approach road of {road.approach:g} m "
                   f"(drive.road.approach): the car must start beyond the horizon; use less "
                   f"than {most:g} m per cell or a longer road")
    shortest = min(c.hi - c.lo for c in cells)
    if shortest < road.speed_limit * step:
        raise _err(cl_loc, f"a cell of {shortest:g} m is shorter than one step at the speed "
                   f"limit ({road.speed_limit:g} m/s x {step:g} s = "
                   f"{road.speed_limit * step:g} m): the car could skip a cell; use longer "
                   "cells or a shorter drive.step_length")
    conditions = _conditions(node.get("conditions"), trees, sc.event, vehicle)
    actions = _actions(node.get("actions"), node.child_loc("actions"), sc, road, vehicle)
    traffic = _traffic(node.get("traffic"), road)
    return DriveWorld(scenario=sc, file=sc.file, line=node.head().line, cell_length=cell,
                      step_length=step, max_time=max_time, episodes=n_ep, seed=sc.seed,
                      road=road, junction=junction, traffic=traffic, vehicle=vehicle,
                      conditions=conditions, actions=actions, conflict_gap=gap,
                      cells=tuple(cells))


def _road(node: Node) -> Road:
    r = node.get("road")
    loc = node.child_loc("road")
    if r is None:
        raise _err(loc, f"missing; give the road: {{{', '.join(ROAD_KEYS[:4])}}} (m, m/s)")
    _keys(r, ROAD_KEYS, "drive.road")
    return Road(
        approach=_number(r.get("approach"), None, 0.0, 100_000.0, "m",
                         loc=r.child_loc("approach")),
        exit=_number(r.get("exit"), 100.0, 0.0, 100_000.0, "m"),
        cross=_number(r.get("cross"), 150.0, 0.0, 100_000.0, "m"),
        speed_limit=_number(r.get("speed_limit"), None, 0.0, 100.0, "m/s",
                            loc=r.child_loc("speed_limit")),
        lane_width=_number(r.get("lane_width"), 3.2, 1.0, 10.0, "m"))


def _episodes(node: Node | None, default: int) -> int:
    if node is None:
        return default
    v = node.value
    if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 1_000_000:
        raise _err(node.loc, f"expected a whole number of episodes 1..1000000; got "
                   f"{node.plain()!r}")
    return v


def _vehicle(node: Node | None) -> Vehicle:
    if node is None:
        return Vehicle(4.5, 2.6, 7.5, 2.0)
    _keys(node, VEHICLE_KEYS, "drive.vehicle")
    v = Vehicle(length=_number(node.get("length"), 4.5, 0.0, 30.0, "m"),
                accel=_number(node.get("accel"), 2.6, 0.0, 15.0, "m/s^2"),
                max_decel=_number(node.get("max_decel"), 7.5, 0.0, 15.0, "m/s^2"),
                comfort_decel=_number(node.get("comfort_decel"), 2.0, 0.0, 15.0, "m/s^2"))
    if v.comfort_decel > v.max_decel:
        where = node.child_loc("comfort_decel")
        raise _err(where, f"comfort_decel {v.comfort_decel:g} m/s^2 exceeds the car's "
                   f"braking limit max_decel {v.max_decel:g} m/s^2")
    return v


def _junction(node: Node | None, loc: Location, sc: Scenario) -> Junction:
    if node is None:
        raise _err(loc, f"missing; give the junction: {{type: {'|'.join(JUNCTIONS)}, ...}}")
    _keys(node, JUNCTION_KEYS, "drive.junction")
    tnode = node.get("type")
    if tnode is None:
        raise _err(node.child_loc("type"), f"missing; valid: {', '.join(JUNCTIONS)}")
    jtype = _word(tnode, JUNCTIONS, "junction type")
    tree = next(t for t in sc.spec.trees if t.name == sc.event)
    leaves = ", ".join(tree.leaves)
    gap = _number(node.get("gap"), 3.0, 0.0, 60.0, "s", open_lo=False)
    full_stop = _number(node.get("full_stop"), 1.0, 0.0, 60.0, "s", open_lo=False)
    sign_node, col_node, prog_node = node.get("sign"), node.get("colours"), node.get("program")
    if jtype != "traffic_light":
        for key, given in (("colours", col_node), ("program", prog_node)):
            if given is not None:
                raise _err(node.child_loc(key), f"a {jtype} junction has no light; {key} is "
                           "for type traffic_light")
        if sign_node is None:
            raise _err(node.child_loc("sign"), f"missing: which leaf of the event tree "
                       f'"{tree.name}" this {jtype} junction shows; leaves: {leaves}')
        sign = _leaf(sign_node, tree.leaves, tree.name)
        _fits(sign_node, sign, jtype, f"a {jtype} junction", tree.name, tree.leaves)
        return Junction(jtype, sign, {}, (), gap, full_stop)
    if sign_node is not None:
        raise _err(node.child_loc("sign"), "a traffic_light junction shows its colours, not "
                   "a sign; map them with colours: {red: LEAF, yellow: LEAF, green: LEAF}")
    if col_node is None:
        raise _err(node.child_loc("colours"), f"missing: which leaf of the event tree "
                   f'"{tree.name}" each colour of the light is, e.g. {{red: ..., yellow: ..., '
                   f"green: ...}}; leaves: {leaves}")
    if not col_node.is_map() or not col_node.value:
        raise _err(col_node.loc, f"colours maps {', '.join(COLOURS)} to leaves of "
                   f'"{tree.name}" ({leaves})')
    colours: dict[str, str] = {}
    for cname, leaf in col_node.items():
        if cname not in COLOURS:
            raise _err(col_node.child_loc(cname), f'unknown colour "{cname}"'
                       f"{suggest(cname, COLOURS)}; colours: {', '.join(COLOURS)}")
        colours[cname] = _leaf(leaf, tree.leaves, tree.name)
        _fits(leaf, colours[cname], cname, f"the {cname} lamp", tree.name, tree.leaves)
    program = _program(prog_node, node.child_loc("program"))
    shown = {p.approach for p in program}
    for cname in COLOURS:
        named = [leaf for leaf in tree.leaves if _fit(leaf, cname)]
        if named and cname not in shown:
            assert prog_node is not None
            raise _err(prog_node.loc, f"the light's program never shows {cname} to the "
                       f'approach, but the event tree "{tree.name}" names it '
                       f"({', '.join(named)}), so SUMO would never test that case; add a "
                       f"phase {{approach: {cname}, duration: SECONDS}}")
    for cname in colours:
        if cname not in shown:
            raise _err(col_node.child_loc(cname), f'the light\'s program never shows {cname} '
                       f'to the approach, so "{colours[cname]}" can never be the ground truth; '
                       f"the program shows {', '.join(c for c in COLOURS if c in shown)}")
    for cname in COLOURS:
        if cname in shown and cname not in colours:
            raise _err(col_node.loc, f"the light's program shows {cname} to the approach, "
                       f"but colours does not say which leaf of \"{tree.name}\" it is; "
                       f"leaves: {leaves}")
    return Junction(jtype, None, colours, program, gap, full_stop)


def _fit(leaf: str, what: str) -> bool:
    return any(word in leaf.lower() for word in FITS[what])


def _fits(node: Node, leaf: str, what: str, shown: str, tree: str,
          leaves: tuple[str, ...]) -> None:
    """Refuse a leaf whose name does not hold `what`'s word (`FITS`)."""
    if _fit(leaf, what):
        return
    fitting = [x for x in leaves if _fit(x, what)]
    words = " or ".join(f'"{w}"' for w in FITS[what])
    valid = (f"leaves that fit: {', '.join(fitting)}" if fitting else
             f'the tree "{tree}" has no leaf that fits; leaves: {", ".join(leaves)}')
    raise _err(node.loc, f'"{leaf}" does not match {shown} (a leaf that fits has {words} in '
               f"its name); {valid}")


def _leaf(node: Node, leaves: tuple[str, ...], tree: str) -> str:
    v = node.value
    if node.kind != "scalar" or not isinstance(v, str) or v not in leaves:
        shown = v if isinstance(v, str) else node.plain()
        hint = suggest(v, leaves) if isinstance(v, str) else ""
        raise _err(node.loc, f'"{shown}" is not a leaf of the event tree "{tree}"{hint}; '
                   f"leaves: {', '.join(leaves)}")
    return v


def _program(node: Node | None, loc: Location) -> tuple[Phase, ...]:
    example = "[{approach: green, duration: 30}, {approach: yellow, duration: 3}, " \
              "{approach: red, cross: green, duration: 30}]"
    if node is None:
        raise _err(loc, f"missing: the light's phases, e.g. {example}")
    if not node.is_seq() or not node.value:
        raise _err(node.loc, f"program is a list of phases, e.g. {example}")
    out = []
    for item in node.value:
        _keys(item, PHASE_KEYS, "a phase")
        a = item.get("approach")
        if a is None:
            raise _err(item.child_loc("approach"), f"missing: the approach's colour "
                       f"({', '.join(COLOURS)})")
        approach = _word(a, COLOURS, "colour")
        c = item.get("cross")
        cross = "red" if c is None else _word(c, COLOURS, "colour")
        if approach != "red" and cross != "red":
            where = c.loc if c is not None else item.loc
            raise _err(where, f"the approach ({approach}) and the crossing road ({cross}) "
                       "would both be allowed to go; one of them must be red")
        dur = _number(item.get("duration"), None, 0.0, 3600.0, "s",
                      loc=item.child_loc("duration"))
        out.append(Phase(approach, cross, dur))
    return tuple(out)


def _conditions(node: Node | None, trees: dict[str, Any], event: str,
                vehicle: Vehicle) -> tuple[Condition, ...]:
    if node is None:
        return ()
    if not node.is_seq():
        raise _err(node.loc, "conditions is a list, e.g. [{when: reduced_traction, "
                   "max_decel: 4.5}]")
    leaf_of: dict[str, str] = {}
    for tname, t in trees.items():
        if tname != event:
            for leaf in t.leaves:
                leaf_of[leaf] = tname
    out = []
    for item in node.value:
        _keys(item, CONDITION_KEYS, "a condition")
        w = item.get("when")
        if w is None or not isinstance(w.value, str) or w.value not in leaf_of:
            shown = "" if w is None else w.plain()
            where = item.child_loc("when") if w is None else w.loc
            hint = suggest(shown, leaf_of) if isinstance(shown, str) else ""
            known = ", ".join(leaf_of) or "(none: the spec has no other tree)"
            raise _err(where, f'when must name a leaf of a tree other than the event "{event}"'
                       f"{f'; got {shown!r}' if w is not None else ''}{hint}; leaves: {known}")
        md = item.get("max_decel")
        ac = item.get("accel")
        if md is None and ac is None:
            raise _err(item.loc, "a condition changes max_decel or accel (or both)")
        cond = Condition(leaf_of[w.value], w.value,
                         None if md is None else _number(md, None, 0.0, vehicle.max_decel,
                                                         "m/s^2, at most the car's max_decel"),
                         None if ac is None else _number(ac, None, 0.0, 15.0, "m/s^2"))
        out.append(cond)
    return tuple(out)


def _actions(node: Node | None, loc: Location, sc: Scenario, road: Road,
             vehicle: Vehicle) -> dict[str, Command]:
    names = sc.spec.actions.names
    form = "{speed: M/S, decel: M/S2, stop: line|if_conflict}"
    if node is None:
        raise _err(loc, f"missing: what each action commands ({', '.join(names)}), each "
                   f"{form}")
    if not node.is_map():
        raise _err(node.loc, f"actions maps each action ({', '.join(names)}) to {form}")
    out: dict[str, Command] = {}
    for a, cmd in node.items():
        aloc = node.child_loc(a)
        if a not in names:
            raise _err(aloc, f'unknown action "{a}"{suggest(a, names)}; actions of the spec: '
                       f"{', '.join(names)}")
        if cmd.value is None or (cmd.is_map() and not cmd.value):
            raise _err(aloc, f"no command; give {form}")
        _keys(cmd, COMMAND_KEYS, f"drive.actions.{a}")
        speed_node = cmd.get("speed")
        stop_node = cmd.get("stop")
        stop = None if stop_node is None else _word(stop_node, STOPS, "stop")
        speed = None if speed_node is None else _number(
            speed_node, None, 0.0, road.speed_limit, "m/s, at most the speed limit")
        decel = _number(cmd.get("decel"), vehicle.comfort_decel, 0.0, vehicle.max_decel,
                        "m/s^2, at most the car's max_decel")
        if speed is None and stop is None:
            speed = road.speed_limit
        out[a] = Command(a, speed, decel, stop)
    for a in names:
        if a not in out:
            raise _err(node.loc, f'action "{a}" has no command; every action of the spec '
                       f"needs one, {form}")
    return out


def _traffic(node: Node | None, road: Road) -> tuple[Flow, ...]:
    if node is None:
        return ()
    if not node.is_seq():
        raise _err(node.loc, "traffic is a list of flows, e.g. [{from: south, vehs_per_hour: "
                   "400}]")
    out = []
    for item in node.value:
        _keys(item, FLOW_KEYS, "a flow")
        o = item.get("from")
        if o is None:
            raise _err(item.child_loc("from"), f"missing; valid: {', '.join(ORIGINS)}")
        origin = _word(o, ORIGINS, "origin")
        vph = _number(item.get("vehs_per_hour"), None, 0.0, 7200.0, "vehicles per hour",
                      loc=item.child_loc("vehs_per_hour"))
        begin = _number(item.get("begin"), 0.0, 0.0, 86_400.0, "s", open_lo=False)
        end = _number(item.get("end"), 3600.0, begin, 86_400.0, "s, after begin")
        speed = item.get("speed")
        out.append(Flow(origin, vph, begin, end,
                        None if speed is None else _number(speed, None, 0.0, road.speed_limit,
                                                           "m/s, at most the speed limit")))
    return tuple(out)

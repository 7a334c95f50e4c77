"""JSON Schemas (draft-07) of incsym's YAML files: specs, scenarios and traces.

The schemas say what the loaders (`incsym.model.loader`,
`incsym.scenario.loader`, `incsym.play.trace`) accept as far as a schema can:
keys, types, identifiers, enums and ranges. What only the loaders can check
(tree structure, names that must refer to each other, monotone tables,
formulas) is listed in `SEMANTIC_CHECKS` and in docs/yaml-reference.md.

Draft-07 because yaml-language-server (the YAML support of VS Code and of
most LSP editors) reads draft-07 and older. The shipped copies are
``incsym/examples/schemas/<kind>.schema.json``; every shipped YAML file names
its schema on its first line, relative to itself::

    # yaml-language-server: $schema=../schemas/spec.schema.json
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Literal

from incsym.drive import world as drive_world
from incsym.limits import MAX_RESILIENCE
from incsym.model.loader import NAME_RE, QINITS, SPEC_EXPECT, TOP_KEYS
from incsym.model.rules import EXCLUSIVE
from incsym.model.spec import GLITCH_KINDS, PARTS
from incsym.model.trees import TREE_KEYS
from incsym.names import Role, reserved_words
from incsym.scenario.loader import COUPLINGS, SYSTEM_NAMES
from incsym.schema.checks import READINGS, SEMANTIC_CHECKS, STRICTER, Check

__all__ = ["KINDS", "READINGS", "SEMANTIC_CHECKS", "STRICTER", "Check", "Kind", "modeline",
           "schema", "schema_file", "schema_text"]

Kind = Literal["spec", "scenario", "trace"]
KINDS: tuple[Kind, ...] = ("spec", "scenario", "trace")
DRAFT = "http://json-schema.org/draft-07/schema#"
#: A distance as a mapping key: a plain decimal number >= 0 (the YAML key's text).
DISTANCE = r"^([0-9]+(\.[0-9]*)?|\.[0-9]+)$"
IDENT = NAME_RE.pattern


def _not_reserved(role: Role) -> dict[str, Any]:
    return {"enum": sorted(reserved_words(role))}


def _ident(what: str, role: Role = "label") -> dict[str, Any]:
    """An identifier of `role` (what it becomes: `incsym.names.Role`)."""
    return {"title": "identifier", "type": "string", "pattern": IDENT,
            "not": _not_reserved(role), "description": what}


def _formula(what: str) -> dict[str, Any]:
    return {"title": "formula", "type": "string", "minLength": 1, "description": what}


def _fault_models() -> dict[str, Any]:
    """The step-by-step fault models of a scenario's `faults:` (incsym.scenario.faults)."""
    p_at = {"description": "a probability per step, or {distance: probability} (the entry "
            "of the nearest listed distance at or beyond the object's applies; 0 farther)",
            "oneOf": [PROBABILITY, {"type": "object", "propertyNames": {"pattern": DISTANCE},
                                    "additionalProperties": PROBABILITY}]}
    level = {"description": "a level name or depth of the tree",
             "oneOf": [{"type": "string"}, {"type": "integer", "minimum": 0}]}
    steps = {"type": "integer", "minimum": 1, "maximum": 1000, "default": 1,
             "description": "steps the fault lasts"}
    models: dict[str, tuple[dict[str, Any], str]] = {
        "misclassification": ({"probability": p_at, "level": {
            **level, "description": "the level whose branch is wrong (default: the "
            "perceived node's own, a wrong sibling)"}}, "a wrong node as deep as the knowledge"),
        "dropout": ({"probability": p_at, "steps": steps, "to": {
            "description": "the level the knowledge falls back to, or nothing (default)",
            "oneOf": [{"type": "string"}, {"type": "integer", "minimum": 0}]}},
            "the knowledge falls back to an ancestor or to nothing"),
        "phantom": ({"probability": p_at, "steps": steps, "level": {
            **level, "description": "the level of the phantom's node (default 0)"}},
            "an object perceived that is not there, while nothing of the tree is"),
        "latency": ({"probability": {**p_at, "default": 1}, "steps": {
            **steps, "minimum": 0, "description": "how many steps old the perception is"}},
            "the tree's perception is some steps old"),
    }
    return {k: {"type": "object", "description": f"tree -> {what}",
                "additionalProperties": _obj(props, ("probability",) if k != "latency" else ())}
            for k, (props, what) in models.items()}


def _obj(props: dict[str, Any], required: tuple[str, ...] = (), what: str = "",
         title: str = "", **extra: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"title": title} if title else {}
    out["type"] = "object"
    if what:
        out["description"] = what
    out["properties"] = props
    if required:
        out["required"] = list(required)
    out["additionalProperties"] = False
    out.update(extra)
    return out


LEVEL = {
    "title": "level",
    "description": "a level: a name from the tree's `levels`, a depth number (0 = the root), "
                   "or none (-1: nothing)",
    "oneOf": [{"type": "string", "pattern": IDENT, "not": _not_reserved("label")},
              {"const": "none"}, {"type": "integer", "minimum": -1}],
}


def _depth_table(what: str) -> dict[str, Any]:
    return {"type": "object", "description": what, "minProperties": 1,
            "propertyNames": {"pattern": DISTANCE},
            "additionalProperties": {"$ref": "#/definitions/level"}}


RULE = _obj({"name": _ident("the rule's name, unique across all parts"),
             "formula": _formula("the formula, in the rule language")},
            ("name", "formula"), "one named formula", title="{name, formula}")


def _spec() -> dict[str, Any]:
    tree = _obj({
        "name": _ident("the object class; names its variables (`<name>`, `<name>_cell`, or "
                       "`<name>1..N` with max_objects > 1)", "variable"),
        "root": _ident("the root symbol: an object of this class is present", "symbol"),
        "children": {"type": "object", "description": "each symbol -> the list of its "
                     "refinements (one parent per symbol; symbols are unique across trees)",
                     "propertyNames": {"pattern": IDENT, "not": _not_reserved("symbol")},
                     "additionalProperties": {
                         "type": ["array", "null"], "uniqueItems": True,
                         "description": "the symbol's refinements (empty: a leaf)",
                         "items": _ident("a refinement of the symbol", "symbol")}},
        "levels": {"type": "array", "uniqueItems": True,
                   "description": "names of the depths 0.. (root first), one per depth; "
                   "default depth0, depth1, ...",
                   "items": _ident("a level name")},
        "max_objects": {"type": "integer", "minimum": 1, "maximum": 8, "default": 1,
                        "description": "objects of this tree in view at once"},
        "resolution": _depth_table("this tree's own distance -> deepest resolvable level "
                                   "(overrides perception.resolution)"),
        "guaranteed": _depth_table("this tree's own distance -> level surely resolved by "
                                   "then (overrides perception.guaranteed; default: the "
                                   "tree's resolution)"),
        "dynamic": _dynamic(),
    }, ("name", "root"), "one refinement tree")
    assert tuple(tree["properties"]) == TREE_KEYS
    cell = _ident("a cell name")
    weight = {"type": "number", "exclusiveMinimum": 0, "default": 1,
              "description": "the edge's length (distance units); default 1"}
    edge = {"description": "an edge: [from, to], [from, to, weight] or {from, to, weight}",
            "oneOf": [{"title": "[from, to] or [from, to, weight]", "type": "array",
                       "minItems": 2, "maxItems": 3, "items": [cell, cell, weight],
                       "additionalItems": False},
                      _obj({"from": cell, "to": cell, "weight": weight}, ("from", "to"),
                           title="{from, to, weight}")]}
    layout = {
        "description": "the cells ahead of the car (a weighted transition system); default "
                       "straight: <horizon>",
        "oneOf": [
            _obj({"straight": {"type": "integer", "minimum": 1, "maximum": 1000,
                               "description": "N unit cells cN -> ... -> c1 -> c0; c0 is the "
                               "target (the object's cell)"}}, ("straight",),
                 "a straight road", title="{straight: N}"),
            _obj({"cells": {"type": "array", "uniqueItems": True, "minItems": 1,
                            "description": "the cell names", "items": cell},
                  "edges": {"type": "array", "description": "the transitions between cells",
                            "items": edge},
                  "target": _ident("the object's cell (no outgoing edges)")},
                 ("cells", "edges", "target"), "cells, edges and a target",
                 title="{cells, edges, target}"),
        ],
    }
    props: dict[str, Any] = {
        "name": _ident("the spec's name; names its saved controllers"),
        "description": {"type": "string", "description": "free text (the first sentence is "
                        "what `incsym examples` shows)"},
        "trees": {"type": "array", "minItems": 1, "description": "the refinement trees of "
                  "perception", "items": tree},
        "perception": _obj({
            "horizon": {"type": "number", "exclusiveMinimum": 0,
                        "description": "distance (layout weight) of the farthest cell seen"},
            "resolution": _depth_table("distance -> deepest level resolvable from there "
                                       "inwards; required unless every tree has its own"),
            "guaranteed": _depth_table("distance -> level surely resolved from there inwards "
                                       "(at most the resolution); default: the resolution"),
            "initial": {"enum": ["empty", "any"], "default": "empty",
                        "description": "empty: nothing is perceived at step 0; any: any "
                        "admissible perception"},
        }, ("horizon",), "what the car perceives, and where"),
        "layout": layout,
        "actions": _obj({
            "names": {"type": "array", "minItems": 1, "uniqueItems": True,
                      "description": "the car's actions (Boolean system variables)",
                      "items": _ident("an action", "variable")},
            "exclusive": {"enum": list(EXCLUSIVE), "default": "exactly_one",
                          "description": "how many actions hold at once"},
            "stationary": _formula("an expression over actions: when it holds the car "
                                   "stands still (\"false\": it never does)"),
            "constraints": {"type": "array", "description": "named conditions over the "
                            "current actions, added to sys_init and sys_safety",
                            "items": {"$ref": "#/definitions/rule"}},
        }, ("names", "stationary"), "the car's actions"),
        "define": {"type": "object", "description": "named sub-formulas (macros), expanded "
                   "into the rules and constraints; each may use those above it",
                   "propertyNames": {"pattern": IDENT, "not": _not_reserved("symbol")},
                   "additionalProperties": _formula("the definition")},
        "rules": _obj({part: {"type": ["array", "null"], "items": {"$ref": "#/definitions/rule"},
                              "description": _PART_WHAT[part]} for part in PARTS},
                      (), "the GR(1) parts, each a list of {name, formula}"),
        "synthesis": _obj({
            "moore": {"type": "boolean", "default": False,
                      "description": "true: the controller answers before seeing the "
                      "perception (Moore); false: after (Mealy)"},
            "plus_one": {"type": "boolean", "default": False,
                         "description": "tulip's plus_one: false is strict realizability "
                         "(Bloem et al. 2012)"},
            "qinit": {"enum": list(QINITS), "default": QINITS[0],
                      "description": "initial-state quantification"},
            "resilience": {"type": "integer", "minimum": 0, "maximum": MAX_RESILIENCE,
                           "default": 0,
                           "description": "glitch budget K: the controller keeps every "
                           "guarantee while up to K steps break the environment's safety "
                           "assumptions (docs/semantics.md, section 14); needs moore: false"},
            "glitches": {"type": "array", "minItems": 1, "uniqueItems": True,
                         "items": {"enum": list(GLITCH_KINDS)},
                         "description": "the kinds of assumptions a glitch may break "
                         "(default: all): persistence, motion, appearance, stationary, dynamic, "
                         "rules, lines (docs/semantics.md, section 14.1)"},
        }, (), "game semantics (docs/semantics.md, sections 7 and 14)"),
        "expect": {"enum": list(SPEC_EXPECT),
                   "description": "what `incsym batch` expects of both variants (default: "
                   "realizable, verified and non-vacuous; unrealizable under a folder named "
                   "unrealizable)"},
        "fallback": _obj({
            "description": {"type": "string", "description": "what the maneuver does"},
            "rules": _obj({part: {"type": ["array", "null"],
                                  "items": {"$ref": "#/definitions/rule"},
                                  "description": _PART_WHAT[part]} for part in PARTS},
                          (), "the fallback's rules: its own sys parts; the spec's env parts "
                          "unless given"),
        }, ("rules",), "a minimal-risk maneuver the run-time monitor hands over to "
           "(--on-violation fallback), checked to take over from every state the controller "
           "reaches (docs/faults.md)"),
    }
    assert tuple(props) == TOP_KEYS
    return {
        "type": "object",
        "description": "an incsym spec: refinement trees of perception, a perception horizon, "
                       "a cell layout, actions and rules of the road",
        "properties": props,
        "required": ["name", "trees", "perception", "actions", "rules"],
        "additionalProperties": False,
        "if": {"properties": {"trees": {"type": "array", "contains": {
            "type": "object", "not": {"required": ["resolution"]}}}}, "required": ["trees"]},
        "then": {"properties": {"perception": {"required": ["resolution"]}}},
    }


def _dynamic() -> dict[str, Any]:
    name = IDENT[1:-1]
    word = f"(?:{name}|none)"
    chain = {"type": "string", "pattern": rf"^\s*{name}\s*(->\s*{word}\s*)+$",
             "description": "a chain of changes a -> b -> ... (none: the object leaves)"}
    target = {"type": "string", "pattern": f"^{word}$",
              "description": "a member of the dynamic level, or none (the object has left)"}
    return _obj({
        "level": _ident("a level of the tree, all of whose nodes are leaves"),
        "symbols": {"type": "array", "minItems": 1, "uniqueItems": True,
                    "description": "sibling leaves (instead of a level)",
                    "items": _ident("a leaf")},
        "changes": {"description": "the changes the world may make between steps, each a "
                    "chain a -> b -> ...; a change stays under one parent",
                    "oneOf": [chain, {"type": "array", "minItems": 1, "items": chain}]},
        "eventually": {"description": "fairness: the object does not stay at the other "
                       "members for ever (env_prog)",
                       "oneOf": [target, {"type": "array", "minItems": 1, "uniqueItems": True,
                                          "items": target}]},
        "dwell": {"type": "integer", "minimum": 1, "maximum": 64, "default": 1,
                  "description": "at most one change every this many steps"},
    }, ("changes",), "leaves whose true value the world changes between steps "
        "(docs/semantics.md, section 3.1)",
        **_LEVEL_OR_SYMBOLS)


#: `level` or `symbols`, never both
_LEVEL_OR_SYMBOLS: dict[str, Any] = {
    "if": {"required": ["level"]}, "then": {"not": {"required": ["symbols"]}},
    "else": {"required": ["symbols"]}}


_PART_WHAT = {
    "env_init": "assumptions on the first perception (no actions)",
    "env_safety": "assumptions on each step; X(...) of perception only",
    "env_prog": "assumptions that hold infinitely often",
    "sys_init": "guarantees on the first actions",
    "sys_safety": "guarantees on each step; may use X(...)",
    "sys_prog": "guarantees that hold infinitely often",
}

PROBABILITY = {"type": "number", "minimum": 0, "maximum": 1, "description": "a probability"}


NUMBER0 = {"type": "number", "minimum": 0, "description": "a number >= 0"}


def _per_system(what: str, value: dict[str, Any]) -> dict[str, Any]:
    return {"type": "object", "description": f"system (baseline, incremental) -> {what}",
            "minProperties": 1, "propertyNames": {"enum": list(SYSTEM_NAMES)},
            "additionalProperties": value}


def _num(what: str, lo: float, hi: float, default: float | None = None,
         open_lo: bool = True) -> dict[str, Any]:
    out: dict[str, Any] = {"type": "number",
                           ("exclusiveMinimum" if open_lo else "minimum"): lo, "maximum": hi}
    if default is not None:
        out["default"] = default
    out["description"] = what
    return out


def _drive() -> dict[str, Any]:
    """The `drive:` block (`incsym.drive.world`; docs/drive.md)."""
    w = drive_world
    colour = {"enum": list(w.COLOURS)}
    leaf = {"type": "string", "description": "a leaf of the event tree"}
    road = _obj({
        "approach": _num("metres from the car's start to the stop line", 0, 100_000),
        "exit": _num("metres of road after the junction", 0, 100_000, 100.0),
        "cross": _num("metres of each arm of the crossing road", 0, 100_000, 150.0),
        "speed_limit": _num("m/s, of every road (the car's top speed)", 0, 100),
        "lane_width": _num("metres; one lane each way", 1, 10, 3.2),
    }, ("approach", "speed_limit"), "the road: a four-armed junction, the car from the west")
    assert tuple(road["properties"]) == w.ROAD_KEYS
    phase = _obj({
        "approach": colour | {"description": "the car's colour in this phase"},
        "cross": colour | {"default": "red", "description": "the crossing road's colour"},
        "duration": _num("seconds", 0, 3600),
    }, ("approach", "duration"), "one phase of the light's program")
    assert tuple(phase["properties"]) == w.PHASE_KEYS
    junction = _obj({
        "type": {"enum": list(w.JUNCTIONS), "description": "the junction at the stop line "
                 "(netconvert's node type; yield: the approach is the minor road)"},
        "sign": leaf | {"description": "all but traffic_light: the event tree's leaf this "
                        "junction shows (the ground truth of every episode)"},
        "colours": _obj({c: leaf | {"description": f"the leaf the {c} lamp is"}
                         for c in w.COLOURS}, (), "traffic_light: colour -> leaf of the "
                        "event tree; every colour the program shows the approach",
                        minProperties=1),
        "program": {"type": "array", "minItems": 1, "description": "traffic_light: the "
                    "phases, cycled; one direction is red in each", "items": phase},
        "gap": _num("seconds: the car enters only if no crossing car comes within this "
                    "margin of its passage", 0, 60, 3.0, open_lo=False),
        "full_stop": _num("seconds a stop at a stop sign lasts at least", 0, 60, 1.0,
                          open_lo=False),
    }, ("type",), "the junction and what it tells the event tree")
    assert tuple(junction["properties"]) == w.JUNCTION_KEYS
    flow = _obj({
        "from": {"enum": list(w.ORIGINS), "description": "the crossing road's side it "
                 "comes from (it drives straight across)"},
        "vehs_per_hour": _num("Poisson arrivals per hour", 0, 7200),
        "begin": _num("seconds", 0, 86_400, 0.0, open_lo=False),
        "end": _num("seconds, after begin", 0, 86_400, 3600.0, open_lo=False),
        "speed": _num("m/s at departure, at most the speed limit (default: the limit)",
                      0, 100),
    }, ("from", "vehs_per_hour"), "one flow of crossing cars")
    assert tuple(flow["properties"]) == w.FLOW_KEYS
    vehicle = _obj({
        "length": _num("metres", 0, 30, 4.5),
        "accel": _num("m/s^2", 0, 15, 2.6),
        "max_decel": _num("m/s^2: the braking limit on a dry road", 0, 15, 7.5),
        "comfort_decel": _num("m/s^2 of a command that names none (at most max_decel)",
                              0, 15, 2.0),
    }, (), "the controlled car")
    assert tuple(vehicle["properties"]) == w.VEHICLE_KEYS
    condition = _obj({
        "when": {"type": "string", "description": "a leaf of a tree other than the event"},
        "max_decel": _num("m/s^2: the braking limit under that leaf", 0, 15),
        "accel": _num("m/s^2 under that leaf", 0, 15),
    }, ("when",), "what another tree's leaf changes about the car", minProperties=2)
    assert tuple(condition["properties"]) == w.CONDITION_KEYS
    command = _obj({
        "speed": _num("m/s target, at most the speed limit (a stop: the approach speed)",
                      0, 100),
        "decel": _num("m/s^2 used to slow down or to stop, at most max_decel (default "
                      "comfort_decel)", 0, 15),
        "stop": {"enum": list(w.STOPS), "description": "line: stop at the line, then go "
                 "when the junction allows; if_conflict: stop only if a crossing car would "
                 "come within the gap"},
    }, (), "what an action commands the car", minProperties=1)
    assert tuple(command["properties"]) == w.COMMAND_KEYS
    props: dict[str, Any] = {
        "cell_length": _num("metres per unit of layout distance: a cell at distance d "
                            "spans [d, d + 1) x cell_length before the line", 0, 10_000),
        "step_length": _num("seconds per SUMO step", 0, 1, 0.1),
        "max_time": _num("seconds a car may take to pass the junction", 0, 86_400, 300.0),
        "episodes": {"type": "integer", "minimum": 1, "maximum": 1_000_000,
                     "description": "paired episodes (--episodes overrides; default the "
                     "scenario's trials)"},
        "road": road,
        "junction": junction,
        "traffic": {"type": "array", "description": "flows on the crossing road (SUMO's "
                    "seed, drawn per episode, places the cars)", "items": flow},
        "vehicle": vehicle,
        "conditions": {"type": "array", "description": "what other trees' leaves change "
                       "(e.g. reduced traction lowers max_decel)", "items": condition},
        "actions": {"type": "object", "minProperties": 1, "description": "every action of "
                    "the spec -> its command", "propertyNames": {"title": "action"},
                    "additionalProperties": command},
        "conflict_gap": _num("seconds: a smaller time gap to a crossing car counts as a "
                             "conflict", 0, 60, 1.5),
    }
    assert tuple(props) == w.KEYS
    return _obj(props, ("cell_length", "road", "junction", "actions"),
                "the world of `incsym drive` in Eclipse SUMO, and how the abstraction maps "
                "onto it (docs/drive.md)")


def _scenario() -> dict[str, Any]:
    name = _ident("the event's name; names its output files (unique within one compare)")
    return _obj({
        "name": name,
        "description": {"type": "string", "description": "free text"},
        "spec": {"description": "the spec: a path relative to this file, or the spec itself "
                 "as a mapping",
                 "oneOf": [{"type": "string", "minLength": 1}, {"$ref": "#/definitions/spec"}]},
        "event": {"type": "string", "description": "the tree whose first sensing is "
                  "measured; default: the spec's first tree"},
        "trials": {"type": "integer", "minimum": 1, "maximum": 1_000_000, "default": 100,
                   "description": "paired trials (--trials overrides)"},
        "seed": {"type": "integer", "minimum": 0, "maximum": 2**63 - 1, "default": 0,
                 "description": "seed of the draws (--seed overrides)"},
        "ground_truth": {"type": "object", "description": "every tree of the spec -> "
                         "{leaf or absent: probability}, summing to 1",
                         "additionalProperties": {
                             "type": "object", "description": "leaf (ground symbol) or "
                             "absent -> probability", "additionalProperties": PROBABILITY}},
        "resolution": {"type": "object", "description": "tree -> level -> {distance: "
                       "P(level resolved by then)}; a tree left out is deterministic",
                       "additionalProperties": {
                           "type": "object", "description": "level (name or depth) -> "
                           "{distance: probability}",
                           "propertyNames": {"pattern": f"{IDENT}|^[0-9]+$"},
                           "additionalProperties": {
                               "type": "object", "description": "distance -> P(resolved by "
                               "then), a step function", "propertyNames": {"pattern": DISTANCE},
                               "additionalProperties": PROBABILITY}}},
        "faults": _obj({"missed_detection": {"type": "object", "description": "tree -> share "
                                             "of trials in which its object goes unseen until "
                                             "the spec forces it",
                                             "additionalProperties": PROBABILITY},
                        **_fault_models()},
                       (), "sensor faults (docs/faults.md)"),
        "placement": {"type": "object", "description": "tree -> cells behind the first object",
                      "additionalProperties": {"type": "integer", "minimum": 0,
                                               "maximum": 1000, "default": 0,
                                               "description": "whole cells"}},
        "bad_actions": {"type": "array", "description": "actions counted as bad outcomes; "
                        "default: hard_stop and infeasible if the spec has them",
                        "items": {"type": "string"}},
        "coupling": {"description": "how a tree's levels become resolvable: nested (one draw "
                     "per tree; a finer level never before a coarser one) or independent (one "
                     "draw per level; the deepest fired level is known); default nested",
                     "oneOf": [{"enum": list(COUPLINGS)},
                               {"type": "object", "description": "tree -> coupling",
                                "additionalProperties": {"enum": list(COUPLINGS)}}]},
        "expect": _obj({
            "min_mean_s": _per_system("lowest acceptable mean s", NUMBER0),
            "max_mean_s": _per_system("highest acceptable mean s", NUMBER0),
            "min_paired_difference": {"type": "number", "description": "lowest acceptable "
                                      "mean of s(incremental) - s(baseline)"},
            "max_count": _per_system("action -> most trials that may choose it",
                                     {"type": "object", "minProperties": 1,
                                      "additionalProperties": NUMBER0}),
            "min_count": _per_system("action -> fewest trials that must choose it",
                                     {"type": "object", "minProperties": 1,
                                      "additionalProperties": NUMBER0}),
            "min_mean_wait": _per_system("lowest acceptable mean of the steps waited at the "
                                         "line", NUMBER0),
            "max_mean_wait": _per_system("highest acceptable mean of the steps waited at the "
                                         "line", NUMBER0),
        }, (), "thresholds `incsym batch` checks on the comparison"),
        "drive": _drive(),
        "dynamics": {"type": "object", "description": "tree with a dynamic level -> how the "
                     "world changes it: a fixed phase program or a Markov chain (simulation "
                     "only)",
                     "additionalProperties": {"oneOf": [
                         _obj({"phases": {"type": "array", "minItems": 1,
                                          "description": "the program, repeated: {member: "
                                          "steps} in the order shown",
                                          "items": {"type": "object", "minProperties": 1,
                                                    "maxProperties": 1,
                                                    "additionalProperties": {
                                                        "type": "integer", "minimum": 1,
                                                        "description": "steps"}}}},
                              ("phases",), title="{phases: [...]}"),
                         _obj({"markov": {"type": "object", "minProperties": 1,
                                          "description": "member -> {next member or none: "
                                          "probability}, each row summing to 1",
                                          "additionalProperties": {
                                              "type": "object", "minProperties": 1,
                                              "additionalProperties": PROBABILITY}}},
                              ("markov",), title="{markov: {...}}")]}},
    }, ("name", "spec", "ground_truth"),
        "an incsym scenario: one event's ground truth and resolution probabilities, for "
        "simulation only")


def _trace() -> dict[str, Any]:
    node_at_cell = {"type": "string", "pattern": f"^none$|^{IDENT[1:-1]}@{IDENT[1:-1]}$",
                    "description": "node@cell, or none (a YAML spec)"}
    value = {"type": ["boolean", "integer"], "description": "the variable's value: true or "
             "false, or an integer in its domain (a gr1c or slugs file)"}
    step = {"description": "one perception; empty: nothing perceived",
            "anyOf": [{"title": "{slot: node@cell}", "type": "object",
                       "propertyNames": {"title": "slot"}, "additionalProperties": node_at_cell},
                      {"title": "{variable: value}", "type": "object",
                       "propertyNames": {"title": "variable"}, "additionalProperties": value},
                      {"type": "null", "description": "nothing perceived"}]}
    return _obj({
        "description": {"type": "string", "description": "free text"},
        "steps": {"type": "array", "minItems": 1, "description": "one perception per step: "
                  "object slots (a YAML spec) or environment variables (a gr1c or slugs "
                  "file); one left out is none, false or 0", "items": step},
    }, ("steps",), "an incsym perception trace for `incsym play`")


def schema(kind: Kind) -> dict[str, Any]:
    """The JSON Schema (draft-07) of a `kind` file, as a dict."""
    defs: dict[str, Any] = {"level": LEVEL, "rule": RULE}
    title = {"spec": "incsym spec", "scenario": "incsym scenario", "trace": "incsym trace"}
    if kind == "spec":
        body = _spec()
    elif kind == "scenario":
        body = _scenario()
        defs["spec"] = _spec()
    else:
        body = _trace()
        defs = {}
    out: dict[str, Any] = {"$schema": DRAFT, "title": title[kind]}
    out.update(body)
    if defs:
        out["definitions"] = defs
    return out


def schema_text(kind: Kind) -> str:
    """`schema(kind)` as the JSON text that is shipped and printed."""
    return json.dumps(schema(kind), indent=2, ensure_ascii=False) + "\n"


def schema_file(kind: Kind) -> Path:
    """The shipped copy of `kind`'s schema (package data)."""
    from incsym.examples import root

    return root() / "schemas" / f"{kind}.schema.json"


def modeline(kind: Kind, depth: int) -> str:
    """The first line of a shipped `kind` file `depth` folders below the examples root."""
    return f"# yaml-language-server: $schema={'../' * depth}schemas/{kind}.schema.json"

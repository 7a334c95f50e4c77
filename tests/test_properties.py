"""Property-based tests over generated trees, horizons, layouts and rules."""

from __future__ import annotations

from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from incsym.model import load_spec_text
from incsym.synth import tulip_engine
from incsym.synth.omega_engine import is_realizable
from incsym.translate import translate

ACTIONS = ["go", "slow", "halt"]


@st.composite
def trees(draw: Any) -> tuple[str, dict[str, list[str]], int]:
    """A random refinement tree: root name, children map, height."""
    depth = draw(st.integers(1, 3))
    counter = [0]
    children: dict[str, list[str]] = {}

    def node(level: int) -> str:
        counter[0] += 1
        name = f"n{counter[0]}"
        if level < depth:
            k = draw(st.integers(1 if level == 0 else 0, 3))
            kids = [node(level + 1) for _ in range(k)]
            if kids:
                children[name] = kids
        return name

    root = node(0)
    height = 0

    def h(n: str, d: int) -> None:
        nonlocal height
        height = max(height, d)
        for c in children.get(n, []):
            h(c, d + 1)

    h(root, 0)
    return root, children, height


@st.composite
def specs(draw: Any) -> str:
    root, children, height = draw(trees())
    nodes = [root, *[c for cs in children.values() for c in cs]]
    horizon = draw(st.integers(1, 4))
    # resolution: monotone in distance, depth <= height
    res: dict[int, int] = {}
    depth = draw(st.integers(0, height))
    for d in range(horizon, -1, -1):
        depth = draw(st.integers(depth, height))
        res[d] = depth
    sym = st.sampled_from(nodes)
    act = st.sampled_from(ACTIONS)
    templates = [
        lambda s, a, d: f"X({s}@0..{d}) -> X({a})",
        lambda s, a, d: f"X({s}) -> X(!{a})",
        lambda s, a, d: f"X({a}) -> {a} | X(!{s}@{d})",
        lambda s, a, d: f"{s}@0 & {a} -> X(!{a})",
        lambda s, a, d: f"X(exactly({s})) -> X({a})",
        lambda s, a, d: f"X({s}@{d}) -> X(halt)",
        lambda s, a, d: "X(halt) -> slow | halt",
        lambda s, a, d: f"X({s}@0..{d}) -> X(slow) & X(!{s}@0)",
    ]
    rules = []
    for i in range(draw(st.integers(0, 4))):
        t = draw(st.sampled_from(templates))
        rules.append({"name": f"r{i}", "formula": t(draw(sym), draw(act),
                                                      draw(st.integers(0, horizon)))})
    doc: dict[str, Any] = {
        "name": "generated",
        "trees": [{"name": "obj", "root": root, "children": children,
                   "max_objects": draw(st.integers(1, 2))}],
        "perception": {"horizon": horizon, "resolution": res},
        "actions": {"names": ACTIONS, "exclusive": "exactly_one", "stationary": "halt"},
        "rules": {
            "sys_safety": rules,
            "sys_prog": [{"name": "progress", "formula": draw(st.sampled_from(
                ["go", "!halt", f"!{root}", "slow | go"]))}],
            "env_prog": [{"name": "clear", "formula": f"!{draw(sym)}"}],
        },
    }
    if draw(st.booleans()):
        doc["synthesis"] = {"plus_one": draw(st.booleans())}
    return yaml.safe_dump(doc, sort_keys=False)


def _agree(text: str, variant: str) -> None:
    gr1 = translate(load_spec_text(text, "<generated>"), variant)  # type: ignore[arg-type]
    omega = is_realizable(gr1)
    event(f"realizable={omega}")
    assert omega == tulip_engine.is_realizable(gr1)[0], text


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.sampled_from(["incremental", "baseline"]))
def test_omega_and_tulip_engines_agree(text: str, variant: str) -> None:
    _agree(text, variant)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.sampled_from(["incremental", "baseline"]))
def test_omega_and_tulip_engines_agree_many(text: str, variant: str) -> None:
    _agree(text, variant)


@settings(max_examples=40, deadline=None)
@given(trees())
def test_subtree_intervals_match_ancestry(t: tuple[str, dict[str, list[str]], int]) -> None:
    root, children, _ = t
    doc = {"name": "t", "trees": [{"name": "obj", "root": root, "children": children}],
           "perception": {"horizon": 1, "resolution": {1: 0}},
           "actions": {"names": ["go"], "stationary": "false"}, "rules": {}}
    tree = load_spec_text(yaml.safe_dump(doc), "<t>").trees[0]
    for a in tree.nodes:
        lo, hi = tree.subtree(a)
        for b in tree.nodes:
            inside = lo <= tree.index[b] <= hi
            assert inside == (a in tree.ancestors(b))


@settings(max_examples=30, deadline=None)
@given(specs())
def test_spec_text_is_deterministic(text: str) -> None:
    a = translate(load_spec_text(text, "<g>"))
    b = translate(load_spec_text(text, "<g>"))
    assert a.digest() == b.digest()


@st.composite
def tiny_specs(draw: Any) -> str:
    """Specs small enough for gr1py's explicit-state solver (about 6-8 bits)."""
    kids = draw(st.integers(0, 2))
    children = {"a": [f"b{i}" for i in range(kids)]} if kids else {}
    nodes = ["a", *children.get("a", [])]
    horizon = draw(st.integers(1, 2))
    res = {horizon: 0, **({horizon - 1: 1} if kids and draw(st.booleans()) else {})}
    sym = st.sampled_from(nodes)
    act = st.sampled_from(["go", "halt"])
    templates = [
        lambda s, a, d: f"X({s}@0..{d}) -> X({a})",
        lambda s, a, d: f"X({s}@{d}) -> X(halt)",
        lambda s, a, d: f"{s}@0 & {a} -> X(!{a})",
        lambda s, a, d: f"X(halt) -> {a}",
        lambda s, a, d: f"X(exactly({s})) -> X(go)",
        lambda s, a, d: f"X({s}@{d}) & !{s} -> X(halt) & {a}",
        lambda s, a, d: f"X({s}@0..{d}) -> X(go) & X(halt)",
    ]
    rules = []
    for i in range(draw(st.integers(0, 3))):
        t = draw(st.sampled_from(templates))
        rules.append({"name": f"r{i}", "formula": t(draw(sym), draw(act),
                                                      draw(st.integers(0, horizon)))})
    doc: dict[str, Any] = {
        "name": "tiny",
        "trees": [{"name": "obj", "root": "a", "children": children}],
        "perception": {"horizon": horizon, "resolution": res},
        "actions": {"names": ["go", "halt"], "exclusive": "exactly_one", "stationary": "halt"},
        "rules": {
            "sys_safety": rules,
            "sys_prog": [{"name": "progress", "formula": draw(st.sampled_from(
                ["go", "!a", "halt", "go | halt"]))}],
        },
    }
    if draw(st.booleans()):
        doc["rules"]["env_prog"] = [{"name": "clear", "formula": f"!{draw(sym)}"}]
    return yaml.safe_dump(doc, sort_keys=False)


def _three_way(text: str, variant: str) -> None:
    gr1 = translate(load_spec_text(text, "<tiny>"), variant)  # type: ignore[arg-type]
    omega = is_realizable(gr1)
    tulip = tulip_engine.is_realizable(gr1, "omega")[0]
    gr1py = tulip_engine.is_realizable(gr1, "gr1py")[0]
    event(f"realizable={omega}")
    assert omega == tulip == gr1py, (omega, tulip, gr1py, text)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tiny_specs(), st.sampled_from(["incremental", "baseline"]))
def test_omega_tulip_and_gr1py_agree(text: str, variant: str) -> None:
    _three_way(text, variant)


@pytest.mark.slow
@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tiny_specs(), st.sampled_from(["incremental", "baseline"]))
def test_omega_tulip_and_gr1py_agree_many(text: str, variant: str) -> None:
    _three_way(text, variant)

"""`--param KEY=V1,V2,...`: the swept keys of a scenario (or its spec) and their grid.

A key is the dotted path of a number in the scenario file
(``resolution.sign.sign_present.4``, ``ground_truth.traction.reduced_traction``,
``faults.missed_detection.light``) or, after ``spec.``, in its spec
(``spec.perception.horizon``: a new game, so new controllers). The key must
exist in the file and hold a number; `trials` and `seed` are set with
``--trials`` and ``--seed``. Several parameters make a Cartesian grid, the
first one varying slowest.
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from incsym.errors import IncsymError
from incsym.model.yamlsrc import (
    Node,
    decimal_number,
    decode_input,
    load_located_text,
    lookup,
    read_input,
)
from incsym.scenario.loader import COUPLINGS, SWEEP_ADDABLE

Value = int | float | str


class ParamError(IncsymError):
    """A `--param` that cannot be swept (exit 2)."""


@dataclass(frozen=True)
class Param:
    """One swept key and its values, in the order given."""

    key: str
    values: tuple[Value, ...]

    @property
    def is_spec(self) -> bool:
        """Whether the key is in the spec (each value needs its own synthesis)."""
        return self.key.startswith("spec.")


def _number(text: str, as_int: bool) -> Value | None:
    """The number `text` in a decimal spelling the YAML loader also takes, else None
    (`yamlsrc.decimal_number`: no `1_000`, `0x0A`, `010` or `1e3`)."""
    v = decimal_number(text.strip())
    if v is None or math.isinf(v):
        return None
    if as_int:
        return int(v) if v == int(v) else v
    return float(v) if isinstance(v, int) else v


def _sources(scenario: Path) -> tuple[Node, Node | None, str]:
    """The scenario's YAML tree, its spec's (None if the spec cannot be read) and the spec's
    file name as shown."""
    root = load_located_text(decode_input(read_input(scenario), str(scenario)), str(scenario))
    spec_node = root.get("spec") if root.is_map() else None
    if spec_node is None:
        return root, None, str(scenario)
    if spec_node.is_map():
        return root, spec_node, str(scenario)
    if not isinstance(spec_node.value, str):
        return root, None, str(scenario)
    sp = Path(os.path.normpath(scenario.parent / spec_node.value))
    try:
        return root, load_located_text(decode_input(read_input(sp), str(sp)), str(sp)), str(sp)
    except IncsymError:
        return root, None, str(sp)


def parse_params(texts: tuple[str, ...], scenario: Path) -> list[Param]:
    """The `--param` options, checked against the scenario file and its spec."""
    root, spec_root, spec_file = _sources(scenario)
    out: list[Param] = []
    seen: set[str] = set()
    for text in texts:
        key, eq, rest = text.partition("=")
        key = key.strip()
        if not eq or not key:
            raise ParamError(f"--param {text}: expected KEY=V1,V2,... (e.g. "
                             "resolution.sign.sign_present.4=0.4,0.6,0.8)")
        if key in seen:
            raise ParamError(f"--param {text}: {key} is given twice; give each key once with "
                             "all its values")
        seen.add(key)
        if key in ("trials", "seed"):
            raise ParamError(f"--param {text}: {key} is not swept; set it with --{key}")
        if key.startswith("spec."):
            if spec_root is None:
                raise ParamError(f"--param {text}: the spec {spec_file} cannot be read; run "
                                 f"`incsym compare {scenario}` to see why")
            base, inner, where = spec_root, key[5:], spec_file
        else:
            base, inner, where = root, key, str(scenario)
        node = _check_key(text, key, base, inner, where)
        values: list[Value] = []
        if node is None or isinstance(node.value, str):  # a word: coupling=nested,independent
            values = [part.strip() for part in rest.split(",")]
            choices = CHOICES.get(key)
            for w in values:
                if (choices is not None and w not in choices) or not w:
                    raise ParamError(f'--param {text}: "{w or "(empty)"}" is not a value of '
                                     f"{key}; valid: {', '.join(choices or ())}")
            if len(set(values)) != len(values):
                raise ParamError(f"--param {text}: a value is given twice; give each value "
                                 "once")
            out.append(Param(key, tuple(values)))
            continue
        as_int = isinstance(node.value, int) and not isinstance(node.value, bool)
        for part in rest.split(","):
            v = _number(part, as_int)
            if v is None:
                shown = part.strip() or "(empty)"
                raise ParamError(f'--param {text}: "{shown}" is not a number; give numbers '
                                 f"separated by commas (e.g. {key}=" +
                                 ("3,4,5" if as_int else "0.4,0.6,0.8") + ")")
            values.append(v)
        if len(set(values)) != len(values):
            dup = next(v for v in values if values.count(v) > 1)
            raise ParamError(f"--param {text}: the value {show_value(dup)} is given twice; give "
                             "each value once")
        out.append(Param(key, tuple(values)))
    return out


#: Words a swept key may take (keys whose values are words, not numbers).
CHOICES = {"coupling": COUPLINGS}


def _check_key(text: str, key: str, base: Node, inner: str, where: str,
               option: str = "--param") -> Node | None:
    node, found, keys = lookup(base, inner)
    prefix = "spec." if key.startswith("spec.") else ""
    if node is None and key in SWEEP_ADDABLE:
        return None  # left out of the file: its default applies unless swept
    if node is not None and node.kind == "scalar" and isinstance(node.value, str) and \
            key in CHOICES:
        return node
    if node is None:
        at = f"under {prefix}{found}" if found else ("in the spec" if prefix else
                                                    "at the top level")
        missing = inner[len(found):].lstrip(".").split(".")[0] if found else \
            inner.split(".")[0]
        listed = ", ".join(keys) if keys else "none"
        raise ParamError(f'{option} {text}: no key "{missing}" {at} ({where}); keys there: '
                         f"{listed}")
    if node.kind != "scalar" or isinstance(node.value, bool) or \
            not isinstance(node.value, int | float):
        below = ", ".join(f"{key}.{k}" for k, _ in node.items())[:300] if node.is_map() else ""
        what = "a mapping" if node.is_map() else "a list" if node.is_seq() else \
            f"{node.value!r}"
        hint = f"; keys below it: {below}" if below else ""
        raise ParamError(f"{option} {text}: {key} ({where}:{node.loc.line}) is {what}, not a "
                         f"number{hint}")
    return node


def parse_complements(keys: tuple[str, ...], params: list[Param],
                      scenario: Path) -> list[str]:
    """The `--complement` keys: ground-truth entries set to the rest of their tree."""
    root, _, _ = _sources(scenario)
    swept = {p.key for p in params}
    out: list[str] = []
    for key in keys:
        parts = key.split(".")
        if len(parts) != 3 or parts[0] != "ground_truth":
            raise ParamError(f"--complement {key}: expected ground_truth.TREE.ENTRY (an entry "
                             "of a tree's ground truth, e.g. ground_truth.traction.absent)")
        _check_key(key, key, root, key, str(scenario), "--complement")
        if key in swept:
            raise ParamError(f"--complement {key}: it is also swept with --param; give it "
                             "once")
        tree = ".".join(parts[:2])
        if any(k.startswith(tree + ".") for k in out):
            raise ParamError(f"--complement {key}: {tree} already has a complement; give at "
                             "most one entry per tree")
        out.append(key)
    return out


def complete(values: dict[str, Value], complements: list[str],
             scenario: Path) -> dict[str, Value]:
    """`values` plus each complement: 1 minus its tree's other entries at this point."""
    if not complements:
        return dict(values)
    root, _, _ = _sources(scenario)
    out = dict(values)
    for key in complements:
        tree_key = key.rsplit(".", 1)[0]
        tree, _, _ = lookup(root, tree_key)
        assert tree is not None and tree.is_map()
        rest = 1.0
        for entry, node in tree.items():
            k = f"{tree_key}.{entry}"
            if k == key:
                continue
            v = values.get(k, node.value)
            if isinstance(v, bool) or not isinstance(v, int | float):
                continue  # the loader will say what is wrong with it
            rest -= float(v)
        out[key] = round(rest, 12)
    return out


def grid(params: list[Param]) -> list[dict[str, Value]]:
    """Every combination of the values, the first parameter varying slowest."""
    return [dict(zip([p.key for p in params], combo, strict=True))
            for combo in itertools.product(*(p.values for p in params))]


def show_value(v: Any) -> str:
    """A parameter value as written in tables and file names (numbers without noise)."""
    return v if isinstance(v, str) else f"{v:g}"


def show(values: dict[str, Any]) -> str:
    """`key=value, ...` of one grid point."""
    return ", ".join(f"{k}={show_value(v)}" for k, v in values.items())


def point_head(index: int, total: int, values: dict[str, Any],
               derived: dict[str, Any]) -> str:
    """The start of a point's progress line: `[i/n] key=value, ... (derived)`."""
    head = f"[{index + 1}/{total}] {show(values)}"
    return f"{head} ({show(derived)})" if derived else head

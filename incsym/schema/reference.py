"""The generated parts of docs/yaml-reference.md: key tables and check lists from the schemas.

The document is written by hand around blocks that this module fills::

    <!-- generated: spec-keys -->
    ...
    <!-- end generated -->

`render(text)` returns `text` with every block regenerated;
tests/test_schema.py fails when the document differs from it
(``INCSYM_UPDATE_GOLDEN=1`` rewrites it).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from incsym.schema import DISTANCE, KINDS, READINGS, SEMANTIC_CHECKS, STRICTER, Kind, schema

BLOCK = re.compile(r"(<!-- generated: ([a-z-]+) -->\n)(.*?)(<!-- end generated -->)", re.S)

#: Placeholders for keys that the file's author chooses, by the path of the mapping.
KEY_NAMES = {
    "trees[].children": "<symbol>", "define": "<name>", "ground_truth": "<tree>",
    "ground_truth.<tree>": "<leaf>", "resolution": "<tree>", "resolution.<tree>": "<level>",
    "faults.missed_detection": "<tree>", "placement": "<tree>", "coupling": "<tree>",
    "expect.min_mean_s": "<system>", "expect.max_mean_s": "<system>",
    "expect.max_count": "<system>", "expect.max_count.<system>": "<action>",
    "expect.min_count": "<system>", "expect.min_count.<system>": "<action>",
    "expect.min_mean_wait": "<system>", "expect.max_mean_wait": "<system>",
    "dynamics": "<tree>", "dynamics.<tree>.phases[]": "<member>",
    "dynamics.<tree>.markov": "<member>", "dynamics.<tree>.markov.<member>": "<next>",
}


@dataclass(frozen=True)
class Row:
    path: str
    type: str
    required: bool
    default: str
    meaning: str


def _type(node: dict[str, Any]) -> str:
    if "title" in node:
        return f"`{node['title']}`" if node["title"].startswith(("{", "[")) else \
            str(node["title"])
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        names = {"spec": "a spec mapping (the spec keys)", "rule": "`{name, formula}`"}
        return names.get(name, str(name))
    if "enum" in node:
        return " \\| ".join(f"`{v}`" for v in node["enum"])
    if "oneOf" in node or "anyOf" in node:
        return " or ".join(_type(alt) for alt in node.get("oneOf") or node["anyOf"])
    kinds = node.get("type")
    if isinstance(kinds, list):
        return " or ".join(_type({**node, "type": k}) for k in kinds)
    if kinds == "array":
        items = node.get("items")
        if isinstance(items, list):
            return "[" + ", ".join(_type(i) for i in items) + "]"
        return f"list of {_type(items)}" if items else "list"
    if kinds == "object":
        return "mapping"
    if kinds in ("integer", "number"):
        lo, hi = node.get("minimum"), node.get("maximum")
        if "exclusiveMinimum" in node:
            return f"{kinds} > {node['exclusiveMinimum']}"
        if lo is not None and hi is not None:
            return f"{kinds} {lo}..{hi}"
        if lo is not None:
            return f"{kinds} >= {lo}"
        return str(kinds)
    if kinds == "string":
        return "non-empty string" if node.get("minLength") else "string"
    if kinds == "null":
        return "empty"
    if kinds == "boolean":
        return "true \\| false"
    return str(kinds)


def _default(value: Any) -> str:
    if value is None:
        return ""
    return f"`{str(value).lower()}`" if isinstance(value, bool) else f"`{value}`"


def _resolve(node: dict[str, Any], defs: dict[str, Any]) -> dict[str, Any]:
    ref = node.get("$ref")
    if ref and not ref.endswith("/spec"):
        return dict(defs[ref.rsplit("/", 1)[-1]])
    return node


def _key_name(obj: dict[str, Any], path: str) -> str:
    """The placeholder for the keys that the author chooses in mapping `obj` at `path`."""
    names = obj.get("propertyNames", {})
    if names.get("pattern") == DISTANCE:
        return "<distance>"
    if "title" in names:
        return f"<{names['title']}>"
    return KEY_NAMES.get(path, "<name>")


def _walk(node: dict[str, Any], path: str, required: bool, defs: dict[str, Any],
          out: list[Row]) -> None:
    node = _resolve(node, defs)
    if path:
        out.append(Row(path, _type(node), required, _default(node.get("default")),
                       node.get("description", "")))
    objects = [node] if node.get("type") == "object" else [
        alt for alt in node.get("oneOf", ()) if alt.get("type") == "object"]
    for obj in objects:
        req = set(obj.get("required", ()))
        for key, sub in obj.get("properties", {}).items():
            _walk(sub, f"{path}.{key}" if path else key, key in req, defs, out)
        extra = obj.get("additionalProperties")
        if isinstance(extra, dict):
            _walk(extra, f"{path}.{_key_name(obj, path)}", False, defs, out)
    items = node.get("items")
    if isinstance(items, dict) and "$ref" not in items:
        alts = items.get("oneOf") or items.get("anyOf") or [items]
        for obj in alts:
            kinds = obj.get("type")
            if kinds != "object" and not (isinstance(kinds, list) and "object" in kinds):
                continue
            req = set(obj.get("required", ()))
            for key, sub in obj.get("properties", {}).items():
                _walk(sub, f"{path}[].{key}", key in req, defs, out)
            extra = obj.get("additionalProperties")
            if isinstance(extra, dict):
                _walk(extra, f"{path}[].{_key_name(obj, path + '[]')}", False, defs, out)


def key_rows(kind: Kind) -> list[Row]:
    """One row per key path of `kind`'s schema, in schema order (rules as `{name, formula}`)."""
    s = schema(kind)
    out: list[Row] = []
    _walk(s, "", True, s.get("definitions", {}), out)
    if kind == "spec":
        rule = s["definitions"]["rule"]
        out += [Row(f"<rule>.{k}", _type(v), True, "", v["description"])
                for k, v in rule["properties"].items()]
    return out


def key_table(kind: Kind) -> str:
    """The Markdown table of `kind`'s keys."""
    lines = ["| key | type | required | default | meaning |", "|---|---|---|---|---|"]
    for r in key_rows(kind):
        lines.append(f"| `{r.path}` | {r.type} | {'yes' if r.required else ''} | {r.default} "
                     f"| {r.meaning} |")
    return "\n".join(lines) + "\n"


def checks_list() -> str:
    """The Markdown list of `SEMANTIC_CHECKS`."""
    return "".join(f"{i}. **{c.files}**: {c.rule}\n" for i, c in enumerate(SEMANTIC_CHECKS, 1))


def stricter_list() -> str:
    """The Markdown list of `STRICTER`."""
    return "".join(f"* {what}: {why}.\n" for what, why in STRICTER)


def _value(v: object) -> str:
    if isinstance(v, bool):
        return f"`{str(v).lower()}`"
    if v == "a date":
        return "a date"
    if isinstance(v, str):
        return f"the text `{v}`"
    return f"the number `{v}`"


def readings_table() -> str:
    """The Markdown table of `READINGS`."""
    lines = ["| you write | YAML 1.1 (PyYAML) reads | editors (YAML 1.2) read | write instead |",
             "|---|---|---|---|"]
    for text, loader, editor, instead in READINGS:
        lines.append(f"| `{text}` | {_value(loader)} | {_value(editor)} | {instead} |")
    return "\n".join(lines) + "\n"


def block(name: str) -> str:
    """The generated text of block `name`."""
    for kind in KINDS:
        if name == f"{kind}-keys":
            return key_table(kind)
    if name == "semantic-checks":
        return checks_list()
    if name == "stricter":
        return stricter_list()
    if name == "yaml-readings":
        return readings_table()
    raise KeyError(name)


def render(text: str) -> str:
    """`text` with every generated block filled in afresh."""
    return BLOCK.sub(lambda m: m.group(1) + block(m.group(2)) + m.group(4), text)

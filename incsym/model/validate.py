"""Validators of located YAML values: each returns the value or raises a located `SpecError`.

Messages follow one shape: ``FILE:LINE: key.path: what is wrong; what is valid``."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from typing import Any, cast

from incsym.errors import Location, SpecError
from incsym.model.yamlsrc import (
    Node,
)
from incsym.names import (
    MAX_LENGTH,
    Role,
    reserved_reason,
    reserved_summary,
    syntax_problem,
)


# --- small validators -------------------------------------------------------
def check_keys(node: Node, allowed: Iterable[str], required: Iterable[str] = ()) -> None:
    allowed = tuple(allowed)
    required = tuple(required)
    if not node.is_map():
        raise SpecError(node.loc, f"expected a mapping with keys {', '.join(allowed)}; "
                        f"got {got(node)}")
    for key, _ in node.items():
        if key not in allowed:
            hint = difflib.get_close_matches(key, allowed, n=1)
            extra = f' (did you mean "{hint[0]}"?)' if hint else ""
            raise SpecError(node.child_loc(key),
                            f'unknown key "{key}"{extra}; valid keys: {", ".join(allowed)}')
    for key in required:
        if node.get(key) is None:
            missing(node, key, f"required: {', '.join(required)}")


def missing(node: Node, key: str, note: str) -> None:
    """Raise for `key` missing from mapping `node`, at the line of the mapping's key."""
    where = "top-level " if not node.loc.path else ""
    raise SpecError(node.head(), f'missing required {where}key "{key}" ({note})')


def got(node: Node) -> str:
    """The value of `node` for a "got ..." clause; containers by kind only."""
    if node.is_seq():
        return "a list" if node.value else "an empty list"
    if node.is_map():
        return "a mapping" if node.value else "an empty mapping"
    return show(node.value)


def show(value: Any) -> str:
    text = repr(value) if not isinstance(value, str) else f'"{escape(value)}"'
    return text if len(text) <= 60 else text[:57] + "..."


def escape(text: str) -> str:
    """`text` with line breaks and other control characters written as escapes."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def string(node: Node, what: str = "a string") -> str:
    if node.kind != "scalar" or not isinstance(node.value, str):
        raise SpecError(node.loc, f"expected {what}; got {got(node)}")
    return node.value


def name_of(node: Node, what: str = "name") -> str:
    value = node.value if node.kind == "scalar" else None
    if not isinstance(value, str) or isinstance(value, bool):
        hint = ""
        if node.plain_text is not None and isinstance(value, bool | None | int | float):
            kind = ("a boolean" if isinstance(value, bool) else "null" if value is None
                    else "a number")
            hint = (f"; YAML reads the unquoted {node.plain_text} as {kind}, quote it "
                    f'("{node.plain_text}") if it is meant as a name')
        raise SpecError(node.loc, f"{what} must be an identifier ({IDENTIFIER}); got "
                        f"{got(node)}{hint}")
    check_ident(value, node.loc, what)
    return value


def identifier(node: Node, what: str) -> str:
    """The identifier in `node`, refused (located) if any engine reserves it."""
    return name_of(node, what)


def suggest(word: str, known: Iterable[str]) -> str:
    """' (did you mean "x"?)' for the closest of `known`, or ''."""
    hint = difflib.get_close_matches(word, list(known), n=1)
    return f' (did you mean "{hint[0]}"?)' if hint else ""


IDENTIFIER = f"an ASCII letter, then letters, digits or _, at most {MAX_LENGTH} characters"


ROLES: dict[str, Role] = {"tree name": "variable", "action name": "variable",
                         "root symbol": "symbol", "symbol": "symbol",
                         "definition name": "symbol"}
"""What each kind of name becomes (`incsym.names.Role`); every other name is a label."""


def check_ident(value: str, loc: Location, what: str) -> None:
    """Refuse `value` unless it can be a name where `what` goes (see incsym.names)."""
    problem = syntax_problem(value)
    if problem is not None:
        raise SpecError(loc, f"{what} must be an identifier ({IDENTIFIER}); got "
                        f"{show(value)}: {problem}")
    role = ROLES.get(what, "label")
    reason = reserved_reason(value, role)
    if reason is not None:
        raise SpecError(loc, f"{what} {show(value)} is {reason}; rename it "
                        f"({reserved_summary(role)})")


def boolean(node: Node) -> bool:
    if node.kind != "scalar" or not isinstance(node.value, bool):
        raise SpecError(node.loc, f"expected true or false; got {got(node)}")
    return node.value


def number(node: Node, what: str = "a number", positive: bool = False) -> float:
    v = node.value if node.kind == "scalar" else None
    valid = f"a finite number {'> 0' if positive else '>= 0'}"
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise SpecError(node.loc, f"expected {what}, {valid}; got {got(node)}")
    if not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise SpecError(node.loc, f"expected {what}, {valid}; got {v}")
    return float(v)


def integer(node: Node, what: str, lo: int, hi: int | None = None) -> int:
    v = node.value if node.kind == "scalar" else None
    if isinstance(v, bool) or not isinstance(v, int) or v < lo or (hi is not None and v > hi):
        rng = f"{lo}..{hi}" if hi is not None else f">= {lo}"
        raise SpecError(node.loc, f"{what} must be an integer {rng}; got {got(node)}")
    return v


def sequence(node: Node, what: str) -> list[Node]:
    if not node.is_seq():
        raise SpecError(node.loc, f"expected a list of {what}; got {got(node)}")
    return cast(list[Node], node.value)

"""Indentation mistakes in YAML, told in words: which line, how far it is indented,
and how far the blocks above it are.

PyYAML reports them in its parser's terms ("expected <block end>, but found
'<block mapping start>'", "mapping values are not allowed here"); `explain`
turns the common ones into one sentence from the error's marks and the text.
"""

from __future__ import annotations

import re

import yaml

_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")
"""YAML's line breaks (YAML 1.1, which PyYAML reads), so line numbers agree with its marks."""


def _indent_and_key(line: str) -> tuple[int, int]:
    """A line's indentation and the column of its content after any "- " markers."""
    i = len(line) - len(line.lstrip(" "))
    j = i
    while line.startswith("- ", j) or line[j:].rstrip() == "-":
        j += 2
        while line.startswith(" ", j):
            j += 1
    return i, j


def _blocks_above(lines: list[str], line: int) -> list[tuple[int, int]]:
    """The (indentation, 1-based line) of each block open above `line`, innermost first."""
    out: list[tuple[int, int]] = []
    limit = None
    for k in range(line - 2, -1, -1):
        text = lines[k]
        if not text.strip() or text.lstrip().startswith("#"):
            continue
        ind, key = _indent_and_key(text)
        for col in (key, ind):
            if limit is None or col < limit:
                out.append((col, k + 1))
                limit = col
        if limit == 0:
            break
    return out


def _spaces(n: int) -> str:
    return f"{n} space" if n == 1 else f"{n} spaces"


def explain(exc: yaml.YAMLError, text: str) -> tuple[int, str] | None:
    """(line, sentence) for an indentation mistake behind `exc`, or None for other errors."""
    pm = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or ""
    cm = getattr(exc, "context_mark", None)
    if pm is None:
        return None
    lines = _BREAK.split(text)
    line = pm.line + 1
    if line > len(lines):
        return None
    here = lines[line - 1]
    ind, _ = _indent_and_key(here)
    above = _blocks_above(lines, line)
    if problem.startswith("expected <block end>, but found "):
        found = problem.removeprefix("expected <block end>, but found ")
        within = cm.line + 1 if cm is not None else None
        if found == "'-'":
            return line, (f"this line starts a list item (\"- \") among the keys of the "
                          f"mapping of line {within}; put the list under a key (\"key:\" with "
                          "the items indented below it) or remove the \"- \"")
        if found == "'?'":
            return line, (f"this line has a key where the list of line {within} expects an "
                          "item; start it with \"- \" for a new item, or indent it like the "
                          "keys of the item above it")
        if above and ind > above[0][0]:
            col, p = above[0]
            return line, (f"this line is indented {_spaces(ind)}, more than line {p} above it "
                          f"({col}), whose value is complete; indent it {_spaces(col)} for "
                          f"another key beside line {p}'s, or fewer to end that block")
        if not above:
            return None
        shown = [f"{c} (line {p})" for c, p in above]
        listed = shown[0] if len(shown) == 1 else f"{', '.join(shown[:-1])} or {shown[-1]}"
        return line, (f"this line is indented {_spaces(ind)}, which matches no block above "
                      f"it: those are indented {listed}; indent it like the block it belongs "
                      "to")
    if problem == "mapping values are not allowed here":
        start = _indent_and_key(here)[1]
        before = here[start:pm.column]
        if ": " in before or before.endswith(":"):
            return line, (f"this line has a second \": \" in one value; quote the value "
                          f"(\"{here[start:].split(': ', 1)[1].strip()}\") if it is text")
        if above and ind > above[0][0]:
            col, p = above[0]
            return line, (f"this line is indented {_spaces(ind)}, more than line {p} above it "
                          f"({col}), so YAML reads it as the rest of line {p}'s value; indent it "
                          f"{_spaces(col)} for another key beside line {p}'s, or end line {p} "
                          "with \":\" if it belongs under it")
        return None
    if problem == "could not find expected ':'" and cm is not None:
        at = cm.line + 1
        word = lines[at - 1].strip() if at <= len(lines) else ""
        return at, (f"\"{word}\" has no \":\", but the line below it is indented "
                    f"as if it belonged under it; write \"{word}:\" for a key")
    return None

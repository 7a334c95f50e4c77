"""Load YAML with `yaml.SafeLoader` and keep the line of every value.

`load_located` returns a `Node` tree: plain Python values plus, for each
mapping key and sequence item, its source line and dotted key path, so the
validators can say ``FILE:LINE: key.path: message``.

Plain values are read as YAML 1.1 (PyYAML) reads them, except that a value
YAML 1.1 and YAML 1.2 (what editors and yaml-language-server use) read
differently, and every number not written in decimal, is refused with a
located error naming both readings and what to write (`reading_problem`):
``horizon: 010`` is 8 to YAML 1.1 and 10 to YAML 1.2, ``0x0A``, ``1_000`` and
``1:20`` are numbers to YAML 1.1 only, ``5e0`` and ``0o7`` to YAML 1.2 only,
``yes`` and ``on`` are true to YAML 1.1 only. Decimal numbers (``10``,
``+5``, ``-2.5``, ``.5``, ``1.0e+3``) and ``.inf``/``.nan`` mean the same to
both and are read.

Composition uses libyaml (`yaml.CSafeLoader`) when PyYAML has it, 10 to 20
times faster than the pure-Python composer on large files; a document it
refuses is composed again in pure Python, so every message is PyYAML's own.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from incsym.errors import Location, SpecError


@dataclass
class Node:
    """One YAML value with its location; `value` holds children as Nodes."""

    value: Any
    loc: Location
    kind: str = "scalar"  # scalar | map | seq
    keys: dict[str, Location] = field(default_factory=dict)
    key_line: int = 0  # line of the mapping key that holds this value (0: none)
    plain_text: str | None = None  # an unquoted scalar as written (for "quote it" hints)

    # --- mapping helpers -------------------------------------------------
    def is_map(self) -> bool:
        return self.kind == "map"

    def is_seq(self) -> bool:
        return self.kind == "seq"

    def items(self) -> Iterator[tuple[str, Node]]:
        assert self.kind == "map"
        yield from self.value.items()

    def get(self, key: str) -> Node | None:
        assert self.kind == "map"
        node: Node | None = self.value.get(key)
        return node

    def child_loc(self, key: str) -> Location:
        """Location of `key` in this mapping (the mapping's own if absent)."""
        if key in self.keys:
            return self.keys[key]
        return Location(self.loc.file, self.loc.line, _join(self.loc.path, key))

    def head(self) -> Location:
        """Where this value starts for a reader: the line of its key, else its own."""
        return Location(self.loc.file, self.key_line or self.loc.line, self.loc.path)

    def plain(self) -> Any:
        """The value with Nodes stripped (for hashing and dumping)."""
        if self.kind == "map":
            return {k: v.plain() for k, v in self.value.items()}
        if self.kind == "seq":
            return [v.plain() for v in self.value]
        return self.value


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def read_input(path: Path, display: str | None = None) -> bytes:
    """The bytes of the input file `path`, refused past `limits.current().max_input_bytes`.

    A regular file only (`incsym.inputs.read_file`: a FIFO, a socket, a device
    or a folder is refused before reading), and at most that many bytes (plus
    one), read in chunks, so ``/dev/zero`` or a huge file is refused at once,
    before any parsing, and a large limit costs nothing.
    """
    from incsym import limits
    from incsym.inputs import InputProblem, read_file

    name = display if display is not None else str(path)
    cap = limits.current().max_input_bytes
    try:
        return read_file(path, cap)
    except InputProblem as exc:
        if exc.code == "large":
            raise SpecError(Location(name, 0, ""), f"larger than the input limit of "
                            f"{limits.show_size(cap)}; raise it with `incsym --max-input-size "
                            "SIZE ...` (or INCSYM_MAX_INPUT_SIZE) if the file is meant to be "
                            "this big") from None
        if exc.code == "folder":
            raise SpecError(Location(name, 0, ""), "is a folder; give a YAML file") from None
        err = SpecError(Location(name, 0, ""), exc.detail)
        if exc.code == "missing":
            err.missing = str(path)  # the command line adds a pointer to the shipped examples
        raise err from None


def decode_input(raw: bytes, name: str) -> str:
    """`raw` as UTF-8 text, or a located error naming the first bad byte."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SpecError(Location(name, line, ""), f"not UTF-8 text: byte "
                        f"0x{raw[exc.start]:02x} cannot be decoded; save the file as "
                        "UTF-8") from None


def load_located(path: Path, display: str | None = None) -> Node:
    """Parse `path` as YAML (safe loader only) into a located `Node` tree."""
    name = display if display is not None else str(path)
    return load_located_text(decode_input(read_input(path, display), name), name)


def load_located_text(text: str, name: str) -> Node:
    """Parse YAML `text` (named `name` in messages) into a `Node` tree."""
    try:
        root = _compose(text)
    except RecursionError:
        raise SpecError(Location(name, 0, ""), "not valid YAML: nested too deeply") from None
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        what = "a NUL byte" if exc.character in ("\0", 0) else (
            f"the character U+{ord(exc.character):04X}" if isinstance(exc.character, str)
            else "a special character")
        raise SpecError(Location(name, line, ""), f"not valid YAML: {what} at column {col}; "
                        "YAML text may not contain control characters") from None
    except yaml.YAMLError as exc:
        line, message = _yaml_problem(exc, text)
        raise SpecError(Location(name, line, ""), f"not valid YAML: {message}") from None
    if root is None:
        raise SpecError(Location(name, 1, ""), "the file is empty; expected a mapping")
    guard = _Guard()
    try:
        return _convert(root, name, "", guard)
    finally:
        guard.loader.dispose()


def _compose(text: str) -> yaml.Node | None:
    """The node graph of `text`, as PyYAML's pure-Python composer makes it.

    libyaml composes it when it can be trusted to agree: it differs on tabs,
    byte order marks and the line of an empty value (measured with a
    differential fuzzer, `tests/test_yaml_readings.py`), so a text with those,
    and one libyaml refuses, is composed in Python (which also raises PyYAML's
    own errors).
    """
    fast = getattr(yaml, "CSafeLoader", None)
    if fast is not None and not _UNSURE.search(text):
        try:
            node: yaml.Node | None = yaml.compose(text, Loader=fast)
        except yaml.YAMLError:
            node = None
        else:
            if node is not None and not _has_empty_plain(node):
                return node
    return yaml.compose(text, Loader=yaml.SafeLoader)


# what the Python reader refuses (control characters), tabs, byte order marks, a block
# scalar's indicator followed by "#" (which libyaml takes for a comment) and a "?" inside
# a word (which libyaml takes in flow collections)
_UNSURE = re.compile("[^\\x0A\\x0D\\x20-\\x7E\\x85\\xA0-\\uD7FF\\uE000-\\uFEFE\\uFF00-\\uFFFD"
                     "\\U00010000-\\U0010ffff]|[|>][-+0-9]*#|\\?[^ \\n\\r]")


def _has_empty_plain(root: yaml.Node) -> bool:
    """Whether the graph holds an empty plain scalar (libyaml puts it on the next line)."""
    stack = [root]
    seen: set[int] = set()
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        if isinstance(n, yaml.ScalarNode):
            if n.value == "" and not n.style:
                return True
        elif isinstance(n, yaml.SequenceNode):
            stack.extend(n.value)
        else:
            for k, v in n.value:
                stack += [k, v]
    return False


MAX_NODES = 200_000
MAX_DEPTH = 100


class _Guard:
    """Stops recursive aliases, alias bombs and absurd nesting."""

    def __init__(self) -> None:
        self.count = 0
        self.active: set[int] = set()
        # one constructor for the document's scalars (one per scalar cost 10x more: a
        # 200,000-value alias bomb took 7 s to refuse)
        self.loader = yaml.SafeLoader("")

    def enter(self, node: yaml.Node, loc: Location, depth: int) -> None:
        self.count += 1
        if id(node) in self.active:
            raise SpecError(loc, "a YAML alias refers to itself (recursive anchor)")
        if self.count > MAX_NODES:
            raise SpecError(loc, f"the document expands to more than {MAX_NODES} values "
                            "(an alias bomb?); write it out plainly")
        if depth > MAX_DEPTH:
            raise SpecError(loc, f"the document is nested more than {MAX_DEPTH} levels deep")


def _yaml_problem(exc: yaml.YAMLError, text: str) -> tuple[int, str]:
    """The 1-based line and a one-line description of a YAML parse error."""
    from incsym.model import yamlindent

    told = yamlindent.explain(exc, text)
    if told is not None:
        return told
    mark = getattr(exc, "problem_mark", None)
    line = mark.line + 1 if mark is not None else 0
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    context = getattr(exc, "context", None)
    cmark = getattr(exc, "context_mark", None)
    if context and problem.startswith("but "):
        message = f"{context}, {problem}"
    elif context:
        at = f" at line {cmark.line + 1}" if cmark is not None and cmark.line + 1 != line else ""
        message = f"{problem} ({context}{at})"
    else:
        message = problem
    if "'\\t'" in problem:
        message += "; indent with spaces, not tabs"
    return line, " ".join(message.split())


def _tag(tag: str) -> str:
    return tag.replace("tag:yaml.org,2002:", "!!")


def _convert(node: yaml.Node, name: str, path: str, guard: _Guard, depth: int = 0) -> Node:
    loc = Location(name, node.start_mark.line + 1, path)
    guard.enter(node, loc, depth)
    guard.active.add(id(node))
    try:
        return _convert_node(node, name, path, guard, depth, loc)
    finally:
        guard.active.discard(id(node))


def _convert_node(node: yaml.Node, name: str, path: str, guard: _Guard, depth: int,
                  loc: Location) -> Node:
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Node] = {}
        keys: dict[str, Location] = {}
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                kind = "list" if isinstance(knode, yaml.SequenceNode) else "mapping"
                raise SpecError(Location(name, knode.start_mark.line + 1, path),
                                f"a {kind} is used as a mapping key; keys must be plain strings")
            key = str(knode.value)
            kloc = Location(name, knode.start_mark.line + 1, _join(path, key))
            if key in out:
                raise SpecError(kloc, f'duplicate key "{key}" (first at line {keys[key].line}); '
                                "each key may appear once")
            keys[key] = kloc
            child = _convert(vnode, name, _join(path, key), guard, depth + 1)
            child.key_line = kloc.line
            out[key] = child
        return Node(out, loc, "map", keys)
    if isinstance(node, yaml.SequenceNode):
        items = [_convert(v, name, _join(path, i), guard, depth + 1)
                 for i, v in enumerate(node.value)]
        return Node(items, loc, "seq")
    assert isinstance(node, yaml.ScalarNode)
    try:
        value = guard.loader.construct_object(node, deep=True)
    except (yaml.YAMLError, ValueError, TypeError, OverflowError):
        if node.tag not in yaml.SafeLoader.yaml_constructors:
            raise SpecError(loc, f'unsupported tag "{_tag(node.tag)}"; write plain YAML values '
                            "without tags") from None
        raise SpecError(loc, f'"{node.value}" is not a valid {_tag(node.tag)} value') from None
    if not node.style and node.tag.startswith("tag:yaml.org,2002:"):
        problem = reading_problem(node.value, value)
        if problem is not None:
            raise SpecError(loc, problem)
    return Node(value, loc, "scalar", plain_text=None if node.style else node.value)


# --- YAML 1.1 against YAML 1.2 --------------------------------------------------------
_INT_12 = re.compile(r"[-+]?[0-9]+")
_OCT_12 = re.compile(r"0o[0-7]+")
_HEX_12 = re.compile(r"0x[0-9a-fA-F]+")
_FLOAT_12 = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
_DECIMAL_INT = re.compile(r"[-+]?(0|[1-9][0-9]*)")
_DECIMAL_FLOAT = re.compile(r"[-+]?(\.[0-9]+|(0|[1-9][0-9]*)\.[0-9]*)([eE][-+][0-9]+)?|"
                            r"[-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN)")


def decimal_number(text: str) -> int | float | None:
    """The number `text` writes in a spelling both YAML versions read alike (a decimal
    integer, or a decimal with a point: ``4``, ``-2``, ``0.5``, ``.5``, ``1.0e+3``), else None.

    For numbers given outside YAML (`incsym sweep --param`), so they take the same
    spellings as the files."""
    if _DECIMAL_INT.fullmatch(text):
        return int(text)
    if _DECIMAL_FLOAT.fullmatch(text) and "n" not in text.lower():  # not .inf or .nan
        return float(text)
    return None


def yaml12(text: str) -> object:
    """A plain scalar as YAML 1.2's core schema reads it (the YAML 1.2.2 spec, 10.3.2)."""
    if re.fullmatch(r"null|Null|NULL|~|", text):
        return None
    if re.fullmatch(r"true|True|TRUE|false|False|FALSE", text):
        return text.lower() == "true"
    if _INT_12.fullmatch(text):
        return int(text, 10)
    if _OCT_12.fullmatch(text):
        return int(text[2:], 8)
    if _HEX_12.fullmatch(text):
        return int(text[2:], 16)
    if _FLOAT_12.fullmatch(text):
        return float(text)
    if re.fullmatch(r"[-+]?\.(inf|Inf|INF)", text):
        return -math.inf if text.startswith("-") else math.inf
    if re.fullmatch(r"\.(nan|NaN|NAN)", text):
        return math.nan
    return text


def _same(a: object, b: object) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


def _reading(v: object) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, int | float):
        return f"the number {v!r}"
    if isinstance(v, str):
        return "text"
    return f"a {type(v).__name__}"  # a date or a time


def reading_problem(text: str, value: object) -> str | None:
    """Why the plain scalar `text` (which YAML 1.1 reads as `value`) is refused, or None.

    Refused: a value YAML 1.2 reads otherwise, and a number not in decimal.
    """
    v12 = yaml12(text)
    if _same(value, v12):
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or (_DECIMAL_FLOAT if isinstance(value, float) else _DECIMAL_INT
                          ).fullmatch(text):
            return None
        return (f'"{text}" is not a decimal number (YAML reads it as {value!r}); incsym reads '
                f"numbers only in decimal: write {value!r}")
    numbers = [v for v in (value, v12) if isinstance(v, int | float) and
               not isinstance(v, bool)]
    if isinstance(value, bool):
        advice = f"write {str(value).lower()}, or quote it for the text"
    elif numbers:
        shown = " or ".join(dict.fromkeys(repr(v) for v in numbers))
        advice = f"write {shown} in decimal, or quote it for the text"
    else:
        advice = f'quote it ("{text}") for the text'
    return (f'"{text}" is {_reading(value)} to YAML 1.1 and {_reading(v12)} to YAML 1.2 '
            f"(editors), so incsym does not guess: {advice}")


# --- overriding values (incsym sweep) -------------------------------------------
def lookup(root: Node, dotted: str) -> tuple[Node | None, str, list[str]]:
    """The node at the dotted key path `dotted`, or (None, the path found, the keys there).

    A mapping key may itself contain dots (a distance such as ``2.5``): at each
    mapping the longest run of the remaining parts that is a key is taken.
    List items are reached by their index (``trees.0.max_objects``).
    """
    parts = dotted.split(".")
    node = root
    found: list[str] = []
    i = 0
    while i < len(parts):
        if node.is_map():
            for j in range(len(parts), i, -1):
                key = ".".join(parts[i:j])
                child = node.get(key)
                if child is not None:
                    found.append(key)
                    node, i = child, j
                    break
            else:
                return None, ".".join(found), [k for k, _ in node.items()]
        elif node.is_seq():
            part = parts[i]
            if not (part.isascii() and part.isdigit()) or int(part) >= len(node.value):
                return None, ".".join(found), [str(k) for k in range(len(node.value))]
            found.append(part)
            node, i = node.value[int(part)], i + 1
        else:
            return None, ".".join(found), []
    return node, ".".join(found), []


def override(root: Node, overrides: dict[str, Any], addable: tuple[str, ...] = ()) -> None:
    """Set each dotted key of `overrides` in `root` (keys must exist, see `lookup`, except
    the top-level keys in `addable`, which are added when missing)."""
    for key, value in overrides.items():
        node, _, _ = lookup(root, key)
        if node is None and key in addable and root.is_map():
            loc = Location(root.loc.file, root.loc.line, key)
            root.value[key] = Node(value, loc)
            root.keys[key] = loc
            continue
        if node is None or node.kind != "scalar":
            raise KeyError(key)
        node.value = value
        node.plain_text = None


# The keys that tell the three kinds of incsym YAML file apart (a file of another
# kind than the command reads gets a message naming its kind, not "unknown key").
_KIND_KEYS = (("scenario", "ground_truth"), ("trace", "steps"), ("spec", "trees"),
              ("spec", "rules"))
_KIND_ADVICE = {
    "spec": ("a spec", "synthesize it with `incsym synth {file}`"),
    "scenario": ("a scenario", "run it with `incsym compare {file}`"),
    "trace": ("a perception trace", "play it on the spec it was written for, with "
              "`incsym play SPEC --trace {file}`"),
}


def refuse_other_kind(root: Node, expected: str) -> None:
    """Refuse `root` (a top-level mapping) if its keys say it is not an `expected` file.

    The message names the key that gives it away and the command that reads it,
    with the file's path as given (quoted for a shell where needed).
    """
    import shlex

    if not root.is_map():
        return
    for kind, key in _KIND_KEYS:
        if root.get(key) is not None:
            if kind == expected:
                return
            loc = root.child_loc(key)
            what, advice = _KIND_ADVICE[kind]
            other = {"spec": "a spec", "scenario": "a scenario",
                     "trace": "a perception trace"}[expected]
            raise SpecError(Location(loc.file, loc.line, ""),
                            f'this is {what} (it has "{key}"), not {other}: '
                            + advice.format(file=shlex.quote(loc.file)))

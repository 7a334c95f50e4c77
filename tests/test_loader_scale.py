"""The loader's checks are linear in the spec's size (issue 23, row 5).

The duplicate checks scanned the names before each name (``n in names[:i]``),
the tree walk the list of ancestors, and the gr1py name check every variable,
so 40,000 actions (a 0.3 MB file) took over 120 s before the state-bit budget
refused them. Speed is never timed here: the tests count the comparisons of
names (a `str` subclass that counts `==`), which a set or a mapping makes
(nearly) zero and a scan makes quadratic.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from incsym import limits
from incsym.errors import SpecError
from incsym.model import load_spec_text
from incsym.model import rules as rules_mod
from incsym.model import trees as trees_mod

HEAD = """name: big
trees:
  - name: sign
    root: sign_present
    children:
{children}
perception:
  horizon: 2
  resolution: {{2: 0, 1: 1}}
layout:
  straight: 2
actions:
  names: [{actions}]
  exclusive: exactly_one
  stationary: stop
rules:
  sys_safety:
    - name: r0
      formula: "move | stop"
"""


def spec_text(actions: list[str] | None = None, children: dict[str, list[str]] | None = None
              ) -> str:
    kids = children or {"sign_present": ["stop_sign"]}
    return HEAD.format(
        children="\n".join(f"      {p}: [{', '.join(cs)}]" for p, cs in kids.items()),
        actions=", ".join(["move", "stop", *(actions or [])]))


class Counted(str):
    """A name that counts how often it is compared with `==`."""

    compared = 0

    def __eq__(self, other: object) -> bool:
        Counted.compared += 1
        return str.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        return not self.__eq__(other)

    __hash__ = str.__hash__


@pytest.fixture
def counting(monkeypatch: pytest.MonkeyPatch) -> Callable[[], int]:
    """Names read by the actions and trees readers are `Counted`; returns the count."""
    for mod in (rules_mod, trees_mod):
        real = mod.name_of

        def counted(*args: Any, _real: Any = real) -> str:
            return Counted(_real(*args))

        monkeypatch.setattr(mod, "name_of", counted)
    Counted.compared = 0
    return lambda: Counted.compared


N = 3000  # a scan makes about N**2 / 2 = 4.5 million comparisons


def test_distinct_actions_are_checked_without_scanning(counting: Callable[[], int]) -> None:
    with limits.use(limits.Limits(max_state_bits=10 * N)):
        spec = load_spec_text(spec_text([f"a{i}" for i in range(N)]))
    assert len(spec.actions.names) == N + 2
    assert counting() < 10 * N, counting()


def test_actions_named_like_next_values_are_checked_without_scanning(
        counting: Callable[[], int]) -> None:
    """Each ``a_next`` name looked for ``a`` among all variables in a list."""
    with limits.use(limits.Limits(max_state_bits=10 * N)):
        load_spec_text(spec_text([f"a{i}_next" for i in range(N)]))
    assert counting() < 10 * N, counting()


def test_many_children_are_checked_without_scanning(counting: Callable[[], int]) -> None:
    load_spec_text(spec_text(children={"sign_present": [f"s{i}" for i in range(N)]}))
    assert counting() < 10 * N, counting()


def test_a_deep_tree_is_walked_without_scanning_or_recursion(
        counting: Callable[[], int]) -> None:
    """A chain of 3,000 symbols was a RecursionError (exit 3), and the walk scanned the
    ancestors of every symbol."""
    chain = {"sign_present": ["d0"], **{f"d{i}": [f"d{i + 1}"] for i in range(N - 1)}}
    spec = load_spec_text(spec_text(children=chain))
    assert spec.trees[0].nodes[-1] == f"d{N - 1}"
    assert counting() < 10 * N, counting()


def test_duplicates_are_still_found_with_their_first_place() -> None:
    with pytest.raises(SpecError, match=r'duplicate action "a7" \(first at actions.names\[9\]\)'):
        load_spec_text(spec_text([f"a{i}" for i in range(20)] + ["a7"]))
    with pytest.raises(SpecError, match='duplicate child "s3" under "sign_present"'):
        load_spec_text(spec_text(children={"sign_present": ["s1", "s2", "s3", "s4", "s3"]}))


@pytest.mark.parametrize(("children", "message"), [
    ({"sign_present": ["a"], "a": ["b"], "b": ["sign_present"]},
     "cycle in refinement tree: sign_present -> a -> b -> sign_present"),
    ({"sign_present": ["a", "b"], "a": ["c"], "b": ["c"]},
     'symbol "c" has two parents: "a" and "b"'),
    ({"sign_present": ["a"], "a": ["a"]}, "cycle in refinement tree: a -> a"),
])
def test_the_walk_still_finds_cycles_and_second_parents(children: dict[str, list[str]],
                                                        message: str) -> None:
    with pytest.raises(SpecError, match=message.replace("(", r"\(")):
        load_spec_text(spec_text(children=children))


def test_the_walk_keeps_the_pre_order() -> None:
    spec = load_spec_text(spec_text(children={"sign_present": ["a", "b"], "a": ["a1", "a2"],
                                              "b": ["b1"]}))
    assert spec.trees[0].nodes == ("sign_present", "a", "a1", "a2", "b", "b1")


def test_the_gr1c_lexer_tries_every_rule_that_can_start_at_a_character() -> None:
    """The lexer tries only the rules that can start with the character at hand (trying all
    14 at every character made a 4.6 MB SYSTRANS take 14 s to lex): every rule that
    matches a string must be listed under its first character."""
    from incsym.interchange import gr1c

    tails = ["", "[]<>", "]", ">", "=", "NVINIT:", "YS:", "rue", "alse", "a", "1", " ENV:",
             "\t[]", " \t[]<>"]
    for kind, rx in gr1c._RULES:
        for c in map(chr, range(256)):
            for tail in tails:
                m = rx.match(c + tail)
                if m and m.end() > 0:
                    assert (kind, rx) in gr1c._BY_FIRST.get(c, []), (kind, c, tail)
    for c, rules in gr1c._BY_FIRST.items():  # in gr1c_scan.l's order (ties go to the first)
        assert rules == [r for r in gr1c._RULES if r in rules], c

"""Enumerate a symbolic controller into an explicit Mealy machine (small ones only).

The machine is the controller as `incsym play` runs it: from each state, for
every admissible perception, the one reaction `Controller.step` picks. Its
initial states follow the spec's initial-condition rule
(`incsym.synth.initial.situations`): the answer to each initial perception,
or, under gr1c's ALL_INIT, every state of ENVINIT & SYSINIT; a spec
realizable without any initial state has an empty machine.
Enumeration is refused past a state limit: large controllers stay BDDs.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.errors import IncsymError
from incsym.synth import initial
from incsym.synth.controller import Controller, State
from incsym.synth.game import GOAL

Key = tuple[tuple[str, Any], ...]


class MealyTooLarge(IncsymError):
    """The explicit machine would exceed the requested number of states."""


@dataclass
class Mealy:
    states: list[State] = field(default_factory=list)
    initial: list[int] = field(default_factory=list)
    edges: list[tuple[int, int]] = field(default_factory=list)


def _key(state: State) -> Key:
    return tuple(sorted(state.items()))





def enumerate_mealy(ctrl: Controller, max_states: int = 500) -> Mealy:
    """Breadth-first enumeration of the closed loop of `ctrl` and the environment."""
    aut = ctrl.aut
    m = Mealy()
    index: dict[Key, int] = {}
    queue: deque[int] = deque()

    def add(state: State) -> int:
        k = _key(state)
        if k not in index:
            if len(m.states) >= max_states:
                raise MealyTooLarge(f"the explicit Mealy machine has more than {max_states} "
                                    "states; keep the controller symbolic (raise --max-states "
                                    "to enumerate anyway)")
            index[k] = len(m.states)
            m.states.append(state)
            queue.append(index[k])
        return index[k]

    sp = ctrl.game.space
    env_vars = list(ctrl.env_vars)
    starts, care = initial.situations(ctrl.gr1, aut)
    picks = list(sp.pick_iter(starts, care))  # typed: bool for Boolean variables, int else
    for sit in sorted(picks, key=_key):
        if care == env_vars:  # the controller answers the perception
            m.initial.append(add(ctrl.initial(sit)))
            continue
        # gr1c's ALL_INIT: the environment picks the whole state, the controller starts there
        goal = sp.pick(sp.let(sit, ctrl.init), [GOAL])
        if goal is None:
            raise IncsymError(f"the controller cannot start in {ctrl.show(sit)}, a state of "
                              "ENVINIT & SYSINIT (gr1c's ALL_INIT)")
        m.initial.append(add({**sit, GOAL: int(goal[GOAL])}))
    while queue:
        i = queue.popleft()
        state = m.states[i]
        vals = {k: v for k, v in state.items() if not k.startswith("_")}
        succ = sp.let(vals, aut.action["env"])
        primed = [f"{v}'" for v in env_vars]
        nexts = [{k[:-1]: v for k, v in p.items()} for p in sp.pick_iter(succ, primed)]
        for env in sorted(nexts, key=_key):
            j = add(ctrl.step(state, env))
            m.edges.append((i, j))
    return m


def mealy_dot(ctrl: Controller, m: Mealy) -> str:
    """DOT text: one node per state (perception and actions), edges for reactions."""
    lines = [f'digraph "{ctrl.gr1.name}_{ctrl.gr1.variant}_mealy" {{', "  rankdir=LR;",
             '  node [shape=box, fontsize=9]; "init" [shape=point];']
    for i, st in enumerate(m.states):
        label = ctrl.show(st).strip("{}").replace(", do=", "\\n")
        if ctrl.aut.vars.get("_goal", {}).get("dom", (0, 0))[1] > 0:
            label += f"\\ngoal {st.get('_goal', 0)}"
        lines.append(f'  s{i} [label="{label}"];')
    lines += [f'  "init" -> s{i};' for i in m.initial]
    lines += [f"  s{i} -> s{j};" for i, j in m.edges]
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_mealy(ctrl: Controller | None, engine: str, path: Path, max_states: int) -> Mealy:
    """Enumerate `ctrl` (at most `max_states` states) and write it to `path` as DOT.

    Refused (exit 2) without a controller (an engine that decides realizability
    only) or past the limit.
    """
    from incsym.atomic import atomic_write_text

    if ctrl is None:
        raise IncsymError(f"--mealy needs a controller; the {engine} engine decides "
                          "realizability only")
    try:
        machine = enumerate_mealy(ctrl, max_states)
    except MealyTooLarge as exc:
        raise IncsymError(str(exc)) from None
    atomic_write_text(path, mealy_dot(ctrl, machine))
    return machine

"""Perception traces: YAML lists of what each object slot shows, step by step.

A trace file::

    steps:
      - {}                          # nothing perceived
      - {sign: sign_present@c5}     # slot: node@cell, or none
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from incsym.columns import columns
from incsym.errors import AssumptionViolation, ControllerFault, TraceError
from incsym.model.yamlsrc import Node, load_located, refuse_other_kind
from incsym.synth.controller import Controller, State, step_header, step_row
from incsym.translate.gr1 import GR1Spec, Tagged


@dataclass(frozen=True)
class Step:
    """One row of a play: the perception and the reaction."""

    index: int
    state: State
    # a K-resilient controller's glitch: the breakable assumptions this
    # perception broke (docs/semantics.md, section 14), in words
    glitch: tuple[str, ...] = ()

    def actions(self, gr1: GR1Spec) -> list[str]:
        return _actions(gr1, self.state)


def _actions(gr1: GR1Spec, state: State) -> list[str]:
    """The actions that `state` turns on, in the spec's order."""
    return [a for a in gr1.actions if state.get(a)]


def load_trace(path: Path, gr1: GR1Spec) -> list[dict[str, int]]:
    """Parse a trace file into one environment assignment per step."""
    root = load_located(path)
    refuse_other_kind(root, "trace")
    if not root.is_map() or set(root.value) - {"steps", "description"}:
        raise TraceError(root.loc, 'a trace is a mapping with key "steps" (and optional '
                        '"description")')
    steps_node = root.get("steps")
    if steps_node is None or not steps_node.is_seq() or not steps_node.value:
        where = root.child_loc("steps") if steps_node is None else steps_node.loc
        raise TraceError(where,
                        "expected a non-empty list of perceptions")
    out = []
    for item in cast(list[Node], steps_node.value):
        out.append(_step(item, gr1))
    if any(t.dynamic is not None for t in gr1.slots.values()):
        _fill_dwell(gr1, out)  # never in a trace: computed from the knowledge
    return out


def _fill_dwell(gr1: GR1Spec, steps: list[dict[str, int]]) -> None:
    """Set every slot's dwell counter in `steps` (one environment assignment per step,
    in order), each step after the one before it (`fill_dwell`)."""
    before: dict[str, Any] | None = None
    for env in steps:
        fill_dwell(gr1, env, before)
        before = env


def fill_dwell(gr1: GR1Spec, env: dict[str, int], before: Mapping[str, Any] | None) -> None:
    """Set the dwell counter of every slot with one in the perception `env`, after the
    accepted state (or perception) `before` (None: the first step), as
    `incsym.translate.dynamic.next_dwell` computes it. Traces, `incsym serve` and the
    simulator never give the counter: it follows from the knowledge."""
    from incsym.translate.dynamic import next_dwell

    for slot, tree in gr1.slots.items():
        dw = tree.dwell_var(slot)
        if dw is None or dw not in gr1.variables:
            continue
        assert tree.dynamic is not None
        k, h = (int(before.get(slot, 0)), int(before.get(dw, 0))) if before else (0, 0)
        env[dw] = next_dwell(tree.dynamic, tree.index, k, h, env.get(slot, 0))


def _step(item: Node, gr1: GR1Spec) -> dict[str, int]:
    if item.kind == "scalar" and item.value is None:
        return read_perception(gr1, {})
    if not item.is_map():
        raise TraceError(item.loc, ("a step maps object slots to node@cell or none; got "
                                    if gr1.slots else "a step maps environment variables to "
                                    "values; got ") + repr(item.plain()))
    plain = {key: (val.value if val.kind == "scalar" else val.plain())
             for key, val in item.items()}
    try:
        return read_perception(gr1, plain)
    except PerceptionError as exc:
        raise TraceError(item.child_loc(exc.key), exc.message) from None


class PerceptionError(ValueError):
    """A perception that does not fit the spec: the key at fault and what is wrong."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(f"{key}: {message}")
        self.key = key
        self.message = message


def read_perception(gr1: GR1Spec, items: dict[str, Any]) -> dict[str, int]:
    """One perception in the spec's terms as an environment assignment.

    A YAML spec maps object slots to ``node@cell`` or ``none``; a gr1c or slugs
    spec maps environment variables (the file's names) to values. An omitted
    variable is false, an omitted integer its range's low end (``none`` for
    slots). Raises `PerceptionError` naming the key at fault (traces and
    `incsym serve` share this reader).
    """
    env = {v: (False if gr1.variables[v].kind == "bool" else gr1.variables[v].lo)
           for v in gr1.env_vars}
    if not gr1.slots:
        return _plain_step(items, gr1, env)
    slots = list(gr1.slots)
    for slot, text in items.items():
        if slot not in gr1.slots:
            raise PerceptionError(slot, f'unknown object slot "{slot}"; slots: '
                                  f'{", ".join(slots)}')
        if not isinstance(text, str):
            raise PerceptionError(slot, f'expected "node@cell" or "none"; got {text!r}')
        if text == "none":
            continue
        node, _, cell = text.partition("@")
        kinfo = gr1.variables[slot]
        cinfo = gr1.variables[f"{slot}_cell"]
        if node not in kinfo.values[1:]:
            raise PerceptionError(slot, f'unknown symbol "{node}" for slot "{slot}"; symbols: '
                                  f"{', '.join(kinfo.values[1:])}")
        if cell not in cinfo.values[1:]:
            raise PerceptionError(slot, f'unknown cell "{cell}" (write node@cell); cells in '
                                  f"the horizon: {', '.join(cinfo.values[1:])}")
        env[slot] = kinfo.values.index(node)
        env[f"{slot}_cell"] = cinfo.values.index(cell)
    return env


def _plain_step(items: dict[str, Any], gr1: GR1Spec, env: dict[str, int]) -> dict[str, int]:
    """A step of a spec without slots: environment variables (the file's names) to values."""
    by_label = {gr1.variables[v].shown: v for v in gr1.env_vars}
    for name, value in items.items():
        if name not in by_label:
            raise PerceptionError(name, f'unknown environment variable "{name}"; environment '
                                  f"variables: {', '.join(by_label) or '(none)'}")
        info = gr1.variables[by_label[name]]
        if info.kind == "bool":
            if not isinstance(value, bool) and value not in (0, 1):
                raise PerceptionError(name, f'"{name}" is Boolean: give true or false; got '
                                      f"{value!r}")
            env[info.name] = bool(value)
        else:
            if not isinstance(value, int) or isinstance(value, bool) or \
                    not info.lo <= value <= info.hi:
                raise PerceptionError(name, f'"{name}" takes an integer in {info.lo}..'
                                      f"{info.hi}; got {value!r}")
            env[info.name] = value
    return env


@dataclass(frozen=True)
class Violation:
    """Why a play stopped at step `step`, and the error `incsym play` raises for it.

    `kind` is ``assumption`` (the perception breaks an environment assumption:
    the trace's fault), ``no_answer`` (the controller has no answer to an
    admissible perception) or ``guarantee`` (its answer breaks a guarantee);
    the last two are the controller's fault. `broken` holds the conjuncts
    broken (none for ``no_answer``), `env` the step's perception and `answer`
    the controller's state after it (``guarantee`` only).
    """

    step: int
    kind: str
    error: AssumptionViolation | ControllerFault
    env: dict[str, int]
    broken: tuple[Tagged, ...] = ()
    answer: State | None = None

    @property
    def fault(self) -> str:
        return "trace" if self.kind == "assumption" else "controller"


def run_trace(ctrl: Controller, inputs: list[dict[str, int]]) -> list[Step]:
    """Step `ctrl` through `inputs`.

    Raises `AssumptionViolation` for a perception the assumptions forbid (the
    trace's fault) and `ControllerFault` for a controller that has no answer to
    an admissible perception or answers with actions that break a guarantee
    (the controller's fault); both name the step.
    """
    steps, failure = play_steps(ctrl, inputs)
    if failure is not None:
        raise failure.error
    return steps


def play_steps(ctrl: Controller, inputs: list[dict[str, int]]
               ) -> tuple[list[Step], Violation | None]:
    """Play `inputs` as far as they go: the steps before a failure, and the failure.

    The failure's `error` is what `run_trace` raises (its message names the
    step); the steps are those played before it, so a caller can show them.
    """
    steps: list[Step] = []
    prev: State | None = None
    for i, env in enumerate(inputs):
        try:
            state = ctrl.initial(env) if prev is None else ctrl.step(prev, env)
        except AssumptionViolation as exc:
            return steps, Violation(i, "assumption", AssumptionViolation(
                f"step {i}: {exc}", exc.broken), dict(env),
                tuple(cast(tuple[Tagged, ...], exc.broken)))
        except ControllerFault as exc:
            return steps, Violation(i, "no_answer", ControllerFault(f"step {i}: {exc}"),
                                    dict(env))
        broken = (ctrl.game.broken_conjuncts("sys_init", state) if prev is None else
                  ctrl.game.broken_conjuncts("sys_safety", prev, state))
        if broken:
            origins = [str(t.origin) for t in broken]
            return steps, Violation(i, "guarantee", ControllerFault(
                f"step {i}: {ctrl.who()} answers {ctrl.show(state)}, which breaks the "
                f"guarantee {'; '.join(origins[:3])}: the controller is at fault, not the "
                "trace (`incsym verify` checks a saved controller)"), dict(env),
                tuple(broken), state)
        glitch = (tuple(str(t.origin) for t in ctrl.glitch(prev, env))
                   if prev is not None and ctrl.resilience else ())
        steps.append(Step(i, state, glitch))
        prev = state
    return steps, None


def format_steps(gr1: GR1Spec, steps: list[Step]) -> str:
    """A fixed-width table: step, each slot's knowledge, the actions; then, for a
    K-resilient controller, each glitch step (marked ``!``) with what it broke."""
    rows = [step_header(gr1), *(step_row(gr1, f"{s.index}{'!' if s.glitch else ''}", s.state)
                                for s in steps)]
    lines = columns(rows)
    spent = 0
    for s in steps:
        if s.glitch:
            spent += 1
            more = f"; and {len(s.glitch) - 2} more" if len(s.glitch) > 2 else ""
            lines.append(f"glitch at step {s.index} ({spent} of {gr1.resilience}): the "
                         f"perception breaks {'; '.join(s.glitch[:2])}{more}")
    return "\n".join(lines) + "\n"


def steps_json(gr1: GR1Spec, steps: list[Step]) -> list[dict[str, Any]]:
    """One object per step: ``step``, then ``perception`` and ``actions`` (YAML
    specs) or ``env`` and ``sys`` (an imported spec, under the file's own names)."""
    return [{"step": s.index, **_row_json(gr1, s.state, s.state),
             **({"glitch": list(s.glitch)} if gr1.resilience else {})} for s in steps]


def _row_json(gr1: GR1Spec, env: dict[str, Any], answer: State | None) -> dict[str, Any]:
    """A step's perception and the controller's answer (null: none) as `steps_json` shows them."""
    if not gr1.slots:  # an imported spec: every variable under the file's own name
        return {"env": gr1.trace_step(env),
                "sys": None if answer is None else
                {gr1.variables[v].shown: (bool(answer[v]) if gr1.variables[v].kind == "bool"
                                          else int(answer[v]))
                 for v in gr1.sys_vars if not gr1.variables[v].aux}}
    return {"perception": gr1.trace_step(env),
            "actions": None if answer is None else _actions(gr1, answer)}


def violation_json(gr1: GR1Spec, v: Violation) -> dict[str, Any]:
    """The failure record of `incsym play --json` (``violation``).

    The step's number and perception as in `steps_json` (the answer null unless
    the answer itself is the fault), the kind and whose fault it is, every
    broken conjunct as `incsym spec --json` lists formulas, the ``Error:``
    line's text and the exit code.
    """
    return {"step": v.step, "kind": v.kind, "fault": v.fault,
            **_row_json(gr1, v.env, v.answer),
            "broken": [{"part": t.part, "formula": t.text, "origin": t.origin.to_json()}
                       for t in v.broken],
            "message": str(v.error), "exit_code": v.error.exit_code}


def play_json(gr1: GR1Spec, steps: list[Step], violation: Violation | None,
              **about: Any) -> dict[str, Any]:
    """`incsym play --json`: `about` (file, variant, ...), the steps played and the
    violation that stopped the play (null when every step was played)."""
    return {**about, "steps": steps_json(gr1, steps),
            "violation": None if violation is None else violation_json(gr1, violation)}

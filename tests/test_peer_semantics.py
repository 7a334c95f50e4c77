"""slugs' own fixpoint as the reference: random slugsin specs, same verdict, certified.

The reference below transcribes slugs' ``GR1Context::computeWinningPositions``
and ``checkRealizability`` (src/synthesisAlgorithm.cpp): a transition-based
fixpoint in which liveness formulas may mention next values. incsym instead
monitors such formulas with auxiliary variables and solves omega's state-based
game; the verdicts must agree, each realizable spec's controller must verify and
each unrealizable spec's counter-strategy must pass its check.
"""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from incsym.certify.counter import counter_strategy
from incsym.certify.store import reload
from incsym.interchange.foreign import ForeignSpec, build, internal_names, rename
from incsym.interchange.slugsin import parse_slugsin
from incsym.quiet import silenced
from incsym.synth.controller import synthesize
from incsym.translate.formula import to_bdd
from incsym.verify.check import verify
from incsym.verify.counter import check_counter

pytestmark = pytest.mark.slow

INPUTS, OUTPUTS = ["a", "b"], ["x", "y"]
# which variables each section may mention (slugs' rule): (names, primes allowed)
ATOMS = {
    "ENV_INIT": INPUTS,
    "SYS_INIT": INPUTS + OUTPUTS,
    "ENV_TRANS": INPUTS + OUTPUTS + [f"{v}'" for v in INPUTS],
    "SYS_TRANS": INPUTS + OUTPUTS + [f"{v}'" for v in INPUTS + OUTPUTS],
    "ENV_LIVENESS": INPUTS + OUTPUTS + [f"{v}'" for v in INPUTS + OUTPUTS],
    "SYS_LIVENESS": INPUTS + OUTPUTS + [f"{v}'" for v in INPUTS + OUTPUTS],
}


def _prefix(atoms: list[str]) -> st.SearchStrategy[str]:
    # a change of a variable ("^ v v'") makes the difference between a step and a state
    changes = [f"^ {v[:-1]} {v}" for v in atoms if v.endswith("'")]
    leaf = st.sampled_from([*atoms, *changes, "1", "0"])
    return st.recursive(
        leaf,
        lambda sub: st.one_of(st.builds(lambda a: f"! {a}", sub),
                              st.builds(lambda o, a, b: f"{o} {a} {b}",
                                        st.sampled_from(["&", "|", "^"]), sub, sub)),
        max_leaves=5)


@st.composite
def slugsin_specs(draw: Any) -> str:
    lines = ["[INPUT]", *INPUTS, "[OUTPUT]", *OUTPUTS]
    for section, most in (("ENV_INIT", 1), ("SYS_INIT", 1), ("ENV_TRANS", 2),
                          ("SYS_TRANS", 2), ("ENV_LIVENESS", 2), ("SYS_LIVENESS", 2)):
        lines.append(f"[{section}]")
        lines += draw(st.lists(_prefix(ATOMS[section]), max_size=most))
    return "\n".join(lines) + "\n"


def slugs_realizable(fs: ForeignSpec) -> bool:
    """slugs' transition-based GR(1) fixpoint and initial condition, on the raw formulas."""
    with silenced():
        from omega.symbolic.temporal import Automaton

        aut = Automaton()
    names = internal_names([v.name for v in fs.variables])
    aut.declare_variables(**{names[v.name]: "bool" for v in fs.variables})
    env = [names[v.name] for v in fs.variables if v.owner == "env"]
    sys = [names[v.name] for v in fs.variables if v.owner == "sys"]
    env_p, sys_p = [f"{v}'" for v in env], [f"{v}'" for v in sys]

    def bdds(part: str) -> list[Any]:
        return [to_bdd(rename(f.formula, names), aut) for f in fs.formulas if f.part == part]

    def conj(us: list[Any]) -> Any:
        out = aut.true
        for u in us:
            out &= u
        return out

    init_e, init_s = conj(bdds("env_init")), conj(bdds("sys_init"))
    safety_e, safety_s = conj(bdds("env_safety")), conj(bdds("sys_safety"))
    live_e = bdds("env_prog") or [aut.true]
    live_s = bdds("sys_prog") or [aut.true]

    def post(u: Any) -> Any:  # SwapVariables(varVectorPre, varVectorPost)
        return aut.replace(u, {v: f"{v}'" for v in env + sys})

    z = aut.true
    while True:
        goals = aut.true
        for g in live_s:
            live = g & post(z)
            y = aut.false
            while True:
                live |= post(y)
                good = y
                for a in live_e:
                    x = aut.true
                    while True:
                        found = (live | (post(x) & ~a)) & safety_s
                        x_new = aut.forall(env_p, aut.exist(sys_p, ~safety_e | found))
                        if x_new == x:
                            break
                        x = x_new
                    good |= x
                if good == y:
                    break
                y = good
            goals &= y
        if goals == z:
            break
        z = goals
    return bool(aut.forall(env, ~init_e | aut.exist(sys, z & init_s)) == aut.true)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(slugsin_specs())
def test_random_slugsin_specs_agree_with_slugs_fixpoint(text: str) -> None:
    fs = parse_slugsin(text, "random.slugsin")
    gr1 = build(fs)
    res = synthesize(gr1)
    assert res.solution.realizable == slugs_realizable(fs), text
    if res.controller is not None:
        assert verify(res.controller).ok, text
    else:
        b = reload(counter_strategy(gr1))
        rep = check_counter(b.game, b.init, b.move, b.update, list(b.memory), b.empty_init)
        assert rep.ok, (text, rep.failure)

"""K-resilient synthesis: the environment may break its safety assumptions K times.

docs/semantics.md, section 14. A controller synthesized with `--resilience K`
answers K injected glitches on a concrete trace keeping every guarantee, the
independent checker (its own glitch counter) accepts it for K and rejects it
for K + 1, the layered search (`incsym.synth.resilience.search`) agrees with
the game that carries the counter, and bad budgets are refused.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.assess import assess as run_synth
from incsym.cli import main
from incsym.errors import AssumptionViolation, IncsymError
from incsym.examples import root
from incsym.model import load_spec
from incsym.play.trace import load_trace
from incsym.synth.controller import Controller, synthesize
from incsym.synth.resilience import search
from incsym.translate.gr1 import GR1Spec, translate
from incsym.translate.resilience import GLITCH, breakable, essential, resilient
from incsym.verify.check import verify

SPECS = Path(str(root())) / "specs"

# traffic_light: a red light approached, misread as green at c1 (knowledge
# never changes colour: glitch 1), red again at the line (glitch 2); the car
# never stands still, so the light seen at the line again one step later is
# a third glitch (a passed object is gone)
GLITCHY = """steps:
  - {light: none}
  - {light: intersection@c4}
  - {light: traffic_light@c3}
  - {light: red_light@c2}
  - {light: green_light@c1}
  - {light: red_light@c0}
"""
THIRD = "steps:\n  - {light: red_light@c0}\n"


def _gr1(name: str) -> GR1Spec:
    return translate(load_spec(SPECS / f"{name}.yaml"))


def _run(ctrl: Controller, steps: list[dict[str, int]]) -> list[dict[str, object]]:
    """Step `ctrl` through `steps`; every step keeps every guarantee (sys_safety)."""
    states = [ctrl.initial(steps[0])]
    for env in steps[1:]:
        nxt = ctrl.step(states[-1], env)
        assert ctrl.game.broken_conjuncts("sys_safety", states[-1], nxt) == []
        states.append(nxt)
    return states


def _trace(tmp_path: Path, text: str, gr1: GR1Spec) -> list[dict[str, int]]:
    path = tmp_path / "trace.yaml"
    path.write_text(text)
    return load_trace(path, gr1)


def test_a_2_resilient_controller_answers_two_injected_glitches(tmp_path: Path) -> None:
    base = _gr1("traffic_light")
    steps = _trace(tmp_path, GLITCHY, base)
    plain = synthesize(base).controller
    assert plain is not None
    with pytest.raises(AssumptionViolation):  # the ordinary controller has no answer
        _run(plain, steps)
    res = synthesize(base, resilience=2)
    ctrl = res.controller
    assert res.solution.realizable and ctrl is not None and ctrl.resilience == 2
    states = _run(ctrl, steps)
    broke = [bool(ctrl.glitch(a, {v: b[v] for v in base.env_vars}))
             for a, b in itertools.pairwise(states)]
    assert broke == [False, False, False, True, True]
    assert [ctrl.glitches(s) for s in states] == [0, 0, 0, 0, 1, 2]
    third = _trace(tmp_path, THIRD, base)[0]
    with pytest.raises(AssumptionViolation, match=r"beyond the budget: .* at most 2, and 2 came"):
        ctrl.step(states[-1], third)
    # the colour at c4, where only "intersection" is resolvable, is no perception at all
    early = _trace(tmp_path, "steps:\n  - {light: red_light@c4}\n", base)[0]
    with pytest.raises(AssumptionViolation, match=r"resolution at c4 .*\(not a glitch"):
        ctrl.step(states[1], early)


def test_the_checker_accepts_k_and_rejects_one_more_glitch() -> None:
    ctrl = synthesize(_gr1("traffic_light"), resilience=2).controller
    assert ctrl is not None
    ok = verify(ctrl)
    assert ok.ok and ok.resilience == 2
    bad = verify(ctrl, 3)
    assert not bad.ok and bad.counterexample is not None
    assert len(bad.counterexample.glitch_steps) == 3
    # and the K = 0 controller fails once a single glitch is allowed
    plain = synthesize(_gr1("traffic_light")).controller
    assert plain is not None and verify(plain).ok and not verify(plain, 1).ok


@pytest.mark.parametrize("name", ["stop_sign", "yield_sign", "traffic_light", "work_zone"])
def test_the_layered_search_agrees_with_the_counter_game(name: str) -> None:
    gr1 = _gr1(name)
    found = search(gr1, 3)
    layers = {layer.left: layer.realizable for layer in found.layers}
    for k in range(4):
        want = layers.get(k, layers[max(layers)] if found.every else False)
        res = synthesize(gr1, resilience=k)
        assert res.solution.realizable == want, (name, k)
        if k and res.controller is not None:  # the counter's game, checked independently
            assert verify(res.controller).ok


def test_stop_sign_has_no_1_resilient_controller_and_the_report_says_so(tmp_path: Path) -> None:
    rep = run_synth(SPECS / "stop_sign.yaml", out_dir=tmp_path, resilience=1)
    assert not rep.realizable and rep.certified is True
    assert rep.resilience_search is not None and rep.resilience_search.largest == 0
    assert rep.certificate_saved is not None and rep.certificate_saved.exists()


def test_a_saved_resilient_controller_reloads_with_its_budget(tmp_path: Path) -> None:
    rep = run_synth(SPECS / "yield_sign.yaml", out_dir=tmp_path, resilience=1)
    assert rep.realizable and rep.verified is True and rep.saved is not None
    back = Controller.load(rep.saved, _gr1("yield_sign"))
    assert back.resilience == 1 and GLITCH in back.gr1.variables
    assert verify(back).ok and not verify(back, 2).ok


def test_the_spec_key_sets_the_budget(tmp_path: Path) -> None:
    text = (SPECS / "yield_sign.yaml").read_text() + "synthesis:\n  resilience: 2\n"
    path = tmp_path / "yield_k2.yaml"
    path.write_text(text)
    gr1 = translate(load_spec(path))
    assert gr1.resilience == 2 and gr1.digest() == resilient(_gr1("yield_sign"), 2).digest()
    r = CliRunner().invoke(main, ["synth", str(path), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "at most 2 glitches" in r.stdout
    r = CliRunner().invoke(main, ["verify", str(path), "--out", str(tmp_path / "o"),
                                  "--resilience", "3"])
    assert r.exit_code == 1 and "glitches        up to 3" in r.stdout


def test_a_glitch_keeps_ranges_and_single_perceptions() -> None:
    gr1 = _gr1("stop_sign")
    kept = [t for t in gr1.part("env_safety") if essential(t)]
    kinds = {(t.origin.kind, t.origin.detail.split(" ")[0]) for t in kept}
    assert ("perception", "resolution") in kinds and ("perception", "no") in kinds
    assert all(t.origin.kind not in ("tree", "layout", "movement") for t in kept)


@pytest.mark.parametrize("args,message", [
    (["--resilience", "-1"], "-1 is not in the range 0<=x<=255"),
    (["--resilience", "256"], "256 is not in the range 0<=x<=255"),
])
def test_bad_budgets_on_the_command_line(args: list[str], message: str, tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", str(SPECS / "yield_sign.yaml"), *args, "--out",
                                  str(tmp_path)])
    assert r.exit_code == 2 and message in r.stderr
    assert r.stderr.count("Error:") == 1


def test_a_budget_whose_counter_exceeds_the_state_bits_is_refused(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["--max-state-bits", "14", "synth",
                                  str(SPECS / "yield_sign.yaml"), "--resilience", "3",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert r.stderr.count("Error:") == 1 and "exceeds the state-bit budget of 14" in r.stderr
    assert not any(tmp_path.iterdir())
    with pytest.raises(IncsymError, match="moore: true"):
        from dataclasses import replace

        g = _gr1("yield_sign")
        synthesize(replace(g, settings=replace(g.settings, moore=True)), resilience=1)


# x is never true twice in a row (a glitch breaks that); the system must
# answer x twice in a row with y, and never raise y twice in a row: one
# glitch is answered, two in a row are not
SLUGSIN = """[INPUT]
x

[OUTPUT]
y

[ENV_INIT]
! x

[SYS_INIT]
! y

[ENV_TRANS]
| ! x ! x'

[SYS_TRANS]
| ! & x x' y'
| ! y ! y'
| ! y' & x x'

[SYS_LIVENESS]
! y
"""


def test_an_imported_slugs_file_takes_a_budget(tmp_path: Path) -> None:
    path = tmp_path / "twice.slugsin"
    path.write_text(SLUGSIN)
    one = run_synth(path, out_dir=tmp_path / "o", resilience=1)
    assert one.realizable and one.verified is True and one.saved is not None
    two = run_synth(path, out_dir=tmp_path / "o", resilience=2)
    assert not two.realizable and two.certified is True
    assert two.resilience_search is not None and two.resilience_search.largest == 1
    r = CliRunner().invoke(main, ["verify", str(path), "--out", str(tmp_path / "o"),
                                  "--resilience", "2"])
    assert r.exit_code == 1 and "!" in r.stdout  # the glitch it cannot answer, marked


PEER_VERDICTS = json.loads((Path(__file__).parent / "fixtures" / "resilience" /
                            "peer_verdicts.json").read_text())
# the peer specs whose verdict depends on K (fast); the rest run in the slow suite
K_DEPENDENT = ("slugs/examples/firefighting.slugsin",
               "slugs/examples/optimisticRecoveryTest.slugsin",
               "gr1c/tests/specs/trivial_partwin.spc")


@pytest.mark.parametrize("file", [
    f if f in K_DEPENDENT else pytest.param(f, marks=pytest.mark.slow)
    for f in PEER_VERDICTS["slugs"]])
def test_verdicts_match_slugs_k_resilience_checker_on_the_peer_specs(file: str) -> None:
    """incsym's largest-K search against verdicts measured with slugs' own tool.

    The expected verdicts were measured outside the repository (how: the
    file's "how"); the specs are read in place from ../shared/peer-specs.
    """
    from helpers import PEER_SPECS
    from incsym.interchange import load_gr1

    if not PEER_SPECS.is_dir():
        pytest.skip(f"the peer test specifications are not at {PEER_SPECS} (set "
                    "INCSYM_PEER_SPECS to their folder)")
    assert len(PEER_VERDICTS["slugs"]) == 21
    kmax = max(PEER_VERDICTS["k"])
    found = search(load_gr1(PEER_SPECS / file), kmax)
    layers = {layer.left: layer.realizable for layer in found.layers}
    got = [layers.get(k, layers[max(layers)] if found.every else False)
           for k in PEER_VERDICTS["k"]]
    assert got == PEER_VERDICTS["slugs"][file]


def test_play_marks_the_glitches_it_answers(tmp_path: Path) -> None:
    rep = run_synth(SPECS / "traffic_light.yaml", out_dir=tmp_path, resilience=2)
    assert rep.saved is not None
    trace = tmp_path / "trace.yaml"
    trace.write_text(GLITCHY + "  - {light: red_light@c0}\n")  # and a third glitch
    r = CliRunner().invoke(main, ["play", str(SPECS / "traffic_light.yaml"), "--trace",
                                  str(trace), "--controller", str(rep.saved)])
    assert r.exit_code == 1
    assert "\n4!" in r.stdout and "\n5!" in r.stdout and "\n3 " in r.stdout
    assert "glitch at step 4 (1 of 2): the perception breaks tree light: persistence: " \
        "red_light stays or refines" in r.stdout
    assert "glitch at step 5 (2 of 2)" in r.stdout
    assert "step 6:" in r.stderr and "a glitch beyond the budget" in r.stderr
    r = CliRunner().invoke(main, ["synth", str(SPECS / "stop_sign.yaml"), "--resilience", "1",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 1 and "\n  1!" in r.stdout  # the counter-play's phantom at the line
    assert "unrealizable (incremental) with 1 glitch: the largest realizable glitch budget " \
        "is K=0" in r.stderr


def test_the_certificate_checker_counts_the_glitches_itself() -> None:
    """stop_sign's 1-glitch certificate passes with the budget it was computed for and
    fails when the checker allows none: its winning move is the glitch."""
    from incsym.certify.counter import counter_strategy
    from incsym.certify.store import reload
    from incsym.verify.resilience import check_glitch_certificate

    gr1 = resilient(_gr1("stop_sign"), 1)
    back = reload(counter_strategy(gr1))
    ok = check_glitch_certificate(back.game.gr1, back.init, back.move, back.update, back.memory,
                                  back.empty_init)
    assert ok.ok
    none = check_glitch_certificate(back.game.gr1, back.init, back.move, back.update,
                                    back.memory, back.empty_init, k=0)
    # its one move from the start is the glitch, which a budget of 0 does not allow
    assert not none.ok and none.failure is not None and none.failure.check == "env_moves"


def _family(tmp_path: Path) -> Path:
    from incsym.bench.family import family_spec

    path = tmp_path / "p8.yaml"
    path.write_text(family_spec(8, 3, 2, 1))
    return path


def test_glitches_of_one_kind(tmp_path: Path) -> None:
    """P(8, 3, 2, 1) survives no glitch of every kind (a sign that appears at the target
    cannot be stopped for), but any number of persistence glitches (knowledge misread
    or dropped to an ancestor): the controller is saved with its kinds, and refuses an
    object that jumps along the road (a motion glitch) as no glitch it answers."""
    path = _family(tmp_path)
    every = run_synth(path, resilience=1)
    assert not every.realizable and every.resilience_search.largest == 0
    assert not run_synth(path, resilience=1, glitches=("appearance",)).realizable
    rep = run_synth(path, out_dir=tmp_path / "o", resilience=2, glitches=("persistence",))
    assert rep.realizable and rep.verified is True and rep.saved is not None
    assert not rep.vacuous
    back = Controller.load(rep.saved, translate(load_spec(path)))
    assert back.resilience == 2 and back.gr1.glitches == ("persistence",)
    assert verify(back).ok
    assert {t.origin.kind for t in breakable(back.gr1)} == {"tree"}
    gr1 = back.gr1
    steps = _trace(tmp_path, "steps:\n  - {obj: none}\n  - {obj: n@c8}\n  - {obj: n_1@c7}\n"
                   "  - {obj: n_0@c6}\n  - {obj: n@c5}\n", gr1)
    states = _run(back, steps)  # n_1 misread for n_0, then dropped to n: two glitches
    assert [back.glitches(s) for s in states] == [0, 0, 0, 1, 2]
    jump = _trace(tmp_path, "steps:\n  - {obj: n@c2}\n", gr1)[0]
    with pytest.raises(AssumptionViolation, match="not a glitch this controller answers"):
        back.step(states[1], jump)
    r = CliRunner().invoke(main, ["synth", str(path), "--glitches", "persistence", "--out",
                                  str(tmp_path / "x")])
    assert r.exit_code == 2 and "give --resilience K too" in r.stderr

"""The paper-faithful stop sign: five cells c5..c1, the sign in the last one (Sec. V-A)."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import ROOT
from incsym.model import load_spec
from incsym.play.trace import load_trace, run_trace
from incsym.synth.controller import synthesize
from incsym.translate import translate

PAPER = "specs/stop_sign_paper.yaml"
SIX = "specs/stop_sign.yaml"


def test_the_road_is_the_papers_five_cells_with_the_sign_last() -> None:
    sp = load_spec(PAPER)
    cells = sp.layout.cells_within(sp.perception.horizon)
    assert list(cells) == ["c5", "c4", "c3", "c2", "c1"]
    assert sp.layout.target == "c1" == cells[-1]
    assert [sp.layout.distance[c] for c in cells] == [4, 3, 2, 1, 0]
    tree = sp.trees[0]
    # presence in c5, colour in c4, shape in c3, the exact sign in c2 and c1 (o_5 .. o_1)
    assert [tree.levels[sp.perception.depth_at(sp.perception.resolution, sp.layout.distance[c])]
            for c in cells] == ["presence", "colour", "shape", "exact", "exact"]
    six = load_spec(SIX)
    assert len(six.layout.cells_within(six.perception.horizon)) == 6


def test_same_trees_actions_and_rules_as_the_six_cell_stop_sign() -> None:
    paper, six = load_spec(PAPER), load_spec(SIX)
    assert paper.trees[0].nodes == six.trees[0].nodes
    assert paper.actions.names == six.actions.names
    assert [(r.part, r.name, r.text.replace("@1..4", "@1..5")) for r in paper.rules] == \
        [(r.part, r.name, r.text) for r in six.rules]


def _actions(variant: str, trace: Path | str) -> list[str]:
    gr1 = translate(load_spec(PAPER), variant)  # type: ignore[arg-type]
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    steps = run_trace(ctrl, load_trace(Path(trace), gr1))
    return ["+".join(s.actions(gr1)) for s in steps]


def test_the_incremental_car_stops_at_the_sign_in_c1() -> None:
    assert _actions("incremental", ROOT / "specs/traces/stop_sign_paper_approach.yaml") == [
        "move", "attention", "slow_down", "prepare_to_stop", "prepare_to_stop", "stop", "move",
        "move"]


def test_the_baseline_sees_the_sign_one_cell_before_the_line(tmp_path: Path) -> None:
    trace = tmp_path / "baseline.yaml"
    trace.write_text("steps:\n  - {}\n  - {}\n  - {}\n  - {}\n  - {sign: stop_sign@c2}\n"
                     "  - {sign: stop_sign@c1}\n  - {sign: stop_sign@c1}\n  - {}\n")
    assert _actions("baseline", trace) == ["move"] * 4 + ["prepare_to_stop", "stop", "move",
                                                          "move"]
    from incsym.errors import AssumptionViolation

    early = tmp_path / "early.yaml"
    early.write_text("steps:\n  - {}\n  - {sign: stop_sign@c3}\n")
    with pytest.raises(AssumptionViolation, match="new objects appear only at the horizon"):
        _actions("baseline", early)

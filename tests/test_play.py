"""Controller behaviour on concrete traces (`incsym play`)."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.cli import main
from incsym.errors import AssumptionViolation
from incsym.model import load_spec
from incsym.play.trace import load_trace, run_trace
from incsym.synth.controller import synthesize
from incsym.translate import translate

STOP = Path("specs/stop_sign.yaml")


def actions_of(variant: str, trace: str) -> list[str]:
    gr1 = translate(load_spec(STOP), variant)  # type: ignore[arg-type]
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    steps = run_trace(ctrl, load_trace(Path(trace), gr1))
    return ["+".join(s.actions(gr1)) for s in steps]


def test_stop_sign_approach_is_cautious_then_stops_then_moves() -> None:
    acts = actions_of("incremental", "specs/traces/stop_sign_approach.yaml")
    assert acts == ["move", "move", "attention", "slow_down", "prepare_to_stop",
                    "prepare_to_stop", "prepare_to_stop", "stop", "move", "move"]


def test_baseline_reacts_only_when_the_exact_sign_is_seen() -> None:
    acts = actions_of("baseline", "specs/traces/stop_sign_baseline.yaml")
    assert acts == ["move"] * 5 + ["prepare_to_stop", "prepare_to_stop", "stop", "move",
                                   "move"]


def test_cli_play_prints_one_row_per_step() -> None:
    r = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace",
                                  "specs/traces/stop_sign_approach.yaml"])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["step", "sign", "actions"]
    assert lines[3].split() == ["2", "sign_present@c5", "attention"]
    assert lines[8].split() == ["7", "stop_sign@c0", "stop"]
    assert len(lines) == 11


@pytest.mark.parametrize(
    ("steps", "message"),
    [
        ("[{}, {sign: sign_red@c5}]", "new objects appear only at the horizon edge"),
        ("[{}, {sign: sign_present@c3}]", "new objects appear only at the horizon edge"),
        ("[{}, {sign: sign_present@c5}, {sign: sign_present@c4}]", "resolution at c4"),
    ],
)
def test_inadmissible_perceptions_are_rejected(tmp_path: Path, steps: str,
                                               message: str) -> None:
    trace = tmp_path / "t.yaml"
    trace.write_text(f"steps: {steps}\n")
    gr1 = translate(load_spec(STOP))
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    with pytest.raises(AssumptionViolation, match=message):
        run_trace(ctrl, load_trace(trace, gr1))
    r = CliRunner().invoke(main, ["play", str(STOP), "--trace", str(trace)])
    assert r.exit_code == 1
    assert r.stderr.startswith("Error: step ") and "perception {sign=" in r.stderr
    assert "violates the environment assumption" in r.stderr
    assert "Traceback" not in r.output


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("steps: [{light: none}]", 'unknown object slot "light"; slots: sign'),
        ("steps: [{sign: octagon@c5}]", 'unknown symbol "octagon" for slot "sign"'),
        ("steps: [{sign: stop_sign@c9}]", 'unknown cell "c9"'),
        ("steps: []", ":1: steps: expected a non-empty list"),
    ],
)
def test_malformed_traces_exit_2(tmp_path: Path, body: str, message: str) -> None:
    trace = tmp_path / "t.yaml"
    trace.write_text(body + "\n")
    r = CliRunner().invoke(main, ["play", str(STOP), "--trace", str(trace)])
    assert r.exit_code == 2
    assert r.stderr.startswith("Error: ") and message in r.stderr

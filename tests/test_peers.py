"""The peers' own test suites: every gr1c and slugs verdict, every refusal, certified.

The specs are read in place from ../shared/peer-specs (override with
INCSYM_PEER_SPECS); manifest.json gives, per entry, the peer's command line
and the verdict its own test scripts expect.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import PEER_SPECS, gr1c_init_of, peer_id, peer_manifest
from incsym.cli import main
from incsym.interchange import export, load_gr1
from incsym.interchange.errors import ExportError
from incsym.synth.controller import synthesize

MANIFEST = peer_manifest()
if not MANIFEST:
    pytest.skip(f"the peer test specifications are not at {PEER_SPECS} (set INCSYM_PEER_SPECS "
                "to the folder holding manifest.json)", allow_module_level=True)

pytestmark = pytest.mark.slow
VERDICTS = [e for e in MANIFEST if e["expected"] != "invalid"]
FLAWED = [e for e in MANIFEST if e["expected"] == "invalid"]

# gr1c rejects each flawed file (gr1c -s); incsym names the place and the fault
REFUSALS = {
    "duplicate_crossvars.spc": '2:8: variable "x" declared twice (first at line 1, column 6)',
    "duplicate_envvars.spc": '1:8: variable "x" declared twice (first at line 1, column 6)',
    "invalidvarnames.spc": '1:9: expected a number for the lower bound of a domain [0,n]; got "["',
    "trivial_dupeinit.spc": "5:1: duplicate ENVINIT section (the first, with a formula, is at "
                            "line 4)",
    "trivial_novars.spc": "1:1: no variables declared; declare them in ENV: and SYS:",
    "trivial_trans.spc": '5:10: ENVTRANS expects formulas written [] FORMULA, joined by & []; '
                         'got "y"',
    "trivial_trans2.spc": '6:1: ENVTRANS is not ended by ";": expected [] FORMULA or ";" before '
                          '"ENVGOAL:"',
    "trivial_trans3.spc": "5:13: ENVTRANS may not use the next value of the system variable "
                          '"y" (the environment moves first)',
    "trivialnb_lowerbound.spc": "1:9: domain [2,10] of y: the lower bound must be 0 (gr1c's "
                                "integer domains are [0,n])",
}


def test_the_manifest_has_the_whole_suite() -> None:
    assert Counter(e["expected"] for e in MANIFEST) == {"realizable": 19, "unrealizable": 5,
                                                       "invalid": 9}
    assert {Path(e["file"]).name for e in FLAWED} == set(REFUSALS)


@pytest.mark.parametrize("entry", VERDICTS, ids=peer_id)
def test_peer_verdict_controller_and_certificate(entry: dict[str, Any], tmp_path: Path) -> None:
    path = str(PEER_SPECS / entry["file"])
    opts = gr1c_init_of(entry)
    r = CliRunner().invoke(main, ["synth", path, *opts, "--out", str(tmp_path)])
    realizable = entry["expected"] == "realizable"
    assert r.exit_code == (0 if realizable else 1), r.output
    assert "Traceback" not in r.output
    lines = r.stdout.splitlines()
    assert f"realizable  {'yes' if realizable else 'no'}" in lines
    if realizable:
        assert "verified    yes (independent check of init, safety, dead ends, liveness)" \
            in lines
        again = CliRunner().invoke(main, ["verify", path, *opts, "--out", str(tmp_path)])
    else:
        assert any(line.startswith("certified   yes") for line in lines), r.stdout
        again = CliRunner().invoke(main, ["verify", path, *opts, "--counter", "--out",
                                          str(tmp_path)])
    assert again.exit_code == 0, again.output
    last = again.stdout.splitlines()[-1]
    assert last.startswith("verified" if realizable else "certified"), last
    assert all(line.endswith("ok") for line in again.stdout.splitlines()
               if line.split()[0] in ("init_answer", "init_guarantee", "safety", "no_dead_end",
                                      "liveness", "init", "env_safety", "env_moves", "memory",
                                      "env_goals", "sys_goals"))


@pytest.mark.parametrize("entry", FLAWED, ids=peer_id)
def test_flawed_file_is_refused_with_its_location(entry: dict[str, Any]) -> None:
    path = PEER_SPECS / entry["file"]
    for command in (["synth", str(path)], ["spec", str(path)]):
        r = CliRunner().invoke(main, command)
        assert r.exit_code == 2, r.output
        assert r.stdout == ""
        assert r.stderr == f"Error: {path}:{REFUSALS[path.name]}\n"


@pytest.mark.parametrize("entry", VERDICTS, ids=peer_id)
def test_round_trip_through_both_formats_keeps_the_verdict(entry: dict[str, Any],
                                                           tmp_path: Path) -> None:
    path = PEER_SPECS / entry["file"]
    init = "ALL_INIT" if gr1c_init_of(entry) else None
    gr1 = load_gr1(path, gr1c_init=init)
    verdict = synthesize(gr1).solution.realizable
    assert verdict == (entry["expected"] == "realizable")
    done = []
    for fmt, ext in (("slugsin", ".slugsin"), ("gr1c", ".spc")):
        try:
            text = export(gr1, fmt)
        except ExportError as exc:  # only gr1c's ALL_INIT has no slugs counterpart
            assert init == "ALL_INIT" and fmt == "slugsin", exc
            continue
        out = tmp_path / f"{path.stem}{ext}"
        out.write_text(text)
        back = load_gr1(out, gr1c_init=init if fmt == "gr1c" else None)
        assert synthesize(back).solution.realizable == verdict, fmt
        done.append(fmt)
    assert done == (["gr1c"] if init else ["slugsin", "gr1c"])

"""`incsym table` (most permissive actions) and `incsym analyze` (perception needed)."""

from __future__ import annotations

import json

from click.testing import CliRunner

from incsym.analyze.depth import analyze, drivers
from incsym.analyze.table import permissive_table
from incsym.cli import main
from incsym.model import load_spec
from incsym.synth.controller import synthesize
from incsym.translate import translate


def test_stop_sign_table_is_the_cautious_ladder() -> None:
    rows = permissive_table(translate(load_spec("specs/stop_sign.yaml")))
    table = {r.perception["sign"]: (r.always, r.sometimes) for r in rows}
    assert table["none"] == (("move",), ())
    assert table["sign_present@c5"] == (("attention",), ())
    assert table["sign_red@c4"] == (("slow_down",), ())
    assert table["sign_hexagonal@c3"] == (("prepare_to_stop",), ())
    # at the line: stop on arrival, move once stopped; which depends on the context
    assert table["stop_sign@c0"] == ((), ("move", "stop"))


def test_table_contains_every_choice_of_the_synthesized_strategy() -> None:
    gr1 = translate(load_spec("specs/yield_sign.yaml"))
    rows = {tuple(sorted(r.perception.items())): set(r.always) | set(r.sometimes)
            for r in permissive_table(gr1)}
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    from incsym.synth.controller import show_slot
    from incsym.synth.mealy import enumerate_mealy

    m = enumerate_mealy(ctrl, 5000)
    for st in m.states:
        key = tuple(sorted((s, show_slot(gr1, s, st)) for s in gr1.slots))
        acts = "+".join(a for a in gr1.sys_vars if st.get(a))
        assert acts in rows[key], (key, acts)


def test_analyze_finds_the_perception_the_stop_rules_need() -> None:
    sp = load_spec("specs/stop_sign.yaml")
    inc = analyze(sp, "incremental")
    assert inc[0].min_horizon == 1
    # the shape must be known one cell before the line (colour alone is too coarse)
    assert inc[0].coarsest == ((1.0, 2), (0.0, 3))
    tried = [t for t in inc[0].attempts if "resolution" in t.what and "{1: 1" in t.what]
    assert tried and not tried[0].realizable
    base = analyze(sp, "baseline")
    assert base[0].coarsest == ((1.0, 3), (0.0, 3)), "the baseline needs the exact sign"
    assert "sys_safety.no_abrupt_stop (line 52)" in drivers(inc)


def test_cli_table_and_analyze() -> None:
    r = CliRunner().invoke(main, ["table", "specs/stop_sign.yaml"])
    assert r.exit_code == 0
    assert r.stdout.splitlines()[0].split() == ["sign", "always", "allowed", "in", "some",
                                                "contexts"]
    r = CliRunner().invoke(main, ["table", "specs/stop_sign.yaml", "--json", "--baseline"])
    rows = json.loads(r.stdout)["rows"]
    assert {"perception": {"sign": "stop_sign@c2"}, "always": ["prepare_to_stop"],
            "sometimes": []} in rows
    r = CliRunner().invoke(main, ["analyze", "specs/stop_sign.yaml", "-v"])
    assert r.exit_code == 0
    assert "all rules: smallest horizon 1; coarsest resolution {1: shape, 0: exact}" in r.stdout
    assert "no  horizon 1, resolution {1: 1, 0: 3}" in r.stdout
    r = CliRunner().invoke(main, ["table", "specs/unrealizable/stop_sign_contradiction.yaml"])
    assert r.exit_code == 1 and "unrealizable" in r.stderr

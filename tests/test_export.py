"""`incsym export` and `incsym verify --code`: standalone code that is the controller.

The fast tier exports every shipped controller to Python (checked on every
reachable closed-loop pair) and compiles one C pair (strict flags), plus the
mutation test and the bad inputs; the slow tier compiles every shipped
controller, both variants, with the strict flags and under the sanitizers,
and a generated family member with more than 10^4 reachable pairs.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import PEER_SPECS, SPECS, gr1c_init_of, peer_id, peer_manifest
from incsym.assess import controller_of
from incsym.bench.family import family_name, family_spec
from incsym.cli import main
from incsym.errors import UnrealizableError
from incsym.export import MAX_STATE_BITS, ExportError, export_code, render
from incsym.export.cnames import Namer
from incsym.export.equivalence import CodeFileError, check_code
from incsym.export.tables import build_tables, check_size
from incsym.model import load_spec_text
from incsym.synth.controller import Controller
from incsym.translate import translate

STOP = "specs/stop_sign.yaml"
CC = shutil.which("cc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc) on PATH")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]


@cache
def controller(spec: str, variant: str = "incremental") -> Controller:
    from incsym.cli.common import load_any

    return controller_of(load_any(spec, variant == "baseline"), spec)


@cache
def family(h: int, depth: int, b: int, k: int) -> Controller:
    name = family_name(h, depth, b, k)
    gr1 = translate(load_spec_text(family_spec(h, depth, b, k), f"{name}.yaml"), "incremental")
    return controller_of(gr1, name)


def realizable(spec: Path, variant: str) -> bool:
    try:
        controller(str(spec.relative_to(Path.cwd())), variant)
    except UnrealizableError:
        return False
    return True


def invoke(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args))
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


def one_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), err
    assert "Traceback" not in err
    return lines[0]


# --- every shipped controller, Python (fast) -------------------------------------------
@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_every_shipped_controller_exports_to_python_equal_on_every_reachable_pair(
        spec: Path, tmp_path: Path) -> None:
    ctrl = controller(f"specs/{spec.name}")
    done = export_code(ctrl, "python", f"specs/{spec.name}", out_dir=tmp_path, monitor=500)
    rep = done.report
    assert rep is not None and rep.difference is None
    assert rep.exhaustive and rep.pairs >= rep.reachable_states >= 1
    text = done.files[0].read_text()
    imports = set(re.findall(r"^(?:import|from) (\w+)", text, re.M))
    assert imports <= {"json", "sys"}, imports  # the standard library only
    # -I -S: no site-packages, no user paths: the module runs on the standard library alone
    ident = json.loads(subprocess.run([sys.executable, "-I", "-S", str(done.files[0]),
                                       "--identity"], capture_output=True, text=True,
                                      check=True).stdout)
    assert ident["spec_sha256"] == ctrl.gr1.source_sha256
    assert ident["controller_sha256"] == done.tables.identity["controller_sha256"]
    assert re.fullmatch(r"[0-9a-f]{64}", ident["controller_sha256"])


def test_the_code_is_the_same_bytes_every_time(tmp_path: Path) -> None:
    from incsym.cli.common import load_any

    ctrl = controller(STOP)
    again = controller_of(load_any(STOP, False), STOP, cache=False)  # synthesized anew
    first = render(ctrl, "c")[1]
    assert render(again, "c")[1] == first
    assert render(again, "python")[1] == render(ctrl, "python")[1]


def test_the_python_module_steps_in_the_specs_terms(tmp_path: Path) -> None:
    ctrl = controller(STOP)
    done = export_code(ctrl, "python", STOP, out_dir=tmp_path, check=False)
    import importlib.util

    spec = importlib.util.spec_from_file_location("stop_mod", done.files[0])
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    state = mod.new_state()
    assert mod.step(state, mod.perception({"sign": "none"})) == mod.OK
    first = ctrl.initial({v: 0 for v in ctrl.env_vars})
    assert mod.answer(state)["actions"] == [a for a in ctrl.sys_vars if first[a]]
    assert mod.step(state, mod.perception({"sign": "sign_present@c5"})) == mod.OK
    assert mod.knowledge(state) == {"sign": "sign_present@c5"}
    # from c5 the object must come one cell closer: none breaks env_safety
    assert mod.step(state, mod.perception({"sign": "none"})) == mod.VIOLATION
    assert state.broken and all(mod.ASSUMPTIONS[i][0] == "env_safety" for i in state.broken)
    assert mod.knowledge(state) == {"sign": "sign_present@c5"}  # unchanged
    with pytest.raises(ValueError, match="unknown symbol"):
        mod.perception({"sign": "bogus@c1"})


# --- C (one compile in the fast tier) ----------------------------------------------------
@needs_cc
def test_c_export_compiles_strictly_and_equals_the_controller(tmp_path: Path) -> None:
    code, out, err = invoke("export", STOP, "--to", "c", "--out", str(tmp_path), "--json")
    assert code == 0, err
    rep = json.loads(out)
    assert rep["check"]["equal"] and rep["check"]["exhaustive"]
    assert sorted(Path(p).name for p in rep["written"]) == ["stop_sign.c", "stop_sign.h"]
    header = (tmp_path / "stop_sign.h").read_text()
    # typed enums named as in the YAML; the step function and the monitor
    assert "STOP_SIGN_SIGN_stop_sign = 4" in header and "STOP_SIGN_CELL_c5 = 1" in header
    assert "STOP_SIGN_ACTION_stop" in header
    assert "stop_sign_status stop_sign_step(" in header and "stop_sign_monitor(" in header
    source = (tmp_path / "stop_sign.c").read_text()
    assert "malloc" not in source and "#include <stdio.h>" not in source.split("#ifdef")[0]
    # a user's program: strict flags, no driver, printing the identity
    prog = tmp_path / "use.c"
    prog.write_text('#include <stdio.h>\n#include "stop_sign.h"\nint main(void) {\n'
                    "    stop_sign_state s; stop_sign_perception p = {0}; stop_sign_verdict v;\n"
                    "    stop_sign_init(&s);\n"
                    "    if (stop_sign_step(&s, &p, &v) != STOP_SIGN_OK) return 1;\n"
                    '    printf("%s %s %d\\n", stop_sign_spec_sha256(), '
                    "stop_sign_controller_sha256(), s.actions.move);\n"
                    "    return 0;\n}\n")
    exe = tmp_path / "use"
    subprocess.run([CC, *STRICT, f"-I{tmp_path}", str(prog), str(tmp_path / "stop_sign.c"),
                    "-o", str(exe)], check=True, capture_output=True)
    spec_sha, ctrl_sha, move = subprocess.run([str(exe)], capture_output=True, text=True,
                                              check=True).stdout.split()
    assert spec_sha == rep["identity"]["spec_sha256"]
    assert ctrl_sha == rep["identity"]["controller_sha256"]
    ctrl = controller(STOP)
    assert move == str(int(ctrl.initial({v: 0 for v in ctrl.env_vars})["move"]))


@needs_cc
def test_a_mutated_table_entry_fails_the_check_naming_the_pair(tmp_path: Path) -> None:
    code, _, err = invoke("export", STOP, "--to", "c", "--out", str(tmp_path))
    assert code == 0, err
    src = tmp_path / "stop_sign.c"
    text = src.read_text()
    m = re.search(r"(static const uint8_t stop_sign_answers_\[\d+\] = \{\n    )(\d+)", text)
    assert m, "the answers table"
    flipped = str(1 - int(m.group(2))) if m.group(2) in "01" else "0"
    mutated = tmp_path / "mut"
    mutated.mkdir()
    (mutated / "stop_sign.h").write_text((tmp_path / "stop_sign.h").read_text())
    (mutated / "stop_sign.c").write_text(text[:m.start(2)] + flipped + text[m.end(2):])
    code, out, err = invoke("verify", STOP, "--code", str(mutated / "stop_sign.c"))
    assert code == 1
    line = one_error(err)
    # the first answer is the first step's (move): the mutation turns move off
    assert m.group(2) == "1"
    assert line == (f"Error: {mutated / 'stop_sign.c'}: differs from the controller at the "
                    "first step, on perception {sign=none}: the controller answers do=move "
                    "(goal 0), the code answers do=- (goal 0)")
    # the unmutated code verifies
    code, out, err = invoke("verify", STOP, "--code", str(src))
    assert code == 0 and "verified" in out, err


def test_past_the_limit_the_closed_loop_is_sampled_from_the_seed(tmp_path: Path) -> None:
    from incsym.export.equivalence import Reference, closed_loop

    ctrl = controller("specs/traffic_light.yaml")
    ref = Reference(ctrl)
    full = closed_loop(ref, 10**6, 0)
    assert full[2] and len(full[0]) > 300
    a, b, c = (closed_loop(ref, 300, seed) for seed in (5, 5, 6))
    assert not a[2] and len(a[0]) == 300
    assert a[0] == b[0] and a[0] != c[0]  # reproducible from the seed
    assert set(a[0]) <= set(full[0])  # reachable pairs only
    done = export_code(ctrl, "python", "specs/traffic_light.yaml", out_dir=tmp_path,
                       limit=300, monitor=100)
    assert done.report is not None and not done.report.exhaustive
    assert done.report.pairs == 300 and done.report.difference is None


def test_a_mutated_python_table_fails_the_check(tmp_path: Path) -> None:
    code, _, err = invoke("export", STOP, "--to", "python", "--out", str(tmp_path))
    assert code == 0, err
    text = (tmp_path / "stop_sign.py").read_text()
    m = re.search(r"^_ANSWERS = \(\((\d)", text, re.M)
    assert m and m.group(1) == "1"
    bad = tmp_path / "bad" / "stop_sign.py"
    bad.parent.mkdir()
    bad.write_text(text[:m.start(1)] + "0" + text[m.end(1):])
    code, _, err = invoke("verify", STOP, "--code", str(bad))
    assert code == 1
    assert one_error(err) == (f"Error: {bad}: differs from the controller at the first step, on "
                              "perception {sign=none}: the controller answers do=move (goal 0), "
                              "the code answers do=- (goal 0)")


# --- bad input ---------------------------------------------------------------------------
def test_an_unknown_target_is_one_error_line(tmp_path: Path) -> None:
    code, out, err = invoke("export", STOP, "--to", "rust", "--out", str(tmp_path))
    assert code == 2 and out == ""
    assert 'unknown target "rust"' in one_error(err)
    assert not any(tmp_path.iterdir())
    with pytest.raises(ExportError, match="unknown target"):
        render(controller(STOP), "java")


def test_no_c_compiler_is_one_error_line_and_nothing_written(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    code, out, err = invoke("export", STOP, "--to", "c", "--out", str(tmp_path / "o"))
    assert code == 2 and out == ""
    assert one_error(err) == (f"Error: cannot run the C compiler '{tmp_path / 'no-such-cc'}': "
                              "No such file or directory")
    assert not (tmp_path / "o").exists()
    code, out, err = invoke("export", STOP, "--to", "c", "--out", str(tmp_path / "o"),
                            "--no-check")
    assert code == 0 and "checked    no (--no-check)" in out, err


def test_a_controller_of_another_spec_or_variant_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "ctl"
    assert invoke("synth", "specs/traffic_light.yaml", "--out", str(out))[0] == 0
    other = out / "traffic_light.incremental.controller.json"
    code, _, err = invoke("export", STOP, "--to", "python", "--controller", str(other),
                          "--out", str(tmp_path / "code"))
    assert code == 2 and "different spec or variant" in one_error(err)
    assert invoke("synth", STOP, "--out", str(out))[0] == 0
    mine = out / "stop_sign.incremental.controller.json"
    code, _, err = invoke("export", STOP, "--baseline", "--to", "python", "--controller",
                          str(mine), "--out", str(tmp_path / "code"))
    assert code == 2 and "different spec or variant" in one_error(err)
    assert not (tmp_path / "code").exists()


def test_a_damaged_controller_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "ctl"
    assert invoke("synth", STOP, "--out", str(out))[0] == 0
    bdd = out / "stop_sign.incremental.controller.bdd.json"
    raw = bdd.read_bytes()
    bdd.resolve().write_bytes(raw[:len(raw) // 2])  # the published file, cut short
    code, _, err = invoke("export", STOP, "--to", "c", "--out", str(out))
    assert code == 2 and "does not match its header" in one_error(err)


def test_code_of_another_spec_or_controller_is_refused(tmp_path: Path) -> None:
    code, _, err = invoke("export", "specs/traffic_light.yaml", "--to", "python", "--out",
                          str(tmp_path))
    assert code == 0, err
    code, _, err = invoke("verify", STOP, "--code", str(tmp_path / "traffic_light.py"))
    assert code == 2 and "exported from another spec or variant" in one_error(err)
    junk = tmp_path / "junk.py"
    junk.write_text("print('hello')\n")
    code, _, err = invoke("verify", STOP, "--code", str(junk))
    assert code == 2 and "not code exported by `incsym export`" in one_error(err)
    with pytest.raises(CodeFileError, match=r"expected a \.c, \.h or \.py"):
        check_code(controller(STOP), tmp_path / "x.txt", STOP)


def test_a_spec_too_large_for_static_tables_is_refused_before_synthesis(
        tmp_path: Path) -> None:
    # P(32, 1, 2, 8): 8 objects of 6 cell bits and 2 knowledge bits: 64 perception bits
    spec = tmp_path / "big.yaml"
    spec.write_text(family_spec(32, 1, 2, 8))
    code, out, err = invoke("export", str(spec), "--to", "c", "--out", str(tmp_path / "o"))
    assert code == 2 and out == ""
    line = one_error(err)
    assert f"more than the {MAX_STATE_BITS} an exported controller may have" in line
    assert not (tmp_path / "o").exists()
    gr1 = translate(load_spec_text(spec.read_text(), str(spec)), "incremental")
    with pytest.raises(ExportError, match="state bits"):
        check_size(gr1)


def test_export_o_file_names_the_pair_and_writes_nothing_else(tmp_path: Path) -> None:
    code, out, err = invoke("export", STOP, "--to", "python", "-o", str(tmp_path / "ctl.py"))
    assert code == 0, err
    assert (tmp_path / "ctl.py").is_file() and "equal to Controller.step" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ctl.py"]
    code, out, err = invoke("verify", STOP, "--code", str(tmp_path / "ctl.py"), "--json")
    assert code == 0 and json.loads(out)["results"][0]["equal"], err


# --- slow: every shipped controller in C, both variants, sanitizers; a family member -----
VARIANTS = [(s, v) for s in SPECS for v in ("incremental", "baseline")]


@pytest.mark.slow
@needs_cc
@pytest.mark.parametrize(("spec", "variant"), VARIANTS,
                         ids=[f"{s.stem}-{v}" for s, v in VARIANTS])
def test_every_shipped_controller_in_c_and_python_strict_and_sanitized(
        spec: Path, variant: str, tmp_path: Path) -> None:
    if not realizable(spec, variant):
        pytest.skip(f"{spec.name} is unrealizable in the {variant} variant")
    rel = f"specs/{spec.name}"
    ctrl = controller(rel, variant)
    for target in ("c", "python"):
        done = export_code(ctrl, target, rel, out_dir=tmp_path)
        assert done.report is not None and done.report.difference is None, done.report
        assert done.report.exhaustive
    rep = check_code(ctrl, tmp_path / f"{done.tables.name}"
                     f"{'' if variant == 'incremental' else '_baseline'}.c", rel,
                     sanitize=True)
    assert rep.difference is None and rep.exhaustive


@pytest.mark.slow
@needs_cc
def test_c_export_to_one_file_names_its_header_after_it(tmp_path: Path) -> None:
    code, out, err = invoke("export", STOP, "--to", "c", "-o", str(tmp_path / "ecu.c"))
    assert code == 0 and "equal to Controller.step" in out, err
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith(".")) == \
        ["ecu.c", "ecu.h"]
    assert '#include "ecu.h"' in (tmp_path / "ecu.c").read_text()
    exe = tmp_path / "driver"  # the source's own main prints where it came from
    subprocess.run([CC, *STRICT, "-DSTOP_SIGN_MAIN", str(tmp_path / "ecu.c"), "-o", str(exe)],
                   check=True, capture_output=True)
    ident = json.loads(subprocess.run([str(exe), "--identity"], capture_output=True,
                                      text=True, check=True).stdout)
    ctrl = controller(STOP)
    assert ident["target"] == "c" and ident["spec_sha256"] == ctrl.gr1.source_sha256
    assert ident["gr1_sha256"] == ctrl.gr1.digest()
    code, out, err = invoke("verify", STOP, "--code", str(tmp_path / "ecu.h"), "--sanitize")
    assert code == 0 and "verified" in out, err


@pytest.mark.slow
@needs_cc
@pytest.mark.skipif(shutil.which("g++") is None, reason="no C++ compiler (g++) on PATH")
def test_the_c_header_serves_a_cpp_program(tmp_path: Path) -> None:
    code, _, err = invoke("export", STOP, "--to", "c", "--out", str(tmp_path))
    assert code == 0, err
    (tmp_path / "use.cpp").write_text(
        '#include "stop_sign.h"\nint main() {\n    stop_sign_state s;\n'
        "    stop_sign_perception p = {STOP_SIGN_SIGN_none, STOP_SIGN_CELL_none};\n"
        "    stop_sign_init(&s);\n"
        "    return stop_sign_step(&s, &p, nullptr) == STOP_SIGN_OK && s.actions.move ? 0 : 1;"
        "\n}\n")
    subprocess.run([CC, *STRICT, "-c", str(tmp_path / "stop_sign.c"), "-o",
                    str(tmp_path / "ctl.o")], check=True, capture_output=True)
    subprocess.run(["g++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic",
                    f"-I{tmp_path}", str(tmp_path / "use.cpp"), str(tmp_path / "ctl.o"),
                    "-o", str(tmp_path / "use")], check=True, capture_output=True)
    assert subprocess.run([str(tmp_path / "use")], check=False).returncode == 0


@pytest.mark.slow
@needs_cc
def test_a_family_member_with_over_ten_thousand_reachable_pairs(tmp_path: Path) -> None:
    ctrl = family(8, 2, 2, 2)
    name = family_name(8, 2, 2, 2)
    for target in ("c", "python"):
        done = export_code(ctrl, target, name, out_dir=tmp_path)
        rep = done.report
        assert rep is not None and rep.difference is None
        assert rep.exhaustive and rep.pairs >= 10_000, rep.pairs
    rep = check_code(ctrl, tmp_path / f"{name}.c", name, sanitize=True, monitor=2000)
    assert rep.difference is None and rep.pairs >= 10_000


def test_tables_bound_a_step(tmp_path: Path) -> None:
    t = build_tables(controller(STOP), "c")
    # a walk reads each digit at most once: never more nodes than digits
    digits = sum(-(-v.width // 6) for v in [*t.env, *t.mem]) + sum(-(-v.width // 6)
                                                                  for v in t.env)
    assert 1 <= t.strategy.depth(t.step_root) <= digits
    assert t.state_bits() <= MAX_STATE_BITS


def test_c_names_are_mangled_into_unreserved_identifiers() -> None:
    n = Namer()
    got = {w: n(w) for w in ("int", "register", "size_t", "out_t", "EXIT", "isx", "SIGA",
                             "[SYS_LIVENESS#1]", "x@0.0.3", "9lives", "Ebit", "is_on")}
    assert got == {"int": "int_", "register": "register_", "size_t": "size_t_",
                   "out_t": "out_t_", "EXIT": "v_EXIT", "isx": "v_isx", "SIGA": "v_SIGA",
                   "[SYS_LIVENESS#1]": "SYS_LIVENESS_1", "x@0.0.3": "x_0_0_3",
                   "9lives": "v_9lives", "Ebit": "Ebit", "is_on": "is_on"}
    assert n("x") == "x" and n("x") == "x_"  # unique
    why = {want: reason for want, _, reason in n.mangled}
    assert why["int"] == "a C keyword" and why["x@0.0.3"] == "not a C identifier"
    assert why["EXIT"] == "reserved by the C standard library"


@needs_cc
def test_a_tree_named_cell_gets_its_own_enumeration(tmp_path: Path) -> None:
    spec = tmp_path / "cells.yaml"
    spec.write_text(Path(STOP).read_text().replace("  - name: sign\n", "  - name: cell\n"))
    code, _, err = invoke("export", str(spec), "--to", "c", "--out", str(tmp_path / "o"))
    assert code == 0, err
    header = (tmp_path / "o" / "stop_sign.h").read_text()
    assert "STOP_SIGN_CELL_c5 = 1" in header and "} stop_sign_cell;" in header
    # the tree's enumeration is another type; its "none" is renamed, as listed
    assert "STOP_SIGN_CELL_sign_present = 1" in header and "STOP_SIGN_CELL_none_ = 0" in header
    assert "stop_sign_cell_ cell;" in header and "stop_sign_cell cell_cell;" in header


def test_a_spec_without_perception_exports(tmp_path: Path) -> None:
    spec = tmp_path / "lonely.spc"  # no environment variable: the perception is empty
    spec.write_text("ENV: ;\nSYS: x;\nSYSINIT: x;\nSYSTRANS: [](x' <-> !x);\n"
                    "SYSGOAL: []<>x;\n")
    code, out, err = invoke("export", str(spec), "--to", "python", "--out", str(tmp_path))
    assert code == 0 and "equal to Controller.step" in out, err


REALIZABLE_PEERS = [e for e in peer_manifest() if e["expected"] == "realizable"]


@pytest.mark.slow
@needs_cc
@pytest.mark.skipif(not REALIZABLE_PEERS, reason="the peers' suite is not on this machine")
@pytest.mark.parametrize("entry", REALIZABLE_PEERS, ids=peer_id)
def test_every_realizable_peer_spec_exports_to_c_and_python(entry: dict[str, str],
                                                            tmp_path: Path) -> None:
    # imported names ([SYS_LIVENESS#1], x@0.0.3), no perception, no assumptions
    path = str(PEER_SPECS / entry["file"])
    for target in ("c", "python"):
        code, out, err = invoke("export", path, *gr1c_init_of(entry), "--to", target,
                                "--out", str(tmp_path / target), "--json")
        assert code == 0, err
        assert json.loads(out)["check"]["equal"]

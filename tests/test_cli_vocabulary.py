"""One option vocabulary: grouped help, examples that work, old spellings.

The option table and the table of renamed options are part of docs/cli.md,
generated from the click commands (tests/test_cli_reference.py).
"""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

import click
import pytest
from click.testing import CliRunner
from doccheck import DURATION

from helpers import ROOT
from incsym.cli import ALIASES, SECTIONS, main

STOP = "specs/stop_sign.yaml"
CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"
TRACE = "specs/traces/stop_sign_approach.yaml"


def commands() -> dict[str, click.Command]:
    """Every command by its name as typed (``bench generate`` for a subcommand)."""
    out: dict[str, click.Command] = {}
    for name, cmd in main.commands.items():
        out[name] = cmd
        if isinstance(cmd, click.Group):
            out.update({f"{name} {n}": c for n, c in cmd.commands.items()})
    return out


def help_of(name: str) -> str:
    r = CliRunner().invoke(main, [*name.split(), "--help"], terminal_width=100)
    assert r.exit_code == 0, r.output
    return r.output


# --- incsym --help ----------------------------------------------------------------------
def test_help_lists_commands_in_sections_in_the_order_of_work() -> None:
    text = help_of("")
    heads = re.findall(r"^(\w+) commands:$", text, re.M)
    assert heads == ["Write", "Check", "Synthesize", "Run", "Deploy", "Compare", "Explain",
                     "Batch"]
    listed = re.findall(r"^  (\w+) {2,}", text.split("Write commands:")[1].split("Exit codes")[0],
                        re.M)
    assert sorted(listed) == sorted(main.commands) and len(listed) == len(set(listed))
    order = [n for _, names in SECTIONS for n in names if n in main.commands]
    assert listed == order
    assert listed.index("synth") < listed.index("play") < listed.index("compare") < \
        listed.index("explain") < listed.index("batch")


# --- Examples: sections that parse, and the cheap ones run ------------------------------
def examples_of(text: str) -> list[str]:
    """The command lines of a help text's ``Examples:`` section (comments dropped)."""
    block = text.split("Examples:\n", 1)[1]
    lines = []
    for line in block.splitlines():
        if not line.startswith("  ") or not line.strip():
            break
        lines.append(shlex.join(shlex.split(line, comments=True)))
    return lines


def _argv(line: str) -> list[str] | None:
    """The incsym arguments of an example (after `cd DIR &&` or VAR=value), or None."""
    argv = shlex.split(line)
    if "&&" in argv:
        argv = argv[argv.index("&&") + 1:]
    while argv and re.fullmatch(r"[A-Z_]+=\S*", argv[0]):
        argv = argv[1:]
    return argv[1:] if argv and argv[0] == "incsym" else None


def _parses(args: list[str]) -> None:
    """Parse `args` as click would, without running any command."""
    ctx = main.make_context("incsym", list(args))
    group: click.Group = main
    rest = [*getattr(ctx, "_protected_args", []), *ctx.args]
    while True:
        _name, cmd, rest = group.resolve_command(ctx, rest)
        assert cmd is not None
        ctx = cmd.make_context(_name or "", list(rest), parent=ctx)
        rest = [*getattr(ctx, "_protected_args", []), *ctx.args]
        if not isinstance(cmd, click.Group) or not rest:
            return
        group = cmd


@pytest.fixture
def shipped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    for d in ("specs", "scenarios", "schemas"):
        shutil.copytree(ROOT / "incsym" / "examples" / d, tmp_path / d)
    (tmp_path / "more-specs").mkdir()
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_every_help_has_examples_and_each_parses(shipped: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    total = 0
    for name in ["", *commands()]:
        lines = examples_of(help_of(name))
        assert lines, f"incsym {name} --help has no Examples"
        own = 0
        for line in lines:
            args = _argv(line)
            if args is None:
                assert line.startswith("make "), line  # the one non-incsym example: make bench
                continue
            _parses(args)  # a follow-up of another command (cd DIR && incsym synth) too
            own += args[:len(name.split())] == name.split()
            total += 1
        assert own, f"incsym {name} --help shows no example of itself"
    assert total >= 40
    assert "Note:" not in capsys.readouterr().err  # no example uses an old spelling


# not run here: long runs, and `drive` (SUMO episodes; tests/test_drive.py runs the command)
CHEAP = re.compile(r"--timeout|--cross-check|--trials 1000|^drive|"
                   r"traffic_signs.yaml --json|"
                   r"traffic_signs.yaml --max-states|^compare|^batch|^bench|^examples$|--socket")


def test_the_cheap_examples_run(shipped: Path) -> None:
    """Examples over shipped files only, in the order of work, exit 0 (or 1 where expected)."""
    assert CliRunner().invoke(main, ["synth", CONTRA]).exit_code == 1  # for verify --counter
    ran = []
    for name in [n for _, names in SECTIONS for n in names if n in main.commands]:
        for line in examples_of(help_of(name)):
            args = _argv(line)
            if args is None or CHEAP.search(shlex.join(args)):
                continue
            paths = [a for a in args if "/" in a or re.search(r"\.[a-z]+$", a)]
            outputs = {args[i + 1] for i, a in enumerate(args[:-1])
                       if a in ("-o", "--output", "--out", "--mealy")}
            if any(not Path(p).exists() for p in paths if p not in outputs):
                continue  # names a file that is not shipped (a gr1c file, your own spec)
            r = CliRunner().invoke(main, args)
            unrealizable = "unrealizable/" in line
            assert r.exit_code == (1 if unrealizable and name not in ("verify", "spec")
                                   else 0), (line, r.output)
            assert "Note:" not in r.stderr, line
            ran.append(line)
    assert len(ran) >= 18, ran


# --- old spellings: hidden, working, one note ------------------------------------------
CASES = {  # command -> (arguments before the option, the option's value)
    "synth": ([STOP, "--out", "o"], "yaml"),
    "verify": ([STOP, "--out", "o"], "yaml"),
    "explain": ([CONTRA, "--out", "o"], "yaml"),
    "table": ([STOP], None),
    "spec": ([STOP], "json"),
}


def _timeless(text: str) -> str:
    return DURATION.sub("Ts", text)


@pytest.mark.parametrize(("command", "old", "new"),
                         [(c, o, n) for c, m in ALIASES.items() for o, n in m.items()])
def test_an_old_spelling_is_hidden_and_works_with_a_note(shipped: Path, command: str, old: str,
                                                         new: str) -> None:
    assert CliRunner().invoke(main, ["synth", STOP, "--out", "o"]).exit_code == 0
    assert not re.search(rf"{re.escape(old)}\b", help_of(command).split("Examples:")[0])
    assert re.search(rf"{re.escape(new)}\b", help_of(command))
    # values that change the outcome, so an alias that dropped its value would show:
    # a YAML file read as gr1c is refused, 2 states is under table's 7 rows
    values = {"--format": "gr1c" if command != "spec" else "json", "--inputs": TRACE,
              "--limit": "2", "--trace": "t.json"}
    base = {"synth": [STOP, "--out", "o"], "verify": [STOP, "--out", "o"],
            "explain": [CONTRA, "--out", "o"], "table": [STOP], "spec": [STOP],
            "play": [STOP, "--trace", TRACE] if old != "--inputs" else [STOP],
            "simulate": ["scenarios/yield_sign.yaml", "--trials", "3"]}[command]
    then = CliRunner().invoke(main, [command, *base, old, values[old]])
    now = CliRunner().invoke(main, [command, *base, new, values[old]])
    assert then.exit_code == now.exit_code, (then.output, now.output)
    default = CliRunner().invoke(main, [command, *base])
    assert (now.exit_code, _timeless(now.stdout)) != (default.exit_code,
                                                      _timeless(default.stdout)), old
    assert _timeless(then.stdout) == _timeless(now.stdout)
    assert then.stderr == (f"Note: `incsym {command} {old}` is now `{new}`; the old spelling "
                           f"works until the next release\n{now.stderr}")
    eq = CliRunner().invoke(main, [command, *base, f"{old}={values[old]}"])
    assert _timeless(eq.stdout) == _timeless(now.stdout)


def test_simulate_still_takes_spec_and_scenario(shipped: Path) -> None:
    old = CliRunner().invoke(main, ["simulate", "specs/yield_sign.yaml", "--scenario",
                                    "scenarios/yield_sign.yaml", "--trials", "3"])
    new = CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml", "--trials", "3"])
    assert (old.exit_code, old.stdout) == (new.exit_code, new.stdout) == (0, new.stdout)
    assert old.stderr.startswith("Note: `incsym simulate SPEC --scenario SC` is now")
    assert "--scenario" not in help_of("simulate")


# --- an old spelling beside its new one is refused ------------------------------------
# (command, arguments, old spelling, its value, new spelling, its value, the Error line)
CLASHES = [
    ("synth", [STOP, "--out", "o"], "--format", "yaml", "--from", "gr1c",
     "Error: `incsym synth` got both `--format` and `--from`, the old and the new spelling of "
     "one option; give only `--from`"),
    ("verify", [STOP, "--out", "o"], "--format", "yaml", "--from", "yaml",
     "Error: `incsym verify` got both `--format` and `--from`, the old and the new spelling of "
     "one option; give only `--from`"),
    ("play", [STOP, "--trace", TRACE], "--format", "yaml", "--from", "yaml",
     "Error: `incsym play` got both `--format` and `--from`, the old and the new spelling of "
     "one option; give only `--from`"),
    ("play", [STOP], "--inputs", TRACE, "--trace", "specs/traces/stop_sign_baseline.yaml",
     "Error: `incsym play` got both `--inputs` and `--trace`, the old and the new spelling of "
     "one option; give only `--trace`"),
    ("explain", [CONTRA, "--out", "o"], "--format", "yaml", "--from", "yaml",
     "Error: `incsym explain` got both `--format` and `--from`, the old and the new spelling "
     "of one option; give only `--from`"),
    ("table", [STOP], "--format", "yaml", "--from", "yaml",
     "Error: `incsym table` got both `--format` and `--from`, the old and the new spelling of "
     "one option; give only `--from`"),
    ("table", [STOP], "--limit", "2", "--max-states", "2000",
     "Error: `incsym table` got both `--limit` and `--max-states`, the old and the new "
     "spelling of one option; give only `--max-states`"),
    ("spec", [STOP], "--format", "json", "--to", "text",
     "Error: `incsym spec` got both `--format` and `--to`, the old and the new spelling of one "
     "option; give only `--to`"),
    ("simulate", ["scenarios/yield_sign.yaml", "--trials", "3"], "--trace", "t.json",
     "--output", "u.json",
     "Error: `incsym simulate` got both `--trace` and `-o`/`--output`, the old and the new "
     "spelling of one option; give only `-o`/`--output`"),
]


def test_every_alias_has_a_clash_case() -> None:
    assert sorted((c, o) for c, _, o, *_ in CLASHES) == sorted(
        (c, o) for c, m in ALIASES.items() for o in m)


@pytest.mark.parametrize(("command", "args", "old", "old_value", "new", "new_value", "error"),
                         CLASHES, ids=[f"{c[0]}{c[2]}" for c in CLASHES])
def test_an_old_and_a_new_spelling_together_are_refused(
        shipped: Path, command: str, args: list[str], old: str, old_value: str, new: str,
        new_value: str, error: str) -> None:
    # both orders, both with `=`, and the same value twice: always refused, nothing run
    for line in ([old, old_value, new, new_value], [new, new_value, old, old_value],
                 [f"{old}={old_value}", f"{new}={new_value}"],
                 [old, old_value, new, old_value]):
        r = CliRunner().invoke(main, [command, *args, *line])
        assert (r.exit_code, r.stdout, r.stderr) == (2, "", error + "\n"), line
    assert sorted(p.name for p in shipped.iterdir()) == ["more-specs", "scenarios", "schemas",
                                                         "specs"]


def test_a_short_new_spelling_beside_the_old_one_is_refused(shipped: Path) -> None:
    error = ("Error: `incsym simulate` got both `--trace` and `-o`/`--output`, the old and the "
             "new spelling of one option; give only `-o`/`--output`\n")
    for line in (["-o", "u.json", "--trace", "t.json"], ["--trace", "t.json", "-qou.json"]):
        r = CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml", "--trials", "3",
                                      *line])
        assert (r.exit_code, r.stdout, r.stderr) == (2, "", error), line
    assert not (shipped / "t.json").exists() and not (shipped / "u.json").exists()


def test_the_clash_is_one_error_line_from_the_console_script(shipped: Path) -> None:
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "incsym", "table", STOP, "--max-states", "5",
                        "--limit", "5"], capture_output=True, text=True, timeout=120,
                       check=False)
    assert (p.returncode, p.stdout) == (2, "")
    assert p.stderr == ("Error: `incsym table` got both `--limit` and `--max-states`, the old "
                        "and the new spelling of one option; give only `--max-states`\n")


def test_an_old_spelling_after_the_end_of_options_is_not_an_option(shipped: Path) -> None:
    # after `--` the old spelling is an argument: no rewrite, no clash (SPEC "--limit")
    r = CliRunner().invoke(main, ["table", "--max-states", "5", "--", "--limit"])
    assert r.exit_code == 2
    assert r.stderr.startswith("Error: --limit: cannot tell the format from the extension")


def test_a_repeated_new_option_keeps_clicks_last_one_wins(shipped: Path) -> None:
    # click's documented behaviour for a single-value option, kept: the later value is used
    r = CliRunner().invoke(main, ["play", STOP, "--trace", "specs/traces/stop_sign_baseline.yaml",
                                  "--trace", TRACE])
    assert (r.exit_code, r.stderr) == (0, "")
    assert r.stdout.splitlines()[3].split() == ["2", "sign_present@c5", "attention"]
    r = CliRunner().invoke(main, ["table", STOP, "--max-states", "2000", "--max-states", "2"])
    assert (r.exit_code, r.stderr) == (2, "Error: 7 reachable perceptions exceed --max-states "
                                          "2; raise --max-states to list them all\n")


# --- -q and --json everywhere ------------------------------------------------------------
def test_every_command_takes_quiet_and_verbose() -> None:
    for name, cmd in commands().items():
        opts = {o for p in cmd.params if isinstance(p, click.Option) for o in p.opts}
        assert {"-q", "--quiet", "-v", "--verbose"} <= opts, name


REPORTS = ("synth", "verify", "play", "explain", "table", "analyze", "compare", "simulate",
           "batch", "examples", "spec", "bench")


def test_every_command_that_reports_takes_json() -> None:
    for name in REPORTS:
        opts = {o for p in commands()[name].params for o in getattr(p, "opts", [])}
        assert "--json" in opts, name


def test_quiet_prints_nothing_and_keeps_the_exit_code(shipped: Path) -> None:
    r = CliRunner().invoke(main, ["play", STOP, "--trace", TRACE, "-q"])
    assert (r.exit_code, r.stdout, r.stderr) == (0, "", "")
    r = CliRunner().invoke(main, ["synth", CONTRA, "-q", "--out", "q"])
    assert r.exit_code == 1 and r.stdout == ""
    assert r.stderr.startswith(f"Error: {CONTRA}: unrealizable")
    assert (shipped / "q" / "stop_sign_contradiction.incremental.counterplay.yaml").is_file()


def test_verify_explain_and_simulate_report_json(shipped: Path) -> None:
    import json

    CliRunner().invoke(main, ["synth", STOP])
    v = json.loads(CliRunner().invoke(main, ["verify", STOP, "--json"]).stdout)["results"][0]
    assert v["verified"] is True and v["checks"] == {
        "init_answer": True, "init_guarantee": True, "safety": True, "no_dead_end": True,
        "liveness": True} and v["reachable_states"] == 8
    e = CliRunner().invoke(main, ["explain", CONTRA, "--json", "--out", "e"])
    assert e.exit_code == 1
    ej = json.loads(e.stdout)
    assert (ej["format_version"], ej["command"], ej["verdict"]) == (1, "explain", "unrealizable")
    assert ej["realizable"] is False and len(ej["explanation"]["core"]) == 5
    assert ej["explanation"]["counter_play"]["weakened_by"] == "sys_safety.prepare_for_hexagon"
    s = json.loads(CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml",
                                             "--json"]).stdout)
    assert (s["trials"], s["mean_s"], s["actions"]) == (
        100, 3.32, {"yield_in_4": 53, "yield_in_3": 26, "yield_in_2": 21})
    sp = CliRunner().invoke(main, ["spec", STOP, "--json"])
    assert sp.stdout == CliRunner().invoke(main, ["spec", STOP, "--to", "json"]).stdout
    assert json.loads(sp.stdout)["name"] == "stop_sign"



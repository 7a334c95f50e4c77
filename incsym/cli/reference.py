"""docs/cli.md, the full command reference, generated from the click commands.

`reference()` renders every command's ``--help`` (at 80 columns, in the
order of ``incsym --help``), the table of every option with its meaning and
the commands that take it, the table of renamed options and the exit codes.
tests/test_cli_reference.py compares docs/cli.md with it, so the reference
cannot drift from the commands; ``python -m incsym.cli.reference >
docs/cli.md`` (or ``INCSYM_UPDATE_GOLDEN=1`` with that test) rewrites it.
"""

from __future__ import annotations

import re
import sys

import click

from incsym.cli.command import ALIASES
from incsym.cli.failures import EXIT_CODES
from incsym.cli.main import main

WIDTH = 80

#: One meaning per shared option (an option's own first help sentence otherwise).
MEANINGS = {
    "--out": "the output folder (or, for `verify` and `serve`, where `synth` saved)",
    "-o, --output": "one output file instead of stdout",
    "--json": "print the report as JSON (docs/json.md)",
    "-q, --quiet": "print nothing on stdout (files are still written; failures still print "
                   "their `Error:` line)",
    "-v, --verbose": "more detail where the command has more to say (`analyze`: every "
                     "candidate; `bench`: RESULTS.md in full)",
    "--from": "read SPEC as `yaml`, `gr1c`, `slugsin` or `structuredslugs` (default: from "
              "the extension)",
    "--to": "the output format: of `spec` `text`, `json`, `slugsin` or `gr1c`; of `export` "
            "`c` or `python`",
    "--code": "check code written by `incsym export` against the controller instead",
    "--socket": "serve on the loopback TCP port PORT instead of stdin/stdout",
    "--trace": "the perception trace to play (an input)",
    "--max-states": "refuse more states than N (`synth --mealy`: machine states; `table`: "
                    "reachable perceptions)",
    "--timeout": "stop the whole command after SECONDS, exit 124",
    "--baseline": "the baseline variant (exact symbols only)",
    "-j, --jobs": "worker processes for the trials (default: all cores; the results do not "
                  "depend on N)",
    "--no-cache": "synthesize even if incsym's controller cache holds the controller, and do "
                  "not store it",
    "--engine": "the solver: `native` (default), `omega` or `tulip` (realizability only)",
    "--verify/--no-verify": "check the controller (or counter-strategy) independently after "
                            "synthesis (default: on)",
    "--resilience": "the glitch budget K: up to K steps may break the environment's safety "
                    "assumptions (synth: synthesize for it; verify: check against it)",
    "--glitches": "with --resilience: the kinds of assumptions a glitch may break "
                  "(docs/semantics.md, section 14.1)",
}


def commands() -> dict[str, click.Command]:
    """Every command by its name as typed (``bench generate`` for a subcommand), in the
    order of ``incsym --help``."""
    out: dict[str, click.Command] = {}
    ctx = click.Context(main, info_name="incsym", **main.context_settings)
    for name in main.list_commands(ctx):
        cmd = main.commands[name]
        if cmd.hidden:
            continue
        out[name] = cmd
        if isinstance(cmd, click.Group):
            out.update({f"{name} {n}": c for n, c in cmd.commands.items() if not c.hidden})
    return out


def help_text(name: str, width: int = WIDTH) -> str:
    """``incsym NAME --help`` as printed at `width` columns ('' for the group)."""
    ctx = click.Context(main, info_name="incsym", terminal_width=width,
                        max_content_width=width, **main.context_settings)
    cmd: click.Command = main
    for part in name.split():
        assert isinstance(cmd, click.Group)
        cmd = cmd.commands[part]
        ctx = click.Context(cmd, info_name=part, parent=ctx, terminal_width=width,
                            max_content_width=width, **cmd.context_settings)
    return cmd.get_help(ctx)


def _key(opt: click.Option) -> str:
    names = ", ".join(sorted(opt.opts, key=lambda o: (o.startswith("--"), o)))
    return names + "".join(f"/{o}" for o in opt.secondary_opts)


def _first_sentence(text: str) -> str:
    return re.split(r"(?<=[.;])\s", text.strip(), maxsplit=1)[0].rstrip(".;")


def option_table() -> str:
    """Every option: its meaning and the commands that take it (most shared first)."""
    cmds_all = commands()
    rows: dict[str, tuple[str, list[str]]] = {}
    for name, cmd in cmds_all.items():
        for p in cmd.params:
            if isinstance(p, click.Option) and not p.hidden:
                k = _key(p)
                meaning = MEANINGS.get(k) or _first_sentence(p.help or "").replace("|", "\\|")
                if meaning[1:2].islower():
                    meaning = meaning[0].lower() + meaning[1:]
                rows.setdefault(k, (meaning, []))[1].append(name)
    lines = ["| option | meaning | commands |", "|---|---|---|"]
    for k in sorted(rows, key=lambda k: (-len(rows[k][1]), k.lstrip("-").lower())):
        meaning, cmds = rows[k]
        every = len(cmds) == len(cmds_all)
        lines.append(f"| `{k}` | {meaning} | {'all' if every else ', '.join(cmds)} |")
    return "\n".join(lines) + "\n"


def renamed_table() -> str:
    """The old spellings that still work (hidden), and what to write now."""
    lines = ["| command | old spelling (hidden, works until the next release) | now |",
             "|---|---|---|"]
    for cmd, m in ALIASES.items():
        lines += [f"| `{cmd}` | `{old}` | `{new}` |" for old, new in m.items()]
    lines.append("| `simulate` | `simulate SPEC --scenario SC` | `simulate SC` (the scenario "
                 "names its spec) |")
    return "\n".join(lines) + "\n"


def exit_code_table() -> str:
    lines = ["| code | meaning |", "|---|---|"]
    lines += [f"| {c} | {what} |" for c, what in EXIT_CODES]
    return "\n".join(lines) + "\n"


def readme_table() -> str:
    """README's table of commands: one line each (the first line of its help), linked to
    its section here."""
    lines = ["| command | what it does |", "|---|---|"]
    for name, cmd in commands().items():
        if " " not in name:
            lines.append(f"| [`{name}`](docs/cli.md#{_anchor(name)}) | "
                         f"{cmd.get_short_help_str(200).replace('|', '/')} |")
    return "\n".join(lines) + "\n"


def _anchor(name: str) -> str:
    return "incsym-" + name.replace(" ", "-")


def reference() -> str:
    """The whole of docs/cli.md."""
    cmds = commands()
    out = [
        "# Command reference",
        "",
        "<!-- Generated from the click commands by incsym/cli/reference.py; do not edit.",
        "     tests/test_cli_reference.py fails when this file and the commands differ;",
        "     `python -m incsym.cli.reference > docs/cli.md` rewrites it. -->",
        "",
        "Every command's `--help`, as printed at 80 columns, then every option",
        "with the commands that take it, the renamed options and the exit codes.",
        "The README has one line per command; docs/json.md documents the JSON",
        "that `--json` prints.",
        "",
        "Commands: " + ", ".join(f"[`{n}`](#{_anchor(n)})" for n in cmds) + ".",
        "",
        "## incsym",
        "",
        "```text",
        help_text("").rstrip("\n"),
        "```",
    ]
    for name in cmds:
        out += ["", f"## incsym {name}", "", "```text", help_text(name).rstrip("\n"), "```"]
    out += ["", "## Options", "",
            "One spelling has one meaning in every command that takes it.", "",
            option_table().rstrip("\n"), "",
            "## Renamed options", "",
            "An old spelling prints one `Note:` line on stderr and works as the new one.", "",
            renamed_table().rstrip("\n"), "",
            "## Exit codes", "",
            "A command given several inputs (`synth SPEC...`, `verify SPEC...`) processes",
            "every one, prints one `Error:` line per failed input at the end (in input",
            "order) and exits with the worst outcome: 3 over 2 over 1 over 0; 124, 130",
            "and 143 stop the command at once.", "",
            exit_code_table().rstrip("\n")]
    return "\n".join(out) + "\n"


if __name__ == "__main__":  # pragma: no cover - maintenance
    sys.stdout.write(reference())

"""The class of every top-level command: it still takes its old option spellings (`ALIASES`)."""

from __future__ import annotations

import os

import click

# Old spellings, per command: they work for one release, are not shown in any
# help, and print one `Note:` line on stderr (README, "Renamed options").
ALIASES: dict[str, dict[str, str]] = {
    "synth": {"--format": "--from"},
    "verify": {"--format": "--from"},
    "play": {"--format": "--from", "--inputs": "--trace"},
    "explain": {"--format": "--from"},
    "table": {"--format": "--from", "--limit": "--max-states"},
    "spec": {"--format": "--to"},
    "simulate": {"--trace": "--output"},
}


class _OptionClash(click.ClickException):
    """An old spelling and the new one of the same option on one command line (exit 2).

    Shown as one ``Error:`` line, without click's usage lines.
    """

    exit_code = 2


class NotUtf8(click.ClickException):
    """An argument that is not valid UTF-8 (exit 2, one ``Error:`` line)."""

    exit_code = 2


def refuse_non_utf8(args: list[str]) -> None:
    """Refuse an argument holding bytes that are not UTF-8 (`NotUtf8`).

    Python hands such bytes over as lone surrogates; every name incsym is given
    reaches its UTF-8 outputs (reports, headers, the reproduce lines) and its
    stdout, where they used to fail as "internal error (UnicodeEncodeError)".
    """
    for arg in args:
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError:
            raw = os.fsencode(arg)
            shown = raw.decode("utf-8", "backslashreplace")
            bad = _first_bad_byte(raw)
            raise NotUtf8(f"the argument '{shown}' is not valid UTF-8 (byte 0x{bad:02x}); "
                          "incsym writes the names it is given into UTF-8 outputs: rename "
                          "the file or folder") from None


def _first_bad_byte(raw: bytes) -> int:
    """The first byte of `raw` that does not decode as UTF-8 (-1: none)."""
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        return raw[exc.start]
    return -1  # pragma: no cover - only called on undecodable bytes


class Command(click.Command):
    """A command that still takes its old option spellings (`ALIASES`), unlisted, and
    refuses arguments that are not UTF-8 (`refuse_non_utf8`)."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        refuse_non_utf8(args)
        aliases = ALIASES.get(self.name or "", {})
        out: list[str] = []
        used: dict[str, int] = {}  # old spelling -> how often it was given
        for i, arg in enumerate(args):
            if arg == "--":
                out += args[i:]
                break
            name, eq, value = arg.partition("=")
            if name in aliases:
                used[name] = used.get(name, 0) + 1
                arg = f"{aliases[name]}{eq}{value}"
            out.append(arg)
        if used:
            self._refuse_both_spellings(ctx, out, used)
        for name in used:
            click.echo(f"Note: `incsym {self.name} {name}` is now `{aliases[name]}`; the old "
                       "spelling works until the next release", err=True)
        return super().parse_args(ctx, out)

    def _refuse_both_spellings(self, ctx: click.Context, args: list[str],
                               used: dict[str, int]) -> None:
        """Refuse an old spelling given beside its new one (whatever the values).

        `args` has the old spellings already rewritten, so click's own parser
        counts every form of the new option (`--output=F`, `-o F`, `-qoF`): more
        occurrences than the old spelling's are the new spelling's.
        """
        try:
            _, _, order = self.make_parser(ctx).parse_args(args=list(args))
        except click.UsageError:
            return  # the real parse reports it
        for old, n in used.items():
            new = ALIASES[self.name or ""][old]
            param = next(p for p in self.params if new in p.opts)
            if sum(p is param for p in order) > n:
                spelled = "/".join(f"`{o}`" for o in param.opts)
                raise _OptionClash(
                    f"`incsym {self.name}` got both `{old}` and {spelled}, the old and the new "
                    f"spelling of one option; give only {spelled}")


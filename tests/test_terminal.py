"""Printed tables fit the terminal: cells wrap at spaces, never mid-word; pipes get no wrap."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from incsym import columns as cols
from incsym.cli import main


def _words(text: str) -> list[str]:
    return text.split()


@pytest.fixture
def width(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Pretend stdout is a terminal of `width[0]` columns."""
    w = [80]
    monkeypatch.setattr(cols, "terminal_width", lambda: w[0])
    return w


def test_examples_fit_an_80_column_terminal(width: list[int]) -> None:
    wide = CliRunner().invoke(main, ["examples"])
    assert wide.exit_code == 0
    lines = wide.stdout.splitlines()
    assert max(map(len, lines[:-1])) <= 80  # the last line names the folder
    from incsym.examples import list_examples

    items = list_examples()
    assert len(lines) - 1 > len(items), "long descriptions wrap onto continuation lines"
    assert _words(wide.stdout) == _words(
        "\n".join(f"{e.kind} {e.rel} {e.about}" for e in items) + "\n" + lines[-1])


def test_a_wide_table_wraps_cells_at_spaces_not_mid_word(width: list[int],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cols, "terminal_width", lambda: None)
    flat = CliRunner().invoke(main, ["table", "specs/traffic_signs.yaml"]).stdout
    assert max(map(len, flat.splitlines())) > 80
    monkeypatch.setattr(cols, "terminal_width", lambda: 80)
    fitted = CliRunner().invoke(main, ["table", "specs/traffic_signs.yaml"]).stdout
    assert max(map(len, fitted.splitlines())) <= 80
    assert sorted(_words(fitted)) == sorted(_words(flat))  # the same words: none was cut
    rows = fitted.splitlines()
    assert rows[0].split()[:2] == ["sign1", "sign2"] and len(rows) > len(flat.splitlines())


def test_columns_narrow_the_widest_column_and_keep_words_whole() -> None:
    rows = [["step", "actions"], ["0", "attention, crawl, move, slow_down"]]
    assert cols.columns(rows, width=None) == ["step  actions",
                                              "0     attention, crawl, move, slow_down"]
    assert cols.columns(rows, width=24) == ["step  actions",
                                            "0     attention, crawl,",
                                            "      move, slow_down"]
    # a word longer than the room stays whole (the line is then longer than asked)
    assert cols.columns([["a", "unbreakable_word_here"]], width=10) == [
        "a  unbreakable_word_here"]


def test_piped_output_is_not_wrapped() -> None:
    assert cols.terminal_width() is None  # pytest captures stdout: not a terminal
    out = CliRunner().invoke(main, ["examples"]).stdout.splitlines()
    from incsym.examples import list_examples

    assert len(out) == len(list_examples()) + 1

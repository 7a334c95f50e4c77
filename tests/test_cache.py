"""incsym's disk cache: checked controllers (and the rule parser, which never uses it)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from incsym import cache
from incsym.assess import cache_key
from incsym.assess import controller_of as checked_controller
from incsym.assess import run as assess_run
from incsym.cli import main
from incsym.model import load_spec, load_spec_text
from incsym.translate import translate

STOP = Path("specs/stop_sign.yaml")
TRACE = "specs/traces/stop_sign_approach.yaml"


@pytest.fixture
def private(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("INCSYM_CACHE_DIR", str(tmp_path / "c"))
    return tmp_path / "c"


def _no_synthesis(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*_: Any, **__: Any) -> Any:
        raise AssertionError("synthesized although the controller is cached")

    monkeypatch.setattr(assess_run, "synthesize", refuse)


def test_location_is_documented_and_overridable(monkeypatch: pytest.MonkeyPatch,
                                                tmp_path: Path) -> None:
    monkeypatch.delenv("INCSYM_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir() == tmp_path / "xdg" / "incsym"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache.cache_dir() == Path.home() / ".cache" / "incsym"
    monkeypatch.setenv("INCSYM_CACHE_DIR", str(tmp_path / "mine"))
    assert cache.cache_dir() == tmp_path / "mine"
    monkeypatch.setenv("INCSYM_CACHE_DIR", "")
    assert cache.cache_dir() is None and cache.entry("controllers", "k") is None


def test_a_checked_controller_is_stored_then_loaded(private: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    gr1 = translate(load_spec(STOP))
    first = checked_controller(gr1, str(STOP))
    entry = private / "controllers" / cache_key(gr1)
    assert (entry / "controller.json").is_file()
    assert [p.name for p in private.glob("controllers/.*")] == [], "no temporary left"
    _no_synthesis(monkeypatch)
    again = checked_controller(translate(load_spec(STOP)), str(STOP))
    env = {"sign": 1, "sign_cell": 1}
    s0 = first.initial({"sign": 0, "sign_cell": 0})
    assert again.step(s0, env) == first.step(s0, env)


def test_no_cache_synthesizes_and_stores_nothing(private: Path) -> None:
    gr1 = translate(load_spec(STOP), "baseline")
    checked_controller(gr1, str(STOP), cache=False)
    assert not private.exists()


def test_the_key_follows_variant_semantics_and_version(monkeypatch: pytest.MonkeyPatch) -> None:
    text = STOP.read_text()
    keys = {cache_key(translate(load_spec_text(text, "a"))),
            cache_key(translate(load_spec_text(text, "a"), "baseline")),
            cache_key(translate(load_spec_text(text + "synthesis: {qinit: '\\E \\A'}\n",
                                               "a"))),
            cache_key(translate(load_spec_text(text, "a")), engine="omega")}
    assert len(keys) == 4
    same = cache_key(translate(load_spec_text(text.replace("# Case study", "# case"), "b")))
    assert same in keys, "comments do not change the emitted spec"
    import incsym

    monkeypatch.setattr(incsym, "__version__", "99.0")
    assert cache_key(translate(load_spec_text(text, "a"))) not in keys


def test_a_damaged_entry_is_rebuilt(private: Path) -> None:
    gr1 = translate(load_spec(STOP))
    checked_controller(gr1, str(STOP))
    entry = private / "controllers" / cache_key(gr1)
    damaged = [f for f in entry.iterdir() if f.is_file()]  # the published members
    assert sorted(f.name for f in damaged) == ["controller.bdd.json", "controller.json"]
    for f in damaged:
        f.write_text("{ not json")
    ctrl = checked_controller(translate(load_spec(STOP)), str(STOP))
    assert ctrl.initial({"sign": 0, "sign_cell": 0})["move"] is True


def test_concurrent_publishers_both_succeed(tmp_path: Path) -> None:
    final = tmp_path / "kind" / "key"
    with cache.publishing(final) as a, cache.publishing(final) as b:
        (a / "x").write_text("first")
        (b / "x").write_text("second")
    assert (final / "x").read_text() in ("first", "second")
    assert sorted(p.name for p in final.parent.iterdir()) == ["key"]


def test_play_and_simulate_reuse_the_cache(private: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    runner = CliRunner()
    fresh = runner.invoke(main, ["play", str(STOP), "--trace", TRACE, "--no-cache"])
    assert fresh.exit_code == 0 and not private.exists()
    first = runner.invoke(main, ["play", str(STOP), "--trace", TRACE])
    assert first.stdout == fresh.stdout
    sim = ["simulate", "scenarios/yield_sign.yaml",
           "--trials", "20"]
    sim_first = runner.invoke(main, sim)
    assert sim_first.exit_code == 0, sim_first.output
    _no_synthesis(monkeypatch)
    again = runner.invoke(main, ["play", str(STOP), "--trace", TRACE])
    assert again.exit_code == 0 and again.stdout == fresh.stdout
    sim_again = runner.invoke(main, sim)
    assert sim_again.exit_code == 0 and sim_again.stdout == sim_first.stdout


class _Planted:
    """Unpickling this creates the file `marker` (code a planted cache would run)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, ...]:
        return (open, (str(self.marker), "w"))


def test_a_planted_parser_pickle_is_never_loaded(private: Path, tmp_path: Path) -> None:
    """Issue 23, row 2: the rule parser came from `lark/expr-*/parser.pickle` in the cache,
    so a planted pickle ran code in every later incsym process."""
    import pickle
    import subprocess
    import sys

    marker = tmp_path / "ran"
    planted = pickle.dumps(_Planted(marker))
    with pytest.raises(FileNotFoundError):  # the bait works when unpickled...
        pickle.loads(pickle.dumps(_Planted(tmp_path / "no" / "such")))
    for key in ("expr-" + "0" * 24, "expr-65a1923c7d2bce0dfa1e1ba9"):
        (private / "lark" / key).mkdir(parents=True)
        (private / "lark" / key / "parser.pickle").write_bytes(planted)
    code = ("from incsym.expr.parser import parse; from incsym.model import load_spec; "
            "print(repr(parse('X(a) & !b -> c@1..2'))); load_spec('specs/stop_sign.yaml')")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert "Implies" in run.stdout and run.stderr == ""
    assert not marker.exists(), "a planted pickle ran"
    assert sorted(p.name for p in private.rglob("*") if p.is_file()) == ["parser.pickle"] * 2, \
        "the parser writes nothing into the cache"
    import incsym.expr.parser as parser

    assert "pickle" not in Path(parser.__file__).read_text()


def test_a_damaged_entry_is_replaced_by_the_new_controller(
        private: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Issue 23, row 14: a damaged entry was ignored but never replaced (the rename onto an
    existing folder failed), so every later run synthesized again."""
    gr1 = translate(load_spec(STOP))
    checked_controller(gr1, str(STOP))
    entry = private / "controllers" / cache_key(gr1)
    (entry / "controller.bdd.json").resolve().write_text("{ damaged")
    checked_controller(translate(load_spec(STOP)), str(STOP))
    _no_synthesis(monkeypatch)
    again = checked_controller(translate(load_spec(STOP)), str(STOP))
    assert again.initial({"sign": 0, "sign_cell": 0})["move"] is True
    assert sorted(p.name for p in (private / "controllers").iterdir()) == [entry.name]


def _forge(entry: Path) -> None:
    """Make the cached controller allow every move (hashes and seal made consistent)."""
    import hashlib
    import json

    from incsym.synth.controller import seal

    table = '{"format":"incsym-bdd/1","vars":[],"nodes":[],"roots":{"impl":1,"init":1}}\n'
    (entry / "controller.bdd.json").resolve().write_text(table)
    header_file = (entry / "controller.json").resolve()
    header = json.loads(header_file.read_text())
    header["bdd_sha256"] = hashlib.sha256(table.encode()).hexdigest()
    header_file.write_text(json.dumps(seal(header)))


def test_a_forged_entry_is_refused_naming_the_entry_and_no_cache(private: Path) -> None:
    """Row 14: a forged entry was caught only by the simulator, as "internal error: trial 0,
    step 1: the controller violated ...", exit 1, naming neither the entry nor --no-cache."""
    sc = "scenarios/yield_sign.yaml"
    runner = CliRunner()
    assert runner.invoke(main, ["simulate", sc, "--trials", "5", "--seed", "1"]).exit_code == 0
    entries = sorted((private / "controllers").iterdir())
    assert len(entries) == 1
    _forge(entries[0])
    r = runner.invoke(main, ["simulate", sc, "--trials", "5", "--seed", "1"])
    assert (r.exit_code, r.stdout) == (2, "")
    assert r.stderr.startswith(f"Error: the controller cache entry {entries[0]} fails "
                               "verification (")
    assert r.stderr.endswith(f"): it was forged or damaged; delete it (rm -r {entries[0]}) or "
                             "run with --no-cache\n")
    fresh = runner.invoke(main, ["simulate", sc, "--trials", "5", "--seed", "1", "--no-cache"])
    assert fresh.exit_code == 0, fresh.output

"""The seeded suite that keeps issue 23's classes closed.

* Special files (FIFO, socket, a link to /dev/null or /dev/zero, a link loop, a
  dangling link, a folder) in every input and output position of every command:
  `INPUTS` x `KINDS` and `OUTPUTS` x `KINDS`. Every case ends with exit 0 (an
  output written through a device) or exit 2 and one `Error:` line; never 1 or 3,
  never a hang (a FIFO input is fed after 5 s, so a command that opens one and
  blocks fails the test instead of hanging it), and the special file is left as
  it was (its inode, type and link target), /dev/null a character device still.
* Cache entries damaged, forged and planted (`DAMAGE`): a damaged entry is
  replaced and the command succeeds, a forged one is refused naming the entry and
  --no-cache, a planted pickle never runs.
* Numbers in every spelling YAML 1.1 or 1.2 accepts (`SPELLINGS`) in every
  numeric position of a spec and a scenario (`POSITIONS`): read as both YAML
  versions read them, or refused with one located line, never read otherwise.

The full matrices are slow (`make test-slow`); `make test` runs a seeded sample of
each (`SAMPLE` cases). The Dask peers (silent, not Dask, lost) are in
tests/test_dask_peers.py. Nothing here touches a device node: devices are reached
through links in the test's folder, and only read or written through.
"""

from __future__ import annotations

import contextlib
import json
import os
import random
import socket
import stat
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import ROOT
from incsym import atomic
from incsym.cli import main

STOP = str(ROOT / "specs" / "stop_sign.yaml")
YIELD = str(ROOT / "specs" / "yield_sign.yaml")
UNREAL = str(ROOT / "specs" / "unrealizable" / "stop_sign_short_horizon.yaml")
SC = str(ROOT / "scenarios" / "yield_sign.yaml")
TRACE = str(ROOT / "specs" / "traces" / "stop_sign_approach.yaml")
KEY = "resolution.sign.sign_present.4=0.3"
KINDS = ("fifo", "socket", "null", "zero", "loop", "dangling", "folder")
SAMPLE = 24  # cases of each matrix in the fast suite


def make(p: Path, kind: str) -> Path:
    """A special file of `kind` at `p` (in the test's own folder)."""
    if kind == "fifo":
        os.mkfifo(p)
    elif kind == "socket":  # bound by a relative name: a socket path has at most 107 bytes
        here = os.getcwd()
        os.chdir(p.parent)
        try:
            with socket.socket(socket.AF_UNIX) as s:
                s.bind(p.name)
        finally:
            os.chdir(here)
    elif kind in ("null", "zero"):
        p.symlink_to(f"/dev/{kind}")
    elif kind == "loop":
        p.symlink_to(p.with_name(p.name + ".other"))
        p.with_name(p.name + ".other").symlink_to(p)
    elif kind == "dangling":
        p.symlink_to(p.with_name("nowhere"))
    elif kind == "folder":
        p.mkdir()
    else:
        raise AssertionError(kind)
    return p


def identity(p: Path) -> tuple[object, ...]:
    st = os.lstat(p)
    return (st.st_ino, stat.S_IFMT(st.st_mode), os.readlink(p) if p.is_symlink() else None)


@contextlib.contextmanager
def fed(p: Path, after: float = 5.0) -> Iterator[None]:
    """Feed a FIFO `p` a line if something still waits on it after `after` seconds."""
    done = threading.Event()

    def feed() -> None:
        end = time.monotonic() + after
        while not done.wait(0.05):
            if time.monotonic() < end:
                continue
            with contextlib.suppress(OSError):
                fd = os.open(p, os.O_WRONLY | os.O_NONBLOCK)
                with contextlib.suppress(OSError):
                    os.write(fd, b"fed: by the test\n")
                os.close(fd)
                return

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    try:
        yield
    finally:
        done.set()
        t.join()


def run(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args))
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


def errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("Error:")]


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the stop sign's controllers, and a private cache for the module."""
    base = tmp_path_factory.mktemp("saved")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("INCSYM_CACHE_DIR", str(base / "cache"))
        assert run("synth", STOP, "--out", str(base / "out"), "-q")[0] == 0
    return base


@pytest.fixture
def cache(saved: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("INCSYM_CACHE_DIR", str(saved / "cache"))
    monkeypatch.setattr(atomic, "FIFO_WAIT_SECONDS", 0.2)
    return saved / "cache"


# --- special files as inputs ---------------------------------------------------------------
@dataclass(frozen=True)
class Position:
    name: str
    args: Callable[[str, Path], list[str]]  # (special path, tmp) -> command line
    suffix: str = ".yaml"
    setup: Callable[[Path, Path], None] | None = None  # (special path, tmp) -> None


def _scenario_naming(p: str, tmp: Path) -> str:
    sc = tmp / "named.yaml"
    sc.write_text(Path(SC).read_text().replace("spec: ../specs/yield_sign.yaml", f"spec: {p}"))
    return str(sc)


def _saved_member(member: str) -> Callable[[Path, Path], None]:
    """Put the special file in place of a saved controller's `member` (its run folder's)."""
    def setup(p: Path, tmp: Path) -> None:
        import shutil

        out = tmp / "ctl"
        shutil.copytree(Path(os.environ["INCSYM_CACHE_DIR"]).parent / "out", out,
                        symlinks=True)
        real = (out / f"stop_sign.incremental.{member}").resolve()
        real.unlink()
        os.symlink(p, real)
    return setup


INPUTS = [
    Position("synth SPEC", lambda p, t: ["synth", p, "--out", str(t / "o")]),
    Position("synth SPEC --from gr1c", lambda p, t: ["synth", p, "--from", "gr1c", "--out",
                                                      str(t / "o")], ".spc"),
    Position("spec SPEC", lambda p, t: ["spec", p]),
    Position("tree SPEC", lambda p, t: ["tree", p]),
    Position("table SPEC", lambda p, t: ["table", p]),
    Position("analyze SPEC", lambda p, t: ["analyze", p]),
    Position("verify SPEC", lambda p, t: ["verify", p, "--out", str(t / "o")]),
    Position("explain SPEC", lambda p, t: ["explain", p, "--out", str(t / "o")]),
    Position("play SPEC", lambda p, t: ["play", p, "--trace", TRACE]),
    Position("play --trace", lambda p, t: ["play", STOP, "--trace", p]),
    Position("play --controller", lambda p, t: ["play", STOP, "--trace", TRACE,
                                                 "--controller", p], ".json"),
    Position("verify --controller", lambda p, t: ["verify", STOP, "--controller", p], ".json"),
    Position("explain --against", lambda p, t: ["explain", UNREAL, "--against", p, "--out",
                                                 str(t / "o")]),
    Position("explain --controller", lambda p, t: ["explain", UNREAL, "--against", STOP,
                                                    "--controller", p, "--out", str(t / "o")],
             ".json"),
    Position("simulate SC", lambda p, t: ["simulate", p, "--trials", "2"]),
    Position("compare SC", lambda p, t: ["compare", p, "--trials", "2", "--out",
                                          str(t / "o")]),
    Position("sweep SC", lambda p, t: ["sweep", p, "--param", KEY, "--trials", "2", "--out",
                                        str(t / "o")]),
    Position("tree --probabilities", lambda p, t: ["tree", YIELD, "--probabilities", p]),
    Position("drive SC", lambda p, t: ["drive", p, "--episodes", "1", "--out", str(t / "o")]),
    Position("scenario spec:", lambda p, t: ["simulate", _scenario_naming(p, t), "--trials",
                                              "2"]),
    Position("batch PATH", lambda p, t: ["batch", p, "-q"]),
    Position("batch DIR/x.yaml", lambda p, t: ["batch", str(Path(p).parent), "-q"]),
    Position("verify --out: header", lambda p, t: ["verify", STOP, "--out", str(t / "ctl")],
             ".json", _saved_member("controller.json")),
    Position("verify --out: BDD", lambda p, t: ["verify", STOP, "--out", str(t / "ctl")],
             ".json", _saved_member("controller.bdd.json")),
]
INPUT_CASES = [(pos, kind) for pos in INPUTS for kind in KINDS]


def _input_case(pos: Position, kind: str, tmp: Path) -> None:
    folder = tmp / "in"
    folder.mkdir()
    p = make(folder / f"x{pos.suffix}", kind)
    if pos.setup is not None:
        pos.setup(p, tmp)
    before = identity(p)
    with fed(p) if kind == "fifo" else contextlib.nullcontext():
        code, _out, err = run(*pos.args(str(p), tmp))
    batch = pos.name.startswith("batch")
    assert code in ((0, 1, 2) if batch else (2,)), (pos.name, kind, code, err)
    if code:  # a batch item that cannot be read fails (1) with the batch's one line
        assert len(errors(err)) == 1, (pos.name, kind, err)
        assert "internal error" not in err
    if code == 0:  # a batch over a folder skips what is no spec (a folder, a FIFO, ...)
        assert pos.name == "batch DIR/x.yaml", (pos.name, kind)
    assert identity(p) == before, (pos.name, kind, "the special input was changed")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert "fed: by the test" not in err, (pos.name, kind, "the FIFO was read")


def _ids(cases: list[tuple[Position, str]]) -> list[str]:
    return [f"{pos.name}-{kind}" for pos, kind in cases]


@pytest.mark.slow
@pytest.mark.parametrize(("pos", "kind"), INPUT_CASES, ids=_ids(INPUT_CASES))
def test_every_special_input(pos: Position, kind: str, cache: Path, tmp_path: Path) -> None:
    _input_case(pos, kind, tmp_path)


INPUT_SAMPLE = random.Random(23).sample(INPUT_CASES, SAMPLE)


@pytest.mark.parametrize(("pos", "kind"), INPUT_SAMPLE, ids=_ids(INPUT_SAMPLE))
def test_a_sample_of_special_inputs(pos: Position, kind: str, cache: Path,
                                    tmp_path: Path) -> None:
    _input_case(pos, kind, tmp_path)


# --- special files as outputs --------------------------------------------------------------
@dataclass(frozen=True)
class Out:
    name: str
    args: Callable[[str, Path], list[str]]
    suffix: str
    through: bool  # a file (a device is written through); else a folder
    done: int = 0  # the exit code of a run that wrote its output
    member: str | None = None  # the special is this file inside the folder given
    links_replaced: bool = False  # a link at `member` is replaced (an output set's place)


OUTPUTS = [
    Out("spec -o", lambda p, t: ["spec", STOP, "-o", p], ".txt", True),
    Out("tree -o", lambda p, t: ["tree", STOP, "-o", p], ".dot", True),
    Out("schema -o", lambda p, t: ["schema", "spec", "-o", p], ".json", True),
    Out("simulate -o", lambda p, t: ["simulate", SC, "--trials", "2", "-o", p], ".json", True),
    Out("synth --mealy", lambda p, t: ["synth", STOP, "--out", str(t / "o"), "--mealy", p],
        ".dot", True),
    Out("batch --junit", lambda p, t: ["batch", STOP, "--junit", p, "-q"], ".xml", True),
    Out("batch --json", lambda p, t: ["batch", STOP, "--json", p, "-q"], ".json", True),
    Out("synth --out", lambda p, t: ["synth", STOP, "--out", p], "", False),
    Out("compare --out", lambda p, t: ["compare", SC, "--trials", "2", "--out", p], "", False),
    Out("sweep --out", lambda p, t: ["sweep", SC, "--param", KEY, "--trials", "2", "--out", p],
        "", False),
    Out("explain --out", lambda p, t: ["explain", UNREAL, "--out", p], "", False, done=1),
    Out("drive --out", lambda p, t: ["drive", SC, "--episodes", "1", "--out", p], "", False),
    Out("synth --out DIR/member", lambda p, t: ["synth", STOP, "--out", p], "", False,
        member="stop_sign.incremental.controller.json", links_replaced=True),
    Out("examples DIR", lambda p, t: ["examples", p, "-q"], "", False),
    Out("examples DIR/member", lambda p, t: ["examples", p, "--force", "-q"], "", False,
        member="specs/stop_sign.yaml"),
    Out("bench generate -o", lambda p, t: ["bench", "generate", "-H", "4", "-L", "1", "-b",
                                           "2", "-o", p], ".yaml", True),
]
OUTPUT_CASES = [(o, kind) for o in OUTPUTS for kind in KINDS]


def _output_case(o: Out, kind: str, tmp: Path) -> None:
    folder = tmp / "out"
    folder.mkdir()
    p = folder / (o.member or f"x{o.suffix}")
    p.parent.mkdir(parents=True, exist_ok=True)
    make(p, kind)
    before = identity(p)
    code, _out, err = run(*o.args(str(folder if o.member else p), tmp))
    assert code in (o.done, 2), (o.name, kind, code, err)
    link = kind in ("null", "zero", "loop", "dangling")
    member = o.member is not None
    if code == 2:
        assert len(errors(err)) == 1, (o.name, kind, err)
        assert "internal error" not in err
    else:  # written through a device; a member's link replaced; an --out that is a folder
        assert (o.through and kind in ("null", "zero")) or (o.links_replaced and link) or \
            (not o.through and not member and kind == "folder"), (o.name, kind, err)
    if member and link and code == 0:  # the member's place holds the output set's link now
        assert os.readlink(p).startswith(".incsym/"), os.readlink(p)
        return
    assert identity(p) == before, (o.name, kind, "the special output was replaced")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def _oids(cases: list[tuple[Out, str]]) -> list[str]:
    return [f"{o.name}-{kind}" for o, kind in cases]


@pytest.mark.slow
@pytest.mark.parametrize(("o", "kind"), OUTPUT_CASES, ids=_oids(OUTPUT_CASES))
def test_every_special_output(o: Out, kind: str, cache: Path, tmp_path: Path) -> None:
    _output_case(o, kind, tmp_path)


OUTPUT_SAMPLE = random.Random(23).sample(OUTPUT_CASES, SAMPLE)


@pytest.mark.parametrize(("o", "kind"), OUTPUT_SAMPLE, ids=_oids(OUTPUT_SAMPLE))
def test_a_sample_of_special_outputs(o: Out, kind: str, cache: Path, tmp_path: Path) -> None:
    _output_case(o, kind, tmp_path)


# --- cache entries damaged, forged, planted ------------------------------------------------
def _forge(entry: Path) -> None:
    """A controller that allows every move, its hashes and seal made consistent."""
    import hashlib

    from incsym.synth.controller import seal

    table = '{"format":"incsym-bdd/1","vars":[],"nodes":[],"roots":{"impl":1,"init":1}}\n'
    (entry / "controller.bdd.json").resolve().write_text(table)
    header_file = (entry / "controller.json").resolve()
    header = json.loads(header_file.read_text())
    header["bdd_sha256"] = hashlib.sha256(table.encode()).hexdigest()
    header_file.write_text(json.dumps(seal(header)))


def _member(entry: Path, name: str) -> Path:
    return (entry / name).resolve()


def _replace(path: Path, kind: str) -> None:
    path.unlink()
    make(path, kind)


#: How an entry is damaged (entry folder -> None).
DAMAGE: dict[str, Callable[[Path], None]] = {
    "header truncated": lambda e: _member(e, "controller.json").write_text('{"format": "inc'),
    "header not JSON": lambda e: _member(e, "controller.json").write_bytes(b"\xff\xfe\x00"),
    "header a list": lambda e: _member(e, "controller.json").write_text("[]"),
    "header edited": lambda e: _member(e, "controller.json").write_text(
        _member(e, "controller.json").read_text().replace('"stop_sign"', '"other"')),
    "BDD garbage": lambda e: _member(e, "controller.bdd.json").write_text("garbage"),
    "BDD empty": lambda e: _member(e, "controller.bdd.json").write_text(""),
    "BDD missing": lambda e: _member(e, "controller.bdd.json").unlink(),
    "BDD a FIFO": lambda e: _replace(_member(e, "controller.bdd.json"), "fifo"),
    "BDD to /dev/zero": lambda e: _replace(_member(e, "controller.bdd.json"), "zero"),
    "header a link loop": lambda e: _replace(_member(e, "controller.json"), "loop"),
    "header a socket": lambda e: _replace(_member(e, "controller.json"), "socket"),
    "entry a file": lambda e: (__import__("shutil").rmtree(e), e.write_text("x")),
    "entry a dangling link": lambda e: (__import__("shutil").rmtree(e),
                                        e.symlink_to(e.with_name("gone"))),
    "entry empty": lambda e: [p.unlink() for p in e.iterdir() if p.is_symlink()],
}


def _play(*extra: str) -> tuple[int, str, str]:
    return run("play", STOP, "--trace", TRACE, *extra)


@pytest.fixture
def fresh_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("INCSYM_CACHE_DIR", str(tmp_path / "cache"))
    assert _play()[0] == 0
    return tmp_path / "cache"


def _one_entry(cache_dir: Path) -> Path:
    [entry] = [p for p in (cache_dir / "controllers").iterdir() if not p.name.startswith(".")]
    return entry


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_cache_entry_is_replaced(damage: str, fresh_cache: Path) -> None:
    entry = _one_entry(fresh_cache)
    DAMAGE[damage](entry)
    code, out, err = _play()
    assert (code, err) == (0, ""), (damage, err)
    assert out == _play("--no-cache")[1]
    again = _one_entry(fresh_cache)
    from incsym.interchange import load_gr1
    from incsym.synth.controller import Controller

    Controller.load(again / "controller.json", load_gr1(STOP, "incremental", None, None))
    assert _play()[0] == 0


def test_a_forged_cache_entry_is_refused_naming_it(fresh_cache: Path) -> None:
    entry = _one_entry(fresh_cache)
    _forge(entry)
    code, out, err = _play()
    assert (code, out) == (2, "")
    assert err.startswith(f"Error: the controller cache entry {entry} fails verification (")
    assert err.endswith("or run with --no-cache\n")
    assert _play("--no-cache")[0] == 0


@pytest.mark.parametrize("where", ["lark/expr-0/parser.pickle", "controllers/x.pickle",
                                   "parser.pickle", "lark/expr-1/__init__.py"])
def test_a_planted_file_never_runs(where: str, fresh_cache: Path, tmp_path: Path) -> None:
    import pickle

    marker = tmp_path / "ran"

    class Payload:
        def __reduce__(self) -> tuple[object, tuple[str, ...]]:
            return (os.system, (f"touch {marker}",))

    path = fresh_cache / where
    path.parent.mkdir(parents=True, exist_ok=True)
    if where.endswith(".py"):
        path.write_text(f"open({str(marker)!r}, 'w').close()\n")
    else:
        path.write_bytes(pickle.dumps(Payload()))
    assert run("spec", STOP)[0] == 0
    assert _play()[0] == 0
    assert not marker.exists()


# --- numbers in every spelling YAML accepts ------------------------------------------------
#: Spellings of numbers that YAML 1.1 (PyYAML) or 1.2 reads as numbers, or nearly so.
SPELLINGS = ["4", "+4", "04", "0o4", "0x4", "0b100", "4_0", "4.0", "4.", "+4.0", "4e0",
             "4E+0", "40e-1", "1:20", ".inf", "-.inf", ".nan", "-4", "0", "00", "4.5",
             ".5", "0.", "\uff14", "٤", "'4'", "\"4\"", "4 # comment", "!!int 4",
             "!!float 4", "yes", "~"]

#: (name, file kind, (a line of the shipped file, what replaces it: V is the spelling)).
POSITIONS = [
    ("perception.horizon", "spec", ("  horizon: 4", "  horizon: V")),
    ("trees.max_objects", "spec", ("    root: sign_present", "    root: sign_present\n"
                                                              "    max_objects: V")),
    ("resolution distance", "spec", ("resolution: {4: sign_present",
                                     "resolution: {V: sign_present")),
    ("layout straight", "spec", ("  straight: 4", "  straight: V")),
    ("scenario trials", "scenario", ("trials: 100", "trials: V")),
    ("scenario seed", "scenario", ("seed: 2023", "seed: V")),
    ("ground truth", "scenario", ("    yield_sign: 0.60", "    yield_sign: V")),
    ("resolution probability", "scenario", ("sign_present: {4: 0.60,", "sign_present: {4: V,")),
]
NUMBER_CASES = [(pos, v) for pos in POSITIONS for v in SPELLINGS]


def _number_case(pos: tuple[str, str, tuple[str, str]], v: str, tmp: Path) -> None:
    from incsym.errors import IncsymError
    from incsym.model import load_spec
    from incsym.scenario import load_scenario

    name, kind, (old, new) = pos
    src = Path(YIELD if kind == "spec" else SC).read_text()
    assert old in src, old
    text = src.replace(old, new.replace("V", v), 1)
    if kind == "scenario":
        text = text.replace("spec: ../specs/yield_sign.yaml", f"spec: {YIELD}")
    p = tmp / f"{kind}.yaml"
    p.write_text(text)
    try:
        loaded = load_spec(p) if kind == "spec" else load_scenario(p)
    except IncsymError as exc:
        assert exc.exit_code == 2
        msg = str(exc)
        assert msg.startswith(f"{p}:") and "\n" not in msg, msg
        return
    import yaml

    from incsym.model.yamlsrc import yaml12

    plain = v.split(" #")[0].strip()
    y11 = yaml.safe_load(f"k: {plain}")["k"]
    if plain[0] in "'\"!":
        return  # quoted or tagged: a text, or a number on purpose, read by both alike
    assert (type(y11), y11) == (type(yaml12(plain)), yaml12(plain)), (name, v, "accepted "
                                                                     "although YAML 1.1 and "
                                                                     "1.2 differ")
    assert loaded is not None


@pytest.mark.slow
@pytest.mark.parametrize(("pos", "v"), NUMBER_CASES,
                         ids=[f"{p[0]}-{v}" for p, v in NUMBER_CASES])
def test_every_number_spelling(pos: tuple[str, str, tuple[str, str]], v: str,
                               tmp_path: Path) -> None:
    _number_case(pos, v, tmp_path)


NUMBER_SAMPLE = random.Random(23).sample(NUMBER_CASES, SAMPLE)


@pytest.mark.parametrize(("pos", "v"), NUMBER_SAMPLE,
                         ids=[f"{p[0]}-{v}" for p, v in NUMBER_SAMPLE])
def test_a_sample_of_number_spellings(pos: tuple[str, str, tuple[str, str]], v: str,
                                      tmp_path: Path) -> None:
    _number_case(pos, v, tmp_path)

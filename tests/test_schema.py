"""The JSON Schemas: shipped, printed, named by every shipped file, and agreeing with the loaders.

Agreement: every shipped and good fixture file passes both the schema and the
loader; every bad fixture is refused by the loader, and one that the schema
accepts is refused for a reason listed in `SEMANTIC_CHECKS` (and so in
docs/yaml-reference.md). Every listed check is met by at least one fixture.
"""

from __future__ import annotations

import functools
import json
import os
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from click.testing import CliRunner

from helpers import ROOT
from incsym.cli import main
from incsym.errors import IncsymError, SpecError
from incsym.examples import root
from incsym.model import load_spec
from incsym.model.yamlsrc import load_located
from incsym.scenario import load_scenario
from incsym.schema import (
    KINDS,
    READINGS,
    SEMANTIC_CHECKS,
    STRICTER,
    Check,
    Kind,
    schema,
    schema_file,
    schema_text,
)
from incsym.schema.reference import render

jsonschema = pytest.importorskip("jsonschema")

SHIPPED = sorted(root().rglob("*.yaml"))
GOOD = sorted((ROOT / "tests" / "fixtures" / "good").rglob("*.yaml"))
BAD_SPECS = sorted((ROOT / "tests" / "fixtures" / "bad").glob("*.yaml"))
BAD_SCENARIOS = sorted((ROOT / "tests" / "fixtures" / "bad_scenarios").glob("*.yaml"))
#: Scenarios whose drive: block the drive loader refuses (tests/test_drive.py runs them).
BAD_DRIVES = sorted((ROOT / "tests" / "fixtures" / "bad_drive").glob("*.yaml"))
GOOD_TRACES = ROOT / "tests" / "fixtures" / "good" / "traces"
BAD_TRACES = sorted((ROOT / "tests" / "fixtures" / "bad_traces").glob("*.yaml"))
STOP = "specs/stop_sign.yaml"


def _kind(path: Path) -> Kind:
    """What a file is, by its folder: a scenario or a trace there, else a spec."""
    parts = path.parts
    if "scenarios" in parts or "bad_scenarios" in parts or "bad_drive" in parts:
        return "scenario"
    if "traces" in parts or "bad_traces" in parts:
        return "trace"
    return "spec"


def _trace_spec(path: Path) -> str:
    """The spec a trace fixture is played on: its ``# spec: FILE`` line (FILE relative to
    the fixture), else the stop sign."""
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if line.startswith("# spec: "):
            spec = path.parent / line.removeprefix("# spec: ")
            return os.path.relpath(spec, ROOT)
    return STOP


def _load(path: Path, kind: Kind) -> None:
    """Load `path` as the tools do; raises the loader's error."""
    if kind == "spec":
        load_spec(path.relative_to(ROOT))
    elif kind == "scenario" and "bad_drive" in path.parts:
        from incsym.drive.world import load_drive

        load_drive(path.relative_to(ROOT))
    elif kind == "scenario":
        load_scenario(path.relative_to(ROOT))
    else:
        from incsym.interchange import load_gr1
        from incsym.play.trace import load_trace

        load_trace(path, load_gr1(_trace_spec(path)))


def _errors(path: Path, kind: Kind) -> list[str]:
    """The schema's complaints about `path` as the YAML reader sees it."""
    instance: Any = load_located(path).plain()
    validator = jsonschema.Draft7Validator(schema(kind))
    return [e.message for e in validator.iter_errors(instance)]


def _message(exc: IncsymError) -> str:
    """The loader's message without its ``FILE:LINE: key.path:`` prefix."""
    return exc.message if isinstance(exc, SpecError) else str(exc)


def _check_of(kind: Kind, message: str) -> Check | None:
    for c in SEMANTIC_CHECKS:
        if c.files in (kind, "all") and any(re.search(p, message) for p in c.patterns):
            return c
    return None


@pytest.mark.parametrize("kind", KINDS)
def test_the_shipped_schema_is_the_generated_one_and_valid_draft_07(kind: Kind) -> None:
    jsonschema.Draft7Validator.check_schema(schema(kind))
    assert schema(kind)["$schema"] == "http://json-schema.org/draft-07/schema#"
    if os.environ.get("INCSYM_UPDATE_GOLDEN") == "1":  # pragma: no cover - maintenance
        schema_file(kind).write_text(schema_text(kind))
    assert schema_file(kind).read_text() == schema_text(kind)
    assert json.loads(schema_text(kind)) == schema(kind)


def test_incsym_schema_prints_and_writes_it(tmp_path: Path) -> None:
    for kind in KINDS:
        r = CliRunner().invoke(main, ["schema", kind])
        assert r.exit_code == 0 and r.stdout == schema_text(kind)
    out = tmp_path / "s" / "spec.schema.json"
    r = CliRunner().invoke(main, ["schema", "spec", "-o", str(out)])
    assert r.exit_code == 0 and r.stdout == f"wrote {out}\n"
    assert out.read_text() == schema_text("spec")
    r = CliRunner().invoke(main, ["schema", "rulebook"])
    assert r.exit_code == 2 and "'rulebook' is not one of 'spec', 'scenario', 'trace'" in r.stderr


def _modeline_target(path: Path) -> Path:
    first = path.read_text().split("\n", 1)[0]
    m = re.fullmatch(r"# yaml-language-server: \$schema=(\S+)", first)
    assert m, f"{path}: line 1 must name the schema"
    return path.parent / m.group(1)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.relative_to(root()).as_posix())
def test_every_shipped_file_names_its_schema_and_passes_it(path: Path) -> None:
    kind = _kind(path.relative_to(root()))
    target = _modeline_target(path)
    assert target.name == f"{kind}.schema.json"
    assert target.resolve() == schema_file(kind).resolve()
    # the checkout's links (specs/, scenarios/, schemas/) resolve it the same way
    linked = ROOT / path.relative_to(root())
    assert os.path.normpath(_modeline_target(linked)) == str(ROOT / "schemas" / target.name)
    assert (ROOT / "schemas" / target.name).read_text() == schema_text(kind)
    assert _errors(path, kind) == []
    _load(path, kind)


def test_the_schema_lines_resolve_in_copies_made_by_incsym_examples(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["examples", str(tmp_path)])
    assert r.exit_code == 0, r.output
    for kind in KINDS:
        assert (tmp_path / "schemas" / f"{kind}.schema.json").read_text() == schema_text(kind)
    for path in SHIPPED:
        copy = tmp_path / path.relative_to(root())
        target = _modeline_target(copy)
        assert os.path.normpath(target).startswith(str(tmp_path / "schemas"))
        assert target.read_text() == schema_text(_kind(copy.relative_to(tmp_path)))


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.stem)
def test_good_fixtures_pass_the_schema_and_the_loader(path: Path) -> None:
    kind = _kind(path.relative_to(ROOT))
    assert _errors(path, kind) == []
    _load(path, kind)


BAD = [*BAD_SPECS, *BAD_SCENARIOS, *BAD_DRIVES, *BAD_TRACES]


@functools.cache
def _outcome(path: Path) -> tuple[str, list[str] | None]:
    """The loader's refusal of a bad fixture, and the schema's complaints (None: the YAML
    reader refused it, so no schema applies; the loader reads with the same reader)."""
    kind = _kind(path.relative_to(ROOT))
    with pytest.raises(IncsymError) as refused:
        _load(path, kind)
    message = _message(refused.value)
    if _check_of(kind, message) is SEMANTIC_CHECKS[0]:
        with pytest.raises((SpecError, UnicodeDecodeError)):
            load_located(path).plain()
        return message, None
    return message, _errors(path, kind)


@pytest.mark.parametrize("path", BAD, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_a_bad_fixture_the_schema_accepts_breaks_a_listed_semantic_check(path: Path) -> None:
    kind = _kind(path.relative_to(ROOT))
    message, complaints = _outcome(path)
    if complaints is None or complaints:
        return
    assert _check_of(kind, message) is not None, (
        f"the schema accepts {path.name}, but the loader refuses it for a reason that "
        f"SEMANTIC_CHECKS does not list: {message}")


def test_every_listed_semantic_check_is_met_by_a_fixture() -> None:
    met: set[int] = set()
    for path in BAD:
        message, complaints = _outcome(path)
        check = _check_of(_kind(path.relative_to(ROOT)), message)
        if not complaints and check is not None:
            met.add(SEMANTIC_CHECKS.index(check))
    assert [c.rule for i, c in enumerate(SEMANTIC_CHECKS) if i not in met] == []


def _expected(path: Path) -> str:
    first = path.read_text().split("\n", 1)[0]
    assert first.startswith("# expect: Error: "), path
    return first.removeprefix("# expect: ")


@pytest.mark.parametrize("path", BAD_SCENARIOS, ids=lambda p: p.stem)
def test_bad_scenarios_print_the_expected_line(path: Path, tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["compare", str(path.relative_to(ROOT)), "--out",
                                  str(tmp_path / "out")])
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr.rstrip("\n") == _expected(path)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("path", BAD_TRACES, ids=lambda p: p.stem)
def test_bad_traces_print_the_expected_line(path: Path, tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["play", _trace_spec(path), "--trace",
                                  str(path.relative_to(ROOT))])
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr.rstrip("\n") == _expected(path)


def test_the_yaml_reference_is_generated_from_the_schemas() -> None:
    doc = ROOT / "docs" / "yaml-reference.md"
    text = doc.read_text()
    if os.environ.get("INCSYM_UPDATE_GOLDEN") == "1":  # pragma: no cover - maintenance
        doc.write_text(render(text))
        text = doc.read_text()
    assert text == render(text)
    for name in ("spec-keys", "scenario-keys", "trace-keys", "semantic-checks", "stricter",
                 "yaml-readings"):
        assert f"<!-- generated: {name} -->" in text
    for c in SEMANTIC_CHECKS:
        assert c.rule in text


def _yaml_blocks(path: Path) -> list[str]:
    return re.findall(r"```yaml\n(.*?)```", path.read_text(), re.S)


def _valid(text: str, kind: Kind) -> None:
    from incsym.model.yamlsrc import load_located_text

    instance = load_located_text(text, "<doc>").plain()
    validator = jsonschema.Draft7Validator(schema(kind))
    assert [e.message for e in validator.iter_errors(instance)] == []


def test_the_guide_short_reference_is_a_spec_both_accept() -> None:
    from incsym.model import load_spec_text

    readme = (ROOT / "docs" / "guide.md").read_text()
    section = readme[readme.index("## The YAML model (short reference)"):]
    text = re.search(r"```yaml\n(.*?)```", section, re.S)
    assert text is not None
    _valid(text.group(1), "spec")
    spec = load_spec_text(text.group(1))
    for key in ("define", "description", "initial", "guaranteed", "weight", "constraints"):
        assert key in text.group(1)
    assert spec.description and spec.perception.initial == "empty"


def test_the_reference_examples_are_files_both_accept(tmp_path: Path) -> None:
    from incsym.interchange import load_gr1
    from incsym.model import load_spec_text
    from incsym.play.trace import load_trace
    from incsym.translate import translate

    modeline, spec, sc, dyn, trace, plain, *rest = _yaml_blocks(
        ROOT / "docs" / "yaml-reference.md")
    assert rest == [] and modeline.startswith("# yaml-language-server: $schema=")
    # the dynamics example: each tree's entry in the shipped scenario of its spec
    for tree, body in yaml.safe_load(dyn)["dynamics"].items():
        name = {"light": "traffic_light_cycle", "crossing": "pedestrian_crossing"}[tree]
        doc = yaml.safe_load((ROOT / "scenarios" / f"{name}.yaml").read_text())
        doc["dynamics"] = {tree: body}
        doc["spec"] = str(ROOT / "specs" / f"{name}.yaml")
        _valid(yaml.safe_dump(doc), "scenario")
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(doc))
        assert load_scenario(tmp_path / f"{name}.yaml").dynamics[tree] is not None
    _valid(spec, "spec")
    load_spec_text(spec)
    _valid(sc, "scenario")
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "traffic_light.yaml").write_text(
        (ROOT / "specs" / "traffic_light.yaml").read_text())
    (tmp_path / "scenarios" / "sc.yaml").write_text(sc)
    assert load_scenario(tmp_path / "scenarios" / "sc.yaml").name == "traffic_light"
    _valid(trace, "trace")
    (tmp_path / "t.yaml").write_text(trace)
    assert len(load_trace(tmp_path / "t.yaml", translate(load_spec(STOP), "incremental"))) == 3
    # the trace of an imported spec, on a gr1c file that declares the variables it names
    _valid(plain, "trace")
    (tmp_path / "plain.yaml").write_text(plain)
    imported = load_gr1(GOOD_TRACES / "imported.spc")
    assert "ENV: request level [0,2];" in (GOOD_TRACES / "imported.spc").read_text()
    steps = load_trace(tmp_path / "plain.yaml", imported)
    assert [{imported.variables[v].shown: x for v, x in st.items()} for st in steps] == [
        {"request": False, "level": 0}, {"request": True, "level": 2},
        {"request": False, "level": 1}]


def _stop_sign_with(old: str, new: str) -> str:
    text = (ROOT / STOP).read_text()
    assert text.count(old) == 1, old
    return text.replace(old, new)


#: a spec with a long straight road, for distance keys up to 10
LONG_ROAD = """name: long_road
trees: [{name: thing, root: r}]
perception: {horizon: 10, resolution: {KEY: 0}}
layout: {straight: 10}
actions: {names: [go], stationary: "false"}
rules: {}
"""

#: per entry of STRICTER: each form it names (in backticks), as a whole file of its kind
STRICTER_EXAMPLES: list[dict[str, tuple[Kind, str]]] = [
    {"layout: {straight: N, target: c}": (
        "spec", _stop_sign_with("layout:\n  straight: 5\n",
                                "layout:\n  straight: 5\n  target: c0\n"))},
    {"description": ("trace", "description: 5\nsteps:\n  - {}\n")},
]


@pytest.mark.parametrize(("what", "examples"),
                         list(zip([w for w, _ in STRICTER], STRICTER_EXAMPLES, strict=True)),
                         ids=["layout", "description"])
def test_each_stricter_example_is_loaded_but_refused_by_the_schema(
        what: str, examples: dict[str, tuple[Kind, str]], tmp_path: Path) -> None:
    from incsym.model import load_spec_text
    from incsym.model.yamlsrc import load_located_text
    from incsym.play.trace import load_trace
    from incsym.translate import translate

    assert set(examples) == set(re.findall(r"`([^`]+)`", what)), "an example of every form"
    for form, (kind, text) in examples.items():
        if kind == "spec":
            load_spec_text(text)
        else:
            (tmp_path / "t.yaml").write_text(text)
            load_trace(tmp_path / "t.yaml", translate(load_spec(STOP), "incremental"))
        instance = load_located_text(text, "<example>").plain()
        complaints = list(jsonschema.Draft7Validator(schema(kind)).iter_errors(instance))
        assert complaints, f"the schema accepts {form}"


@pytest.mark.parametrize(("text", "yaml11", "yaml12", "instead"), READINGS,
                         ids=[r[0] for r in READINGS])
def test_values_yaml_11_and_12_read_differently_are_refused(text: str, yaml11: object,
                                                            yaml12: object, instead: str) -> None:
    """Issue 23, row 6: `horizon: 010` was read as 8, `0x0A` as 10, `1_000` as 1000 without a
    word; now each is refused, naming both readings."""
    import datetime

    from incsym.model.yamlsrc import load_located_text
    from incsym.model.yamlsrc import yaml12 as read12

    got = yaml.safe_load(f"v: {text}\n")["v"]
    if yaml11 == "a date":
        assert isinstance(got, datetime.date)
    else:
        assert (type(got), got) == (type(yaml11), yaml11)
    assert (type(read12(text)), read12(text)) == (type(yaml12), yaml12)
    with pytest.raises(SpecError) as caught:
        load_located_text(f"v: {text}\n", "<value>")
    assert str(caught.value).startswith(f'<value>:1: v: "{text}" is ')
    for written in re.findall(r"`([^`]+)`", instead):
        both = load_located_text(f"v: {written}\n", "<value>").plain()["v"]
        assert _same(both, yaml.safe_load(f"v: {written}")["v"]), written
        if not written.startswith("'"):
            assert _same(both, read12(written)), written


def _same(a: object, b: object) -> bool:
    return type(a) is type(b) and a == b


def test_the_reference_examples_of_those_values_hold(tmp_path: Path) -> None:
    from incsym.model.yamlsrc import yaml12

    sc = (ROOT / "scenarios" / "yield_sign.yaml").read_text()
    assert "trials: 100" in sc
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "specs").mkdir()
    spec = (ROOT / "specs" / "yield_sign.yaml").read_text()
    (tmp_path / "specs" / "yield_sign.yaml").write_text(spec)
    (tmp_path / "scenarios" / "octal.yaml").write_text(sc.replace("trials: 100", "trials: 010"))
    with pytest.raises(SpecError, match=r'trials: "010" is the number 8 to YAML 1.1 and the '
                       r"number 10 to YAML 1.2 \(editors\), so incsym does not guess: write 8 "
                       r"or 10 in decimal, or quote it for the text$"):
        load_scenario(tmp_path / "scenarios" / "octal.yaml")
    assert yaml12("010") == 10
    from incsym.model import load_spec_text

    text = _stop_sign_with("horizon: 5\n", "horizon: 5e0\n")
    message = ('perception.horizon: "5e0" is text to YAML 1.1 and the number 5.0 to YAML 1.2 '
               "(editors), so incsym does not guess: write 5.0 in decimal, or quote it for "
               "the text")
    with pytest.raises(SpecError, match=re.escape(message) + "$"):
        load_spec_text(text)
    doc = (ROOT / "docs" / "yaml-reference.md").read_text()
    assert message in doc.replace("\n", " ")

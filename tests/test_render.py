"""Tree figures: YAML symbols as labels, no overlapping boxes, graphviz `dot` or the tidy layout."""

from __future__ import annotations

import itertools
import os
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import ROOT, SPECS, UNREALIZABLE
from incsym.cli import main
from incsym.model import load_spec, load_spec_text
from incsym.model.spec import Spec
from incsym.present.tree import (
    dot_program,
    node_text,
    scenario_probabilities,
    tree_dot,
    tree_figure,
    write_tree,
)
from incsym.scenario import load_scenario

SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))


def _boxes(spec: Spec, probs: dict[str, float] | None) -> tuple[Any, dict[str, Any], list[Any]]:
    """The figure, each node's box and every other text's extent (pixels), drawn."""
    fig, artists = tree_figure(spec, probs)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = {n: a.get_bbox_patch().get_window_extent(renderer) for n, a in artists.items()}
    others = [t.get_window_extent(renderer) for t in fig.axes[0].texts
              if (t.get_gid() or "").startswith(("title-", "level-"))]
    assert len(others) == sum(1 + len(t.levels) for t in spec.trees)
    return fig, boxes, others


def _apart(a: Any, b: Any) -> bool:
    return a.x1 <= b.x0 or b.x1 <= a.x0 or a.y1 <= b.y0 or b.y1 <= a.y0


def _check_layout(spec: Spec, probs: dict[str, float] | None = None) -> None:
    import matplotlib.pyplot as plt

    fig, boxes, others = _boxes(spec, probs)
    try:
        assert set(boxes) == {n for t in spec.trees for n in t.nodes}
        for (m, a), (n, b) in itertools.combinations(boxes.items(), 2):
            assert _apart(a, b), f"the boxes of {m} and {n} overlap"
        for n, a in boxes.items():
            for o in others:
                assert _apart(a, o), f"the box of {n} overlaps a title or level name"
        w, h = fig.canvas.get_width_height()
        for n, a in boxes.items():
            assert a.x0 >= 0 and a.x1 <= w and a.y0 >= 0 and a.y1 <= h, f"{n} is cut off"
        for t in spec.trees:
            for a in t.nodes:
                for c in t.children[a]:
                    assert boxes[c].y1 < boxes[a].y0, f"{c} is not below its parent {a}"
    finally:
        plt.close(fig)


@pytest.mark.parametrize("path", SPECS + UNREALIZABLE, ids=lambda p: p.stem)
def test_no_two_label_boxes_meet_on_any_shipped_tree(path: Path) -> None:
    _check_layout(load_spec(path.relative_to(ROOT)))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_no_two_label_boxes_meet_with_probabilities(path: Path) -> None:
    sc = load_scenario(path)
    probs = {n: p for t in sc.spec.trees for n, p in sc.node_probability(t).items()}
    _check_layout(sc.spec, probs)


def _spec_with(children: str, levels: int) -> Spec:
    names = ", ".join(f"l{i}" for i in range(levels))
    return load_spec_text(f"""name: wide
trees:
  - name: thing
    root: r
    levels: [{names}]
    children:
{children}
perception: {{horizon: 2, resolution: {{2: 0}}}}
actions: {{names: [go], stationary: "false"}}
rules: {{}}
""")


def test_no_overlap_on_uneven_trees_with_long_and_short_names() -> None:
    # a long leaf beside a deep narrow subtree, and a wide parent over narrow children
    _check_layout(_spec_with("""      r: [a_very_long_symbol_name_indeed, b, c]
      b: [b1]
      b1: [b2, an_even_longer_symbol_name_down_here]
      c: [c_parent_with_a_long_name_over_two_kids]
      c_parent_with_a_long_name_over_two_kids: [x, y]""", 4))


def test_labels_are_the_yaml_symbols() -> None:
    import matplotlib.pyplot as plt

    spec = load_spec("specs/traffic_signs.yaml")
    fig, artists = tree_figure(spec)
    try:
        assert {n: a.get_text() for n, a in artists.items()} == {n: n for n in spec.symbols}
        assert artists["crossroads_minor_road"].get_text() == "crossroads_minor_road"
        texts = [t.get_text() for t in fig.axes[0].texts]
        assert "crossroads minor road" not in texts
        assert [t for t in texts if t in ("presence", "colour", "shape", "exact")] == \
            ["presence", "colour", "shape", "exact"]
    finally:
        plt.close(fig)
    assert node_text("stop_sign", {"stop_sign": 0.125}) == "stop_sign\nP=0.125"


def _no_dot(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    empty = tmp_path / "empty-path"
    empty.mkdir(exist_ok=True)
    monkeypatch.setenv("PATH", str(empty))


def test_tidy_figures_are_byte_stable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _no_dot(monkeypatch, tmp_path)
    spec = load_spec("specs/traffic_signs.yaml")
    for ext in ("png", "svg"):
        a, b = tmp_path / f"a.{ext}", tmp_path / f"b.{ext}"
        assert write_tree(spec, a) == "tidy"
        write_tree(spec, b, layout="tidy")
        assert a.read_bytes() == b.read_bytes()
    assert 'id="node-crossroads_minor_road"' in (tmp_path / "a.svg").read_text()


def _fake_dot(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, body: str) -> Path:
    """A `dot` on PATH that records its arguments and input and runs `body`."""
    bindir = tmp_path / "bin"
    bindir.mkdir()
    dot = bindir / "dot"
    dot.write_text(f"#!/bin/sh\necho \"$@\" > {tmp_path}/dot.args\ncat > {tmp_path}/dot.in\n"
                   f"{body}\n")
    dot.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ['PATH']}")
    return dot


def test_graphviz_dot_draws_when_it_is_installed(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    _fake_dot(tmp_path, monkeypatch, "printf '<svg>drawn by dot</svg>'")
    out = tmp_path / "t.svg"
    r = CliRunner().invoke(main, ["tree", "specs/traffic_signs.yaml", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert r.stdout == f"wrote {out} (dot layout)\n"
    assert out.read_text() == "<svg>drawn by dot</svg>"
    assert (tmp_path / "dot.args").read_text() == "-Tsvg\n"
    assert (tmp_path / "dot.in").read_text() == tree_dot(load_spec("specs/traffic_signs.yaml"))
    # --layout tidy never asks dot
    (tmp_path / "dot.args").unlink()
    png = tmp_path / "t.png"
    r = CliRunner().invoke(main, ["tree", "specs/traffic_signs.yaml", "-o", str(png),
                                  "--layout", "tidy"])
    assert r.stdout == f"wrote {png} (tidy layout)\n"
    assert png.read_bytes()[:4] == b"\x89PNG" and not (tmp_path / "dot.args").exists()


def test_a_failing_dot_is_one_error_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    dot = _fake_dot(tmp_path, monkeypatch, "echo 'Error: syntax error in line 3' >&2; exit 1")
    out = tmp_path / "t.png"
    r = CliRunner().invoke(main, ["tree", "specs/stop_sign.yaml", "-o", str(out)])
    assert r.exit_code == 2
    assert r.stderr == (f"Error: {dot} -Tpng failed (exit 1): Error: syntax error in line 3; "
                        "try --layout tidy\n")
    assert not out.exists()


def test_layout_dot_without_graphviz_is_refused(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    _no_dot(monkeypatch, tmp_path)
    r = CliRunner().invoke(main, ["tree", "specs/stop_sign.yaml", "-o",
                                  str(tmp_path / "t.svg"), "--layout", "dot"])
    assert r.exit_code == 2
    assert r.stderr == ('Error: graphviz "dot" is not on PATH; install graphviz (e.g. apt-get '
                        "install graphviz) or use --layout tidy\n")
    r = CliRunner().invoke(main, ["tree", "specs/stop_sign.yaml", "-o",
                                  str(tmp_path / "t.svg")])
    assert r.exit_code == 0 and r.stdout.endswith("(tidy layout)\n")


@pytest.mark.skipif(dot_program() is None, reason="graphviz dot is not installed")
@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_real_graphviz_labels_every_node_with_its_symbol(path: Path, tmp_path: Path) -> None:
    spec = load_spec(path.relative_to(ROOT))
    out = tmp_path / "t.svg"
    assert write_tree(spec, out, layout="dot") == "dot"
    svg = out.read_text()
    for n in spec.symbols:
        assert f">{n}</text>" in svg


def _leaf_sum(spec: Spec, scenario: Path) -> dict[str, float]:
    """P(node) from the scenario's YAML: the ground-truth probabilities of the leaves below."""
    import yaml

    truth = yaml.safe_load(scenario.read_text())["ground_truth"]
    out: dict[str, float] = {}
    for t in spec.trees:
        def below(n: str, t: Any = t) -> float:
            kids = t.children[n]
            return sum(below(c) for c in kids) if kids else float(truth[t.name].get(n, 0.0))
        out.update({n: below(n) for n in t.nodes})
    return out


# stop_sign.yaml is case study I's deterministic world (P = 1 for its one leaf): nothing
# to label between 0 and 1
@pytest.mark.parametrize("path", [p for p in SCENARIOS if p.stem != "stop_sign"],
                         ids=lambda p: p.stem)
def test_probability_labels_are_the_scenarios_total_probabilities(path: Path) -> None:
    import matplotlib.pyplot as plt

    sc = load_scenario(path)
    want = _leaf_sum(sc.spec, path)
    assert any(0 < p < 1 for p in want.values())
    fig, artists = tree_figure(sc.spec, scenario_probabilities(sc.spec, path))
    try:
        assert {n: a.get_text() for n, a in artists.items()} == {
            n: f"{n}\nP={p:.3g}" for n, p in want.items()}
    finally:
        plt.close(fig)
    dot = tree_dot(sc.spec, scenario_probabilities(sc.spec, path))
    for n, p in want.items():
        assert f'label="{n}\\nP={p:.3g}"' in dot


def test_probabilities_of_another_spec_are_refused() -> None:
    r = CliRunner().invoke(main, ["tree", "specs/stop_sign.yaml", "--probabilities",
                                  "scenarios/yield_sign.yaml"])
    assert r.exit_code == 2
    assert r.stderr == ('Error: scenarios/yield_sign.yaml: spec: the scenario is for spec '
                        '"yield_sign", which lacks symbol "sign_red" of specs/stop_sign.yaml\n')


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_each_parent_is_centred_over_its_children(path: Path) -> None:
    import matplotlib.pyplot as plt

    spec = load_spec(path.relative_to(ROOT))
    fig, boxes, _ = _boxes(spec, None)
    try:
        for t in spec.trees:
            for n in t.nodes:
                kids = t.children[n]
                if not kids:
                    continue
                first, last = boxes[kids[0]], boxes[kids[-1]]
                below = (first.x0 + first.x1 + last.x0 + last.x1) / 4
                assert (boxes[n].x0 + boxes[n].x1) / 2 == pytest.approx(below, abs=0.5), n
    finally:
        plt.close(fig)


def test_figure_files_carry_no_date_or_tool_version(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    import matplotlib

    _no_dot(monkeypatch, tmp_path)
    spec = load_spec("specs/traffic_signs.yaml")
    for ext in ("svg", "png"):
        out = tmp_path / f"t.{ext}"
        assert write_tree(spec, out) == "tidy"
        data = out.read_bytes()
        for word in (b"Matplotlib v", b"matplotlib.org", matplotlib.__version__.encode(),
                     b"<dc:date>", b"Software"):
            assert word not in data, (ext, word)


def test_a_tree_can_be_written_as_pdf_and_the_bytes_are_stable(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from incsym.cli import main

    for name in ("a.pdf", "b.pdf"):
        r = CliRunner().invoke(main, ["tree", "specs/traffic_signs.yaml", "-o",
                                      str(tmp_path / name), "--layout", "tidy"])
        assert r.exit_code == 0, r.output
    data = (tmp_path / "a.pdf").read_bytes()
    assert data.startswith(b"%PDF-") and data == (tmp_path / "b.pdf").read_bytes()
    assert b"CreationDate" not in data and b"Matplotlib" not in data

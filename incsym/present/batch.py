"""What `incsym batch` prints and writes: progress lines, the table, JUnit XML, JSON."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

from incsym import __version__
from incsym.batch.discover import Skipped
from incsym.batch.item import ItemResult


def _one_line(text: str) -> str:
    return " ".join(text.split())


def progress_line(done: int, total: int, r: ItemResult) -> str:
    """One line per finished item: `[3/9] ok    specs/stop_sign.yaml  0.71s`."""
    width = len(str(total))
    head = f"[{done:>{width}}/{total}] {'ok  ' if r.ok else 'FAIL'}  {r.item.shown}"
    fails = [c for c in r.cases if not c.ok]
    tail = f"  {r.seconds:.2f}s"
    if fails:
        first = fails[0]
        tail += f"  {first.name}: {_one_line(first.reason)[:160]}"
    return head + tail


def table(results: list[ItemResult], verbose: bool = False) -> str:
    """The summary: one row per testcase, the reasons of the failed ones, the counts."""
    rows = [(c, r) for r in results for c in r.cases]
    if not rows:
        return "no items\n"
    w = max(len(r.item.shown) for _, r in rows)
    we = max(len(c.expected) for c, _ in rows)
    lines = []
    for c, r in rows:
        exp = c.expected if len(c.expected) <= 40 else c.expected[:37] + "..."
        lines.append(f"{'ok  ' if c.ok else 'FAIL'}  {r.item.shown:<{w}}  {c.name:<11}  "
                     f"expected {exp:<{min(we, 40)}}  got {c.got}  {c.seconds:.3f}s")
        if not c.ok:
            lines.append(f"      because {_one_line(c.reason)}")
            if verbose and c.detail:
                lines += [f"      {x}" for x in c.detail.splitlines()]
    n_ok = sum(c.ok for c, _ in rows)
    n_items = sum(r.ok for r in results)
    lines.append(f"{n_ok} of {len(rows)} testcases as expected ({n_items} of {len(results)} "
                 "items)")
    return "\n".join(lines) + "\n"


def failure_summary(results: list[ItemResult]) -> str:
    """The last line's text when some item failed."""
    bad = [r for r in results if not r.ok]
    names = ", ".join(f"{r.item.shown} ({', '.join(c.name for c in r.cases if not c.ok)})"
                      for r in bad[:5])
    more = f" and {len(bad) - 5} more" if len(bad) > 5 else ""
    return (f"{len(bad)} of {len(results)} items did not meet their expectations: "
            f"{names}{more}")


def junit_xml(results: list[ItemResult], seconds: float) -> str:
    """JUnit XML: one testsuite, one testcase per item and variant (`classname` the file)."""
    cases = [(c, r) for r in results for c in r.cases]
    failures = sum(1 for c, _ in cases if not c.ok and c.kind == "failure")
    errors = sum(1 for c, _ in cases if not c.ok and c.kind != "failure")
    counts = {"tests": str(len(cases)), "failures": str(failures), "errors": str(errors),
              "skipped": "0", "time": f"{seconds:.3f}"}
    top = ET.Element("testsuites", {"name": "incsym batch", **counts})
    suite = ET.SubElement(top, "testsuite", {"name": "incsym batch", **counts})
    for c, r in cases:
        tc = ET.SubElement(suite, "testcase", {"classname": r.item.shown, "name": c.name,
                                               "file": r.item.shown,
                                               "time": f"{c.seconds:.3f}"})
        if not c.ok:
            tag = "failure" if c.kind == "failure" else "error"
            el = ET.SubElement(tc, tag, {"message": _one_line(c.reason), "type": c.got})
            el.text = c.reason + (f"\n{c.detail}" if c.detail else "")
    ET.indent(top)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(top, "unicode") + "\n"


def batch_json(results: list[ItemResult], skipped: list[Skipped], seconds: float) -> str:
    """The JSON report: every item with its testcases, the skipped files, the counts."""
    payload: dict[str, Any] = {
        "incsym_version": __version__,
        "ok": all(r.ok for r in results),
        "items": [{"path": r.item.shown, "kind": r.item.kind, "ok": r.ok,
                   "seconds": round(r.seconds, 3),
                   "testcases": [c.to_json() for c in r.cases],
                   **({"stats": r.stats} if r.stats else {})} for r in results],
        "skipped": [{"path": s.shown, "why": s.why} for s in skipped],
        "summary": {"items": len(results), "items_failed": sum(not r.ok for r in results),
                    "testcases": sum(len(r.cases) for r in results),
                    "testcases_failed": sum(not c.ok for r in results for c in r.cases),
                    "seconds": round(seconds, 3)},
    }
    from incsym.jsondoc import dumps

    return dumps("batch", payload)

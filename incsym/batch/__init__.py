"""`incsym batch`: every spec and scenario of a rulebook, judged against its expectations.

* `discover.py`: which files are specs and which are scenarios (by content).
* `item.py`: one item's job (`run_item`) and its verdicts (`Case`, `ItemResult`).
* `run.py`: items on forked processes, with a per-item time limit (`run_items`).
* `report.py`: progress lines, the summary table, JUnit XML and JSON.
"""

from __future__ import annotations

from incsym.batch.discover import Item, Skipped, default_paths, discover
from incsym.batch.item import BAD_INPUT, Case, ItemResult, run_item
from incsym.batch.report import batch_json, failure_summary, junit_xml, progress_line, table
from incsym.batch.run import run_items

__all__ = ["BAD_INPUT", "Case", "Item", "ItemResult", "Skipped", "batch_json", "default_paths",
           "discover", "failure_summary", "junit_xml", "progress_line", "run_item", "run_items",
           "table"]

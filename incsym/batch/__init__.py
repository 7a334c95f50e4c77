"""`incsym batch`: every spec and scenario of a rulebook, judged against its expectations.

* `discover.py`: which files are specs and which are scenarios (by content).
* `item.py`: one item's job (`run_item`) and its verdicts (`Case`, `ItemResult`).
* `run.py`: items on forked processes, with a per-item time limit (`run_items`).

What the command prints and writes (progress lines, the table, JUnit XML,
JSON) is `incsym.present.batch`.
"""

from __future__ import annotations

from incsym.batch.discover import Item, Skipped, default_paths, discover
from incsym.batch.item import BAD_INPUT, Case, ItemResult, run_item
from incsym.batch.run import run_items

__all__ = ["BAD_INPUT", "Case", "Item", "ItemResult", "Skipped", "default_paths", "discover",
           "run_item", "run_items"]

"""The JSON contracts: one envelope for every JSON document incsym writes or prints.

Every document is an object whose first two keys are ``format_version`` (an
integer, `FORMAT_VERSION`, raised when a field changes meaning or goes away;
new fields may appear within a version) and ``command`` (the incsym command
that wrote it). A command that takes several inputs lists one entry per
input under ``results``, also for one input. Each document's fields are
documented in docs/json.md.
"""

from __future__ import annotations

import json
from typing import Any

FORMAT_VERSION = 1


def document(command: str, payload: dict[str, Any]) -> dict[str, Any]:
    """`payload` in the envelope: ``format_version`` and ``command`` first."""
    return {"format_version": FORMAT_VERSION, "command": command, **payload}


def dumps(command: str, payload: dict[str, Any], indent: int | None = 2) -> str:
    """The document of `command` as JSON text, ending in a newline."""
    return json.dumps(document(command, payload), indent=indent) + "\n"


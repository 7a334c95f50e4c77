"""The JSON Schemas (draft-07) of `incsym serve`'s messages: a request line and its answer.

The protocol itself is described in `incsym.play.serve` and docs/deploy.md.
"""

from __future__ import annotations

import json
from typing import Any, Literal

from incsym.names import IDENT_RE

DRAFT = "http://json-schema.org/draft-07/schema#"
Message = Literal["serve-request", "serve-answer"]
MESSAGES: tuple[Message, ...] = ("serve-request", "serve-answer")

_IDENT = IDENT_RE.pattern
_NODE_AT_CELL = {"type": "string", "pattern": f"^none$|^{_IDENT}@{_IDENT}$",
                 "description": "node@cell (the most refined node known, and its cell), or "
                 "none"}
_VALUE = {"type": ["boolean", "integer"],
          "description": "an environment variable's value (a gr1c or slugs spec)"}


def _request() -> dict[str, Any]:
    return {
        "$schema": DRAFT, "title": "incsym serve request",
        "description": "One line of JSON: one perception in the spec's terms, as a step of "
        "an `incsym play` trace. An omitted slot is none, an omitted Boolean false, an "
        "omitted integer its range's low end. A line that does not fit gets an answer with "
        "status error, and the server goes on.",
        "anyOf": [
            {"title": "{slot: node@cell} (a YAML spec)", "type": "object",
             "propertyNames": {"title": "object slot"}, "additionalProperties": _NODE_AT_CELL},
            {"title": "{variable: value} (a gr1c or slugs spec)", "type": "object",
             "propertyNames": {"title": "environment variable"},
             "additionalProperties": _VALUE},
        ]}


def _answer() -> dict[str, Any]:
    knowledge = {"description": "the perception the controller's state holds (the last one "
                 "answered), as in the request; null before the first answer",
                 "anyOf": [{"type": "object", "additionalProperties": _NODE_AT_CELL},
                           {"type": "object", "additionalProperties": _VALUE},
                           {"type": "null"}]}
    broken = {"type": "object", "additionalProperties": False,
              "required": ["part", "formula", "origin", "text"], "properties": {
                  "part": {"enum": ["env_init", "env_safety"],
                           "description": "env_init at the first step, env_safety after"},
                  "formula": {"type": "string", "description": "the GR(1) conjunct"},
                  "text": {"type": "string", "description": "its origin, as one line"},
                  "origin": {"type": "object", "description": "where it comes from in the "
                             "spec: kind, name, detail, file, line"}}}
    monitor = {"type": "object", "additionalProperties": False,
               "required": ["verdict", "broken"], "properties": {
                   "verdict": {"enum": ["ok", "violation", "no_answer"],
                               "description": "ok: the perception keeps the environment "
                               "assumptions; violation: it breaks those in broken"},
                   "broken": {"type": "array", "items": broken}}}
    answered = {
        "type": "object", "additionalProperties": False,
        "required": ["status", "step", "knowledge", "actions", "goal", "monitor"],
        "properties": {
            "status": {"enum": ["ok", "violation", "no_answer"],
                       "description": "ok: the controller answered; violation or no_answer: "
                       "it did not, and its state is unchanged (the fields below are the last "
                       "answer's, held)"},
            "step": {"type": "integer", "minimum": 0,
                     "description": "the number of this step of the session (from 0); a "
                     "refused perception does not advance it"},
            "perception": {**knowledge, "description": "the refused perception (not with "
                           "status ok)"},
            "knowledge": knowledge,
            "actions": {"type": ["array", "null"], "items": {"type": "string"},
                        "description": "the actions taken (Boolean system variables that are "
                        "true), in the spec's order"},
            "system": {"type": "object", "additionalProperties": _VALUE,
                       "description": "every system variable's value (gr1c and slugs specs)"},
            "goal": {"type": ["integer", "null"], "minimum": 0,
                     "description": "the goal counter: which system liveness goal is pursued"},
            "monitor": monitor,
        }}
    failed = {"type": "object", "additionalProperties": False, "required": ["status", "error"],
              "properties": {"status": {"const": "error"},
                             "error": {"type": "string", "description": "what is wrong with "
                                       "the request line; nothing changed"}}}
    return {"$schema": DRAFT, "title": "incsym serve answer",
            "description": "One line of JSON answering one request line.",
            "anyOf": [answered, failed]}


def message_schema(kind: Message) -> dict[str, Any]:
    """The JSON Schema of an `incsym serve` message."""
    return _request() if kind == "serve-request" else _answer()


def message_schema_text(kind: Message) -> str:
    return json.dumps(message_schema(kind), indent=2) + "\n"

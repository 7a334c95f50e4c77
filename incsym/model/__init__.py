"""The validated YAML model: refinement trees, perception, layout, actions, rules."""

from incsym.model.loader import load_spec, load_spec_text
from incsym.model.spec import (
    Actions,
    Layout,
    Perception,
    Rule,
    Settings,
    Spec,
    Tree,
)

__all__ = [
    "Actions",
    "Layout",
    "Perception",
    "Rule",
    "Settings",
    "Spec",
    "Tree",
    "load_spec",
    "load_spec_text",
]

"""`Origin`: where a formula of a GR(1) spec comes from (its own module, so the
translation's helpers can name it without importing `translate.gr1`)."""

from __future__ import annotations

from dataclasses import dataclass

from incsym.errors import Location


@dataclass(frozen=True)
class Origin:
    """Where a formula comes from: kind, name and YAML location."""

    # rule | tree | perception | layout | actions | domain | movement | dynamic (YAML);
    # source (a formula of an imported file) | monitor (its auxiliary variable)
    kind: str
    name: str
    loc: Location | None = None
    detail: str = ""

    def __str__(self) -> str:
        where = f" ({self.loc.file}:{self.loc.line})" if self.loc is not None else ""
        detail = f": {self.detail}" if self.detail else ""
        kind = "" if self.kind == "source" else f"{self.kind} "
        return f"{kind}{self.name}{detail}{where}"

    def to_json(self) -> dict[str, object]:
        return {
            "kind": self.kind,
            "name": self.name,
            "detail": self.detail,
            "file": self.loc.file if self.loc else None,
            "line": self.loc.line if self.loc else None,
        }

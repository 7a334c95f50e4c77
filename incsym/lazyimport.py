"""Import dd.cudd without paying for networkx.

`dd._utils` (imported by dd.cudd) imports networkx at load, about 0.1 s, a
third of an `incsym synth` process, for one pure-Python helper
(`dd.bdd.to_nx`) that incsym never calls. `import_cudd` imports dd.cudd with
networkx refused to that import alone, in that thread alone (a meta path
finder; dd then keeps ``_nx = None``, its documented "networkx missing"
state), and then hands dd a stand-in (`OnFirstUse`) that imports networkx
normally on its first attribute access, so `dd.bdd.to_nx` still works.
Nothing else changes: `sys.modules` never holds a stand-in or a None, other
threads import networkx as usual meanwhile, and incsym's own users of
networkx (`sim.simulate`, `model.loader`'s cycle report, omega) import the
real module. dd is pinned (pyproject.toml); tests check that a synthesis
leaves networkx unloaded and that dd's networkx helper still works.
"""

from __future__ import annotations

import importlib
import importlib.abc
import sys
import threading
import types
from collections.abc import Sequence
from typing import Any

_LOCK = threading.Lock()


class OnFirstUse(types.ModuleType):
    """Stands for a module that is imported (normally) when an attribute is first read."""

    def __getattr__(self, attr: str) -> Any:
        return getattr(importlib.import_module(self.__name__), attr)


class _Refuse(importlib.abc.MetaPathFinder):
    """Refuses `name` to imports in one thread; every other import goes on as usual."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.thread = threading.get_ident()

    def find_spec(self, fullname: str, path: Sequence[str] | None,
                  target: types.ModuleType | None = None) -> None:
        if fullname == self.name and threading.get_ident() == self.thread:
            raise ModuleNotFoundError(f"{fullname} is not loaded while dd.cudd is imported",
                                      name=fullname)
        return None


def import_cudd() -> types.ModuleType:
    """`dd.cudd`, imported without loading networkx (see the module docstring)."""
    done = sys.modules.get("dd.cudd")
    if done is not None:
        return done
    with _LOCK:
        if "networkx" in sys.modules or "dd._utils" in sys.modules:
            return importlib.import_module("dd.cudd")
        refuse = _Refuse("networkx")
        sys.meta_path.insert(0, refuse)
        try:
            cudd = importlib.import_module("dd.cudd")
        finally:
            sys.meta_path.remove(refuse)
        utils = sys.modules.get("dd._utils")
        if utils is not None and getattr(utils, "_nx", False) is None:
            utils._nx = OnFirstUse("networkx")  # type: ignore[attr-defined]
        return cudd

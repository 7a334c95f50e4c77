"""Import dd.cudd without paying for networkx.

`dd._utils` (imported by dd.cudd) imports networkx at load, about 0.1 s, a
third of an `incsym synth` process, for one pure-Python helper
(`dd.bdd.to_nx`) that incsym never calls; it reads networkx's attributes at
once (a type alias), so a lazy module alone would load it anyway.
`import_cudd` therefore imports dd.cudd with networkx blocked (dd then keeps
``_nx = None``, its documented "networkx missing" state), unblocks it, and
hands dd a lazy networkx (`importlib.util.LazyLoader`) in place of None, so
`dd.bdd.to_nx` still works and networkx's code runs on its first use (the
simulator's `approach_path`, a figure, omega). dd is pinned (pyproject.toml),
and tests check both halves: a synthesis leaves networkx unloaded, and dd's
networkx helper still works afterwards.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from types import ModuleType


def lazy(name: str) -> ModuleType | None:
    """`name` as a module whose code runs on its first attribute access.

    Returns the loaded module when it is already imported, None when it is
    not installed.
    """
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None:
        return None
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    loader.exec_module(module)
    return module


def import_cudd() -> ModuleType:
    """`dd.cudd`, imported without loading networkx (see the module docstring)."""
    done = sys.modules.get("dd.cudd")
    if done is not None:
        return done
    if "networkx" in sys.modules or "dd._utils" in sys.modules:
        return importlib.import_module("dd.cudd")
    sys.modules["networkx"] = None  # type: ignore[assignment]  # `import networkx` raises
    try:
        cudd = importlib.import_module("dd.cudd")
    finally:
        if "networkx" in sys.modules and sys.modules["networkx"] is None:
            del sys.modules["networkx"]
    utils = sys.modules.get("dd._utils")
    if utils is not None and getattr(utils, "_nx", False) is None:
        utils._nx = lazy("networkx")  # type: ignore[attr-defined]
    return cudd

"""Finding Eclipse SUMO: the optional extra ``incsym[sumo]`` (eclipse-sumo, libsumo, sumolib).

`require()` imports the three and raises a `SumoError` (exit 2) that says how
to install them when one is missing; `tool(name)` is the path of a SUMO
program (netconvert, sumo); `api(backend)` the module that runs simulations:
``libsumo`` (SUMO in this process, one simulation at a time) or ``traci``
(a `sumo` process driven over a loopback socket).
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from types import ModuleType
from typing import Any, Literal

from incsym.errors import SumoError

Backend = Literal["libsumo", "traci"]
BACKENDS: tuple[Backend, ...] = ("libsumo", "traci")
INSTALL = 'pip install "incsym[sumo]"'
#: The distributions of the extra, in the order their absence is reported.
PACKAGES = (("libsumo", "libsumo"), ("sumo", "eclipse-sumo"), ("sumolib", "sumolib"))


def require() -> None:
    """Import SUMO's Python packages, or raise a `SumoError` naming the missing one."""
    for module, dist in PACKAGES:
        try:
            importlib.import_module(module)
        except ImportError:
            raise SumoError(f"incsym drive needs Eclipse SUMO, an optional extra that is not "
                            f"installed (no module {module!r}, from {dist}); install it with: "
                            f"{INSTALL}") from None


def home() -> Path:
    """SUMO_HOME of the installed eclipse-sumo package."""
    require()
    import sumo

    return Path(sumo.SUMO_HOME)


def tool(name: str) -> Path:
    """The path of the SUMO program `name` (netconvert, sumo, ...)."""
    path = home() / "bin" / name
    if not path.exists():
        raise SumoError(f"SUMO's {name} is missing from the eclipse-sumo package ({path}); "
                        f"reinstall it with: {INSTALL}")
    return path


def environment() -> dict[str, str]:
    """The environment for SUMO's programs: this one with SUMO_HOME set."""
    return {**os.environ, "SUMO_HOME": str(home())}


def version() -> str:
    """The installed eclipse-sumo version (e.g. 1.28.0)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version("eclipse-sumo")
    except PackageNotFoundError:  # pragma: no cover - require() passed
        return "unknown"


def api(backend: Backend) -> Any:
    """The simulation module of `backend` (libsumo and traci share one API)."""
    require()
    mod: ModuleType = importlib.import_module(backend)
    return mod

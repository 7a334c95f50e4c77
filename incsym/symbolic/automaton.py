"""`Automaton`: a game's variable table and BDD manager, in omega's shape, without omega.

omega's ``temporal.Automaton`` is the object omega's solver, dd's dump and load
and incsym's tests work with: a variable table ``vars`` (omega's format:
``bitnames``, ``dom``, ``width``, ``signed``, ``type``, for ``x`` and ``x'``),
the manager ``bdd``, ``varlist``, ``init``/``action``/``win`` and the settings.
Importing omega costs a few tens of milliseconds per process, and incsym's own
paths never need more than those attributes. This class holds them itself;
any other attribute (omega's ``add_expr``, ``let``, ``pick``, ``support``,
...) is answered by a real omega ``Automaton`` created on first use over the
*same* table, manager, lists and dictionaries, so both views always agree.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

_SHARED = ("vars", "bdd", "varlist", "init", "action", "win", "moore", "plus_one", "qinit")


def table_entry(kind: str, lo: int, hi: int, name: str) -> dict[str, Any]:
    """omega's table entry of variable `name` (``x`` or ``x'``)."""
    if kind == "bool":
        return {"type": "bool"}
    if lo < 0:
        raise ValueError(f"{name}: incsym encodes integers with lo >= 0; got {lo}..{hi}")
    width = max(1, max(abs(lo), abs(hi)).bit_length())  # omega's dom_to_width, unsigned
    base, prime = (name[:-1], "'") if name.endswith("'") else (name, "")
    return {"type": "int", "signed": False, "width": width, "dom": (lo, hi),
            "bitnames": [f"{base}_{i}{prime}" for i in range(width)]}


class Automaton:
    """omega's ``Automaton`` attributes for one game, omega itself only on demand."""

    def __init__(self, bdd: Any) -> None:
        d = self.__dict__
        d["bdd"] = bdd
        d["vars"] = {}
        d["varlist"] = {}
        d["init"] = {}
        d["action"] = {}
        d["win"] = {}
        d["moore"] = False
        d["plus_one"] = False
        d["qinit"] = "\\A \\E"
        d["_omega"] = None
        d["sealed"] = False  # set once the game's own variables are declared

    # --- what incsym itself uses ------------------------------------------------
    @property
    def true(self) -> Any:
        return self.bdd.true

    @property
    def false(self) -> Any:
        return self.bdd.false

    def declare_variables(self, **vrs: Any) -> None:
        """Declare `vrs` (name -> "bool" or (lo, hi)) and their primes, as omega does.

        Declaring a variable again with the same domain does nothing; with
        another, it is an error (omega's rule). Variables added after the
        game's own (a counter-strategy's memory, or any a caller adds) go to
        the bottom of the level order, which need not suit how they are
        related to the others; CUDD's dynamic reordering is then turned back
        on for this manager (picks never depend on the level order).
        """
        if self.sealed and any(name not in self.vars for name in vrs):
            self.bdd.configure(reordering=True)
        for name, dom in vrs.items():
            kind, lo, hi = ("bool", 0, 1) if dom == "bool" else ("int", *dom)
            for v in (name, f"{name}'"):
                entry = table_entry(kind, int(lo), int(hi), v)
                old = self.vars.get(v)
                if old is not None:
                    if old.get("type") != entry["type"] or old.get("dom") != entry.get("dom"):
                        raise ValueError(f'attempted to redeclare "{v}" where old: {old} '
                                         f"and new: {entry}")
                    continue
                self.vars[v] = entry
        for name in vrs:
            for v in (name, f"{name}'"):
                for bit in self.vars[v].get("bitnames", [v]):
                    self.bdd.add_var(bit)

    def prime_varlists(self, keys: Iterable[str] | None = None) -> None:
        """For each (unprimed) list of `varlist`, the list of its primed names."""
        for k in list(self.varlist if keys is None else keys):
            if not k.endswith("'"):
                self.varlist[f"{k}'"] = [f"{v}'" for v in self.varlist[k]]

    def build(self) -> None:
        self.prime_varlists(["env", "sys"])

    # --- everything else: omega, over the same objects ------------------------------
    def omega(self) -> Any:
        """The real omega ``Automaton`` sharing this table and manager."""
        real = self.__dict__["_omega"]
        if real is None:
            real = omega_automaton(self.bdd)
            for k in _SHARED:
                setattr(real, k, self.__dict__[k])
            self.__dict__["_omega"] = real
        return real

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.omega(), name)

    def __setattr__(self, name: str, value: Any) -> None:
        self.__dict__[name] = value
        real = self.__dict__.get("_omega")
        if real is not None and name in _SHARED:
            setattr(real, name, value)


def omega_automaton(bdd: Any) -> Any:
    """An omega `Automaton` whose manager is `bdd` (omega would allocate its own)."""
    import types

    from incsym.quiet import silenced

    with silenced():
        from omega.symbolic import fol
        from omega.symbolic import temporal as trl

    real = fol._bdd
    fol._bdd = types.SimpleNamespace(BDD=lambda: bdd)  # what Context.__init__ calls
    try:
        return trl.Automaton()
    finally:
        fol._bdd = real

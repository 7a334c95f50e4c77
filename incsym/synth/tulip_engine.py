"""The reference path: `tulip.synth.is_realizable` on the emitted `GRSpec`."""

from __future__ import annotations

import threading
import time
from typing import Any

from incsym.quiet import deep_recursion, import_tulip, silenced
from incsym.translate.gr1 import GR1Spec


def refusal(gr1: GR1Spec) -> str:
    """Why tulip (and gr1py through it) would decide another game than `gr1`'s, or "".

    TuLiP hands its solvers qinit '\\A \\E' (the spec's settings), which has no
    gr1c ALL_INIT and differs from gr1c's default rule when SYSINIT cannot hold
    (`incsym.synth.initial.coincides_with_qinit`); there tulip would answer
    another question, so incsym refuses instead of comparing.
    """
    from incsym.synth.initial import coincides_with_qinit

    if gr1.init_rule == "gr1c_all_init":
        return ("--engine tulip and --cross-check have no gr1c ALL_INIT semantics (tulip's "
                "qinit '\\A \\A' differs); use the omega engine")
    why = coincides_with_qinit(gr1)
    if why:
        return (f"--engine tulip and --cross-check decide qinit '\\A \\E', which differs "
                f"here from gr1c's rule: {why}; use the omega engine")
    return ""


def is_realizable(gr1: GR1Spec, solver: str = "omega") -> tuple[bool, float]:
    """Decide realizability through TuLiP; return (realizable, seconds).

    TuLiP joins each part into one string and parses it recursively, so this
    runs in a thread with a large stack and a raised recursion limit.
    """
    from incsym.errors import IncsymError
    from incsym.names import gr1py_names
    from incsym.translate.tulip_out import to_grspec

    st = gr1.settings
    if solver == "gr1py" and (st.moore or st.plus_one or st.qinit != "\\A \\E"):
        raise IncsymError("gr1py (through tulip's gr1c translation) supports only moore=False, "
                          f"plus_one=False, qinit='\\A \\E'; this spec sets moore={st.moore}, "
                          f"plus_one={st.plus_one}, qinit='{st.qinit}'")
    _, tsynth = import_tulip()
    result: dict[str, Any] = {}

    def work() -> None:
        try:
            with deep_recursion(), silenced():
                if solver == "gr1py":  # it evaluates formulas as Python: no keywords
                    spec = to_grspec(gr1, expand_same=True,
                                     names=gr1py_names(gr1.variables))
                else:
                    spec = to_grspec(gr1)
                t0 = time.perf_counter()
                result["ok"] = bool(tsynth.is_realizable(spec, solver=solver))
                result["t"] = time.perf_counter() - t0
        except BaseException as exc:  # re-raised in the caller's thread
            result["exc"] = exc

    old = threading.stack_size()
    threading.stack_size(512 * 1024 * 1024)
    try:
        th = threading.Thread(target=work, name="incsym-tulip")
        th.start()
        th.join()
    finally:
        threading.stack_size(old)
    if "exc" in result:
        raise result["exc"]
    return result["ok"], result["t"]

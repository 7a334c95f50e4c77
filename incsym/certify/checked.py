"""`certified`: an unrealizable spec's counter-strategy, checked as it is saved."""

from __future__ import annotations

from typing import Any

from incsym.translate.gr1 import GR1Spec


def certified(gr1: GR1Spec, check: bool = True) -> tuple[Any, Any, str]:
    """The counter-strategy of an unrealizable `gr1` and (with `check`) its independent check.

    Returns ``(counter_strategy, report, note)``; the first two are None, with
    the reason in `note`, when the spec's semantics have no counter-strategy;
    the report is None without `check`. The check runs on the certificate as
    saved: its node table is read back into a fresh game
    (`incsym.certify.store.reload`) before `incsym.verify.counter.check_counter`
    runs (in the checker game of `incsym.verify.resilience` for a K-resilient
    game).
    """
    from incsym.certify import store
    from incsym.certify.counter import CertificateUnavailable, counter_strategy
    from incsym.verify.resilience import check_certificate

    try:
        cs = counter_strategy(gr1)
    except CertificateUnavailable as exc:
        return None, None, str(exc)
    if not check:
        return cs, None, ""
    back = store.reload(cs)
    crep = check_certificate(back.game, back.init, back.move, back.update, back.memory,
                             back.empty_init)
    return cs, crep, ""

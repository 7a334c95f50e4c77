"""lark is imported only when a rule needs it (a syntax error): not for a synthesis."""

from __future__ import annotations

import subprocess
import sys

from helpers import ROOT


def _loaded(code: str) -> str:
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       check=True, cwd=ROOT)
    return p.stdout.strip()


def test_synthesizing_a_shipped_spec_imports_no_lark() -> None:
    code = ("import sys; from incsym.assess import assess; "
            "out = assess('specs/stop_sign.yaml', verify=True); "
            "print(out.verdict, 'lark' in sys.modules)")
    assert _loaded(code) == "realizable False"


def test_a_syntax_error_still_gets_larks_message() -> None:
    code = ("import sys\nfrom incsym.expr import ExprSyntaxError, parse\n"
            "try:\n    parse('a & (b |')\nexcept ExprSyntaxError as e:\n"
            "    print(e, e.column, 'lark' in sys.modules)")
    assert _loaded(code) == "the expression ends too early 9 True"

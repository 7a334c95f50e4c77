"""The rule expression language: grammar, AST and parser (no eval)."""

from incsym.expr.ast import And, Atom, Const, Expr, Iff, Implies, Next, Not, Or
from incsym.expr.parser import ExprSyntaxError, parse

__all__ = [
    "And",
    "Atom",
    "Const",
    "Expr",
    "ExprSyntaxError",
    "Iff",
    "Implies",
    "Next",
    "Not",
    "Or",
    "parse",
]

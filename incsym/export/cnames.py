"""C identifiers for the exported code: the YAML names where C allows them.

A spec's names (slots, actions, symbols, cells) are identifiers of incsym's
own kind (`incsym.names.IDENT_RE`), so most are C identifiers as they stand.
Struct fields keep them; those that C reserves are *mangled*: a trailing
``_`` is added (more until the name is unique), and the header lists every
mangled name. Reserved here:

* the keywords of C99, C11 and C23 (`int`, `register`, `bool`, `typeof`, ...);
* the macros and type names of the standard headers that a user's file may
  include beside ours (`NULL`, `errno`, `assert`, `EOF`, `stdin`, ...), and
  gcc's predefined `linux`, `unix` and `i386` (in its GNU modes);
* the names C99's "future library directions" (7.26) reserve: ``E`` and a
  digit or capital, ``is``/``to``/``str``/``mem``/``wcs`` and a lower-case
  letter, ``SIG``/``LC_`` and a capital, ``int``/``uint`` names ending in
  ``_t``, ``INT``/``UINT`` names ending in ``_MAX``, ``_MIN`` or ``_C``,
  ``PRI``/``SCN`` and a lower-case letter or X, and every name ending in
  ``_t`` (POSIX).

Everything else the code declares starts with the controller's prefix.
"""

from __future__ import annotations

import re


def _words(text: str) -> frozenset[str]:
    return frozenset(text.split())


KEYWORDS = _words("""
auto break case char const continue default do double else enum extern float for goto if
inline int long register restrict return short signed sizeof static struct switch typedef
union unsigned void volatile while _Bool _Complex _Imaginary _Alignas _Alignof _Atomic
_Generic _Noreturn _Static_assert _Thread_local alignas alignof bool constexpr false nullptr
static_assert thread_local true typeof typeof_unqual _BitInt _Decimal32 _Decimal64
_Decimal128
""")

MACROS = _words("""
NULL EOF errno assert offsetof complex imaginary I noreturn stdin stdout stderr FILE BUFSIZ
FILENAME_MAX FOPEN_MAX L_tmpnam TMP_MAX SEEK_SET SEEK_CUR SEEK_END RAND_MAX EXIT_SUCCESS
EXIT_FAILURE MB_CUR_MAX CHAR_BIT CHAR_MIN CHAR_MAX SCHAR_MIN SCHAR_MAX UCHAR_MAX SHRT_MIN
SHRT_MAX USHRT_MAX INT_MIN INT_MAX UINT_MAX LONG_MIN LONG_MAX ULONG_MAX LLONG_MIN LLONG_MAX
ULLONG_MAX MB_LEN_MAX INFINITY NAN HUGE_VAL HUGE_VALF HUGE_VALL math_errhandling
va_arg va_start va_end va_copy va_list setjmp longjmp jmp_buf getc putc getchar putchar
size_t ptrdiff_t wchar_t main linux unix i386 __STDC__ CLOCKS_PER_SEC NDEBUG
""")

_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*")

_RESERVED = re.compile(
    r"E[0-9A-Z].*|(is|to|str|mem|wcs)[a-z].*|SIG_?[A-Z].*|LC_[A-Z].*|(u?int).*_t|"
    r"U?INT.*_(MAX|MIN|C)|(PRI|SCN)[a-zX].*|.*_t")


def reserved(name: str) -> str:
    """Why C reserves `name` (for the header's list), or "" when it does not."""
    if name in KEYWORDS:
        return "a C keyword"
    if name in MACROS:
        return "a standard C macro or type name"
    if _RESERVED.fullmatch(name):
        return "reserved by the C standard library"
    return ""


class Namer:
    """Hands out unique identifiers of one C namespace, mangling reserved ones."""

    def __init__(self, taken: tuple[str, ...] = ()) -> None:
        self.taken = set(taken)
        self.mangled: list[tuple[str, str, str]] = []  # (wanted, given, why)

    def __call__(self, wanted: str, check: bool = True) -> str:
        """A unique identifier for `wanted`; `check` also refuses reserved names.

        A name that is not a C identifier (an imported spec's ``[SYS_LIVENESS#1]``
        or ``x@0.0.3``) has each other character replaced by ``_``, and the
        ``_`` at its ends dropped (a leading ``_`` and a capital are reserved).
        """
        why = ""
        name = wanted
        if not _IDENT.fullmatch(name):
            name = re.sub(r"[^A-Za-z0-9_]", "_", name).strip("_")
            if not name or not name[0].isalpha():
                name = f"v_{name}"
            why = "not a C identifier"
        if check and reserved(name):
            why = why or reserved(name)
            name += "_"  # a keyword or macro, or a name ending in _t
            if reserved(name):  # a reserved prefix (E1, isx, SIGx, ...): a trailing _ is not enough
                name = f"v_{name.rstrip('_')}"
        while name in self.taken:
            why = why or "already the name of another declaration"
            name += "_"
        self.taken.add(name)
        if name != wanted:
            self.mangled.append((wanted, name, why))
        return name


def c_string(text: str) -> str:
    """`text` as a C string literal: ASCII only, no trigraph, escapes for the rest."""
    out = ['"']
    for ch in text:
        o = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "?":
            out.append("\\?")  # never a trigraph (gcc -std=c99 reads them)
        elif 32 <= o < 127:
            out.append(ch)
        else:
            out.extend(f"\\{b:03o}" for b in ch.encode())
    out.append('"')
    return "".join(out)


def c_comment(text: str) -> str:
    """`text` safe inside a /* */ comment: no `*/`, no trigraph, ASCII only."""
    safe = text.replace("*/", "* /").replace("??", "?-?")
    return safe.encode("ascii", "backslashreplace").decode().replace("\\\n", "\\ \n")

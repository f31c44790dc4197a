"""Writing C99 text: numbers that round-trip exactly, identifiers, comment-safe strings."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

from fuzzycoupling.validate import invalid

__all__ = ["c_comment", "c_double", "c_doubles", "c_ident", "c_ints", "c_string"]


def c_double(x: float) -> str:
    """``x`` as a C double literal that parses to the same double (``repr`` is the
    shortest round-tripping decimal); infinities as ``HUGE_VAL``-free ``1e999``-style
    literals are refused: callers keep infinities out of the tables."""
    v = float(x)
    if not math.isfinite(v):
        raise invalid("c_double value", x, "finite (C tables hold finite doubles only)")
    text = repr(v)
    if "e" not in text and "." not in text:
        text += ".0"
    return text


def c_doubles(values: Iterable[float], per_line: int = 4, indent: str = "    ") -> str:
    """Comma-separated literals, ``per_line`` to a line."""
    items = [c_double(v) for v in values]
    lines = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return (",\n" + indent).join(lines) if lines else "0.0"


def c_ints(values: Iterable[int], per_line: int = 16, indent: str = "    ") -> str:
    """Comma-separated int literals."""
    items = [str(int(v)) for v in values]
    lines = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return (",\n" + indent).join(lines) if lines else "0"


def c_ident(name: str, field: str = "prefix") -> str:
    """``name`` if it is a valid C identifier (ASCII letters, digits, ``_``; not
    starting with a digit), else ``ValueError`` naming ``field``."""
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]{0,30}", name):
        raise ValueError(f"{field} = {name!r}: must be a C identifier of 1-31 characters "
                         "(letters, digits, '_'; not starting with a digit)")
    return name


def c_comment(text: str) -> str:
    """``text`` safe inside a ``/* */`` comment (no ``*/``, ASCII only)."""
    return text.replace("*/", "* /").encode("ascii", "replace").decode("ascii")


def c_string(text: str) -> str:
    """``text`` as a C string literal (UTF-8 bytes, octal escapes outside printable
    ASCII)."""
    out = []
    for b in text.encode("utf-8"):
        ch = chr(b)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 32 <= b < 127 and ch != "?":
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'

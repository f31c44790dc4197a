"""Fuzzy-system files by extension: ``.fis`` (MATLAB), ``.fll`` (fuzzylite), ``.fcl``
(IEC 61131-7), and fuzzylite's ``.fld`` datasets.

Importing this module (as :mod:`fuzzycoupling.fuzzy` does) makes ``str(engine)`` the
engine's ``.fis`` text, or its ``.fll`` text when a ``.fis`` file cannot hold it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from fuzzycoupling.files import write_text
from fuzzycoupling.fuzzy.engine import Engine, set_text_format
from fuzzycoupling.fuzzy.fcl import dumps_fcl, read_fcl
from fuzzycoupling.fuzzy.fis import FisFormatError, dumps_fis, read_fis
from fuzzycoupling.fuzzy.fll import dumps_fll, read_fll

__all__ = ["FORMATS", "dumps_fld", "engine_text", "read_system", "write_system"]

_READERS: dict[str, Callable[[str | PathLike[str]], Engine]] = {
    ".fis": read_fis, ".fll": read_fll, ".fcl": read_fcl}
_WRITERS: dict[str, Callable[[Engine], str]] = {
    ".fis": dumps_fis, ".fll": dumps_fll, ".fcl": dumps_fcl}
FORMATS = tuple(_READERS)
"""The file extensions :func:`read_system` and :func:`write_system` know."""


def _suffix(path: str | PathLike[str]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in _READERS:
        raise FisFormatError(f"unknown extension {suffix or '(none)'!r}; allowed: "
                             f"{list(FORMATS)}", None, path)
    return suffix


def read_system(path: str | PathLike[str]) -> Engine:
    """Read a fuzzy system from a ``.fis``, ``.fll`` or ``.fcl`` file (by extension)."""
    return _READERS[_suffix(path)](path)


def write_system(engine: Engine, path: str | PathLike[str]) -> None:
    """Write ``engine`` as ``.fis``, ``.fll`` or ``.fcl`` (by extension); raises
    ``ValueError`` naming what the format cannot hold."""
    text = _WRITERS[_suffix(path)](engine)
    write_text(path, text)


def dumps_fld(engine: Engine, X: ArrayLike, Y: ArrayLike) -> str:
    """fuzzylite's dataset text: a header of input then output names, then one
    space-separated row per point (``repr`` numbers, so nothing is rounded)."""
    names = [v.name for v in engine.inputs + engine.outputs]
    for n in names:
        if re.search(r"\s", n):
            raise ValueError(f"variable name {n!r} has white space, which a .fld header "
                             "cannot hold")
    rows = np.hstack([np.asarray(X, dtype=float), np.asarray(Y, dtype=float)])
    lines = [" ".join(names)]
    lines += [" ".join("nan" if math.isnan(v) else repr(float(v)) for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def engine_text(engine: Engine) -> str:
    """``engine`` as MATLAB ``.fis`` text, or as ``.fll`` text when a ``.fis`` file
    cannot hold it (what ``str(engine)`` gives)."""
    try:
        return dumps_fis(engine)
    except ValueError:
        return dumps_fll(engine)


set_text_format(engine_text)

"""Names that are not in a known set: the one "did you mean" suggestion every message
of the package gives for a misspelt key, section, scenario or system name.

::

    [coupling] unknown key 'dead_zon' = 0.2: must be left out; did you mean 'dead_zone'?
    unknown section [couplng]; did you mean [coupling]?

This module is a bottom layer: it imports nothing of fuzzycoupling.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterable

__all__ = ["close_names", "did_you_mean"]

#: how close a name must be to count as a likely misspelling (difflib's ratio)
_CUTOFF = 0.6


def close_names(word: str, choices: Iterable[str], n: int = 3) -> list[str]:
    """The (at most ``n``) names of ``choices`` closest to ``word``: those it begins
    (``paper`` of ``paper_positive``, for a word of 3 or more characters), sorted,
    then the rest by :func:`difflib.get_close_matches` (ratio >= 0.6), best first;
    empty when none is close."""
    names = list(choices)
    starts = sorted(c for c in names if len(word) >= 3 and c.startswith(word) and c != word)
    similar = difflib.get_close_matches(word, names, n=n, cutoff=_CUTOFF)
    return list(dict.fromkeys(starts + similar))[:n]


def did_you_mean(word: str, choices: Iterable[str], *,
                 show: Callable[[str], str] = repr) -> str:
    """``"did you mean 'a'?"`` (or ``"'a', 'b' or 'c'"``) for the names of ``choices``
    close to ``word``, each written by ``show`` (``repr`` by default; ``"[{}]".format``
    for a section); ``""`` when none is close."""
    close = [show(c) for c in close_names(word, choices)]
    if not close:
        return ""
    listed = close[0] if len(close) == 1 else f"{', '.join(close[:-1])} or {close[-1]}"
    return f"did you mean {listed}?"

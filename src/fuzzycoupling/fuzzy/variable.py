"""Fuzzy variables: an :class:`InputVariable` or :class:`OutputVariable` is a range
and the terms (membership functions) over it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fuzzycoupling.fuzzy.membership import Constant, Linear, Term
from fuzzycoupling.validate import invalid

__all__ = ["MAX_MAGNITUDE", "InputVariable", "OutputVariable"]

MAX_MAGNITUDE = 1e150
"""Largest magnitude of a range end or a parameter: centroid moments square it."""


def _check_range(owner: str, rng: tuple[float, float], degenerate: bool = False
                 ) -> tuple[float, float]:
    try:
        lo, hi = (float(rng[0]), float(rng[1]))
    except (TypeError, ValueError, IndexError):
        raise invalid(f"{owner}.range", rng, "a pair (lo, hi) of numbers") from None
    ok = lo <= hi if degenerate else lo < hi
    if not (math.isfinite(lo) and math.isfinite(hi)) or not ok:
        rel = "<=" if degenerate else "<"
        raise invalid(f"{owner}.range", rng, f"finite, with lo {rel} hi")
    if max(abs(lo), abs(hi)) > MAX_MAGNITUDE:
        raise invalid(f"{owner}.range", rng, f"within [-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] "
                      "at both ends (beyond, the centroid's moments overflow)")
    return lo, hi


def _check_terms(owner: str, terms: Sequence[Term]) -> tuple[Term, ...]:
    terms = tuple(terms)
    for t in terms:
        if not isinstance(t, Term):
            raise invalid(f"{owner}.terms", t, "Term objects", TypeError)
        for p in t.params:
            if abs(p) > MAX_MAGNITUDE and not math.isinf(p):
                raise invalid(f"{owner} term {t.name!r} parameter", p,
                              f"within [-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] (beyond, its "
                              "arithmetic overflows)")
    # duplicate term names are allowed, as in MATLAB (rules index terms); a rule's
    # text names the first term of that name, as in fuzzylite
    return terms


@dataclass(frozen=True)
class InputVariable:
    """An input with a range ``(lo, hi)`` and named terms.

    Term names may repeat (MATLAB files do this); rule text then names the first.
    ``lock_range`` (fuzzylite) clamps the input to its range in fuzzylite mode; the
    exact mode always clamps (or refuses, see ``Engine.on_out_of_range``).
    """

    name: str
    range: tuple[float, float]
    terms: tuple[Term, ...] = ()
    lock_range: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise invalid("InputVariable.name", self.name, "a non-empty string")
        owner = f"InputVariable {self.name!r}"
        object.__setattr__(self, "range", _check_range(owner, self.range))
        object.__setattr__(self, "terms", _check_terms(owner, self.terms))
        for t in self.terms:
            if isinstance(t, Constant | Linear):
                raise invalid(f"{owner} term {t.name!r}", t.mf_type, "a membership function "
                              "(constant and linear are Sugeno output terms)", TypeError)

    def term_index(self, name: str) -> int:
        """0-based index of the term called ``name``."""
        index = self.__dict__.get("_term_index")
        if index is None:
            index = {}
            for i, t in enumerate(self.terms):
                index.setdefault(t.name, i)
            object.__setattr__(self, "_term_index", index)
        if name in index:
            return int(index[name])
        raise KeyError(f"variable {self.name!r} term = {name!r}: must be one of "
                       f"{[t.name for t in self.terms]}")


@dataclass(frozen=True)
class OutputVariable(InputVariable):
    """An output with a range, named terms and the value it takes when no rule fires.

    ``default=None`` means the middle of the range; ``default=nan`` (fuzzylite's
    ``default: nan``) returns NaN when no rule fires.  ``lock_range`` clamps the
    output to its range; ``lock_previous`` (fuzzylite mode only) repeats the
    previous row's value when no rule fires; ``resolution`` is the number of
    samples of fuzzylite's integral defuzzifiers (``None``: fuzzylite's default,
    1000).  A Sugeno output (constant/linear
    terms only) may have a degenerate range ``lo == hi``: it is unused.
    """

    default: float | None = None
    lock_previous: bool = False
    resolution: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise invalid("OutputVariable.name", self.name, "a non-empty string")
        owner = f"OutputVariable {self.name!r}"
        terms = _check_terms(owner, self.terms)
        sugeno = bool(terms) and all(isinstance(t, Constant | Linear) for t in terms)
        object.__setattr__(self, "range", _check_range(owner, self.range, degenerate=sugeno))
        object.__setattr__(self, "terms", terms)
        if self.default is not None:
            d = float(self.default)
            if math.isinf(d) or (d == d and abs(d) > MAX_MAGNITUDE):
                raise invalid(f"{owner}.default", self.default,
                              f"finite with |default| <= {MAX_MAGNITUDE:g}, or nan")
            object.__setattr__(self, "default", d)
        if self.resolution is not None and (
                not isinstance(self.resolution, int) or not 1 <= self.resolution <= 10**7):
            raise invalid(f"{owner}.resolution", self.resolution,
                          "None or an integer in [1, 10**7]")

    @property
    def default_value(self) -> float:
        """The no-rule-fired value (the declared default, else the middle of the range)."""
        if self.default is None:
            return 0.5 * (self.range[0] + self.range[1])
        return self.default

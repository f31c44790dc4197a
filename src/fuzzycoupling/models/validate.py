"""Checks shared by the model constructors: each error names the field, the value and
what is allowed."""

from __future__ import annotations

import math
from collections.abc import Collection

__all__ = ["check_choice", "check_int", "check_real"]


def check_real(name: str, value: object, *, positive: bool = False,
               nonnegative: bool = False) -> float:
    """``value`` as a finite float, or a ValueError/TypeError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{name} = {value!r}: must be a number")
    try:
        v = float(value)
    except OverflowError:  # an int beyond ±1.8e308
        digits = int(value.bit_length() * 0.30103) + 1  # type: ignore[union-attr]
        raise ValueError(f"{name} = an integer of {digits} digits: must be finite (a "
                         "float holds up to ±1.8e308)") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r}: must be finite")
    if positive and not v > 0.0:
        raise ValueError(f"{name} = {value!r}: must be > 0")
    if nonnegative and v < 0.0:
        raise ValueError(f"{name} = {value!r}: must be >= 0")
    return v


def check_int(name: str, value: object, *, nonnegative: bool = False) -> int:
    """``value`` as an int (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} = {value!r}: must be an integer")
    if nonnegative and value < 0:
        raise ValueError(f"{name} = {value!r}: must be >= 0")
    return int(value)


def check_choice(name: str, value: object, allowed: Collection[str]) -> str:
    """``value`` as one of ``allowed``."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} = {value!r}: must be one of {sorted(allowed)}")
    return value

"""Constructor checks shared by the couplings: errors name the field, value and what is allowed."""

from __future__ import annotations

import math

__all__ = ["check_choice", "check_gain", "check_limits", "check_period", "check_positive"]


def _number(owner: str, name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{owner}.{name} must be a real number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int beyond ±1.8e308
        digits = int(value.bit_length() * 0.30103) + 1  # type: ignore[union-attr]
        raise ValueError(f"{owner}.{name} must be a finite number (a float holds up to "
                         f"±1.8e308), got an integer of {digits} digits") from None


def check_gain(owner: str, name: str, value: object) -> float:
    """A finite number >= 0."""
    v = _number(owner, name, value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"{owner}.{name} must be a finite number >= 0, got {value!r}")
    return v


def check_positive(owner: str, name: str, value: object, *, allow_inf: bool = False) -> float:
    """A number > 0 (finite unless ``allow_inf``)."""
    v = _number(owner, name, value)
    ok = v > 0.0 and (math.isfinite(v) or (allow_inf and v == math.inf))
    if not ok:
        what = "a number > 0 (inf allowed)" if allow_inf else "a finite number > 0"
        raise ValueError(f"{owner}.{name} must be {what}, got {value!r}")
    return v


def check_period(owner: str, value: object) -> float:
    """The sampling period T (s): a finite number > 0."""
    return check_positive(owner, "T", value)


def check_limits(owner: str, value: object) -> tuple[float, float]:
    """``(low, high)`` output limits, either may be None (no limit), low < high."""
    if value is None:
        return -math.inf, math.inf
    if not isinstance(value, tuple | list) or len(value) != 2:
        raise TypeError(f"{owner}.output_limits must be None or a pair (low, high), "
                        f"got {value!r}")
    lo_in, hi_in = value
    lo = -math.inf if lo_in is None else _number(owner, "output_limits[0]", lo_in)
    hi = math.inf if hi_in is None else _number(owner, "output_limits[1]", hi_in)
    if math.isnan(lo) or math.isnan(hi) or not lo < hi:
        raise ValueError(f"{owner}.output_limits must satisfy low < high (None for no "
                         f"limit), got {value!r}")
    return lo, hi


def check_choice(owner: str, name: str, value: object, allowed: tuple[str, ...]) -> str:
    """One of ``allowed``."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{owner}.{name} must be one of {list(allowed)}, got {value!r}")
    return value

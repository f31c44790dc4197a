"""Checks of the values given to constructors, shared by every package.

One message format names the field, the value and what is allowed::

    PIDCoupling.K = -1.0: must be >= 0
    [sim] period = 'fast': must be a number > 0
    inertia = nan: must be finite and > 0

``name`` is the field as the caller's user knows it (``"PIDCoupling.K"``,
``"[sim] period"``).  This module is a bottom layer: it imports nothing of
fuzzycoupling, so that every package may use it.
"""

from __future__ import annotations

import math
from collections.abc import Collection

from fuzzycoupling.validate._names import did_you_mean

__all__ = ["check_choice", "check_int", "check_limits", "check_real", "invalid", "must_be"]


def must_be(name: str, value: object, rule: str) -> str:
    """The message ``{name} = {value!r}: must be {rule}`` (for code that returns the
    reason a value is refused rather than raising it)."""
    return f"{name} = {value!r}: must be {rule}"


def invalid(name: str, value: object, rule: str,
            error: type[Exception] = ValueError) -> Exception:
    """The error ``{name} = {value!r}: must be {rule}``, of type ``error``, to raise.

    For the checks the ``check_*`` functions do not cover (an order between two
    parameters, a shape, a set of names): ``raise invalid("Rule.weight", w, "in [0, 1]")``.
    """
    return error(must_be(name, value, rule))


def _sign_rule(positive: bool, nonnegative: bool) -> str:
    return " > 0" if positive else " >= 0" if nonnegative else ""


def _as_float(name: str, value: object, rule: str) -> float:
    """``float(value)`` for a real number (bools refused), or an error citing ``rule``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{name} = {value!r}: must be a number{rule}")
    try:
        return float(value)
    except OverflowError:  # an int beyond ±1.8e308
        digits = int(int(value).bit_length() * 0.30103) + 1
        raise ValueError(f"{name} = an integer of {digits} digits: must be finite"
                         f"{' and' + rule if rule else ''} (a float holds up to "
                         "±1.8e308)") from None


def check_real(name: str, value: object, *, positive: bool = False,
               nonnegative: bool = False, allow_inf: bool = False) -> float:
    """``value`` as a float, or a TypeError/ValueError naming ``name``.

    Finite unless ``allow_inf`` (then +inf passes too); ``positive``: > 0;
    ``nonnegative``: >= 0.  Bools are refused; an int too large for a float is a
    ValueError, not an OverflowError.
    """
    sign = _sign_rule(positive, nonnegative)
    v = _as_float(name, value, sign)
    if allow_inf:
        if math.isnan(v) or v == -math.inf or (positive and not v > 0.0) or (
                nonnegative and v < 0.0):
            raise ValueError(f"{name} = {value!r}: must be{sign or ' a number'} "
                             "(inf allowed)")
        return v
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r}: must be finite"
                         f"{' and' + sign if sign else ''}")
    if (positive and not v > 0.0) or (nonnegative and v < 0.0):
        raise ValueError(f"{name} = {value!r}: must be{sign}")
    return v


def check_int(name: str, value: object, *, nonnegative: bool = False) -> int:
    """``value`` as an int (bools refused); ``nonnegative``: >= 0."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} = {value!r}: must be an integer"
                        f"{_sign_rule(False, nonnegative)}")
    if nonnegative and value < 0:
        raise ValueError(f"{name} = {value!r}: must be >= 0")
    return int(value)


def check_choice(name: str, value: object, allowed: Collection[str]) -> str:
    """``value`` as one of ``allowed`` (listed sorted in the message, with the close
    names of :func:`~fuzzycoupling.validate.did_you_mean`)."""
    if not isinstance(value, str) or value not in allowed:
        hint = did_you_mean(value, allowed) if isinstance(value, str) else ""
        raise ValueError(f"{name} = {value!r}: must be one of {sorted(allowed)}"
                         + (f"; {hint}" if hint else ""))
    return value


def check_limits(name: str, value: object) -> tuple[float, float]:
    """``(low, high)`` limits, either None (no limit, ∓inf), with low < high."""
    if value is None:
        return -math.inf, math.inf
    if not isinstance(value, tuple | list) or len(value) != 2:
        raise TypeError(f"{name} = {value!r}: must be None or a pair (low, high)")
    lo_in, hi_in = value
    lo = -math.inf if lo_in is None else _as_float(f"{name}[0]", lo_in, "")
    hi = math.inf if hi_in is None else _as_float(f"{name}[1]", hi_in, "")
    if not lo < hi:  # also refuses NaN
        raise ValueError(f"{name} = {value!r}: must be a pair (low, high) with low < high "
                         "(None: no limit)")
    return lo, hi

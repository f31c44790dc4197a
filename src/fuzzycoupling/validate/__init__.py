"""Checks of the values given to constructors, shared by every package (a bottom layer:
it imports nothing of fuzzycoupling).  One message format names the field, the value
and what is allowed, ``{field} = {value!r}: must be {rule}``.  See :mod:`._checks`."""

from fuzzycoupling.validate._checks import (
    check_choice,
    check_int,
    check_limits,
    check_real,
    invalid,
)

__all__ = ["check_choice", "check_int", "check_limits", "check_real", "invalid"]

"""Checks of the values given to constructors, shared by every package (a bottom layer:
it imports nothing of fuzzycoupling).  One message format names the field, the value
and what is allowed, ``{field} = {value!r}: must be {rule}``; :func:`invalid` builds
that error for a check the ``check_*`` functions do not cover, :func:`must_be` the bare
message; :func:`did_you_mean` the suggestion for a misspelt name.  See
:mod:`._checks` and :mod:`._names`."""

from fuzzycoupling.validate._checks import (
    check_choice,
    check_int,
    check_limits,
    check_real,
    invalid,
    must_be,
)
from fuzzycoupling.validate._names import close_names, did_you_mean

__all__ = ["check_choice", "check_int", "check_limits", "check_real", "close_names",
           "did_you_mean", "invalid", "must_be"]

"""The one validation module: every message is ``{field} = {value!r}: must be {rule}``."""

from __future__ import annotations

import math

import pytest

from fuzzycoupling.validate import check_choice, check_int, check_limits, check_real


@pytest.mark.parametrize(("value", "kw", "exc", "message"), [
    ("1", {}, TypeError, "x = '1': must be a number"),
    (True, {"positive": True}, TypeError, "x = True: must be a number > 0"),
    (math.nan, {}, ValueError, "x = nan: must be finite"),
    (math.inf, {"nonnegative": True}, ValueError, "x = inf: must be finite and >= 0"),
    (0.0, {"positive": True}, ValueError, "x = 0.0: must be > 0"),
    (-1, {"nonnegative": True}, ValueError, "x = -1: must be >= 0"),
    (-math.inf, {"positive": True, "allow_inf": True}, ValueError,
     "x = -inf: must be > 0 (inf allowed)"),
    (10**400, {"positive": True}, ValueError, "x = an integer of 401 digits: must be finite "
     "and > 0 (a float holds up to ±1.8e308)"),
])
def test_check_real_names_field_value_and_rule(value: object, kw: dict[str, bool],
                                               exc: type[Exception], message: str) -> None:
    with pytest.raises(exc) as info:
        check_real("x", value, **kw)
    assert str(info.value) == message


def test_check_real_accepts() -> None:
    assert check_real("x", 3) == 3.0 and isinstance(check_real("x", 3), float)
    assert check_real("x", 0.0, nonnegative=True) == 0.0
    assert check_real("x", math.inf, positive=True, allow_inf=True) == math.inf


def test_check_int_choice_limits() -> None:
    assert check_int("n", 4, nonnegative=True) == 4
    with pytest.raises(TypeError, match=r"^n = 4\.0: must be an integer >= 0$"):
        check_int("n", 4.0, nonnegative=True)
    with pytest.raises(ValueError, match=r"^n = -2: must be >= 0$"):
        check_int("n", -2, nonnegative=True)
    assert check_choice("c", "b", ("b", "a")) == "b"
    with pytest.raises(ValueError, match=r"^c = 'z': must be one of \['a', 'b'\]$"):
        check_choice("c", "z", ("b", "a"))
    assert check_limits("L", None) == (-math.inf, math.inf)
    assert check_limits("L", (None, 2)) == (-math.inf, 2.0)
    assert check_limits("L", (-math.inf, 1.0)) == (-math.inf, 1.0)
    with pytest.raises(ValueError, match=r"^L = \(2\.0, 2\.0\): must be a pair"):
        check_limits("L", (2.0, 2.0))


def test_did_you_mean_suggests_close_names_or_nothing() -> None:
    from fuzzycoupling.validate import close_names, did_you_mean

    keys = ("K", "B", "Ki", "dead_zone", "error_scale")
    assert did_you_mean("dead_zon", keys) == "did you mean 'dead_zone'?"
    assert did_you_mean("couplng", ("sim", "coupling"), show="[{}]".format) == (
        "did you mean [coupling]?")
    assert did_you_mean("zzz", keys) == ""
    # a name a word begins comes first; at most three, the last joined by "or"
    names = ["paper_positive", "paper_negative", "tipper"]
    assert close_names("paper", names) == ["paper_negative", "paper_positive", "tipper"]
    assert did_you_mean("paper", names) == (
        "did you mean 'paper_negative', 'paper_positive' or 'tipper'?")


def test_check_choice_suggests_the_close_choice() -> None:
    with pytest.raises(ValueError, match=r"^type = 'fuzy': must be one of \['fuzzy', 'pid'\]; "
                                         r"did you mean 'fuzzy'\?$"):
        check_choice("type", "fuzy", ("pid", "fuzzy"))

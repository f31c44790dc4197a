"""Hostile inputs to the couplings: huge finite values and Python ints beyond a float.

An overflow anywhere inside a tick (error, rate, P, I, D, the unclipped command, the
state) latches the fault on that tick and gives the safe command; a clip never turns
an overflow into a full-scale command.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzycoupling.coupling import (
    AdamsHannafordCoupling,
    Coupling,
    FuzzyCoupling,
    PassivityController,
    PIDCoupling,
    SpringDamperCoupling,
)
from strategies import huge_numbers

T = 1e-3
LIMITS = (-5.0, 5.0)

FACTORIES: dict[str, Callable[[], Coupling]] = {
    "pid": lambda: PIDCoupling(3.5, 0.12, 0.1, T),
    "pid_limited": lambda: PIDCoupling(3.5, 0.12, 0.1, T, output_limits=LIMITS),
    "fuzzy": lambda: FuzzyCoupling(3.5, 0.12, 0.1, T),
    "fuzzy_limited": lambda: FuzzyCoupling(3.5, 0.12, 0.1, T, output_limits=LIMITS),
    "spring_damper": lambda: SpringDamperCoupling(200.0, 0.5, T),
    "spring_damper_admittance": lambda: SpringDamperCoupling(200.0, 0.5, T,
                                                             causality="admittance"),
    "adams_hannaford": lambda: AdamsHannafordCoupling(200.0, 0.5, T),
    "adams_hannaford_admittance": lambda: AdamsHannafordCoupling(200.0, 0.5, T,
                                                                 causality="admittance"),
    "passivity": lambda: PassivityController(PIDCoupling(3.5, 0.12, 0.1, T,
                                                         output_limits=LIMITS)),
}


def _states(c: Coupling) -> list[np.ndarray]:
    """Every kernel state array a coupling owns (a passivity controller has two)."""
    out = [c.state]  # type: ignore[attr-defined]
    inner = getattr(c, "coupling", None)
    if inner is not None:
        out.append(inner.state)
    return out


def _safe(name: str, c: Coupling, last: float) -> float:
    """The command a latched coupling must give: 0, or the last valid position."""
    return last if name == "spring_damper_admittance" else 0.0


@pytest.mark.parametrize("make", [
    lambda: PIDCoupling(3.5, 0.12, 0.1, T, output_limits=LIMITS),
    lambda: FuzzyCoupling(3.5, 0.12, 0.1, T, output_limits=LIMITS),
    lambda: PIDCoupling(3.5, 0.12, 0.1, T, output_limits=(None, 5.0)),
    lambda: PIDCoupling(3.5, 0.12, 0.1, T, output_limits=(-5.0, None)),
], ids=["pid", "fuzzy", "pid_upper", "pid_lower"])
@pytest.mark.parametrize(("x_r", "x_i"), [(1e308, -1e308), (-1e308, 1e308),
                                          (1.7976931348623157e308, -1e300)])
def test_clipped_overflow_latches_on_the_same_tick(make: Callable[[], Coupling], x_r: float,
                                                   x_i: float) -> None:
    c = make()
    assert c.step(x_r, x_i) == 0.0
    assert c.fault
    assert c.step(0.1, 0.0) == 0.0  # latched until reset


@pytest.mark.parametrize("name", list(FACTORIES))
def test_rate_overflow_latches(name: str) -> None:
    """A finite error whose backward difference over T overflows (1e306 / 1e-3); in
    admittance causality a force whose deflection rate f / (B + K·T) overflows."""
    c = FACTORIES[name]()
    last = c.step(0.0, 0.0)
    big = (1.7976931348623157e308, 0.0) if name.endswith("admittance") else (
        (1e308, -1e308) if name == "adams_hannaford" else (1e306, -1e306))  # velocity ports
    out = c.step(*big)
    assert c.fault
    assert out == _safe(name, c, last)


@pytest.mark.parametrize("name", list(FACTORIES))
@pytest.mark.parametrize("big", [10**400, -(10**400), 10**309])
@pytest.mark.parametrize("slot", [0, 1])
def test_int_beyond_float_latches(name: str, big: int, slot: int) -> None:
    c = FACTORIES[name]()
    last = c.step(0.1, 0.05)
    args: list[float | int] = [0.1, 0.05]
    args[slot] = big
    assert c.step(*args) == _safe(name, c, last)
    assert c.fault


@pytest.mark.parametrize("name", list(FACTORIES))
@given(xs=st.lists(st.tuples(huge_numbers(), huge_numbers()), min_size=1, max_size=8))
@settings(max_examples=40, deadline=None)
def test_huge_inputs_property(name: str, xs: list[tuple[float, float]]) -> None:
    c = FACTORIES[name]()
    last = 0.0
    for a, b in xs:
        out = c.step(a, b)
        assert math.isfinite(out)
        if c.fault:
            assert out == _safe(name, c, last)
        else:
            assert all(np.isfinite(s).all() for s in _states(c))
            last = out


def _hostile_column(rng: np.random.Generator, n: int) -> np.ndarray:
    """n values: a third ordinary, a third at 1e200..1.8e308, a third at the edge."""
    mag = np.where(rng.random(n) < 0.5, 10.0 ** rng.uniform(-3, 2, n),
                   10.0 ** rng.uniform(200, 308.2547, n))
    edge = rng.random(n) < 0.1
    mag[edge] = 1.7976931348623157e308
    return np.where(rng.random(n) < 0.5, -mag, mag)


FUZZ_TICKS = 100_000


@pytest.mark.parametrize("name", list(FACTORIES))
def test_fuzz_huge_finite_ticks(name: str) -> None:
    """10^5 ticks of huge finite values per coupling: no non-finite command, and no
    tick where an intermediate overflowed without latching (faults are reset to keep
    fuzzing)."""
    rng = np.random.default_rng(13)
    a = _hostile_column(rng, FUZZ_TICKS)
    b = _hostile_column(rng, FUZZ_TICKS)
    ordinary = rng.random(FUZZ_TICKS) < 0.5  # runs of ordinary ticks between overflows
    a[ordinary] *= 1e-300
    b[ordinary] *= 1e-300
    c = FACTORIES[name]()
    non_finite = unlatched = faults = 0
    last = 0.0
    for x, y in zip(a.tolist(), b.tolist(), strict=True):
        out = c.step(x, y)
        if not math.isfinite(out):
            non_finite += 1
        if c.fault:
            faults += 1
            if out != _safe(name, c, last):
                unlatched += 1
            c.reset()
            last = 0.0
        else:
            if not all(np.isfinite(s).all() for s in _states(c)):
                unlatched += 1
            last = out
    assert (non_finite, unlatched) == (0, 0)
    assert faults > FUZZ_TICKS // 100  # the fuzz did reach the overflow edge


@pytest.mark.parametrize(("make", "match"), [
    (lambda: PIDCoupling(10**400, 0.1, 0.0, T),
     r"^PIDCoupling\.K = an integer of 401 digits: must be finite and >= 0 \(a float "),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, 10**400),
     r"^PIDCoupling\.T = an integer of 401 digits: must be finite and > 0"),
    (lambda: SpringDamperCoupling(1.0, 10**309, T),
     r"^SpringDamperCoupling\.B = an integer of 310 digits"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, T, output_limits=(-(10**400), 1.0)),
     r"^PIDCoupling\.output_limits\[0\] = an integer of 401 digits: must be finite"),
])
def test_constructors_refuse_ints_beyond_a_float(make: Callable[[], object],
                                                 match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make()

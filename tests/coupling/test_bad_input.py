"""NaN/inf policy (hold a safe command, latch a fault) and constructor validation."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

import fuzzycoupling.coupling as coupling
from fuzzycoupling.coupling import (
    AdamsHannafordCoupling,
    Coupling,
    FuzzyCoupling,
    PassivityController,
    PIDCoupling,
    SpringDamperCoupling,
)

T = 1e-3

FACTORIES: dict[str, Callable[[], Coupling]] = {
    "pid": lambda: PIDCoupling(3.5, 0.12, 1.0, T),
    "pid_saturated": lambda: PIDCoupling(3.5, 0.12, 1.0, T, output_limits=(-1.0, 1.0)),
    "fuzzy": lambda: FuzzyCoupling(3.5, 0.12, 1.0, T, error_scale=0.2, rate_scale=20.0),
    "spring_damper": lambda: SpringDamperCoupling(200.0, 0.5, T),
    "spring_damper_admittance": lambda: SpringDamperCoupling(200.0, 0.5, T,
                                                             causality="admittance"),
    "adams_hannaford": lambda: AdamsHannafordCoupling(200.0, 0.5, T),
    "adams_hannaford_admittance": lambda: AdamsHannafordCoupling(200.0, 0.5, T,
                                                                 causality="admittance"),
    "passivity": lambda: PassivityController(PIDCoupling(3.5, 0.12, 0.0, T)),
}
BAD = [math.nan, math.inf, -math.inf]


@pytest.mark.parametrize("name", list(FACTORIES))
@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("slot", [0, 1])
def test_non_finite_never_reaches_the_command(name: str, bad: float, slot: int) -> None:
    c = FACTORIES[name]()
    assert isinstance(c, Coupling)
    last = 0.0
    for k in range(5):
        last = c.step(0.1 * k, 0.05 * k)
    assert not c.fault
    args = [0.3, 0.1]
    args[slot] = bad
    out = c.step(*args)
    assert math.isfinite(out)
    admittance_position = name == "spring_damper_admittance"
    assert out == (last if admittance_position else 0.0)
    assert c.fault
    # latched: finite input afterwards still gives the safe command
    assert c.step(0.3, 0.1) == out
    assert c.fault
    c.reset()
    assert not c.fault
    assert c.step(0.3, 0.1) == FACTORIES[name]().step(0.3, 0.1)


@pytest.mark.parametrize("name", ["pid", "fuzzy", "spring_damper"])
def test_overflow_latches_fault(name: str) -> None:
    c = FACTORIES[name]()
    out = c.step(1e308, -1e308)
    assert out == 0.0 and c.fault


@pytest.mark.parametrize(("make", "exc", "match"), [
    # one format (fuzzycoupling.validate): "{field} = {value!r}: must be {rule}"
    (lambda: PIDCoupling(-1.0, 0.1, 0.0, T), ValueError, r"^PIDCoupling\.K = -1\.0: must be >= 0$"),
    (lambda: PIDCoupling(1.0, math.nan, 0.0, T), ValueError,
     r"^PIDCoupling\.B = nan: must be finite and >= 0$"),
    (lambda: PIDCoupling(1.0, 0.1, math.inf, T), ValueError,
     r"^PIDCoupling\.Ki = inf: must be finite and >= 0$"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, 0.0), ValueError, r"^PIDCoupling\.T = 0\.0: must be > 0$"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, "1"), TypeError,
     r"^PIDCoupling\.T = '1': must be a number > 0$"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, 10**400), ValueError,
     r"^PIDCoupling\.T = an integer of 401 digits: must be finite and > 0 "),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, T, output_limits=(1.0, -1.0)), ValueError,
     r"^PIDCoupling\.output_limits = \(1\.0, -1\.0\): must be a pair \(low, high\) with "
     r"low < high"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, T, output_limits=(math.nan, 1.0)), ValueError,
     r"^PIDCoupling\.output_limits = \(nan, 1\.0\): must be a pair"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, T, output_limits=3.0), TypeError,
     r"^PIDCoupling\.output_limits = 3\.0: must be None or a pair \(low, high\)$"),
    (lambda: PIDCoupling(1.0, 0.1, 0.0, T, first_sample="hold"), ValueError,
     r"^PIDCoupling\.first_sample = 'hold': must be one of \['bumpless', 'zero'\]$"),
    (lambda: FuzzyCoupling(1.0, 0.1, 0.0, T, error_scale=0.0), ValueError,
     r"^FuzzyCoupling\.error_scale = 0\.0: must be > 0$"),
    (lambda: FuzzyCoupling(1.0, 0.1, 0.0, T, rate_scale=-2.0), ValueError,
     r"^FuzzyCoupling\.rate_scale = -2\.0: must be > 0$"),
    (lambda: FuzzyCoupling(1.0, 0.1, 0.0, T, weight_gain=-0.5), ValueError,
     r"^FuzzyCoupling\.weight_gain = -0\.5: must be >= 0$"),
    (lambda: FuzzyCoupling(1.0, 0.1, 0.0, T, engine="paper"), TypeError,
     r"^FuzzyCoupling\.engine = 'paper': must be a fuzzycoupling\.fuzzy\.Engine$"),
    (lambda: FuzzyCoupling(1.0, 0.1, 0.0, T, negative_engine=1), TypeError,
     r"^FuzzyCoupling\.negative_engine = 1: must be"),
    (lambda: SpringDamperCoupling(1.0, 0.1, T, causality="hybrid"), ValueError,
     r"^SpringDamperCoupling\.causality = 'hybrid': must be one of \['admittance', "
     r"'impedance'\]$"),
    (lambda: SpringDamperCoupling(0.0, 0.0, T, causality="admittance"), ValueError,
     r"^SpringDamperCoupling\.causality = 'admittance': must be 'impedance' when "
     r"B \+ K·T = 0\.0 <= 0 \(K = 0\.0, B = 0\.0\): admittance needs B \+ K·T > 0"),
    (lambda: AdamsHannafordCoupling(1.0, -0.1, T), ValueError,
     r"^AdamsHannafordCoupling\.B = -0\.1: must be >= 0$"),
    (lambda: PassivityController(PIDCoupling(1.0, 0.1, 0.0, T), alpha_max=0.0), ValueError,
     r"^PassivityController\.alpha_max = 0\.0: must be > 0 \(inf allowed\)$"),
    (lambda: PassivityController(PIDCoupling(1.0, 0.1, 0.0, T), alpha_max=math.nan),
     ValueError, r"^PassivityController\.alpha_max = nan: must be > 0 \(inf allowed\)$"),
    (lambda: PassivityController(PIDCoupling(1.0, 0.1, 0.0, T), v2_floor=-1.0), ValueError,
     r"^PassivityController\.v2_floor = -1\.0: must be > 0$"),
    (lambda: PassivityController(object()), TypeError,
     r"^PassivityController\.coupling = <object .*>: must follow the Coupling protocol$"),
    (lambda: PassivityController(SpringDamperCoupling(1.0, 0.1, T, causality="admittance")),
     ValueError, r"^PassivityController\.coupling = a coupling of causality 'admittance': "
     r"must output a force \(impedance causality\)$"),
])
def test_constructor_validation(make: Callable[[], object], exc: type[Exception],
                                match: str) -> None:
    with pytest.raises(exc, match=match):
        make()


def test_engine_shape_is_checked() -> None:
    from fuzzycoupling.fuzzy import Engine, InputVariable, Rule, Triangle

    pe = coupling.FuzzyCoupling(1.0, 0.1, 0.0, T).engine
    one_input = Engine(inputs=(InputVariable("e", (-1.0, 1.0), (Triangle("Z", -1, 0, 1),)),),
                       outputs=pe.outputs, rules=(Rule((1,), (5,)),))
    with pytest.raises(ValueError, match=r"^FuzzyCoupling\.engine = an engine of 1 inputs "
                       r"and 1 outputs: must have 2 inputs \(Δx, Δẋ\) and 1 output \(f\)$"):
        FuzzyCoupling(1.0, 0.1, 0.0, T, engine=one_input)


def test_public_names() -> None:
    assert sorted(coupling.__all__) == sorted(set(coupling.__all__))
    for name in coupling.__all__:
        assert hasattr(coupling, name)
    assert {"PIDCoupling", "FuzzyCoupling", "SpringDamperCoupling", "AdamsHannafordCoupling",
            "PassivityController", "Coupling", "ziegler_nichols"} <= set(coupling.__all__)

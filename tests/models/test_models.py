"""Models: quantizers, encoder resolution, delays, device discretization."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import cont2discrete

import fuzzycoupling.models as models
from fuzzycoupling.models import (
    DelayLine,
    Delays,
    Device,
    Hand,
    PointMass,
    Sensors,
    Wall,
    delay_samples,
    discretize,
    quantize_array,
)
from fuzzycoupling.sim.loop import expm_zoh


def test_all_names_exist() -> None:
    for name in models.__all__:
        assert hasattr(models, name)


@settings(deadline=None)  # the first call compiles
@given(st.floats(-100, 100), st.sampled_from([0.005, 3.9269908169872414e-05, 0.0125, 1.0]))
def test_quantizer_error_at_most_half_a_step(x: float, q: float) -> None:
    y = float(quantize_array([x], q)[0])
    assert abs(y - x) <= 0.5 * q * (1 + 1e-12) + 1e-15
    assert abs(y / q - round(y / q)) < 1e-9  # a whole number of steps


def test_ideal_quantizer_is_identity() -> None:
    x = np.random.default_rng(1).normal(size=50)
    np.testing.assert_array_equal(quantize_array(x, 0.0), x)


@pytest.mark.parametrize(("location", "quad", "counts"), [
    ("motor", True, 500 * 4 * 80), ("motor", False, 500 * 80),
    ("joint", True, 2000), ("joint", False, 500),
])
def test_encoder_resolution(location: str, quad: bool, counts: int) -> None:
    s = Sensors(encoder_location=location, quadrature=quad)
    assert s.counts_per_joint_rev == counts
    assert s.encoder_resolution == pytest.approx(2 * math.pi / counts, rel=1e-15)
    assert Sensors(encoder_ppr=0).encoder_resolution == 0.0


@pytest.mark.parametrize("k", [0, 1, 7, 100])
def test_delay_line_shifts_by_exactly_k_samples(k: int) -> None:
    x = np.random.default_rng(k).normal(size=300)
    y = DelayLine(k).apply(x)
    np.testing.assert_array_equal(y[k:], x[:300 - k])
    np.testing.assert_array_equal(y[:k], 0.0)


def test_delay_seconds_must_be_whole_samples() -> None:
    assert delay_samples("feedback", 0.1, 1e-3) == 100
    assert Delays(feedback=0.1, computation=0.002).samples(1e-3) == (100, 2)
    with pytest.raises(ValueError, match=r"feedback = 0.0015.*whole number.*0.001.*0.002"):
        delay_samples("feedback", 0.0015, 1e-3)
    with pytest.raises(ValueError, match="must be >= 0"):
        Delays(feedback=-0.1)


def test_device_defaults_and_inertia() -> None:
    d = Device()
    assert d.inertia == 2.438e-2
    assert d.joint_inertia == pytest.approx(2.438e-2 + 80**2 * 1.08e-6, rel=1e-15)
    assert d.torque_per_volt == pytest.approx(80 * 23.4e-3)


@pytest.mark.parametrize(("kwargs", "msg"), [
    ({"inertia": -1.0}, r"inertia = -1.0: must be > 0"),
    ({"coulomb_friction": -0.1}, r"coulomb_friction = -0.1: must be >= 0"),
    ({"torque_limit": "big"}, r"torque_limit = 'big': must be a number"),
])
def test_device_rejects_bad_values(kwargs: dict[str, object], msg: str) -> None:
    with pytest.raises((TypeError, ValueError), match=msg):
        Device(**kwargs)  # type: ignore[arg-type]


def test_other_model_validation() -> None:
    with pytest.raises(ValueError, match="encoder_location = 'gear'"):
        Sensors(encoder_location="gear")
    with pytest.raises(ValueError, match=r"mass = -0\.1"):
        PointMass(mass=-0.1)
    with pytest.raises(ValueError, match="causality = 'both'"):
        Wall(causality="both")
    assert Hand().radius == 0.15


@pytest.mark.parametrize(("M", "b", "k"), [(0.03, 0.0, 0.0), (0.03, 0.01, 0.0),
                                           (0.0326, 0.05, 2.25), (0.01, 3.0, 500.0)])
@pytest.mark.parametrize("T", [1e-3, 3.7e-4, 0.05])
def test_discretization_matches_scipy_and_compiled_expm(M: float, b: float, k: float,
                                                         T: float) -> None:
    plant = models.LinearPlant(M, b, k)
    Phi, Gam = discretize(plant, T)
    A, B = plant.matrices()
    Ad, Bd, *_ = cont2discrete((A, B, np.eye(2), np.zeros((2, 1))), T, method="zoh")
    np.testing.assert_allclose(Phi, Ad, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Gam, Bd, rtol=1e-12, atol=1e-18)
    out = np.array(expm_zoh(M, b, k, T))
    # two independent exponentials (Padé vs Taylor): agreement limited by the squarings
    np.testing.assert_allclose(out[:4], Phi.ravel(), rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(out[4:], Gam.ravel(), rtol=1e-10, atol=1e-18)

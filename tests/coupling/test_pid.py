"""PIDCoupling: eq. (3) against hand-derived recurrences, scipy and python-control."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import control
import numpy as np
import pytest
from scipy import signal

from fuzzycoupling.coupling import ZIEGLER_NICHOLS_RULES, PIDCoupling, ziegler_nichols

if TYPE_CHECKING:
    from conftest import Walks

T = 1e-3
GAINS = [(3.5, 0.12, 1.0), (0.5, 0.12, 0.0), (2.0, 0.0, 5.0), (0.0, 0.01, 0.0)]


def _hand(K: float, B: float, Ki: float, e: np.ndarray, e_init: float) -> np.ndarray:
    """f(n) = K e(n) + I(n) + B (e(n) - e(n-1))/T, I(n) = I(n-1) + Ki T/2 (e(n) + e(n-1))."""
    out = np.empty_like(e)
    integ = 0.0
    prev = e_init
    for n, en in enumerate(e):
        integ += Ki * T / 2 * (en + prev)
        out[n] = K * en + integ + B * (en - prev) / T
        prev = en
    return out


@pytest.mark.parametrize("gains", GAINS)
@pytest.mark.parametrize("seed", [0, 1])
def test_recurrence(gains: tuple[float, float, float], seed: int,
                    random_walks: Walks) -> None:
    K, B, Ki = gains
    x_r, x_i = random_walks(seed, 2000)
    c = PIDCoupling(K, B, Ki, T)
    got = np.array([c.step(a, b) for a, b in zip(x_r, x_i, strict=True)])
    want = _hand(K, B, Ki, x_r - x_i, 0.0)
    assert np.max(np.abs(got - want)) <= 1e-12


def test_bumpless_first_sample(random_walks: Walks) -> None:
    x_r, x_i = random_walks(3, 2000)
    x_r += 0.5  # engage with an existing error
    c = PIDCoupling(3.5, 0.12, 1.0, T, first_sample="bumpless")
    got = np.array([c.step(a, b) for a, b in zip(x_r, x_i, strict=True)])
    e = x_r - x_i
    assert np.max(np.abs(got - _hand(3.5, 0.12, 1.0, e, e[0]))) <= 1e-12
    assert c.components.d != 0.0
    c.reset()
    c.step(x_r[0], x_i[0])
    assert c.components.d == 0.0


def test_components_sum_to_output(random_walks: Walks) -> None:
    c = PIDCoupling(3.5, 0.12, 1.0, T)
    for a, b in zip(*random_walks(4, 50), strict=True):
        f = c.step(a, b)
        comp = c.components
        assert f == comp.output == comp.p + comp.i + comp.d
        assert comp.displacement_error == a - b


@pytest.mark.parametrize("gains", GAINS)
def test_impulse_and_step_equal_dlti(gains: tuple[float, float, float]) -> None:
    K, B, Ki = gains
    c = PIDCoupling(K, B, Ki, T)
    num, den = c.coefficients()
    sys = signal.dlti(num, den, dt=T)
    n = 200
    _, (imp,) = signal.dimpulse(sys, n=n)
    _, (stp,) = signal.dstep(sys, n=n)
    for ref, u in ((imp[:, 0], np.eye(1, n)[0]), (stp[:, 0], np.ones(n))):
        c.reset()
        got = np.array([c.step(float(x), 0.0) for x in u])
        scale = max(1.0, float(np.max(np.abs(ref))))
        assert np.max(np.abs(got - ref)) <= 1e-12 * scale


@pytest.mark.parametrize("gains", GAINS)
def test_transfer_function_matches_eq3(gains: tuple[float, float, float],
                                       random_walks: Walks) -> None:
    K, B, Ki = gains
    c = PIDCoupling(K, B, Ki, T)
    tf = c.to_transfer_function()
    assert isinstance(tf, control.TransferFunction)
    assert tf.dt == T
    # frequency response against eq. (3) written with z^-1 directly; above 10 rad/s,
    # |1 - z^-1| >= 1e-2, so the z = 1 pole-zero pair of a pure derivative (K = Ki = 0)
    # costs at most ~1e-14 relative in the rational evaluation
    w = np.logspace(1, math.log10(0.9 * math.pi / T), 25)
    zi = np.exp(-1j * w * T)
    eq3 = K + Ki * T / 2 * (1 + zi) / (1 - zi) + B / T * (1 - zi)
    resp = np.asarray(tf(np.exp(1j * w * T))).ravel()
    np.testing.assert_allclose(resp, eq3, rtol=1e-10)
    # time response of the python-control system to a random input
    x_r, x_i = random_walks(5, 300)
    e = x_r - x_i
    ref = np.asarray(control.forced_response(tf, U=e).outputs).ravel()
    got = np.array([c.step(a, b) for a, b in zip(x_r, x_i, strict=True)])
    assert np.max(np.abs(got - ref)) <= 1e-10 * max(1.0, float(np.max(np.abs(ref))))


def test_saturation_and_anti_windup() -> None:
    Kp, Ki = 0.2, 10.0
    c = PIDCoupling(Kp, 0.0, Ki, T, output_limits=(-0.5, 0.5))
    outs = [c.step(1.0, 0.0) for _ in range(2000)]  # unclamped, I would reach 20
    assert max(outs) == pytest.approx(0.5, abs=1e-15)
    assert c.components.saturated
    # the integrator stopped where the command met the limit
    assert c.components.i == pytest.approx(0.5 - Kp, abs=1e-15)
    # reversing the error leaves saturation at once: no wound-up integrator to unwind
    f = c.step(-1.0, 0.0)
    assert not c.components.saturated
    assert f == pytest.approx(-Kp + 0.5 - Kp, abs=1e-15)


def test_saturation_lets_integrator_unwind() -> None:
    Ki_unwind = 10.0
    c = PIDCoupling(0.0, 0.0, Ki_unwind, T, output_limits=(None, 0.2))
    for _ in range(100):
        c.step(1.0, 0.0)
    i_before = c.components.i
    c.step(-1.0, 0.0)  # trapezoid: this step's increment is Ki·T/2·(-1 + 1) = 0
    c.step(-1.0, 0.0)  # integrating back toward the range is allowed
    assert c.components.i == pytest.approx(i_before - Ki_unwind * T, rel=1e-12)


@pytest.mark.parametrize("rule", list(ZIEGLER_NICHOLS_RULES))
def test_ziegler_nichols_rules(rule: str) -> None:
    kp, ti, td = ZIEGLER_NICHOLS_RULES[rule]
    g = ziegler_nichols(10.0, 0.5, rule)
    assert g.K == pytest.approx(kp * 10.0, rel=1e-15)
    assert g.B == pytest.approx(kp * 10.0 * td * 0.5, rel=1e-15)
    assert g.Ki == (0.0 if math.isinf(ti) else pytest.approx(kp * 10.0 / (ti * 0.5)))


def test_ziegler_nichols_classic_values() -> None:
    g = ziegler_nichols(10.0, 0.5)
    assert (g.K, g.B, g.Ki) == pytest.approx((6.0, 0.375, 24.0))


@pytest.mark.parametrize(("args", "match"), [
    ((0.0, 1.0), "ultimate_gain"), ((1.0, -1.0), "ultimate_period"),
    ((1.0, 1.0, "tyreus"), "rule"),
])
def test_ziegler_nichols_validation(args: tuple[object, ...], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        ziegler_nichols(*args)  # type: ignore[arg-type]

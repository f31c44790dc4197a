"""FuzzyCoupling: eq. (4), Fig. 3 table selection, dead-zone and mirror exactness."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fuzzycoupling.coupling import FuzzyCoupling, PIDCoupling
from fuzzycoupling.fuzzy import Engine, paper_engine, rule_table

T = 1e-3
K, B, KI = 3.5, 0.12, 1.0


def _signals(seed: int, n: int = 1500, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x_r = offset + np.cumsum(rng.normal(0.0, 0.02, n))
    x_i = x_r - np.cumsum(rng.normal(0.0, 0.01, n))
    return x_r, x_i


def _run(c: FuzzyCoupling | PIDCoupling, x_r: np.ndarray, x_i: np.ndarray) -> np.ndarray:
    return np.array([c.step(a, b) for a, b in zip(x_r, x_i, strict=True)])


def _zero_engine() -> Engine:
    pe = paper_engine()
    table = [["Z"] * 5 for _ in range(5)]
    return Engine(inputs=pe.inputs, outputs=pe.outputs,
                  rules=rule_table(table, (pe.inputs[0], pe.inputs[1]), pe.outputs[0]))


@pytest.mark.parametrize("seed", [0, 1])
def test_recurrence_against_eq4(seed: int) -> None:
    es, rs, g = 0.2, 20.0, 0.8
    pos, neg = paper_engine(0.1), paper_engine(0.1, reference_sign=-1)
    x_r, x_i = _signals(seed)
    c = FuzzyCoupling(K, B, KI, T, error_scale=es, rate_scale=rs, weight_gain=g)
    got = _run(c, x_r, x_i)
    want = np.empty_like(got)
    integ, prev = 0.0, 0.0
    for n, (a, b) in enumerate(zip(x_r, x_i, strict=True)):
        e = a - b
        rate = (e - prev) / T
        u, du = float(np.clip(e / es, -1, 1)), float(np.clip(rate / rs, -1, 1))
        f = pos.evaluate(u, du) if a > 0 else (neg.evaluate(u, du) if a < 0 else 0.0)
        integ += KI * T / 2 * (e + prev)
        want[n] = K * ((1 + g * f) * a - b) + integ + B * rate
        prev = e
    assert np.sign(x_r).min() < 0 < np.sign(x_r).max()  # both tables were used
    assert np.max(np.abs(got - want)) <= 1e-12


@pytest.mark.parametrize("make", [
    lambda: FuzzyCoupling(K, B, KI, T, weight_gain=0.0, rate_scale=5.0),
    lambda: FuzzyCoupling(K, B, KI, T, engine=_zero_engine(), rate_scale=5.0),
], ids=["weight_gain_0", "zero_engine"])
def test_zero_engine_equals_pid(make: Callable[[], FuzzyCoupling]) -> None:
    x_r, x_i = _signals(2)
    fz = make()
    got = _run(fz, x_r, x_i)
    want = _run(PIDCoupling(K, B, KI, T), x_r, x_i)
    assert np.array_equal(got, want)


def test_dead_zone_is_pid_bit_for_bit() -> None:
    d, es, rs = 0.2, 1.0, 100.0
    rng = np.random.default_rng(7)
    n = 1000
    e = np.clip(np.cumsum(rng.normal(0, 1e-3, n)), -0.09, 0.09)  # |e/es| <= d/2
    x_r = 0.5 + np.cumsum(rng.normal(0, 0.01, n)) * 0.1
    x_i = x_r - e
    fz = FuzzyCoupling(K, B, KI, T, engine=paper_engine(dead_zone=d), error_scale=es,
                       rate_scale=rs, output_limits=(-50.0, 50.0))
    pid = PIDCoupling(K, B, KI, T, output_limits=(-50.0, 50.0))
    for a, b in zip(x_r, x_i, strict=True):
        assert fz.step(a, b) == pid.step(a, b)
        assert abs(fz.components.error_rate / rs) <= d / 2
        assert fz.components.delta == 1.0
        assert fz.components.f == 0.0


@pytest.mark.parametrize("negative", [None, paper_engine(0.1, reference_sign=-1)],
                         ids=["reflected", "fig3_lower"])
def test_mirror_exact(negative: Engine | None) -> None:
    x_r, x_i = _signals(3)
    a, b = (FuzzyCoupling(K, B, KI, T, error_scale=0.2, rate_scale=20.0,
                          negative_engine=negative) for _ in range(2))
    fa = _run(a, x_r, x_i)
    fb = _run(b, -x_r, -x_i)
    assert np.array_equal(fb, -fa)
    assert np.any(fa != _run(PIDCoupling(K, B, KI, T), x_r, x_i))  # the engine acted


def test_reflection_reproduces_fig3_lower_table() -> None:
    x_r, x_i = _signals(4)
    derived = _run(FuzzyCoupling(K, B, KI, T, error_scale=0.2, rate_scale=20.0), x_r, x_i)
    lower = FuzzyCoupling(K, B, KI, T, error_scale=0.2, rate_scale=20.0,
                          negative_engine=paper_engine(reference_sign=-1))
    assert np.array_equal(derived, _run(lower, x_r, x_i))


def test_zero_reference_uses_delta_one() -> None:
    c = FuzzyCoupling(K, B, KI, T, error_scale=0.2, rate_scale=20.0)
    for x_r in (0.0, -0.0):
        c.reset()
        c.step(0.3, 0.1)
        c.step(x_r, 0.5)
        assert c.components.f == 0.0 and c.components.delta == 1.0


def test_components() -> None:
    c = FuzzyCoupling(K, B, KI, T, error_scale=0.2, rate_scale=20.0)
    out = c.step(0.5, 0.1)
    comp = c.components
    assert comp.delta == 1.0 + comp.f and comp.f != 0.0
    assert out == comp.output == comp.p + comp.i + comp.d
    assert comp.p == K * (comp.delta * 0.5 - 0.1)

"""Spring-damper (Colgate/Zilles-Salisbury) and Adams-Hannaford couplings."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest

from fuzzycoupling.coupling import AdamsHannafordCoupling, PIDCoupling, SpringDamperCoupling

if TYPE_CHECKING:
    from conftest import Walks

T = 1e-3
Kc, Bc = 200.0, 0.5


def test_spring_damper_impedance_recurrence(random_walks: Walks) -> None:
    x_r, x_i = random_walks(0, 1000)
    c = SpringDamperCoupling(Kc, Bc, T)
    got = np.array([c.step(a, b) for a, b in zip(x_r, x_i, strict=True)])
    e = x_r - x_i
    e_prev = np.concatenate([[0.0], e[:-1]])
    assert np.max(np.abs(got - (Kc * e + Bc * (e - e_prev) / T))) <= 1e-12
    pid = PIDCoupling(Kc, Bc, 0.0, T)
    assert np.array_equal(got, [pid.step(a, b) for a, b in zip(x_r, x_i, strict=True)])


@pytest.mark.parametrize("cls", [SpringDamperCoupling, AdamsHannafordCoupling])
def test_admittance_inverts_impedance(cls: type[SpringDamperCoupling],
                                      random_walks: Walks) -> None:
    a_sig, b_sig = random_walks(1, 1000)
    imp = cls(Kc, Bc, T)
    adm = cls(Kc, Bc, T, causality="admittance")
    for a, b in zip(a_sig, b_sig, strict=True):
        f = imp.step(a, b)
        assert adm.step(f, a) == pytest.approx(b, abs=1e-12)
    assert adm.components.force == imp.components.force


def test_adams_hannaford_velocity_recurrence(random_walks: Walks) -> None:
    v_r, v_i = random_walks(2, 1000)
    c = AdamsHannafordCoupling(Kc, Bc, T)
    got = np.array([c.step(a, b) for a, b in zip(v_r, v_i, strict=True)])
    dv = v_r - v_i
    dx = np.empty_like(dv)
    acc = 0.0
    for n, x in enumerate(dv):
        acc += T * x
        dx[n] = acc
    assert np.max(np.abs(got - (Bc * dv + Kc * dx))) <= 1e-12


def test_adams_hannaford_equals_spring_damper_on_positions(random_walks: Walks) -> None:
    x_r, x_i = random_walks(3, 1000)
    sd = SpringDamperCoupling(Kc, Bc, T)
    ah = AdamsHannafordCoupling(Kc, Bc, T)
    pr = pi = 0.0
    for a, b in zip(x_r, x_i, strict=True):
        f_sd = sd.step(a, b)
        f_ah = ah.step((a - pr) / T, (b - pi) / T)
        assert f_ah == pytest.approx(f_sd, abs=1e-9)
        pr, pi = a, b

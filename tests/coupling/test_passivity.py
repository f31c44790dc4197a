"""PassivityController: keeps the observed energy non-negative on an active loop."""

from __future__ import annotations

from collections import deque

import numpy as np

from fuzzycoupling.coupling import PassivityController, PIDCoupling, SpringDamperCoupling
from fuzzycoupling.coupling.kernels import passivity_step

T = 1e-3
MASS = 0.1  # kg
K = 100.0  # N/m
DELAY = 5  # samples of feedback delay: a delayed spring is an active element


class DelayedMeasurement:
    """A coupling that sees the device position ``DELAY`` samples late (Coupling protocol)."""

    def __init__(self, inner: SpringDamperCoupling, x0: float) -> None:
        self.inner = inner
        self.x0 = x0
        self.reset()

    @property
    def T(self) -> float:
        return self.inner.T

    def reset(self) -> None:
        self.inner.reset()
        self.line = deque([self.x0] * DELAY)

    def step(self, x_r: float, x_i: float, /) -> float:
        self.line.append(x_i)
        return self.inner.step(x_r, self.line.popleft())

    @property
    def components(self) -> object:
        return self.inner.components

    @property
    def fault(self) -> bool:
        return self.inner.fault


def _simulate(with_pc: bool, n: int = 4000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass on a delayed virtual spring to x_r = 0; returns energy, |f·v|·T, position."""
    x, v = 0.01, 0.0
    coupling = DelayedMeasurement(SpringDamperCoupling(K, 0.0, T), x)
    pc = PassivityController(coupling, v2_floor=1e-12)
    energy = np.empty(n)
    sample = np.empty(n)
    pos = np.empty(n)
    for k in range(n):
        f = pc.step(0.0, x) if with_pc else coupling.step(0.0, x)
        if not with_pc:
            passivity_step(pc.params, pc.state, f, 0.0, x)  # observe only
        comp = pc.components
        energy[k] = comp.energy if with_pc else comp.observed_energy
        sample[k] = T * abs(comp.force_in * comp.velocity)
        pos[k] = x
        v += T * f / MASS
        x += T * v
    return energy, sample, pos


def test_bare_delayed_coupling_loses_passivity() -> None:
    energy, sample, pos = _simulate(False)
    stored0 = 0.5 * K * 0.01**2  # J, the spring's initial energy
    assert energy.min() < -stored0  # the loop produced energy of its own
    assert energy.min() < -100 * sample[:100].max()
    assert np.abs(pos[-500:]).max() > 2 * 0.01  # the oscillation grows


def test_controller_keeps_energy_above_one_sample() -> None:
    energy, sample, pos = _simulate(True)
    assert energy.min() >= -sample.max()
    assert np.abs(pos[-500:]).max() < 0.01  # and damps the loop


def test_controller_is_transparent_when_passive() -> None:
    rng = np.random.default_rng(0)
    x_r = np.cumsum(rng.normal(0, 0.01, 500))
    x_i = np.cumsum(rng.normal(0, 0.01, 500))
    bare = PIDCoupling(50.0, 0.5, 0.0, T)
    pc = PassivityController(PIDCoupling(50.0, 0.5, 0.0, T))
    for a, b in zip(x_r, x_i, strict=True):
        f = bare.step(a, b)
        g = pc.step(a, b)
        if pc.components.alpha == 0.0:
            assert g == f
        assert pc.energy >= -1e-12


def test_alpha_cap() -> None:
    x = 0.01
    v = 0.0
    coupling = DelayedMeasurement(SpringDamperCoupling(K, 0.0, T), x)
    pc = PassivityController(coupling, alpha_max=0.05, v2_floor=1e-12)
    alphas = []
    for _ in range(3000):
        f = pc.step(0.0, x)
        alphas.append(pc.components.alpha)
        v += T * f / MASS
        x += T * v
    assert max(alphas) == 0.05

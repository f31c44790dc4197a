"""The haptic device of Section 4.1: a planar 1-DOF rotating link on a vertical joint,
driven by a DC motor through a 1:80 gearbox.

Every quantity is expressed on the joint side: angle in rad, torque in N·m, inertia
in kg·m².  The joint moves in a horizontal plane (vertical joint axis), so gravity
does not act on it.

Continuous model between samples (the motor amplifier is a current amplifier, so the
electrical time constant, ~0.1 ms for a small DC motor, is neglected beside the 1 ms
sampling period)::

    M ẍ = τ_m + τ_ext − b ẋ − k x − τ_c sgn(ẋ)

with ``M = link_inertia + gear_ratio² · rotor_inertia (+ operator inertia)``,
``τ_m = clip(τ_cmd, ±torque_limit)`` and Coulomb friction ``τ_c`` (stiction up to
``τ_c`` when ẋ = 0).  ``k`` and the operator terms come from the operator model.

Parameters the paper does not give (placeholders until calibration)
------------------------------------------------------------------
The motor constants are those of a Maxon RE 25 graphite-brush 24 V motor
(catalogue order no. 118752; values as recalled from the catalogue class, to be
confirmed by calibration): torque constant 23.4 mN·m/A, rotor inertia 10.8 g·cm².
Reflected through 1:80 the rotor adds 80² · 1.08e-6 = 6.9e-3 kg·m², about 28 % of
the link.  The amplifier is taken as a current amplifier of 1 A/V.  The torque limit
2.8 N·m is 80 · 23.4 mN·m/A · 1.5 A (a continuous-current rating of that class of
motor), gearbox efficiency taken as 1.  Friction is a placeholder: viscous
0.01 N·m·s/rad and Coulomb 0.02 N·m at the joint (under 1 % of the torque limit,
the order a small 1:80 spur/planetary gearhead shows).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

from fuzzycoupling.validate import check_real

__all__ = ["LINK_INERTIA", "Device", "LinearPlant", "discretize"]

#: The link's moment of inertia about the joint, Section 4.1 (kg·m²).
LINK_INERTIA = 2.438e-2


@dataclass(frozen=True)
class Device:
    """The 1-DOF link, gearbox and DC motor, referred to the joint.

    Parameters
    ----------
    inertia
        Link inertia about the joint (kg·m²), Section 4.1.
    gear_ratio
        Motor turns per joint turn (1:80 in Section 4.1).
    torque_constant
        Motor torque constant (N·m/A).
    amplifier_gain
        Current-amplifier transconductance (A/V).
    rotor_inertia
        Motor rotor inertia (kg·m²), reflected by ``gear_ratio²``.
    viscous_friction
        Joint-side viscous friction b (N·m·s/rad).
    coulomb_friction
        Joint-side Coulomb friction τ_c (N·m); also the stiction limit.
    torque_limit
        Largest joint torque the motor delivers (N·m); ``inf`` for none.
    actuator_gain
        Joint torque per unit of coupling output f_i (N·m per unit), > 0: the whole
        command path (DAC, amplifier, torque constant, gearbox).  1.0 (default) means
        the coupling's gains are joint-torque gains; a coupling that commands amplifier
        volts has ``actuator_gain = torque_per_volt``.  The scenario's controller
        (:func:`fuzzycoupling.sim.build_coupling`, used by the simulator and the servo
        alike) applies it by multiplying the coupling's gains (eq. 1-4 are linear in
        K, B, Ki for a given δ, and δ depends only on Δx, Δẋ), so ``f_i`` is joint N·m.
    """

    inertia: float = LINK_INERTIA
    gear_ratio: float = 80.0
    torque_constant: float = 23.4e-3
    amplifier_gain: float = 1.0
    rotor_inertia: float = 10.8e-7
    viscous_friction: float = 0.01
    coulomb_friction: float = 0.02
    torque_limit: float = 2.8
    actuator_gain: float = 1.0

    def __post_init__(self) -> None:
        for name in ("inertia", "gear_ratio", "torque_constant", "amplifier_gain",
                     "actuator_gain"):
            object.__setattr__(self, name, check_real(name, getattr(self, name), positive=True))
        for name in ("rotor_inertia", "viscous_friction", "coulomb_friction"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), nonnegative=True))
        lim = self.torque_limit
        if isinstance(lim, int | float) and not isinstance(lim, bool) and lim == float("inf"):
            object.__setattr__(self, "torque_limit", float("inf"))
        else:
            object.__setattr__(self, "torque_limit",
                               check_real("torque_limit", lim, positive=True))

    @property
    def reflected_rotor_inertia(self) -> float:
        """``gear_ratio² · rotor_inertia`` (kg·m²)."""
        return self.gear_ratio**2 * self.rotor_inertia

    @property
    def joint_inertia(self) -> float:
        """Link plus reflected rotor inertia (kg·m²), without the operator."""
        return self.inertia + self.reflected_rotor_inertia

    @property
    def torque_per_volt(self) -> float:
        """Joint torque per volt of amplifier command (N·m/V)."""
        return self.gear_ratio * self.torque_constant * self.amplifier_gain

    def plant(self, *, extra_inertia: float = 0.0, extra_damping: float = 0.0,
              stiffness: float = 0.0) -> LinearPlant:
        """The linear part with an operator's inertia, damping and stiffness added."""
        return LinearPlant(self.joint_inertia + extra_inertia,
                           self.viscous_friction + extra_damping, stiffness)


@dataclass(frozen=True)
class LinearPlant:
    """``M ẍ + b ẋ + k x = u``: state ``(x, ẋ)``, input ``u`` (N·m)."""

    inertia: float
    damping: float
    stiffness: float

    def matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Continuous ``A`` (2, 2) and ``B`` (2, 1)."""
        M = self.inertia
        A = np.array([[0.0, 1.0], [-self.stiffness / M, -self.damping / M]])
        B = np.array([[0.0], [1.0 / M]])
        return A, B


def discretize(plant: LinearPlant, period: float) -> tuple[NDArray[np.float64],
                                                           NDArray[np.float64]]:
    """Exact zero-order-hold discretization: ``Φ = e^{A T}``, ``Γ = ∫₀ᵀ e^{A s} ds B``.

    Computed once from the matrix exponential of the block matrix ``[[A, B], [0, 0]] T``
    (as python-control's ``forced_response`` does).  Remembered for the last few
    hundred plants, since a sweep over coupling gains discretizes one plant per
    scenario (each call returns fresh arrays).
    """
    # keyed by the bits, so that -0.0 and 0.0 (equal as floats) are not mixed up
    key = struct.pack("<4d", plant.inertia, plant.damping, plant.stiffness, period)
    Phi, Gam = _discretize(key)
    return Phi.copy(), Gam.copy()


@lru_cache(maxsize=512)
def _discretize(key: bytes) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    inertia, damping, stiffness, period = struct.unpack("<4d", key)
    A, B = LinearPlant(inertia, damping, stiffness).matrices()
    n, m = A.shape[0], B.shape[1]
    blk = np.zeros((n + m, n + m))
    blk[:n, :n] = A
    blk[:n, n:] = B
    E = expm(blk * period)
    return np.ascontiguousarray(E[:n, :n]), np.ascontiguousarray(E[:n, n:])

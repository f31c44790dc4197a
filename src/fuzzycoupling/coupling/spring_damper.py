"""Baseline couplings: the spring-damper virtual coupling in both causalities."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from fuzzycoupling.coupling import _kernels as k
from fuzzycoupling.coupling._base import KernelCoupling, step_input
from fuzzycoupling.coupling._validate import check_choice, check_gain, check_period

__all__ = ["AdamsHannafordCoupling", "SpringDamperComponents", "SpringDamperCoupling"]

Causality = Literal["impedance", "admittance"]
_CAUSALITY = ("impedance", "admittance")


@dataclass(frozen=True)
class SpringDamperComponents:
    """The last tick: deflection Δx (rad) and rate Δv (rad/s), spring and damper terms
    and total force through the element (N·m), and the command returned."""

    deflection: float
    deflection_rate: float
    spring: float
    damper: float
    force: float
    output: float


class _SpringDamper(KernelCoupling):
    _T_SLOT = k.SD_T
    _FAULT_SLOT = k.SD_FAULT
    _owner = "SpringDamperCoupling"
    _velocity_ports = False

    def __init__(self, K: float, B: float, T: float, *, causality: Causality = "impedance",
                 first_sample: Literal["zero", "bumpless"] = "zero") -> None:
        owner = self._owner
        params = np.zeros(k.SD_NPARAMS)
        params[k.SD_K] = check_gain(owner, "K", K)
        params[k.SD_B] = check_gain(owner, "B", B)
        params[k.SD_T] = check_period(owner, T)
        self._causality = check_choice(owner, "causality", causality, _CAUSALITY)
        fs = check_choice(owner, "first_sample", first_sample, ("zero", "bumpless"))
        if self._causality == "admittance" and not params[k.SD_B] + params[k.SD_K] * \
                params[k.SD_T] > 0.0:
            raise ValueError(f"{owner}: admittance causality needs B + K·T > 0 to solve for "
                             f"the motion, got K={K!r}, B={B!r}")
        params[k.SD_VELOCITY_PORTS] = 1.0 if self._velocity_ports else 0.0
        params[k.SD_BUMPLESS] = 1.0 if fs == "bumpless" else 0.0
        params.setflags(write=False)
        self._params = params
        self._state = np.zeros(k.SD_STATE_SIZE)
        self._kernel = (k.spring_damper_step if self._causality == "impedance"
                        else k.spring_damper_admittance_step)

    @property
    def causality(self) -> str:
        return self._causality

    @property
    def components(self) -> SpringDamperComponents:
        s = self._state
        return SpringDamperComponents(
            deflection=float(s[k.SD_DX]), deflection_rate=float(s[k.SD_DV]),
            spring=float(s[k.SD_P]), damper=float(s[k.SD_D]), force=float(s[k.SD_FORCE]),
            output=float(s[k.SD_OUT]))


class SpringDamperCoupling(_SpringDamper):
    """Spring-damper virtual coupling between the device and the virtual environment.

    The virtual coupling of J. E. Colgate, M. C. Stanley and J. M. Brown, "Issues in
    the haptic display of tool use", IROS 1995, and C. B. Zilles and J. K. Salisbury,
    "A constraint-based god-object method for haptic display", IROS 1995: a spring K
    (N·m/rad) and damper B (N·m·s/rad) between the VE point x_r and the device
    point x_i (rad), sampled with period T (s), velocity by backward difference.

    ``causality="impedance"`` (default): ``step(x_r, x_i)`` returns the force on
    the device, ``K·Δx + B·(Δx(nT) − Δx((n−1)T))/T`` with Δx = x_r − x_i (the VE
    receives the reaction).  ``first_sample`` as in :class:`PIDCoupling`.

    ``causality="admittance"``: ``step(f, x_r)`` takes the force f (N·m) the
    coupling must transmit to the device and returns the device position command
    ``x_i = x_r − Δx``, Δx solving K·Δx + B·(Δx − Δx_prev)/T = f: the exact inverse
    of the impedance form (starting from zero deflection).

    Bad input: a NaN/inf input returns 0.0 force (impedance) or holds the last
    valid position (admittance; 0.0 before any) and latches :attr:`fault`.
    """

    _owner = "SpringDamperCoupling"

    def step(self, a: float, b: float) -> float:
        """Impedance: ``step(x_r, x_i) -> force``; admittance: ``step(f, x_r) -> x_i``."""
        return self._kernel(self._params, self._state, step_input(a), step_input(b))  # type: ignore[no-any-return]


class AdamsHannafordCoupling(_SpringDamper):
    """Virtual coupling network of R. J. Adams and B. Hannaford, "Stable haptic
    interaction with virtual environments", IEEE Trans. Robot. Automat. 15(3),
    465–474, 1999, in its velocity-port form.

    Adams and Hannaford write the haptic interface and the coupling as two-port
    networks with (force, velocity) port pairs and choose the coupling so that
    the two-port satisfies Llewellyn's absolute-stability criterion.  The coupling
    element is Z_c(z) = B_c + K_c·T·z/(z − 1): a damper and a spring on the
    backward-Euler integral of the port velocity difference.

    ``causality="impedance"``: ``step(v_r, v_i)`` (rad/s) returns the force on the
    device ``B_c·Δv + K_c·Δx``, Δv = v_r − v_i, Δx(n) = Δx(n−1) + T·Δv(n).

    ``causality="admittance"``: ``step(f, v_r)`` takes the force f (N·m) through
    the coupling and returns the device velocity command ``v_i = v_r − Δv`` with
    Δv = Z_c⁻¹ f; B_c + K_c·T > 0 is required.

    The stability-based selection of K_c and B_c (from device mass and damping)
    is not automated here.  Bad input: a NaN/inf input returns 0.0 (force or
    velocity) and latches :attr:`fault`.
    """

    _owner = "AdamsHannafordCoupling"
    _velocity_ports = True

    def step(self, a: float, b: float) -> float:
        """Impedance: ``step(v_r, v_i) -> force``; admittance: ``step(f, v_r) -> v_i``."""
        return self._kernel(self._params, self._state, step_input(a), step_input(b))  # type: ignore[no-any-return]

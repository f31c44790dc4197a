"""Baseline couplings: the spring-damper virtual coupling in both causalities."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from fuzzycoupling.coupling import kernels as k
from fuzzycoupling.coupling.base import KernelCoupling, step_input
from fuzzycoupling.validate import check_choice, check_real, invalid

__all__ = ["AdamsHannafordCoupling", "SpringDamperComponents", "SpringDamperCoupling",
           "VirtualCouplingDesign", "adams_hannaford_design", "colgate_design"]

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
    _T_SLOT = k.SpringDamperParam.T
    _FAULT_SLOT = k.SpringDamperState.FAULT
    _owner = "SpringDamperCoupling"
    _velocity_ports = False

    def __init__(self, K: float, B: float, T: float, *, causality: Causality = "impedance",
                 first_sample: Literal["zero", "bumpless"] = "zero",
                 _velocity_ports: bool | None = None) -> None:
        if _velocity_ports is not None:
            self._velocity_ports = _velocity_ports
        owner = self._owner
        gain_k = check_real(f"{owner}.K", K, nonnegative=True)
        gain_b = check_real(f"{owner}.B", B, nonnegative=True)
        period = check_real(f"{owner}.T", T, positive=True)
        self._causality = check_choice(f"{owner}.causality", causality, _CAUSALITY)
        fs = check_choice(f"{owner}.first_sample", first_sample, ("zero", "bumpless"))
        if self._causality == "admittance" and not gain_b + gain_k * period > 0.0:
            raise invalid(f"{owner}.causality", "admittance", f"'impedance' when B + K·T = "
                          f"{gain_b + gain_k * period!r} <= 0 (K = {K!r}, B = {B!r}): admittance "
                          "needs B + K·T > 0 to solve for the motion")
        params = k.SpringDamperParam.pack(
            k=gain_k, b=gain_b, t=period, velocity_ports=1.0 if self._velocity_ports else 0.0,
            bumpless=1.0 if fs == "bumpless" else 0.0)
        params.setflags(write=False)
        self._params = params
        self._state = np.zeros(k.SpringDamperState.size())
        self._kernel = (k.spring_damper_step if self._causality == "impedance"
                        else k.spring_damper_admittance_step)

    @property
    def causality(self) -> str:
        return self._causality

    @property
    def kernel_name(self) -> str:
        """``"spring_damper"`` (impedance causality on positions: also the
        Adams-Hannaford network on sampled positions, the same element),
        ``"spring_damper_velocity"`` or ``"spring_damper_admittance"``."""
        if self._causality == "admittance":
            return "spring_damper_admittance"
        return "spring_damper_velocity" if self._params[k.SpringDamperParam.VELOCITY_PORTS] else \
            "spring_damper"

    @property
    def components(self) -> SpringDamperComponents:
        s = k.SpringDamperState.unpack(self._state)
        return SpringDamperComponents(
            deflection=s["dx"], deflection_rate=s["dv"], spring=s["p"], damper=s["d"],
            force=s["force"], output=s["out"])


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
        return self._kernel(self._params, self._state, step_input(a), step_input(b))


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

    ``ports="position"``: the same network on a position-sampled device, the port
    velocities being backward differences of the sampled positions:
    ``step(x_r, x_i)`` (rad).  Z_c applied to V = (1 − z⁻¹)/T·X is exactly
    K_c·ΔX + B_c·(1 − z⁻¹)/T·ΔX (the backward-Euler integral of a backward
    difference telescopes), so the kernel computes that form directly, from a zero
    initial state, without the rounding drift of integrating differenced positions.
    This is the form a scenario's ``coupling.type = "adams_hannaford"`` runs.

    :func:`adams_hannaford_design` chooses K_c and B_c from the device.  Bad input:
    a NaN/inf input returns 0.0 (force or velocity) and latches :attr:`fault`.
    """

    _owner = "AdamsHannafordCoupling"
    _velocity_ports = True

    def __init__(self, K: float, B: float, T: float, *, causality: Causality = "impedance",
                 first_sample: Literal["zero", "bumpless"] = "zero",
                 ports: Literal["velocity", "position"] = "velocity") -> None:
        kind = check_choice(f"{self._owner}.ports", ports, ("velocity", "position"))
        super().__init__(K, B, T, causality=causality, first_sample=first_sample,
                         _velocity_ports=kind == "velocity")

    @property
    def ports(self) -> str:
        """``"velocity"`` or ``"position"``."""
        return "velocity" if self._params[k.SpringDamperParam.VELOCITY_PORTS] else "position"

    def step(self, a: float, b: float) -> float:
        """Impedance: ``step(v_r, v_i) -> force``; admittance: ``step(f, v_r) -> v_i``."""
        return self._kernel(self._params, self._state, step_input(a), step_input(b))


# --------------------------------------------------------------------------- design rules
@dataclass(frozen=True)
class VirtualCouplingDesign:
    """A virtual coupling chosen by a published design rule.

    ``K`` (N·m/rad) and ``B`` (N·m·s/rad) are joint-side gains; ``proxy_mass``
    (kg·m²) and ``proxy_damping`` (N·m·s/rad) are Adams and Hannaford's admittance-
    display proxy (0 for impedance display); ``budget`` is the share of the device's
    damping the coupling uses, ``K·T/2 + B = budget·b``; ``rule`` cites the source.
    """

    K: float
    B: float
    proxy_mass: float
    proxy_damping: float
    budget: float
    rule: str


def _budget(owner: str, damping: float, T: float, margin: float) -> float:
    b = check_real(f"{owner}.damping", damping, nonnegative=True)
    check_real(f"{owner}.T", T, positive=True)
    m = check_real(f"{owner}.margin", margin, nonnegative=True)
    if not 0.0 < m <= 1.0:
        raise invalid(f"{owner}.margin", margin, "in (0, 1]")
    if b == 0.0:
        raise invalid(f"{owner}.damping", damping, "> 0 (a device without viscous damping "
                      "admits no absolutely stable sampled coupling, b >= K·T/2 + B)")
    return m * b


def colgate_design(damping: float, T: float, *, margin: float = 0.9) -> VirtualCouplingDesign:
    """The stiffest passive spring coupling of Colgate, Stanley and Brown (IROS 1995).

    A sampled spring-damper coupling on a device of viscous damping b (N·m·s/rad)
    is passive, and the device-plus-coupling two-port absolutely stable, iff
    ``b >= K·T/2 + B`` (J. E. Colgate and G. G. Schenkel, "Passivity of a class of
    sampled-data systems", J. Robotic Systems 14(1), 1997; the boundary is
    derived for this coupling in :mod:`fuzzycoupling.analysis.twoport`).  The rule
    spends ``margin`` of that budget on stiffness alone: ``K = 2·margin·b/T``,
    ``B = 0``.
    """
    budget = _budget("colgate_design", damping, T, margin)
    return VirtualCouplingDesign(2.0 * budget / T, 0.0, 0.0, 0.0, margin,
                                 "Colgate, Stanley & Brown 1995; Colgate & Schenkel 1997: "
                                 "K = 2·margin·b/T, B = 0")


def adams_hannaford_design(mass: float, damping: float, T: float, *, margin: float = 0.9
                           ) -> VirtualCouplingDesign:
    """Adams and Hannaford's virtual coupling (IEEE Trans. Robot. Automat. 15(3), 1999).

    Their method: choose the coupling so that the haptic interface plus coupling
    two-port satisfies Llewellyn's absolute-stability criterion; then every passive
    operator and every passive virtual environment is stable.  For this device
    (mass M kg·m², damping b N·m·s/rad, period T s) the criterion's boundary is
    ``K_c·T/2 + B_c = b`` (impedance display, and the device-side condition Re g₁₁ >= 0
    of admittance display).  The criterion fixes only that sum; this rule spends
    ``margin`` of it in equal halves on the spring's sampling loss and on the damper,
    ``K_c·T/2 = B_c = margin·b/2``: the two terms then contribute equally to the
    coupling's impedance at the Nyquist frequency, ``|Z_c(−1)| = K_c·T/2 + B_c``.
    The split is ours, stated here; Adams and Hannaford give the criterion.  This is
    the impedance-display design (``proxy_mass = proxy_damping = 0``); the admittance
    display's proxy comes from the full two-port,
    :func:`fuzzycoupling.analysis.adams_hannaford_admittance`.  ``mass`` is checked
    (> 0) and kept for that step.
    """
    budget = _budget("adams_hannaford_design", damping, T, margin)
    check_real("adams_hannaford_design.mass", mass, positive=True)
    return VirtualCouplingDesign(budget / T, budget / 2.0, 0.0, 0.0, margin,
                                 "Adams & Hannaford 1999 (Llewellyn absolute stability): "
                                 "K_c·T/2 = B_c = margin·b/2")

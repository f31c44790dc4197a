"""Time-domain passivity observer and controller around any force-output coupling."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from fuzzycoupling.coupling import kernels as k
from fuzzycoupling.coupling.base import KernelCoupling, step_input
from fuzzycoupling.coupling.protocol import Coupling
from fuzzycoupling.validate import check_choice, check_real

__all__ = ["PassivityComponents", "PassivityController"]


@dataclass(frozen=True)
class PassivityComponents:
    """The last tick: observed energy before and after correction (J), added damping
    α (N·m·s/rad), port velocity (rad/s), wrapped and corrected force (N·m), and
    the wrapped coupling's own components."""

    observed_energy: float
    energy: float
    alpha: float
    velocity: float
    force_in: float
    output: float
    inner: object


class PassivityController(KernelCoupling):
    """Passivity observer / passivity controller of B. Hannaford and J.-H. Ryu,
    "Time-domain passivity control of haptic interfaces", IEEE Trans. Robot.
    Automat. 18(1), 1–10, 2002, wrapped around a force-output coupling.

    Observer: E(n) = E(n−1) + T·f(n)·v(n), with f the wrapped coupling's force and
    v the velocity of its port (power f·v flows into the coupling).  Controller:
    when E(n) < 0 it adds a variable damper α = −E(n)/(T·max(v², v2_floor)),
    capped at ``alpha_max``, returns f + α·v, and corrects E(n) += T·α·v².

    The port velocity is the backward difference of the wrapped coupling's
    displacement port x_r − x_i (v(0) = 0), or the velocity difference v_r − v_i
    for :class:`AdamsHannafordCoupling` with velocity ports (impedance causality).

    Parameters
    ----------
    coupling
        A coupling in impedance causality (force out): :class:`PIDCoupling`,
        :class:`FuzzyCoupling`, :class:`SpringDamperCoupling` or
        :class:`AdamsHannafordCoupling`.
    alpha_max
        Cap on α (N·m·s/rad), > 0 (inf allowed).
    v2_floor
        Floor on v² ((rad/s)²), > 0, so that α stays finite at rest.
    first_sample
        Position ports: ``"bumpless"`` (default) takes v(0) = 0; ``"zero"`` the zero
        initial state (x_r − x_i)(−T) = 0 of eq. (3), so that the energy a coupling
        delivers at the first sample (a step present at n = 0) is observed too.

    Bad input: a NaN/inf input returns 0.0 and latches :attr:`fault` (the wrapped
    coupling latches its own fault too).
    """

    _T_SLOT = k.PassivityParam.T
    _FAULT_SLOT = k.PassivityState.FAULT
    _KERNEL_NAME = "passivity"

    def __init__(self, coupling: Coupling, *, alpha_max: float = float("inf"),
                 v2_floor: float = 1e-6,
                 first_sample: Literal["zero", "bumpless"] = "bumpless") -> None:
        from fuzzycoupling.coupling.spring_damper import AdamsHannafordCoupling, _SpringDamper

        owner = "PassivityController"
        if not isinstance(coupling, Coupling):
            raise TypeError(f"{owner}.coupling = {coupling!r}: must follow the Coupling "
                            "protocol")
        if isinstance(coupling, _SpringDamper) and coupling.causality != "impedance":
            raise ValueError(f"{owner}.coupling = a coupling of causality "
                             f"{coupling.causality!r}: must output a force (impedance "
                             "causality)")
        a_max = check_real(f"{owner}.alpha_max", alpha_max, positive=True, allow_inf=True)
        v2_min = check_real(f"{owner}.v2_floor", v2_floor, positive=True)
        velocity = isinstance(coupling, AdamsHannafordCoupling) and coupling.ports == "velocity"
        fs = check_choice(f"{owner}.first_sample", first_sample, ("zero", "bumpless"))
        params = k.PassivityParam.pack(t=coupling.T, alpha_max=a_max, v2_min=v2_min,
                                       velocity_ports=1.0 if velocity else 0.0,
                                       bumpless=1.0 if fs == "bumpless" else 0.0)
        params.setflags(write=False)
        self._params = params
        self._state = np.zeros(k.PassivityState.size())
        self._coupling = coupling
        self._kernel = k.passivity_step

    @property
    def coupling(self) -> Coupling:
        return self._coupling

    def reset(self) -> None:
        """Reset the observer and the wrapped coupling; clear latched faults."""
        self._state[:] = 0.0
        self._coupling.reset()

    def step(self, a: float, b: float) -> float:
        """Corrected force from the wrapped coupling's ``step(a, b)`` (same arguments)."""
        a = step_input(a)
        b = step_input(b)
        f = self._coupling.step(a, b)
        return self._kernel(self._params, self._state, f, a, b)

    @property
    def energy(self) -> float:
        """Corrected observed energy E(n) (J)."""
        return float(self._state[k.PassivityState.ENERGY])

    @property
    def fault(self) -> bool:
        """True once this controller or the wrapped coupling saw a NaN/inf input."""
        return bool(self._state[k.PassivityState.FAULT]) or self._coupling.fault

    @property
    def components(self) -> PassivityComponents:
        s = k.PassivityState.unpack(self._state)
        return PassivityComponents(
            observed_energy=s["observed"], energy=s["energy"], alpha=s["alpha"],
            velocity=s["v"], force_in=s["f_in"], output=s["out"],
            inner=self._coupling.components)

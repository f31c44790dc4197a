"""Passivity of a sampled virtual wall (Colgate & Schenkel, 1997): the one home of the
boundary every map and verdict draws.

A wall of stiffness K (N·m/rad) and damping B (N·m·s/rad), computed from the sampled
position with a backward-difference velocity and held over the period T (s), on a
device of physical damping b (N·m·s/rad), is passive iff ``b > K·T/2 + |B|``.  Where
the gains are in the coupling's units and the device turns one unit of coupling
output into g N·m of joint torque (``device.actuator_gain``), the wall the device
feels is (g·K, g·B): passive iff ``b > g·K·T/2 + g·|B|``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

from fuzzycoupling.validate import check_real

if TYPE_CHECKING:
    from fuzzycoupling.sim import Scenario

__all__ = ["WallPassivity", "device_damping_of", "passivity_boundary_stiffness",
           "wall_passivity"]


@dataclass(frozen=True)
class WallPassivity:
    """Colgate–Schenkel verdict: ``margin = b − g·K·T/2 − g·|B|`` (N·m·s/rad), passive
    iff ``margin > 0``; ``max_stiffness`` the largest passive K at this B (in K's units,
    0 if none)."""

    passive: bool
    margin: float
    stiffness: float
    damping: float
    period: float
    device_damping: float
    max_stiffness: float
    actuator_gain: float = 1.0

    def as_dict(self) -> dict[str, float | bool]:
        """A plain dict (for JSON)."""
        return asdict(self)


def passivity_boundary_stiffness(damping: float, period: float, device_damping: float,
                                 actuator_gain: float = 1.0) -> float:
    """The largest passive stiffness ``2(b − g·|B|)/(g·T)``, floored at 0 (N·m/rad for
    g = 1; else in the coupling's units, like ``damping``)."""
    g = actuator_gain
    return max(0.0, 2.0 * (device_damping - g * abs(damping)) / (g * period))


def wall_passivity(stiffness: float, damping: float, period: float,
                   device_damping: float, actuator_gain: float = 1.0) -> WallPassivity:
    """Colgate & Schenkel's condition ``b > g·K·T/2 + g·|B|``."""
    K = check_real("stiffness", stiffness, nonnegative=True)
    B = check_real("damping", damping)
    T = check_real("period", period, positive=True)
    b = check_real("device_damping", device_damping, nonnegative=True)
    g = check_real("actuator_gain", actuator_gain, positive=True)
    margin = b - (g * K) * T / 2.0 - abs(g * B)
    return WallPassivity(passive=margin > 0.0, margin=margin, stiffness=K, damping=B,
                         period=T, device_damping=b,
                         max_stiffness=passivity_boundary_stiffness(B, T, b, g),
                         actuator_gain=g)


def device_damping_of(scenario: Scenario) -> float:
    """The damping b the wall's passivity is measured against (N·m·s/rad): the device's
    viscous friction plus the operator's damping at the handle radius."""
    op = scenario.operator
    return scenario.device.viscous_friction + getattr(op, "damping", 0.0) * op.radius**2

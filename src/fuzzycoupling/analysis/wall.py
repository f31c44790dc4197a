"""Passivity of a sampled virtual wall (Colgate & Schenkel, 1997).

A wall of stiffness K (N·m/rad) and damping B (N·m·s/rad), computed from the sampled
position with a backward-difference velocity and held over the period T (s), on a
device of physical damping b (N·m·s/rad), is passive iff ``b > K·T/2 + |B|``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from fuzzycoupling.validate import check_real

__all__ = ["WallPassivity", "passivity_boundary_stiffness", "wall_passivity"]


@dataclass(frozen=True)
class WallPassivity:
    """Colgate–Schenkel verdict: ``margin = b − K·T/2 − |B|`` (N·m·s/rad), passive iff
    ``margin > 0``; ``max_stiffness`` the largest passive K at this B (N·m/rad, 0 if
    none)."""

    passive: bool
    margin: float
    stiffness: float
    damping: float
    period: float
    device_damping: float
    max_stiffness: float

    def as_dict(self) -> dict[str, float | bool]:
        """A plain dict (for JSON)."""
        return asdict(self)


def passivity_boundary_stiffness(damping: float, period: float,
                                 device_damping: float) -> float:
    """The largest passive stiffness ``2(b − |B|)/T`` (N·m/rad), floored at 0."""
    return max(0.0, 2.0 * (device_damping - abs(damping)) / period)


def wall_passivity(stiffness: float, damping: float, period: float,
                   device_damping: float) -> WallPassivity:
    """Colgate & Schenkel's condition ``b > K·T/2 + |B|``."""
    K = check_real("stiffness", stiffness, nonnegative=True)
    B = check_real("damping", damping)
    T = check_real("period", period, positive=True)
    b = check_real("device_damping", device_damping, nonnegative=True)
    margin = b - K * T / 2.0 - abs(B)
    return WallPassivity(passive=margin > 0.0, margin=margin, stiffness=K, damping=B,
                         period=T, device_damping=b,
                         max_stiffness=passivity_boundary_stiffness(B, T, b))

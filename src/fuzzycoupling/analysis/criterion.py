"""The simulation stability criterion: an oscillation / divergence detector on a trace.

A run is judged on the device velocity ``v_i`` (rad/s), which is zero at any rest
point whatever the equilibrium position, over two windows of the run (fractions of
its duration): an *early* one after the transient, [1/4, 1/2), and a *late* one,
[3/4, 1].  With ``A`` the largest |v_i| in a window (the envelope of an oscillation):

* ``diverged``: a non-finite sample, or |x_i| beyond ``position_bound`` (rad);
* ``oscillating``: ``A_late >= growth_ratio · A_early`` and ``A_late > velocity_floor``:
  the motion is not dying out (growing, or a sustained limit cycle);
* ``stable`` otherwise.

``growth_ratio = 1`` puts the boundary where a linear loop's slowest mode neither
grows nor decays, i.e. at the linear stability boundary (a test checks it against
Colgate & Schenkel's analytic boundary).  ``velocity_floor`` (0.01 rad/s, about
0.6 °/s at the joint) ignores motion below what an encoder-quantised loop can resolve
or an operator can feel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.sim import Trace
from fuzzycoupling.validate import check_real

__all__ = ["STATUSES", "StabilityCriterion", "StabilityVerdict", "assess"]

STATUSES = ("stable", "oscillating", "diverged")


@dataclass(frozen=True)
class StabilityVerdict:
    """The criterion's judgement of one run.

    ``growth`` is ``A_late / A_early`` (nan when both are 0), ``late_amplitude`` is
    ``A_late`` (rad/s).
    """

    status: str
    growth: float
    late_amplitude: float

    @property
    def stable(self) -> bool:
        """True iff ``status == "stable"``."""
        return self.status == "stable"


@dataclass(frozen=True)
class StabilityCriterion:
    """Thresholds of the oscillation / divergence detector (see the module docstring)."""

    growth_ratio: float = 1.0
    velocity_floor: float = 0.01
    position_bound: float = 100.0

    def __post_init__(self) -> None:
        for name in ("growth_ratio", "velocity_floor", "position_bound"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), positive=True))

    def assess_arrays(self, x: NDArray[np.float64],
                      v: NDArray[np.float64]) -> tuple[NDArray[np.int64],
                                                       NDArray[np.float64],
                                                       NDArray[np.float64]]:
        """Vectorised core: ``x``, ``v`` of shape (N, n); returns per run the index into
        :data:`STATUSES`, the growth ratio and the late amplitude."""
        x = np.atleast_2d(x)
        v = np.atleast_2d(v)
        n = v.shape[1]
        early = np.abs(v[:, n // 4:n // 2])
        late = np.abs(v[:, (3 * n) // 4:])
        with np.errstate(invalid="ignore", over="ignore"):
            a_early = early.max(axis=1)
            a_late = late.max(axis=1)
            growth = np.where(a_early > 0, a_late / np.where(a_early > 0, a_early, 1.0),
                              np.where(a_late > 0, np.inf, np.nan))
            finite = np.isfinite(x).all(axis=1) & np.isfinite(v).all(axis=1)
            bounded = np.abs(np.where(np.isfinite(x), x, np.inf)).max(axis=1) \
                <= self.position_bound
        diverged = ~(finite & bounded)
        oscillating = ~diverged & (a_late > self.velocity_floor) & \
            (a_late >= self.growth_ratio * a_early)
        status = np.where(diverged, 2, np.where(oscillating, 1, 0)).astype(np.int64)
        return status, growth, a_late

    def assess(self, trace: Trace) -> StabilityVerdict:
        """Judge one trace."""
        s, g, a = self.assess_arrays(trace.x_i[None, :], trace.v_i[None, :])
        return StabilityVerdict(STATUSES[int(s[0])], float(g[0]), float(a[0]))


def assess(trace: Trace, criterion: StabilityCriterion | None = None) -> StabilityVerdict:
    """Judge ``trace`` with ``criterion`` (default thresholds if None)."""
    return (criterion or StabilityCriterion()).assess(trace)

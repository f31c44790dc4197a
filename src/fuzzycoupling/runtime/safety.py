"""The safety layer of the servo loop: a thin owner of the compiled safety kernel of
:mod:`fuzzycoupling.coupling.safety` (the same kernel the simulator runs), fed by
device samples.

Limits come from the scenario file's ``[safety]`` table
(:class:`~fuzzycoupling.coupling.safety.SafetyLimits`); the stages and their order
are documented in :mod:`fuzzycoupling.coupling.safety`.
"""

from __future__ import annotations

import math

import numpy as np

from fuzzycoupling.coupling import Coupling
from fuzzycoupling.coupling.safety import (
    RESET_SLOTS,
    SAFETY_STATE_SIZE,
    Fault,
    SafetyLimits,
    SafetyState,
    safety_check,
    safety_hold,
    safety_latch,
    safety_output,
)
from fuzzycoupling.runtime.packet import Sample
from fuzzycoupling.validate import invalid

__all__ = ["SafetyLayer"]


class SafetyLayer:
    """Wraps ``coupling`` (which outputs a joint torque, N·m) with ``limits``.

    Parameters
    ----------
    coupling
        Any :class:`~fuzzycoupling.coupling.Coupling` whose ``step(x_r, x_i)``
        returns the device torque (N·m).
    limits
        With ``torque_limit`` resolved (see :meth:`SafetyLimits.resolved`).
    """

    def __init__(self, coupling: Coupling, limits: SafetyLimits) -> None:
        if limits.torque_limit is None:
            raise invalid("SafetyLayer limits.torque_limit", None,
                          "a number (use limits.resolved(device.torque_limit))")
        self.coupling = coupling
        self.limits = limits
        self._params = limits.kernel_params()
        self._params.setflags(write=False)
        self._state = np.zeros(SAFETY_STATE_SIZE)
        self._prev_ns = 0

    # ------------------------------------------------------------------ figures
    @property
    def params(self) -> np.ndarray:
        """The kernel's read-only parameter array (``SafetyParam`` slots)."""
        return self._params

    @property
    def state(self) -> np.ndarray:
        """The kernel's live state array (``SafetyState`` slots)."""
        return self._state

    @property
    def fault(self) -> Fault:
        """The latched fault bits (``Fault.NONE`` when none)."""
        return Fault(int(self._state[SafetyState.FAULT]))

    @property
    def fault_tick(self) -> int | None:
        """Tick of the latch (None when none is latched)."""
        tick = int(self._state[SafetyState.FAULT_TICK])
        return tick if self.fault and tick >= 0 else None

    @property
    def fault_count(self) -> int:
        """Latch events since construction."""
        return int(self._state[SafetyState.FAULT_COUNT])

    @property
    def clamped_ticks(self) -> int:
        """Ticks whose command was clamped."""
        return int(self._state[SafetyState.CLAMPED])

    @property
    def peak_torque(self) -> float:
        """Largest |command| sent (N·m)."""
        return float(self._state[SafetyState.PEAK])

    @property
    def coupling_output(self) -> float:
        """Last raw coupling output (N·m)."""
        return float(self._state[SafetyState.COUPLING_OUT])

    @property
    def velocity(self) -> float:
        """Last velocity estimate (rad/s)."""
        return float(self._state[SafetyState.VELOCITY])

    # ------------------------------------------------------------------ control
    def warm(self) -> None:
        """Load every stage's compiled kernel now, on scratch state (the first call of
        each costs milliseconds: not inside a servo tick, not at the first fault)."""
        scratch = np.zeros(SAFETY_STATE_SIZE)
        safety_check(self._params, scratch, 0, 0.0, 0.0, True, 0.0, -1)
        safety_output(self._params, scratch, 0, 0.0, 0.0, False)
        safety_hold(self._params, scratch)
        safety_latch(scratch, int(Fault.ESTOP), 0)

    def latch(self, fault: Fault, tick: int | None = None) -> None:
        """Latch ``fault`` (an E-stop or a fault found outside the layer)."""
        safety_latch(self._state, int(fault), -1 if tick is None else int(tick))

    def reset(self) -> None:
        """Leave the fault state: clear the latch, reset the coupling, restart the ramp."""
        for slot in RESET_SLOTS:
            self._state[slot] = 0.0
        self._prev_ns = 0
        self.coupling.reset()

    def check_sample(self, tick: int, sample: Sample) -> bool:
        """The non-finite guard alone, for a sample that no tick will see (one read
        while the loop starts up); latches ``SAMPLE_NOT_FINITE`` at ``tick`` and
        returns False for a NaN/inf one."""
        if math.isfinite(sample.position) and math.isfinite(sample.force):
            return True
        self.latch(Fault.SAMPLE_NOT_FINITE, tick)
        return False

    def command(self, tick: int, t: float, x_r: float, sample: Sample | None,
                fresh: bool, stale_periods: int | None = None) -> float:
        """The torque to send at ``tick`` (time ``t`` s into the run) for reference
        ``x_r`` (rad) and the latest ``sample`` (``fresh``: new since last tick).

        ``stale_periods``: periods of wall time since the last fresh sample, when the
        caller measures it (the servo loop does, so that ticks skipped while the host
        was stalled count); otherwise ticks without a fresh sample are counted."""
        p, s = self._params, self._state
        stale = -1 if stale_periods is None else int(stale_periods)
        if sample is None:
            safety_check(p, s, tick, 0.0, 0.0, False, 0.0, stale)
            return 0.0
        x = float(sample.position)
        dt = 0.0
        if fresh:
            ts = sample.timestamp_ns
            dt = (ts - self._prev_ns) * 1e-9 if s[SafetyState.HAVE_PREV] else 0.0
        f = float(sample.force)
        ok = safety_check(p, s, tick, x, f, fresh, dt, stale)
        if fresh and math.isfinite(x) and math.isfinite(f):
            self._prev_ns = sample.timestamp_ns
        if not ok:
            return float(safety_hold(p, s))
        u = self.coupling.step(x_r, x)
        return float(safety_output(p, s, tick, t, u, self.coupling.fault))

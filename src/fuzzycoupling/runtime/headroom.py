"""Whether this machine holds a servo rate, and what to change when it does not or a
fault latches.

Before tick 0 the servo times a warm-up of its own tick (:class:`TickCost`, measured
by :func:`fuzzycoupling.runtime.servo.measure_tick`); :func:`rate_warning` turns it
into a warning when the asked rate leaves too little of each period free.  After a
run, :func:`fault_hints` names the ``[safety]`` key and the option that relax the
fault that latched (or the deadlines that were missed).

The rule: a rate is held when ``HEADROOM × (work_p99 + late sleep)`` fits in one
period, where *late sleep* is how much a sleep overshoots beyond the scheduler's
busy-wait margin.  The factor leaves three quarters of the period for what the
warm-up does not do (the device's I/O: over UDP, with the device's reader thread
taking the GIL, a tick costs several times the dry one) and for the other processes
of a shared machine (a device server on the same cores).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fuzzycoupling.coupling import Fault, SafetyLimits

__all__ = ["HEADROOM", "TickCost", "fault_hints", "rate_warning"]

#: the period must be this many times the measured tick (see the module docstring)
HEADROOM = 4.0


@dataclass(frozen=True)
class TickCost:
    """What one servo tick costs on this machine (s).

    ``work_p50`` and ``work_p99``: the work of a tick (read, coupling, safety, write)
    in a warm-up against a dry device; ``sleep_overshoot``: how late a short sleep
    ends (median); ``spin``: how long before a deadline the scheduler stops sleeping
    and busy-waits (a sleep that overshoots less than this costs nothing).
    """

    work_p50: float
    work_p99: float
    sleep_overshoot: float
    spin: float
    ticks: int = 0

    def needed_period(self) -> float:
        """The shortest period this machine holds (s)."""
        late = max(0.0, self.sleep_overshoot - self.spin)
        return HEADROOM * (self.work_p99 + late)

    def holdable_rate(self) -> float:
        """The highest rate this machine holds (Hz; inf for a tick that costs nothing)."""
        need = self.needed_period()
        return math.inf if need <= 0.0 else 1.0 / need


def _round_down(rate: float) -> float:
    """The largest 1, 2 or 5 × 10ⁿ Hz at or below ``rate``."""
    if not rate >= 1.0:
        return rate
    decade = 10.0 ** math.floor(math.log10(rate))
    return max(m * decade for m in (1.0, 2.0, 5.0) if m * decade <= rate)


def rate_warning(cost: TickCost, rate: float, limits: SafetyLimits) -> str | None:
    """A ``warning:`` line when ``rate`` (Hz) is more than this machine holds, else None."""
    holds = cost.holdable_rate()
    if rate <= holds:
        return None
    about = float(f"{holds:.3g}")  # three figures, never an exponent (1720, not 1.72e+03)
    return (f"warning: this machine holds about {about:g} Hz of this tick (work p99 "
            f"{cost.work_p99 * 1e6:.0f} µs, sleep overshoot "
            f"{cost.sleep_overshoot * 1e6:.0f} µs); --rate {rate:g} will miss deadlines; "
            f"try --rate {_round_down(holds):g} or relax [safety] watchdog_periods (now "
            f"{limits.watchdog_periods}) in the scenario")


def _bits(fault: Fault | str) -> Fault:
    """``fault`` as bits; a string as :meth:`Fault.describe` writes it."""
    if isinstance(fault, Fault):
        return fault
    out = Fault.NONE
    for name in fault.split("|"):
        out |= Fault.__members__.get(name, Fault.NONE)
    return out


def fault_hints(fault: Fault | str, limits: SafetyLimits, rate: float,
                missed_deadlines: int = 0) -> list[str]:
    """One line per latched fault bit (and for missed deadlines) saying which
    ``[safety]`` key or ``servo`` option relaxes it; ``fault`` as bits or as
    :meth:`Fault.describe` writes them (``ServoResult.fault``)."""
    fault = _bits(fault)
    hints: list[str] = []
    n = limits.watchdog_periods
    if missed_deadlines:
        hints.append(f"{missed_deadlines} missed deadlines at --rate {rate:g}: lower "
                     "--rate, or run with --realtime / --cpu N; a stall longer than "
                     f"[safety] watchdog_periods = {n} ticks latches WATCHDOG")
    if Fault.WATCHDOG in fault:
        hints.append(f"WATCHDOG: no fresh sample for [safety] watchdog_periods = {n} "
                     f"ticks ({n / rate * 1e3:.3g} ms at --rate {rate:g}); relax it in "
                     "the scenario's [safety] table, or lower --rate")
    if Fault.DEVICE_LOST in fault:
        hints.append(f"DEVICE_LOST: no fresh sample for [safety] device_timeout = "
                     f"{limits.device_timeout:g} s; is the device (or `device serve`) "
                     "running at the --device address? relax device_timeout in the "
                     "scenario's [safety] table for a slow link")
    if Fault.OVERSPEED in fault:
        hints.append(f"OVERSPEED: the joint exceeded [safety] velocity_limit = "
                     f"{limits.velocity_limit:g} rad/s; relax it in the scenario's "
                     "[safety] table")
    return hints

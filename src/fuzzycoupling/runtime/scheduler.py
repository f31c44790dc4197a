"""A fixed-rate tick scheduler: sleep until shortly before the deadline, then busy-wait
on ``time.perf_counter_ns``; and the timing statistics of a run.

Deadlines are ``start + k·period`` (no drift).  A tick that starts more than one
period late skips the ticks whose deadlines have passed (counted as *missed
deadlines*) rather than running a burst to catch up: the tick index stays tied to
the wall clock.  A tick whose work ends after the next deadline is an *overrun*.
*Period jitter* is the interval between consecutive tick starts minus the period.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import os
import time
from array import array
from dataclasses import asdict, dataclass

import numpy as np

from fuzzycoupling.validate import invalid

__all__ = ["FixedRateScheduler", "LockstepScheduler", "RealtimeSettings", "TimingStats",
           "enter_realtime", "leave_realtime"]


@dataclass(frozen=True)
class TimingStats:
    """Timing of a run (µs unless stated).

    ``jitter_*``: |interval between tick starts − period| (p50, p99, max);
    ``lateness_*``: tick start − deadline; ``work_*``: tick start to end of work;
    ``overruns``: ticks whose work ended after the next deadline;
    ``missed_deadlines``: ticks skipped because their deadline had passed;
    ``achieved_rate``: ticks run per second of run (Hz).
    """

    rate: float
    ticks: int
    duration: float
    achieved_rate: float
    jitter_p50: float
    jitter_p99: float
    jitter_max: float
    lateness_p50: float
    lateness_p99: float
    lateness_max: float
    work_p50: float
    work_p99: float
    work_max: float
    overruns: int
    missed_deadlines: int

    def as_dict(self) -> dict[str, float]:
        """A plain dict (for JSON)."""
        return asdict(self)


def _pct(a: np.ndarray, q: float) -> float:
    return float(np.percentile(a, q)) / 1e3 if a.size else math.nan


class FixedRateScheduler:
    """Ticks at ``rate`` Hz.

    Parameters
    ----------
    rate
        Ticks per second (Hz), > 0.
    spin
        How long before each deadline to stop sleeping and busy-wait (s): a little
        more than the OS's sleep overshoot (Linux: ~50-100 µs).
    """

    def __init__(self, rate: float, *, spin: float = 250e-6) -> None:
        if not (isinstance(rate, int | float) and math.isfinite(rate) and rate > 0):
            raise invalid("rate", rate, "a finite number > 0 (Hz)")
        if not (isinstance(spin, int | float) and spin >= 0):
            raise invalid("spin", spin, "a number >= 0 (s)")
        self.rate = float(rate)
        self.period_ns = round(1e9 / rate)
        self._spin_ns = round(spin * 1e9)
        self.start_ns = 0
        self.tick = -1
        self._deadline = 0
        self._tick_start = 0
        self.overruns = 0
        self.missed = 0
        self.window_max_jitter_ns = 0
        self._starts = array("q")
        self._late = array("q")
        self._work = array("q")

    def start(self) -> None:
        """Begin: tick 0 is due one period from now."""
        self.start_ns = time.perf_counter_ns() + self.period_ns
        self.tick = -1

    def wait(self) -> int:
        """Block until the next tick's deadline; returns its index."""
        P = self.period_ns
        k = self.tick + 1
        deadline = self.start_ns + k * P
        now = time.perf_counter_ns()
        pause = deadline - now - self._spin_ns
        if pause > 0:
            time.sleep(pause * 1e-9)
            now = time.perf_counter_ns()
        # checked after the sleep too: a sleep that overran by more than a period (a
        # host stall) skips like late work does, so tick k still starts near its
        # deadline and the stall shows as a gap between tick starts
        if now > deadline + P:
            skip = (now - deadline) // P
            k += skip
            self.missed += skip
            deadline += skip * P
        while now < deadline:
            now = time.perf_counter_ns()
        if self._starts:
            j = abs(now - self._starts[-1] - P)
            if j > self.window_max_jitter_ns:
                self.window_max_jitter_ns = j
        return self._begin(k, now, deadline)

    def _begin(self, k: int, now: int, deadline: int) -> int:
        """Tick ``k`` starts at ``now`` for ``deadline`` (ns): log it, make it current."""
        self._starts.append(now)
        self._late.append(now - deadline)
        self.tick = k
        self._deadline = deadline
        self._tick_start = now
        return k

    @property
    def tick_start_ns(self) -> int:
        """When the current tick started (``perf_counter_ns``)."""
        return self._tick_start

    @property
    def next_deadline_ns(self) -> int:
        """Deadline of the tick after the current one (``perf_counter_ns``)."""
        return self._deadline + self.period_ns

    @property
    def spin_ns(self) -> int:
        """How long before a deadline the scheduler stops sleeping (ns)."""
        return self._spin_ns

    def done(self) -> None:
        """Mark the end of the current tick's work."""
        end = time.perf_counter_ns()
        self._work.append(end - self._tick_start)
        if end > self._deadline + self.period_ns:
            self.overruns += 1

    def stats(self) -> TimingStats:
        """Statistics of the ticks so far."""
        starts = np.frombuffer(self._starts, dtype=np.int64).astype(np.float64)
        jit = np.abs(np.diff(starts) - self.period_ns)
        late = np.frombuffer(self._late, dtype=np.int64).astype(np.float64)
        work = np.frombuffer(self._work, dtype=np.int64).astype(np.float64)
        n = starts.size
        dur = (starts[-1] - starts[0]) * 1e-9 if n > 1 else 0.0
        return TimingStats(
            rate=self.rate, ticks=int(n), duration=dur,
            achieved_rate=(n - 1) / dur if dur > 0 else math.nan,
            jitter_p50=_pct(jit, 50), jitter_p99=_pct(jit, 99),
            jitter_max=float(jit.max()) / 1e3 if jit.size else math.nan,
            lateness_p50=_pct(late, 50), lateness_p99=_pct(late, 99),
            lateness_max=float(late.max()) / 1e3 if late.size else math.nan,
            work_p50=_pct(work, 50), work_p99=_pct(work, 99),
            work_max=float(work.max()) / 1e3 if work.size else math.nan,
            overruns=self.overruns, missed_deadlines=int(self.missed))


class LockstepScheduler(FixedRateScheduler):
    """Ticks as fast as the loop runs, one per :meth:`wait`, for a device that sets
    the pace itself (a lockstep simulation): tick k stands for time k / rate, and
    nothing sleeps.  Lateness is 0 and there are no overruns by construction."""

    def wait(self) -> int:
        now = time.perf_counter_ns()
        return self._begin(self.tick + 1, now, now)

    @property
    def next_deadline_ns(self) -> int:
        return time.perf_counter_ns()

    def done(self) -> None:
        self._work.append(time.perf_counter_ns() - self._tick_start)


_PR_SET_TIMERSLACK = 29
_PR_GET_TIMERSLACK = 30


def _prctl(option: int, arg: int = 0) -> int | None:
    """``prctl(option, arg)`` through libc, or None where there is none (not Linux)."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
        res = int(libc.prctl(option, ctypes.c_ulong(arg), 0, 0, 0))
    except (OSError, AttributeError, TypeError):
        return None
    return None if res < 0 else res


@dataclass(frozen=True)
class RealtimeSettings:
    """What :func:`enter_realtime` changed for the calling thread, to undo it, and what it
    could not do (``notes``, for the run summary)."""

    policy: int | None = None
    priority: int = 0
    affinity: frozenset[int] | None = None
    timer_slack_ns: int | None = None
    realtime: bool = False
    cpu: int | None = None
    notes: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, object]:
        """A plain dict (for JSON)."""
        return {"realtime": self.realtime, "cpu": self.cpu, "notes": list(self.notes)}


def enter_realtime(*, realtime: bool = False, priority: int = 50,
                   cpu: int | None = None) -> RealtimeSettings:
    """Prepare the calling thread for a fixed-rate loop; never raises.

    Always: timer slack 1 ns (Linux ``prctl``), so a sleep ends on time instead of up
    to 50 µs late.  ``cpu``: pin the calling thread to that CPU
    (``os.sched_setaffinity``), so that a device server pinned elsewhere does not
    compete for it.  ``realtime``: ``SCHED_FIFO`` at ``priority`` (needs root or
    ``CAP_SYS_NICE``): the thread preempts every ordinary process.  Whatever is
    refused is skipped and noted in ``notes``; :func:`leave_realtime` undoes the rest.
    """
    notes: list[str] = []
    slack = _prctl(_PR_GET_TIMERSLACK)
    if slack is not None and _prctl(_PR_SET_TIMERSLACK, 1) is None:
        slack = None
    affinity: frozenset[int] | None = None
    pinned: int | None = None
    if cpu is not None:
        if hasattr(os, "sched_setaffinity"):
            try:
                old = frozenset(os.sched_getaffinity(0))
                os.sched_setaffinity(0, {cpu})
                affinity, pinned = old, cpu
            except (OSError, ValueError) as exc:
                notes.append(f"cpu {cpu}: not pinned ({exc})")
        else:
            notes.append(f"cpu {cpu}: not pinned (no sched_setaffinity here)")
    policy: int | None = None
    prio = 0
    rt = False
    if realtime:
        if hasattr(os, "sched_setscheduler"):
            try:
                policy = os.sched_getscheduler(0)
                prio = os.sched_getparam(0).sched_priority
                top = os.sched_get_priority_max(os.SCHED_FIFO)
                os.sched_setscheduler(0, os.SCHED_FIFO,
                                      os.sched_param(max(1, min(priority, top))))
                rt = True
            except OSError as exc:
                policy = None
                notes.append(f"SCHED_FIFO refused ({exc}); running at normal priority")
        else:
            notes.append("SCHED_FIFO not available here; running at normal priority")
    return RealtimeSettings(policy, prio, affinity, slack, rt, pinned, tuple(notes))


def leave_realtime(settings: RealtimeSettings) -> None:
    """Undo :func:`enter_realtime` for the calling thread (never raises)."""
    try:
        if settings.policy is not None:
            os.sched_setscheduler(0, settings.policy, os.sched_param(settings.priority))
        if settings.affinity is not None:
            os.sched_setaffinity(0, settings.affinity)
    except OSError:
        pass
    if settings.timer_slack_ns is not None:
        _prctl(_PR_SET_TIMERSLACK, settings.timer_slack_ns)

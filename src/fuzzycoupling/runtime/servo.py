"""The servo loop: at a fixed rate, read the device, render the scenario's virtual
environment, run the coupling through the safety layer, command the device, record.

Per tick k (t = k/rate): ``device.read()`` (the latest sample; *fresh* if its
sequence number is new), ``x_r = VE.reference(k)``, ``τ = safety.command(...)``,
``device.write(τ)``, the VE advances with ``f_r`` (``f_h`` in admittance causality,
``−f_i`` in impedance), and the tick is queued for the recorder.  Nothing in the loop
raises: devices count their errors, the recorder drops rather than blocks, the
safety layer latches faults.  However the loop ends (duration reached, stop request
from a signal, device lost), a zero-torque command with the E-stop flag goes out
before :func:`run_servo` returns.

A latched fault holds zero torque until an explicit reset: set the ``reset`` event
(the CLI does on SIGUSR1) and at the start of the next tick the safety layer clears
its latch, resets the coupling and ramps the torque up from zero again over
``ramp_time``; each reset is listed in :attr:`ServoResult.fault_resets`.  A fault
whose cause persists (still no fresh samples, still over-speed) latches again at once.

Start-up.  Everything slow (building the coupling and its engines, loading the
compiled kernels, opening the recorder) happens before the device is connected, when
:func:`run_servo` is given a callable that opens the device; connecting, the first
sample and tick 0 then follow within a few periods (``extra["connect_to_tick0_s"]``).
Every sample read before tick 0 (the first one, and what the drain discards) passes
the same non-finite check as in the loop: a NaN/inf one latches ``SAMPLE_NOT_FINITE``
at tick 0 (``extra["startup_fault"]`` says which read saw it).

Lockstep.  Against a device whose ``lockstep`` attribute is true
(:class:`~fuzzycoupling.runtime.device.LockstepDevice`, ``sim://?lockstep=1``) the
loop does not sleep: each tick is one period of the device's own time, and the run
is the simulation of the same file (timing figures then measure only the loop's work).

Timing.  While the loop runs, the garbage collector is off (everything alive is
frozen first, ``gc.freeze``: a full collection of the tens of thousands of objects
numba and numpy leave behind lasts many periods); the recorder's rows are formatted in
the loop's own slack (:meth:`~fuzzycoupling.runtime.recording.Recorder.service`), so
the writer thread does not take the GIL from the loop; the timer slack is 1 ns; and,
when asked, the loop's thread is pinned to one CPU (``cpu``) and runs ``SCHED_FIFO``
(``realtime``), falling back to normal scheduling with a note in ``extra["realtime"]``
where that is not permitted.
"""

from __future__ import annotations

import gc
import math
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from fuzzycoupling.coupling import Coupling, Fault, FuzzyCoupling, PIDCoupling
from fuzzycoupling.coupling import kernels as ck
from fuzzycoupling.models import VirtualEnvironment
from fuzzycoupling.runtime.config import ServoScenario
from fuzzycoupling.runtime.device import DeviceIO
from fuzzycoupling.runtime.headroom import TickCost, rate_warning
from fuzzycoupling.runtime.packet import FLAG_ESTOP, DropCounts, Sample
from fuzzycoupling.runtime.recording import Recorder
from fuzzycoupling.runtime.safety import SafetyLayer
from fuzzycoupling.runtime.scheduler import (
    FixedRateScheduler,
    LockstepScheduler,
    RealtimeSettings,
    TimingStats,
    enter_realtime,
    leave_realtime,
)
from fuzzycoupling.sim import build_coupling
from fuzzycoupling.validate import invalid

__all__ = ["ServoResult", "ServoStatus", "check_timing", "measure_tick", "run_servo"]


@dataclass
class ServoStatus:
    """Live figures, refreshed by the loop about ten times a second (read by a status
    display in another thread)."""

    tick: int = 0
    rate: float = 0.0            # ticks/s over the last refresh window
    max_jitter_us: float = 0.0   # largest |period error| in the window
    peak_torque: float = 0.0     # largest |τ| sent so far (N·m)
    fault: str = "none"
    overruns: int = 0
    missed: int = 0
    drops: int = 0
    dropped_records: int = 0
    resets: int = 0


@dataclass(frozen=True)
class ServoResult:
    """How a run went; ``ended`` is ``"duration"``, ``"stopped"`` or ``"device lost"``.

    ``fault`` and ``fault_tick`` describe the latch at the end of the run; faults
    cleared by a reset during the run are in ``fault_resets`` (``{"tick", "fault",
    "fault_tick"}`` each).
    """

    ended: str
    timing: TimingStats
    fault: str
    fault_tick: int | None
    peak_torque: float
    clamped_ticks: int
    fresh_samples: int
    packet_drops: dict[str, int]
    device_errors: int
    records_dropped: int
    extra: dict[str, Any] = field(default_factory=dict)
    fault_resets: list[dict[str, Any]] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        """A plain dict (for JSON)."""
        d = asdict(self)
        d["timing"] = self.timing.as_dict()
        return d


def _components(coupling: object) -> Callable[[], tuple[float, float, float, float]]:
    if isinstance(coupling, PIDCoupling | FuzzyCoupling):
        s = coupling.state
        fuzzy = isinstance(coupling, FuzzyCoupling)
        return lambda: (float(s[ck.PIDState.P]), float(s[ck.PIDState.I]),
                        float(s[ck.PIDState.D]),
                        float(s[ck.PIDState.DELTA]) if fuzzy else 1.0)
    return lambda: (0.0, 0.0, 0.0, 1.0)


def wait_first_sample(device: DeviceIO, timeout: float,
                      check: Callable[[Sample], object] | None = None) -> Sample | None:
    """Poll ``device`` until it has produced a sample (the bridge may be delayed);
    ``check`` sees every distinct sample read on the way."""
    end = time.monotonic() + timeout
    seen = -1
    while True:
        s = device.read()
        if s is not None and check is not None and s.seq != seen:
            seen = s.seq
            check(s)
        if s is not None or time.monotonic() > end:
            return s
        time.sleep(0.001)


@dataclass
class _Loop:
    """What one run's ticks share (built before the device is connected)."""

    config: ServoScenario
    T: float
    n_ticks: int
    coupling: Coupling
    safety: SafetyLayer
    env: VirtualEnvironment
    recorder: Recorder | None
    stop: threading.Event
    reset: threading.Event
    status: ServoStatus | None
    ended: str = "duration"
    fresh_count: int = 0
    resets: list[dict[str, Any]] = field(default_factory=list)
    startup_fault: str | None = None
    connect_to_tick0_s: float = math.nan
    rt_settings: RealtimeSettings = field(default_factory=RealtimeSettings)
    tick_cost: TickCost | None = None


def check_timing(config: ServoScenario, rate: float | None = None,
                 duration: float | None = None) -> tuple[float, float]:
    """The run's ``(rate, duration)`` (Hz, s): the given values or the scenario's
    (``1 / sim.period``, ``sim.duration``); ``ValueError`` naming ``rate`` or
    ``duration`` unless each is finite and > 0.  :func:`run_servo` checks them so; a
    caller that opens the device itself checks first (the CLI does)."""
    sc = config.scenario
    rate = 1.0 / sc.sim.period if rate is None else rate
    duration = sc.sim.duration if duration is None else duration
    if not (isinstance(rate, int | float) and math.isfinite(rate) and rate > 0):
        raise invalid("rate", rate, "a finite number > 0 (Hz)")
    if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
        raise invalid("duration", duration, "a finite number > 0 (s)")
    return float(rate), float(duration)


def _prepare(config: ServoScenario, rate: float | None, duration: float | None,
             recorder: Recorder | None, stop: threading.Event | None,
             reset: threading.Event | None, status: ServoStatus | None) -> _Loop:
    sc = config.scenario
    rate, duration = check_timing(config, rate, duration)
    T = 1.0 / rate
    coupling = build_coupling(sc, T)
    # the first call of a compiled kernel loads it (tens of ms): not inside the loop
    coupling.step(0.0, 0.0)
    coupling.reset()
    safety = SafetyLayer(coupling, config.safety)
    safety.warm()
    return _Loop(config, T, round(duration * rate), coupling, safety,
                 VirtualEnvironment(sc.environment, T), recorder,
                 threading.Event() if stop is None else stop,
                 threading.Event() if reset is None else reset, status)


class _DryDevice:
    """A device that always has a fresh sample at rest and discards every command:
    what the warm-up ticks against."""

    def __init__(self, period_ns: int) -> None:
        self._seq = 0
        self._period_ns = period_ns

    def read(self) -> Sample:
        self._seq += 1
        return Sample(self._seq, self._seq * self._period_ns, 0.0, 0.0)

    def write(self, torque: float, flags: int = 0) -> None:
        pass

    def close(self) -> None:
        pass


def measure_tick(loop: _Loop, ticks: int = 300, sleeps: int = 20) -> TickCost:
    """Time ``ticks`` of the servo's own tick (:func:`_ticks`) against a dry device,
    on a scratch safety layer and virtual environment over ``loop``'s coupling (reset
    afterwards), and ``sleeps`` sleeps of 100 µs (the median overshoot: a busy
    machine's occasional long one is the watchdog's business, not the rate's): what
    one tick costs on this machine."""
    warm = _Loop(loop.config, loop.T, ticks, loop.coupling,
                 SafetyLayer(loop.coupling, loop.config.safety),
                 VirtualEnvironment(loop.config.scenario.environment, loop.T), None,
                 threading.Event(), threading.Event(), None)
    sched = LockstepScheduler(1.0 / loop.T)
    sched.start()
    try:
        _ticks(warm, _DryDevice(sched.period_ns), sched)
    finally:
        loop.coupling.reset()
    t = sched.stats()
    nap = 100e-6
    over = []
    for _ in range(sleeps):
        t0 = time.perf_counter_ns()
        time.sleep(nap)
        over.append((time.perf_counter_ns() - t0) * 1e-9 - nap)
    over.sort()
    return TickCost(work_p50=t.work_p50 * 1e-6, work_p99=t.work_p99 * 1e-6,
                    sleep_overshoot=max(0.0, over[len(over) // 2]),
                    spin=FixedRateScheduler(1.0 / loop.T).spin_ns * 1e-9, ticks=ticks)


def _startup_check(loop: _Loop, where: str) -> Callable[[Sample], object]:
    def check(sample: Sample) -> None:
        if not loop.safety.check_sample(0, sample) and loop.startup_fault is None:
            loop.startup_fault = f"non-finite sample before tick 0 ({where}, seq {sample.seq})"
    return check


def run_servo(device: DeviceIO | Callable[[], DeviceIO], config: ServoScenario, *,
              rate: float | None = None, duration: float | None = None,
              recorder: Recorder | None = None, stop: threading.Event | None = None,
              status: ServoStatus | None = None, start_timeout: float = 2.0,
              reset: threading.Event | None = None, realtime: bool = False,
              cpu: int | None = None, on_start: Callable[[], object] | None = None,
              on_warning: Callable[[str], object] | None = None,
              tick_cost: TickCost | None = None) -> ServoResult:
    """Run the scenario's coupling against ``device``.

    Parameters
    ----------
    device
        An open :class:`~fuzzycoupling.runtime.device.DeviceIO`, or a callable that opens
        one: it is called after the slow set-up, and the device it returns is closed
        when the run ends.
    config
        Scenario and safety limits (:func:`~fuzzycoupling.runtime.load_servo_scenario`).
    rate
        Ticks per second (Hz); default ``1 / scenario.sim.period``.  The coupling is
        built for period ``1 / rate``.
    duration
        Seconds to run; default the scenario's duration.
    recorder
        Receives one row per tick (:data:`~fuzzycoupling.runtime.recording.COLUMNS`).
    stop
        Set it (e.g. from a signal handler) to end the run with an E-stop.
    status
        Updated about ten times a second for a live display.
    start_timeout
        Seconds to wait for the device's first sample before the clock starts.
    reset
        Set it (e.g. from a SIGUSR1 handler) to reset a latched fault at the next
        tick; the loop clears it.
    realtime
        Run the loop's thread ``SCHED_FIFO`` (needs root or ``CAP_SYS_NICE``; falls
        back to normal scheduling, noted in ``extra["realtime"]``).
    cpu
        Pin the loop's thread to this CPU (e.g. the one a device server does not use).
    on_start
        Called once just before tick 0 (a readiness signal for whoever waits on it).
    on_warning
        Called before the device is connected with a ``warning:`` line when this
        machine cannot hold ``rate`` (:func:`~fuzzycoupling.runtime.headroom.rate_warning`
        of the warm-up, :func:`measure_tick`); the run goes on.  Not called against a
        lockstep device, which sets its own pace.
    tick_cost
        The cost of a tick to judge the rate by, instead of measuring it (a test's
        figure); the measured one is in ``extra["tick_cost"]``.
    """
    loop = _prepare(config, rate, duration, recorder, stop, reset, status)
    cost = measure_tick(loop) if tick_cost is None else tick_cost
    warning = rate_warning(cost, 1.0 / loop.T, config.safety)
    loop.tick_cost = cost
    connect_ns = time.perf_counter_ns()
    owned = not isinstance(device, DeviceIO)
    dev = device if isinstance(device, DeviceIO) else device()
    lockstep = bool(getattr(dev, "lockstep", False))
    if warning is not None and on_warning is not None and not lockstep:
        on_warning(warning)
    sched = (LockstepScheduler if lockstep else FixedRateScheduler)(1.0 / loop.T)
    old_switch = sys.getswitchinterval()
    # another thread that wants the GIL must hand it back within a fraction of a period
    sys.setswitchinterval(min(old_switch, 0.1 * loop.T))
    gc_was_enabled = gc.isenabled()
    try:
        _start_and_run(loop, dev, sched, connect_ns, start_timeout=start_timeout,
                       realtime=realtime, cpu=cpu, on_start=on_start)
    finally:
        _shut_down(loop, dev, owned=owned, switch_interval=old_switch,
                   gc_was_enabled=gc_was_enabled)
    return _result(loop, dev, sched, loop.rt_settings)


def _start_and_run(loop: _Loop, dev: DeviceIO, sched: FixedRateScheduler, connect_ns: int, *,
                   start_timeout: float, realtime: bool, cpu: int | None,
                   on_start: Callable[[], object] | None) -> None:
    """Wait for the first sample, enter the loop's timing regime, run the ticks."""
    sample = wait_first_sample(dev, 0.0 if loop.stop.is_set() else start_timeout,
                               _startup_check(loop, "first sample"))
    if loop.stop.is_set():  # stopped during start-up, even as a sample arrived
        loop.safety.latch(Fault.ESTOP, 0)
        loop.ended = "stopped"
        return
    if sample is None:
        loop.safety.latch(Fault.DEVICE_LOST, 0)
        loop.ended = "device lost"
        return
    # nothing the loop allocates is cyclic: with the collector off, memory is still
    # freed by reference counting, and no collection stalls a tick
    gc.collect()
    gc.freeze()
    gc.disable()
    loop.rt_settings = enter_realtime(realtime=realtime, cpu=cpu)
    loop.reset.clear()
    # drain what arrived while the loop was set up: left for tick 0's read, it would
    # delay that tick's command; a NaN among it still latches
    drained = dev.read()
    if drained is not None:
        _startup_check(loop, "drain")(drained)
    sched.start()
    loop.connect_to_tick0_s = (sched.start_ns - connect_ns) * 1e-9
    if on_start is not None:
        on_start()
    _ticks(loop, dev, sched)


def _shut_down(loop: _Loop, dev: DeviceIO, *, owned: bool, switch_interval: float,
               gc_was_enabled: bool) -> None:
    """However the run ended: the E-stop, then the process's settings as they were."""
    # zero torque goes out in three copies, so a lossy link loses all of them with
    # probability loss³
    for _ in range(3):
        dev.write(0.0, FLAG_ESTOP)
    leave_realtime(loop.rt_settings)
    sys.setswitchinterval(switch_interval)
    if loop.recorder is not None:
        loop.recorder.end_service()
    gc.unfreeze()
    if gc_was_enabled:
        gc.enable()
    if owned:
        dev.close()


def _result(loop: _Loop, dev: DeviceIO, sched: FixedRateScheduler,
            rt_settings: RealtimeSettings) -> ServoResult:
    drops = getattr(dev, "drops", None)
    safety = loop.safety
    rec = loop.recorder
    extra: dict[str, Any] = {"rate": 1.0 / loop.T, "duration": loop.n_ticks * loop.T,
                             "safety": loop.config.safety.as_dict(),
                             "realtime": rt_settings.as_dict(),
                             "connect_to_tick0_s": loop.connect_to_tick0_s,
                             "lockstep": isinstance(sched, LockstepScheduler)}
    if loop.tick_cost is not None:
        extra["tick_cost"] = asdict(loop.tick_cost)
    if loop.startup_fault is not None:
        extra["startup_fault"] = loop.startup_fault
    return ServoResult(
        ended=loop.ended, timing=sched.stats(), fault=safety.fault.describe(),
        fault_tick=safety.fault_tick, peak_torque=safety.peak_torque,
        clamped_ticks=safety.clamped_ticks, fresh_samples=loop.fresh_count,
        packet_drops=drops.as_dict() if isinstance(drops, DropCounts) else {},
        device_errors=int(getattr(dev, "errors", 0)),
        records_dropped=rec.dropped if rec else 0, extra=extra,
        fault_resets=loop.resets)


def _ticks(loop: _Loop, dev: DeviceIO, sched: FixedRateScheduler) -> None:
    """The fixed-rate loop itself, until the duration, a stop request or device loss."""
    safety, env, T = loop.safety, loop.env, loop.T
    comps = _components(loop.coupling)
    push = loop.recorder.push if loop.recorder is not None else None
    service = loop.recorder.service if loop.recorder is not None else None
    timeout_ns = round(loop.config.safety.device_timeout * 1e9)
    # slack left for formatting records: stop this long before the deadline
    reserve_ns = min(sched.spin_ns, sched.period_ns // 4)
    last_seq = -1
    last_fresh_ns = sched.start_ns
    last_fresh_tick = 0
    t0 = sched.start_ns
    window = [t0, 0]
    while not loop.stop.is_set():
        k = sched.wait()
        if k >= loop.n_ticks:
            break
        now = sched.tick_start_ns
        if loop.reset.is_set():
            _reset(loop, k)
        s = dev.read()
        fresh = False
        if s is not None and s.seq != last_seq:
            fresh = True
            last_seq = s.seq
            last_fresh_ns = now
            last_fresh_tick = k
            loop.fresh_count += 1
        elif now - last_fresh_ns > timeout_ns:
            safety.latch(Fault.DEVICE_LOST, k)
            loop.ended = "device lost"
            dev.write(0.0, FLAG_ESTOP)
            break
        t = k * T
        x_r = env.reference(k)
        # periods by tick index: ticks skipped during a host stall count too
        tau = safety.command(k, t, x_r, s, fresh, k - last_fresh_tick)
        dev.write(tau)
        sent_ns = time.perf_counter_ns()
        f_i = safety.coupling_output
        if s is not None:
            env.advance(-f_i if env.impedance else s.force)
            if push is not None:
                p, i, d, delta = comps()
                push((k, t, (now - t0) * 1e-9, s.seq, (sent_ns - s.timestamp_ns) * 1e-9,
                      int(fresh), x_r, s.position, s.force, f_i, tau, p, i, d, delta,
                      safety.velocity, int(safety.fault)))
        if loop.status is not None and now - window[0] > 100_000_000:
            _refresh_status(loop, dev, sched, k, now, window)
        sched.done()
        if service is not None:
            service(sched.next_deadline_ns - reserve_ns)
    if loop.stop.is_set():
        loop.ended = "stopped"
        safety.latch(Fault.ESTOP, sched.tick)


def _reset(loop: _Loop, k: int) -> None:
    loop.reset.clear()
    safety = loop.safety
    if safety.fault:
        loop.resets.append({"tick": k, "fault": safety.fault.describe(),
                            "fault_tick": safety.fault_tick})
    safety.reset()


def _refresh_status(loop: _Loop, dev: DeviceIO, sched: FixedRateScheduler, k: int, now: int,
                    window: list[int]) -> None:
    status = loop.status
    if status is None:
        return
    status.tick = k
    status.rate = (k - window[1]) / ((now - window[0]) * 1e-9)
    status.max_jitter_us = sched.window_max_jitter_ns / 1e3
    sched.window_max_jitter_ns = 0
    status.peak_torque = loop.safety.peak_torque
    status.fault = loop.safety.fault.describe()
    status.overruns = sched.overruns
    status.missed = sched.missed
    drops = getattr(dev, "drops", None)
    status.drops = drops.total if isinstance(drops, DropCounts) else 0
    status.dropped_records = loop.recorder.dropped if loop.recorder else 0
    status.resets = len(loop.resets)
    window[0], window[1] = now, k

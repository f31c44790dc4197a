"""The test bed's physics stepped against the wall clock: the device, operator and
sensors of a scenario, advanced in sub-steps of ``1 / physics_rate`` (10 kHz by
default) with the commanded torque held between commands.

The device integration is the simulator's own compiled interval
(:func:`fuzzycoupling.sim.loop.device_interval`: exact zero-order hold, Coulomb
friction with located velocity reversals), so a torque held over ten 0.1 ms
sub-steps moves the link exactly as one 1 ms step of :func:`fuzzycoupling.sim.simulate`
does.  The sensors follow the simulator too: encoder quantization, force sensor
``F = F(t) − b r ẋ − k r x − m r ẍ`` (acceleration from the left) quantized to its
resolution and reported as the joint torque ``r F`` (N·m).
"""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

from fuzzycoupling.models.kernels import borrowed, force_profile, gaussian, quantize, rng_seed
from fuzzycoupling.runtime.packet import Sample
from fuzzycoupling.sim import Scenario
from fuzzycoupling.sim.loop import SensingParam, device_interval
from fuzzycoupling.sim.simulate import device_rows
from fuzzycoupling.validate import invalid

__all__ = ["DevicePhysics", "RealTimePhysics"]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _step_batch(D: np.ndarray, SO: np.ndarray, x: float, v: float, a: float,
                tau: float, r: float, h: float, steps: int,
                n: int) -> tuple[float, float, float, float]:
    """``n`` sub-steps with the torque held, in one compiled call (a server that
    catches up after a stall steps thousands at once)."""
    D = borrowed(D)
    shape = int(SO[SensingParam.FORCE_SHAPE])
    amp = SO[SensingParam.FORCE_AMPLITUDE]
    start = SO[SensingParam.FORCE_START]
    duration = SO[SensingParam.FORCE_DURATION]
    freq = SO[SensingParam.FORCE_FREQUENCY]
    f = 0.0
    for j in range(n):
        f = force_profile(shape, amp, start, duration, freq, (steps + j) * h)
        x, v, a = device_interval(D, x, v, tau + r * f, h)
    return x, v, a, f


#: the slowest physics sub-step rate (Hz) the device model accepts
MIN_PHYSICS_RATE = 1000.0


def check_physics_rate(physics_rate: float) -> float:
    """``physics_rate`` (Hz) as a float; ``ValueError`` naming it unless it is finite
    and >= :data:`MIN_PHYSICS_RATE`."""
    if not (isinstance(physics_rate, int | float) and math.isfinite(physics_rate)
            and physics_rate >= MIN_PHYSICS_RATE):
        raise invalid("physics_rate", physics_rate, f"a number >= {MIN_PHYSICS_RATE:g} (Hz)")
    return float(physics_rate)


class DevicePhysics:
    """The device of ``scenario`` with its operator, stepped by ``step(n)``.

    Parameters
    ----------
    scenario
        Supplies ``device``, ``operator`` and ``sensors`` (other sections unused).
    physics_rate
        Sub-steps per second (Hz), >= 1000.
    seed
        Seed of the force-sensor noise (if the scenario has any): the simulator's
        own generator, so one sample per period draws what :func:`simulate` draws.
    period
        The sub-step itself (s), instead of ``1 / physics_rate``: a device stepped
        at the scenario's period is the simulator's device bit for bit.
    """

    def __init__(self, scenario: Scenario, physics_rate: float = 10_000.0,
                 seed: int = 0, *, period: float | None = None) -> None:
        if period is not None:
            if not (isinstance(period, int | float) and math.isfinite(period)
                    and period > 0.0):
                raise invalid("period", period, "a finite number > 0 (s)")
            self.h = float(period)
        else:
            self.h = 1.0 / check_physics_rate(physics_rate)
        s = scenario
        op = s.operator
        r = op.radius
        f = op.force
        # the simulator's own device and operator rows, at the physics sub-step
        self._D, SO = device_rows(s, self.h)
        self._SO = SO
        self._has_operator = not (op.mass == 0.0 and op.damping == 0.0
                                  and op.stiffness == 0.0 and f.code == 0)
        self._q_enc = s.sensors.encoder_resolution
        self._q_force = s.sensors.force_resolution
        self._noise = s.sensors.force_noise
        self._rng = rng_seed(seed)
        self.torque_limit = s.device.torque_limit
        self.radius = r
        self.steps = 0
        self.x = 0.0
        self.v = 0.0
        self.a = 0.0
        self._f_prof = 0.0
        self.torque = 0.0  # applied (saturated) motor torque, N·m
        # compile (or load) the stepping kernel now, not at the first step in real time
        _step_batch(self._D, self._SO, 0.0, 0.0, 0.0, 0.0, r, self.h, 0, 0)

    @property
    def time(self) -> float:
        """Physics time (s) since the start."""
        return self.steps * self.h

    def set_torque(self, torque: float) -> None:
        """Command the motor (N·m); saturated at the torque limit, non-finite -> 0."""
        tau = float(torque)
        if not math.isfinite(tau):
            tau = 0.0
        lim = self.torque_limit
        self.torque = min(max(tau, -lim), lim)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` sub-steps with the torque held."""
        if n <= 0:
            return
        self.x, self.v, self.a, self._f_prof = _step_batch(
            self._D, self._SO, self.x, self.v, self.a, self.torque, self.radius, self.h,
            self.steps, n)
        self.steps += n

    def measure(self) -> tuple[float, float]:
        """``(encoder angle (rad), force-sensor joint torque (N·m))`` now, as the
        simulator's loop senses them (noise drawn whether or not an operator acts)."""
        x_meas = float(quantize(self.x, self._q_enc))
        f_tip = 0.0
        if self._has_operator:
            SO = self._SO
            r = self.radius
            f_tip = (self._f_prof - SO[SensingParam.OPERATOR_DAMPING] * r * self.v
                     - SO[SensingParam.OPERATOR_STIFFNESS] * r * self.x
                     - SO[SensingParam.OPERATOR_MASS] * r * self.a)
        if self._noise > 0.0:
            f_tip += self._noise * float(gaussian(self._rng))
        return x_meas, self.radius * float(quantize(f_tip, self._q_force))


class RealTimePhysics:
    """:class:`DevicePhysics` locked to ``time.perf_counter_ns``: ``advance()`` runs the
    sub-steps whose time has come, so physics time tracks the wall clock however
    irregularly it is called.  Sample timestamps are the monotonic clock (ns) at the
    physics instant, comparable across processes on one machine."""

    def __init__(self, physics: DevicePhysics, start_ns: int | None = None) -> None:
        self.physics = physics
        self.start_ns = time.perf_counter_ns() if start_ns is None else start_ns
        self._h_ns = physics.h * 1e9
        self._seq = 0

    def advance(self, now_ns: int | None = None) -> int:
        """Step up to ``now_ns`` (default: now); returns the sub-steps taken."""
        now = time.perf_counter_ns() if now_ns is None else now_ns
        target = int((now - self.start_ns) / self._h_ns)
        n = target - self.physics.steps
        if n > 0:
            self.physics.step(n)
            return n
        return 0

    def advance_past(self, t_ns: int) -> int:
        """Step to the first sub-step boundary at or after ``t_ns`` (an event's
        instant: a torque set next holds from there); returns the sub-steps taken.
        Physics may then lead the wall clock by less than one sub-step."""
        target = math.ceil((t_ns - self.start_ns) / self._h_ns)
        n = target - self.physics.steps
        if n > 0:
            self.physics.step(n)
            return n
        return 0

    @property
    def timestamp_ns(self) -> int:
        """Monotonic time (ns) of the current physics state."""
        return self.start_ns + round(self.physics.steps * self._h_ns)

    def sample(self) -> Sample:
        """A new sample of the current state (next sequence number)."""
        x, f = self.physics.measure()
        self._seq += 1
        return Sample(self._seq, self.timestamp_ns, x, f)

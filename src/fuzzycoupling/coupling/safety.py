"""The safety layer between a coupling and the motor: its limits, its fault bits and
its compiled kernel, shared by the simulator's loop and the real-time servo.

Per tick, in order (:func:`safety_check`, then the coupling, then
:func:`safety_output`; :func:`safety_hold` instead of the coupling while a fault is
latched):

1. watchdog: no fresh sample for ``watchdog_periods`` ticks latches ``WATCHDOG``;
2. NaN/inf guard on the sample (position and force): ``SAMPLE_NOT_FINITE``;
3. velocity limit on the finite difference of fresh positions: ``OVERSPEED``;
4. the coupling itself;
5. NaN/inf guard on its output, or its own latched fault: ``OUTPUT_NOT_FINITE``;
6. the start ramp ``min(1, (t − t₀) / ramp_time)`` from the first tick the coupling
   ran (like OpenHaptics' ``HD_FORCE_RAMPING``), then the torque clamp.

Any fault is latched: the command is zero (or, for over-speed alone with
``brake_damping > 0``, the damping torque ``−b·ẋ``, clamped) until the owner zeroes
the state, which also restarts the ramp.  Nothing resumes by itself.

Units: positions in rad, velocities in rad/s, torques in N·m of joint torque (the
coupling's output after the actuator gain), times in s.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.coupling.kernels import Layout
from fuzzycoupling.validate import check_int, check_real, invalid

__all__ = [
    "SAFETY_NPARAMS",
    "SAFETY_STATE_SIZE",
    "Fault",
    "SafetyError",
    "SafetyLimits",
    "SafetyParam",
    "SafetyState",
    "parse_safety",
    "safety_check",
    "safety_hold",
    "safety_latch",
    "safety_output",
]


class Fault(enum.IntFlag):
    """Why the safety layer latched (bits, several may be set)."""

    NONE = 0
    WATCHDOG = 1            # no fresh sample for watchdog_periods ticks
    SAMPLE_NOT_FINITE = 2   # NaN/inf position or force in a sample
    OUTPUT_NOT_FINITE = 4   # NaN/inf coupling output (or the coupling's own fault)
    OVERSPEED = 8           # |velocity| above velocity_limit
    ESTOP = 16              # SIGINT/SIGTERM or an explicit emergency stop
    DEVICE_LOST = 32        # no fresh sample for device_timeout seconds: the run ends

    def describe(self) -> str:
        """``"WATCHDOG|OVERSPEED"``, or ``"none"``."""
        names = [f.name for f in Fault if f and f in self and f.name]
        return "|".join(n for n in names if n) or "none"


class SafetyParam(Layout):
    """Slots of the safety kernel's parameter array."""

    TORQUE_LIMIT = 0      #: clamp (N·m), > 0
    RAMP_TIME = 1         #: s, 0: no ramp
    VELOCITY_LIMIT = 2    #: rad/s, inf: none
    BRAKE_DAMPING = 3     #: N·m·s/rad while over-speed is latched
    WATCHDOG_PERIODS = 4  #: ticks without a fresh sample that latch WATCHDOG


class SafetyState(Layout):
    """Slots of the safety kernel's state array (all zero at the start)."""

    FAULT = 0          #: latched Fault bits
    FAULT_TICK = 1     #: tick of the first latch since the last reset
    FAULT_COUNT = 2    #: latch events since construction (not cleared by a reset)
    STALE = 3          #: ticks since the last fresh sample
    HAVE_PREV = 4      #: 1 once a fresh finite sample was seen
    PREV_X = 5         #: its position (rad)
    VELOCITY = 6       #: last velocity estimate (rad/s)
    RAMP_STARTED = 7   #: 1 once the coupling ran since the last reset
    RAMP_START = 8     #: the time it first ran (s)
    COUPLING_OUT = 9   #: last raw coupling output (N·m)
    CLAMPED = 10       #: ticks whose command was clamped (not cleared by a reset)
    PEAK = 11          #: largest |command| so far (N·m; not cleared by a reset)


SAFETY_NPARAMS = len(SafetyParam)
SAFETY_STATE_SIZE = len(SafetyState)
#: the state slots a reset clears (the counters and the peak survive it)
RESET_SLOTS = (SafetyState.FAULT, SafetyState.FAULT_TICK, SafetyState.STALE,
               SafetyState.HAVE_PREV, SafetyState.PREV_X, SafetyState.VELOCITY,
               SafetyState.RAMP_STARTED, SafetyState.RAMP_START)

_P_LIM = int(SafetyParam.TORQUE_LIMIT)
_P_RAMP = int(SafetyParam.RAMP_TIME)
_P_VLIM = int(SafetyParam.VELOCITY_LIMIT)
_P_BRAKE = int(SafetyParam.BRAKE_DAMPING)
_P_WD = int(SafetyParam.WATCHDOG_PERIODS)
_S_FAULT = int(SafetyState.FAULT)
_S_TICK = int(SafetyState.FAULT_TICK)
_S_COUNT = int(SafetyState.FAULT_COUNT)
_S_STALE = int(SafetyState.STALE)
_S_HAVE = int(SafetyState.HAVE_PREV)
_S_PREV = int(SafetyState.PREV_X)
_S_VEL = int(SafetyState.VELOCITY)
_S_RAMPED = int(SafetyState.RAMP_STARTED)
_S_RAMP0 = int(SafetyState.RAMP_START)
_S_OUT = int(SafetyState.COUPLING_OUT)
_S_CLAMPED = int(SafetyState.CLAMPED)
_S_PEAK = int(SafetyState.PEAK)
_F_WATCHDOG = int(Fault.WATCHDOG)
_F_SAMPLE = int(Fault.SAMPLE_NOT_FINITE)
_F_OUTPUT = int(Fault.OUTPUT_NOT_FINITE)
_F_OVERSPEED = int(Fault.OVERSPEED)


class SafetyError(ValueError):
    """A ``[safety]`` table that does not fit the schema."""


@dataclass(frozen=True)
class SafetyLimits:
    """Limits of the safety layer (joint side: N·m, rad/s, s).

    Parameters
    ----------
    torque_limit
        Clamp on every command (N·m), > 0; default the device's torque limit
        (1.0 N·m when the device has none).
    ramp_time
        Commands are scaled by ``min(1, t / ramp_time)`` from the start (and after a
        reset); 0 disables the ramp.  Default 0.25 s.
    velocity_limit
        Joint speed (rad/s) above which the layer brakes and latches ``OVERSPEED``;
        default 30 rad/s (about 3× the paper step's peak speed); ``inf`` disables.
    brake_damping
        Damping (N·m·s/rad) applied while over-speed is latched; 0 (default) means
        zero torque.
    watchdog_periods
        Ticks without a fresh sample that latch ``WATCHDOG``, >= 1; default 10.
    device_timeout
        Seconds without a fresh sample after which the run ends (device lost),
        > 0; default 1 s.  Only the servo loop uses it: a simulation always has a
        fresh sample.
    """

    torque_limit: float | None = None
    ramp_time: float = 0.25
    velocity_limit: float = 30.0
    brake_damping: float = 0.0
    watchdog_periods: int = 10
    device_timeout: float = 1.0

    def __post_init__(self) -> None:
        if self.torque_limit is not None:
            object.__setattr__(self, "torque_limit",
                               check_real("torque_limit", self.torque_limit, positive=True))
        object.__setattr__(self, "ramp_time", check_real("ramp_time", self.ramp_time,
                                                         nonnegative=True))
        object.__setattr__(self, "velocity_limit",
                           check_real("velocity_limit", self.velocity_limit, positive=True,
                                      allow_inf=True))
        object.__setattr__(self, "brake_damping", check_real("brake_damping", self.brake_damping,
                                                        nonnegative=True))
        w = self.watchdog_periods
        if check_int("watchdog_periods", w) < 1:
            raise invalid("watchdog_periods", w, ">= 1")
        object.__setattr__(self, "device_timeout",
                           check_real("device_timeout", self.device_timeout, positive=True))

    def resolved(self, device_torque_limit: float) -> SafetyLimits:
        """A copy with ``torque_limit`` filled in from the device."""
        if self.torque_limit is not None:
            return self
        lim = device_torque_limit if math.isfinite(device_torque_limit) else 1.0
        return SafetyLimits(lim, self.ramp_time, self.velocity_limit, self.brake_damping,
                            self.watchdog_periods, self.device_timeout)

    def as_dict(self) -> dict[str, Any]:
        """A plain dict (for JSON and recording headers)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def kernel_params(self) -> NDArray[np.float64]:
        """The kernel's parameter array (``SafetyParam`` slots); needs ``torque_limit``
        resolved (:meth:`resolved`)."""
        if self.torque_limit is None:
            raise invalid("SafetyLimits.torque_limit", None, "a number: call "
                          "resolved(device.torque_limit) first")
        return SafetyParam.pack(torque_limit=self.torque_limit, ramp_time=self.ramp_time,
                                velocity_limit=self.velocity_limit,
                                brake_damping=self.brake_damping,
                                watchdog_periods=self.watchdog_periods)


def parse_safety(table: Mapping[str, Any]) -> SafetyLimits:
    """Validate a ``[safety]`` table into :class:`SafetyLimits`; errors name the key."""
    allowed = tuple(f.name for f in fields(SafetyLimits))
    unknown = [k for k in table if k not in allowed]
    if unknown:
        k = unknown[0]
        raise invalid(f"[safety] unknown key {k!r}", table[k],
                      f"left out; allowed keys: {', '.join(allowed)}", SafetyError)
    try:
        return SafetyLimits(**dict(table))
    except (TypeError, ValueError) as exc:
        raise SafetyError(f"[safety] {exc}") from None


# --------------------------------------------------------------------------- kernel
@nb.njit(cache=True, nogil=True, error_model="numpy")
def safety_latch(state: np.ndarray, bits: int, tick: int) -> None:
    """Latch fault ``bits`` at ``tick`` (the first latch since a reset records it)."""
    if state[_S_FAULT] == 0.0:
        state[_S_TICK] = float(tick)
        state[_S_COUNT] += 1.0
    state[_S_FAULT] = float(int(state[_S_FAULT]) | bits)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _clamp(params: np.ndarray, state: np.ndarray, tau: float) -> float:
    lim = params[_P_LIM]
    if tau > lim:
        tau = lim
        state[_S_CLAMPED] += 1.0
    elif tau < -lim:
        tau = -lim
        state[_S_CLAMPED] += 1.0
    a = abs(tau)
    if a > state[_S_PEAK]:
        state[_S_PEAK] = a
    return tau


@nb.njit(cache=True, nogil=True, error_model="numpy")
def safety_check(params: np.ndarray, state: np.ndarray, tick: int, x: float,
                 force: float, fresh: bool, dt: float, stale_periods: int) -> bool:
    """Stages 1-3 for the sample ``(x, force)`` (rad, N·m); True when the coupling may
    run.  ``dt`` (s): time since the previous fresh sample's instant (<= 0: unknown,
    no velocity); ``stale_periods``: periods since the last fresh sample when the
    caller measures them, -1 to count ticks here."""
    if fresh:
        state[_S_STALE] = 0.0
    else:
        state[_S_STALE] += 1.0
    stale = state[_S_STALE] if stale_periods < 0 else float(stale_periods)
    if not fresh and stale >= params[_P_WD]:
        safety_latch(state, _F_WATCHDOG, tick)
    if not (math.isfinite(x) and math.isfinite(force)):
        safety_latch(state, _F_SAMPLE, tick)
    elif fresh:
        if state[_S_HAVE] != 0.0 and dt > 0.0:
            vel = (x - state[_S_PREV]) / dt
            state[_S_VEL] = vel
            if abs(vel) > params[_P_VLIM]:
                safety_latch(state, _F_OVERSPEED, tick)
        state[_S_PREV] = x
        state[_S_HAVE] = 1.0
    return bool(state[_S_FAULT] == 0.0)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def safety_hold(params: np.ndarray, state: np.ndarray) -> float:
    """The command while a fault is latched: 0, or the brake for over-speed alone."""
    tau = 0.0
    vel = state[_S_VEL]
    if (int(state[_S_FAULT]) == _F_OVERSPEED and params[_P_BRAKE] > 0.0
            and math.isfinite(vel)):
        tau = -params[_P_BRAKE] * vel
    return _clamp(params, state, tau)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def safety_output(params: np.ndarray, state: np.ndarray, tick: int, t: float, u: float,
                  coupling_fault: bool) -> float:
    """Stages 5-6 on the coupling's output ``u`` (N·m) at time ``t`` (s): the torque
    to send (N·m), never NaN or inf."""
    state[_S_OUT] = u
    if not math.isfinite(u) or coupling_fault:
        safety_latch(state, _F_OUTPUT, tick)
        return 0.0
    if state[_S_RAMPED] == 0.0:
        state[_S_RAMPED] = 1.0
        state[_S_RAMP0] = t
    ramp = params[_P_RAMP]
    if ramp > 0.0:
        u *= min(1.0, (t - state[_S_RAMP0]) / ramp)
    return _clamp(params, state, u)

"""Compiled per-tick updates of every coupling (numba, nopython).

Each coupling algorithm is written once here, as a function over plain float64
arrays that updates ``state`` in place and returns the command.  The Python
classes in :mod:`fuzzycoupling.coupling` only own these arrays and call these
functions; the batch simulator calls them directly from its own compiled loops.

Signatures
----------
``pid_step(params, state, x_r, x_i) -> f_i``
    Eq. (3).  ``params``: layout :class:`PIDParam`; ``state``: :class:`PIDState`.
``fuzzy_step(params, state, x_r, x_i, pos_fspec, pos_ispec, neg_fspec, neg_ispec,
X, Y, fwork, iwork) -> F_i``
    Eq. (4).  ``pos_*``/``neg_*`` are ``engine.spec.fspec``/``.ispec`` of the
    engines for x_r > 0 and x_r < 0; ``X`` (1, 2), ``Y`` (1, 1), ``fwork``,
    ``iwork`` come from :func:`make_fuzzy_work` (scratch, reusable across calls
    and couplings with the same engines).
    ``params``: :class:`FuzzyParam`; ``state``: :class:`PIDState`.
``spring_damper_step(params, state, a, b) -> force``
    Spring-damper element in impedance causality (:class:`SpringDamperParam`,
    :class:`SpringDamperState`).
``spring_damper_admittance_step(params, state, f, a) -> position or velocity``
    The same element in admittance causality.
``passivity_step(params, state, f, a, b) -> force``
    Passivity observer/controller around any force-output coupling
    (:class:`PassivityParam`,
    :class:`PassivityState`).

Every array's slots are named by a :class:`Layout` beside its kernel; callers build
and read the arrays with its ``pack`` and ``unpack``.

Units: positions in the device's unit (rad or m), forces in N·m or N, T in s.

Bad input policy (every kernel): a non-finite input, or a non-finite intermediate
(error, rate, each term, the unclipped command, the new state: an overflow of huge
finite inputs), latches ``state[fault slot] = 1`` on that same tick, before any
clip could turn it into a full-scale command; from then on the kernel returns the safe
command (0.0 force; for admittance position output the last valid position,
0.0 for velocity output) without touching the rest of the state, until the
owner resets the state.  No kernel ever returns NaN or inf.
"""

from __future__ import annotations

import enum
import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.fuzzy.kernel import infer_row, make_work


class Layout(enum.IntEnum):
    """A flat float64 array's slot layout: members name the slots, in order.

    Subclasses list their slots; compiled kernels index with the members (numba reads
    them as constants), and everything else packs and reads the arrays through
    :meth:`pack` and :meth:`unpack`, never by number.
    """

    @classmethod
    def size(cls) -> int:
        """Number of slots."""
        return len(cls)

    @classmethod
    def pack(cls, **values: float) -> NDArray[np.float64]:
        """A new array of :meth:`size` slots, the named ones set (lower-case slot
        names), the rest 0.0."""
        out = np.zeros(len(cls))
        for name, value in values.items():
            try:
                slot = cls[name.upper()]
            except KeyError:
                raise ValueError(f"{cls.__name__}: no slot {name!r}; slots: "
                                 f"{[m.name.lower() for m in cls]}") from None
            out[slot] = value
        return out

    @classmethod
    def unpack(cls, array: NDArray[np.float64]) -> dict[str, float]:
        """``{slot name (lower case): value}`` of an array in this layout."""
        if array.shape[-1] < len(cls):
            raise ValueError(f"{cls.__name__}: array of {array.shape[-1]} slots, "
                             f"need {len(cls)}")
        return {m.name.lower(): float(array[m]) for m in cls}


# --------------------------------------------------------------------------- PID / fuzzy
class PIDParam(Layout):
    """Parameters of :func:`pid_step` (float64)."""

    K = 0  #: proportional gain K (N·m/rad)
    B = 1  #: derivative gain B (N·m·s/rad)
    KI = 2  #: integral gain K_i (N·m/(rad·s))
    T = 3  #: sampling period T (s)
    OUT_MIN = 4  #: lower output limit (-inf: none)
    OUT_MAX = 5  #: upper output limit (+inf: none)
    BUMPLESS = 6  #: 0: Δx(-T) = 0 (zero initial state of eq. 3); 1: Δx(-T) = Δx(0)


class FuzzyParam(Layout):
    """Parameters of :func:`fuzzy_step`: :class:`PIDParam`'s slots, then the fuzzy ones."""

    K = 0
    B = 1
    KI = 2
    T = 3
    OUT_MIN = 4
    OUT_MAX = 5
    BUMPLESS = 6
    ERROR_SCALE = 7  #: Δx normalization (rad): engine input 1 is Δx / error_scale
    RATE_SCALE = 8  #: Δẋ normalization (rad/s): engine input 2 is Δẋ / rate_scale
    WEIGHT_GAIN = 9  #: δ = 1 + weight_gain·f
    NEG_MIRROR = 10  #: 1: x_r < 0 uses f(-e, -ė) of the negative arrays; 0: f(e, ė)


PID_NPARAMS = len(PIDParam)
FUZZY_NPARAMS = len(FuzzyParam)


class PIDState(Layout):
    """State of :func:`pid_step` and :func:`fuzzy_step` (float64, zero at the start)."""

    E_PREV = 0  #: Δx((n-1)T), the history of both I and D
    I = 1  #: integral term I(nT) (force)  # noqa: E741
    P = 2  #: proportional term of the last tick (force)
    D = 3  #: derivative term of the last tick (force)
    OUT = 4  #: last command after saturation (force)
    STARTED = 5  #: 0 before the first sample, 1 after
    FAULT = 6  #: latched fault flag (1 after a non-finite input or result)
    SATURATED = 7  #: 1 if the last command was clipped
    DELTA = 8  #: set-point weight δ(nT) (fuzzy; PID writes 1)
    F = 9  #: fuzzy output f(nT) (fuzzy; PID writes 0)
    RATE = 10  #: Δẋ(nT), backward difference (rad/s)
    UNSAT = 11  #: command before saturation (force)


STATE_SIZE = len(PIDState)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _latch_fault(state: np.ndarray, fault: int, out: int) -> float:
    """Latch the fault flag at slot ``fault`` and give the safe command (0 force), kept
    at slot ``out``."""
    state[fault] = 1.0
    state[out] = 0.0
    return 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _pid_fault(state: np.ndarray) -> float:
    return _latch_fault(state, PIDState.FAULT, PIDState.OUT)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _pid_tail(params: np.ndarray, state: np.ndarray, e: float, rate: float,
              p: float) -> float:
    """I and D terms of eq. (3), saturation with integrator clamping, commit.

    Every intermediate (Δx, Δẋ, P, I, D and the unclipped command) is checked before
    the clip: a clip would otherwise turn an overflow into a full-scale command.
    """
    T = params[PIDParam.T]
    e_prev = state[PIDState.E_PREV]
    i_prev = state[PIDState.I]
    i_new = i_prev + params[PIDParam.KI] * (0.5 * T) * (e + e_prev)
    d = params[PIDParam.B] * rate
    u = p + i_new + d
    if not (math.isfinite(e) and math.isfinite(rate) and math.isfinite(p)
            and math.isfinite(i_new) and math.isfinite(d) and math.isfinite(u)):
        return _pid_fault(state)
    lo = params[PIDParam.OUT_MIN]
    hi = params[PIDParam.OUT_MAX]
    sat = 0.0
    out = u
    if u > hi or u < lo:
        sat = 1.0
        # anti-windup (integrator clamping): while saturated, the integrator moves at
        # most up to where the command meets the limit, never further into it
        if u > hi and i_new > i_prev:
            i_new = max(i_prev, hi - p - d)
            u = p + i_new + d
        elif u < lo and i_new < i_prev:
            i_new = min(i_prev, lo - p - d)
            u = p + i_new + d
        out = hi if u > hi else (lo if u < lo else u)
    if not (math.isfinite(out) and math.isfinite(i_new) and math.isfinite(u)):
        return _pid_fault(state)
    state[PIDState.E_PREV] = e
    state[PIDState.I] = i_new
    state[PIDState.P] = p
    state[PIDState.D] = d
    state[PIDState.OUT] = out
    state[PIDState.UNSAT] = u
    state[PIDState.SATURATED] = sat
    state[PIDState.RATE] = rate
    state[PIDState.STARTED] = 1.0
    return float(out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _error_and_rate(params: np.ndarray, state: np.ndarray, e: float) -> float:
    """Δẋ(nT) = (Δx(nT) - Δx((n-1)T)) / T; sets the first-sample history."""
    if state[PIDState.STARTED] == 0.0:
        state[PIDState.E_PREV] = e if params[PIDParam.BUMPLESS] != 0.0 else 0.0
    return float((e - state[PIDState.E_PREV]) / params[PIDParam.T])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def pid_step(params: np.ndarray, state: np.ndarray, x_r: float, x_i: float) -> float:
    """One tick of eq. (3): f_i(nT) from x_r(nT) and x_i(nT); returns the command."""
    e = x_r - x_i
    if state[PIDState.FAULT] != 0.0 or not (math.isfinite(x_r) and math.isfinite(x_i)
                                     and math.isfinite(e)):
        return _pid_fault(state)
    rate = _error_and_rate(params, state, e)
    state[PIDState.DELTA] = 1.0
    state[PIDState.F] = 0.0
    return _pid_tail(params, state, e, rate, params[PIDParam.K] * e)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def fuzzy_step(params: np.ndarray, state: np.ndarray, x_r: float, x_i: float,
               pos_fspec: np.ndarray, pos_ispec: np.ndarray, neg_fspec: np.ndarray,
               neg_ispec: np.ndarray, X: np.ndarray, Y: np.ndarray, fwork: np.ndarray,
               iwork: np.ndarray, all_paths: bool | None = True) -> float:
    """One tick of eq. (4): F_i(nT) = K(δ x_r - x_i) + I + D, δ = 1 + g·f.

    ``all_paths=None`` compiles only the grid and Ruspini paths of the engine
    (:func:`~fuzzycoupling.fuzzy.kernel.infer_row`), for specs that
    :func:`~fuzzycoupling.fuzzy.kernel.ruspini_grid` accepts.

    The positive spec (Fig. 3 upper) serves x_r > 0, the negative spec (Fig. 3
    lower) x_r < 0; at x_r == 0 the engine is not evaluated, f = 0 and δ = 1
    (δ multiplies x_r = 0, so F_i does not depend on f there).
    """
    e = x_r - x_i
    if state[PIDState.FAULT] != 0.0 or not (math.isfinite(x_r) and math.isfinite(x_i)
                                     and math.isfinite(e)):
        return _pid_fault(state)
    rate = _error_and_rate(params, state, e)
    u_e = e / params[FuzzyParam.ERROR_SCALE]
    u_de = rate / params[FuzzyParam.RATE_SCALE]
    if not (math.isfinite(u_e) and math.isfinite(u_de)):
        return _pid_fault(state)
    f = 0.0
    if x_r > 0.0:
        X[0, 0] = u_e
        X[0, 1] = u_de
        infer_row(X, Y, 0, pos_fspec, pos_ispec, fwork, iwork, all_paths)
        f = Y[0, 0]
    elif x_r < 0.0:
        if params[FuzzyParam.NEG_MIRROR] != 0.0:
            X[0, 0] = -u_e
            X[0, 1] = -u_de
        else:
            X[0, 0] = u_e
            X[0, 1] = u_de
        infer_row(X, Y, 0, neg_fspec, neg_ispec, fwork, iwork, all_paths)
        f = Y[0, 0]
    delta = 1.0 + params[FuzzyParam.WEIGHT_GAIN] * f
    if not math.isfinite(delta):
        return _pid_fault(state)
    state[PIDState.DELTA] = delta
    state[PIDState.F] = f
    return _pid_tail(params, state, e, rate, params[PIDParam.K] * (delta * x_r - x_i))


def make_fuzzy_work(pos_ispec: np.ndarray,
                    neg_ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                    np.ndarray]:
    """Scratch ``(X, Y, fwork, iwork)`` for :func:`fuzzy_step`, sized for both engines."""
    fa, ia = make_work(pos_ispec)
    fb, ib = make_work(neg_ispec)
    return (np.zeros((1, 2)), np.zeros((1, 1)), fa if fa.size >= fb.size else fb,
            ia if ia.size >= ib.size else ib)


# --------------------------------------------------------------------------- spring-damper
class SpringDamperParam(Layout):
    """Parameters of the spring-damper kernels."""

    K = 0  #: spring stiffness K (N·m/rad)
    B = 1  #: damping B (N·m·s/rad)
    T = 2  #: sampling period T (s)
    VELOCITY_PORTS = 3  #: 0: port inputs/outputs are positions; 1: velocities
    BUMPLESS = 4  #: position ports: 0: Δx(-T) = 0; 1: Δx(-T) = Δx(0)


class SpringDamperState(Layout):
    """State of the spring-damper kernels."""

    DX = 0  #: deflection Δx(nT) = x_r - x_i (rad)
    DV = 1  #: deflection rate Δv(nT) (rad/s)
    FORCE = 2  #: force through the element K·Δx + B·Δv (N·m)
    OUT = 3  #: last command (force, position or velocity)
    STARTED = 4  #: 0 before the first sample
    FAULT = 5  #: latched fault flag
    P = 6  #: spring term K·Δx
    D = 7  #: damper term B·Δv


SD_NPARAMS = len(SpringDamperParam)
SD_STATE_SIZE = len(SpringDamperState)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _sd_fault(params: np.ndarray, state: np.ndarray, admittance: bool) -> float:
    state[SpringDamperState.FAULT] = 1.0
    if admittance and params[SpringDamperParam.VELOCITY_PORTS] == 0.0:
        return float(state[SpringDamperState.OUT])  # hold the last valid position
    state[SpringDamperState.OUT] = 0.0
    return 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _sd_commit(state: np.ndarray, dx: float, dv: float, p: float, d: float, force: float,
               out: float) -> float:
    """Store a tick's checked values (either causality) and return the command."""
    state[SpringDamperState.DX] = dx
    state[SpringDamperState.DV] = dv
    state[SpringDamperState.P] = p
    state[SpringDamperState.D] = d
    state[SpringDamperState.FORCE] = force
    state[SpringDamperState.OUT] = out
    state[SpringDamperState.STARTED] = 1.0
    return float(out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def spring_damper_step(params: np.ndarray, state: np.ndarray, a: float, b: float) -> float:
    """Impedance causality: ports ``a`` (VE side) and ``b`` (device side) in, force out.

    Position ports: Δx = a - b, Δv = (Δx - Δx_prev)/T.  Velocity ports:
    Δv = a - b, Δx = Δx_prev + T·Δv (backward Euler; Δx starts at 0).
    Returns K·Δx + B·Δv, the force on the device side.
    """
    if state[SpringDamperState.FAULT] != 0.0 or not (math.isfinite(a) and math.isfinite(b)):
        return _sd_fault(params, state, False)
    T = params[SpringDamperParam.T]
    if params[SpringDamperParam.VELOCITY_PORTS] != 0.0:
        dv = a - b
        dx = state[SpringDamperState.DX] + T * dv
    else:
        dx = a - b
        if state[SpringDamperState.STARTED] == 0.0:
            state[SpringDamperState.DX] = dx if params[SpringDamperParam.BUMPLESS] != 0.0 else 0.0
        dv = (dx - state[SpringDamperState.DX]) / T
    p = params[SpringDamperParam.K] * dx
    d = params[SpringDamperParam.B] * dv
    force = p + d
    if not (math.isfinite(dx) and math.isfinite(dv) and math.isfinite(p)
            and math.isfinite(d) and math.isfinite(force)):
        return _sd_fault(params, state, False)
    return _sd_commit(state, dx, dv, p, d, force, force)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def spring_damper_admittance_step(params: np.ndarray, state: np.ndarray, f: float,
                                  a: float) -> float:
    """Admittance causality: force ``f`` through the element and VE port ``a`` in,
    device-port motion out.

    Solves K·Δx + B·Δv = f with the same backward-Euler element as
    :func:`spring_damper_step` (Δv = (Δx - Δx_prev)/T), so the two causalities
    are exact inverses.  Returns ``a - Δx`` (position ports) or ``a - Δv``
    (velocity ports).
    """
    if state[SpringDamperState.FAULT] != 0.0 or not (math.isfinite(f) and math.isfinite(a)):
        return _sd_fault(params, state, True)
    T = params[SpringDamperParam.T]
    K = params[SpringDamperParam.K]
    B = params[SpringDamperParam.B]
    dx_prev = state[SpringDamperState.DX]
    # K(dx_prev + T dv) + B dv = f
    dv = (f - K * dx_prev) / (B + K * T)
    dx = dx_prev + T * dv
    out = a - dv if params[SpringDamperParam.VELOCITY_PORTS] != 0.0 else a - dx
    p = K * dx
    d = B * dv
    if not (math.isfinite(out) and math.isfinite(dx) and math.isfinite(dv)
            and math.isfinite(p) and math.isfinite(d)):
        return _sd_fault(params, state, True)
    return _sd_commit(state, dx, dv, p, d, f, out)


# --------------------------------------------------------------------------- passivity
class PassivityParam(Layout):
    """Parameters of :func:`passivity_step`."""

    T = 0  #: sampling period T (s)
    ALPHA_MAX = 1  #: cap on the added damping α (N·m·s/rad)
    V2_MIN = 2  #: floor on v² in α = -E/(T·v²) ((rad/s)²)
    VELOCITY_PORTS = 3  #: 0: v = backward difference of a - b; 1: v = a - b
    BUMPLESS = 4  #: position ports: 1: v(0) = 0; 0: (a - b)(-T) = 0, zero initial state


class PassivityState(Layout):
    """State of :func:`passivity_step`."""

    X_PREV = 0  #: previous port displacement a - b (position ports)
    ENERGY = 1  #: corrected energy E(n) (J)
    OBSERVED = 2  #: observed energy before this tick's correction (J)
    ALPHA = 3  #: damping α(n) added this tick
    V = 4  #: port velocity v(n)
    F_IN = 5  #: force from the wrapped coupling
    OUT = 6  #: corrected force f + α·v
    STARTED = 7  #: 0 before the first sample
    FAULT = 8  #: latched fault flag


PC_NPARAMS = len(PassivityParam)
PC_STATE_SIZE = len(PassivityState)




@nb.njit(cache=True, nogil=True, error_model="numpy")
def passivity_step(params: np.ndarray, state: np.ndarray, f: float, a: float,
                   b: float) -> float:
    """Passivity observer and controller (Hannaford & Ryu 2002) at one port.

    E(n) = E(n-1) + T·f(n)·v(n), v = port velocity (power f·v flows into the
    coupling).  If E(n) < 0: α = min(-E/(T·max(v², v²_min)), α_max), the output
    is f + α·v and E(n) += T·α·v² (the energy the added damper dissipates).
    First sample (position ports): v(0) = 0 (``PassivityParam.BUMPLESS``), or from the zero
    initial state (a − b)(−T) = 0, so the energy of a step present at n = 0 counts.
    """
    if state[PassivityState.FAULT] != 0.0 or not (math.isfinite(f) and math.isfinite(a)
                                      and math.isfinite(b)):
        return _latch_fault(state, PassivityState.FAULT, PassivityState.OUT)
    T = params[PassivityParam.T]
    x = a - b
    if params[PassivityParam.VELOCITY_PORTS] != 0.0:
        v = x
    else:
        x_prev = state[PassivityState.X_PREV]
        if state[PassivityState.STARTED] == 0.0:
            x_prev = x if params[PassivityParam.BUMPLESS] != 0.0 else 0.0
        v = (x - x_prev) / T
    energy = state[PassivityState.ENERGY] + T * f * v
    observed = energy
    alpha = 0.0
    if energy < 0.0:
        v2 = v * v
        den = v2 if v2 > params[PassivityParam.V2_MIN] else params[PassivityParam.V2_MIN]
        alpha = -energy / (T * den)
        if alpha > params[PassivityParam.ALPHA_MAX]:
            alpha = params[PassivityParam.ALPHA_MAX]
        energy = energy + T * alpha * v2
    out = f + alpha * v
    if not (math.isfinite(v) and math.isfinite(observed) and math.isfinite(alpha)
            and math.isfinite(out) and math.isfinite(energy)):
        return _latch_fault(state, PassivityState.FAULT, PassivityState.OUT)
    if params[PassivityParam.VELOCITY_PORTS] == 0.0:
        state[PassivityState.X_PREV] = x
    state[PassivityState.ENERGY] = energy
    state[PassivityState.OBSERVED] = observed
    state[PassivityState.ALPHA] = alpha
    state[PassivityState.V] = v
    state[PassivityState.F_IN] = f
    state[PassivityState.OUT] = out
    state[PassivityState.STARTED] = 1.0
    return out

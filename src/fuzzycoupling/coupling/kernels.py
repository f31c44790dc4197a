"""Compiled per-tick updates of every coupling (numba, nopython).

Each coupling algorithm is written once here, as a function over plain float64
arrays that updates ``state`` in place and returns the command.  The Python
classes in :mod:`fuzzycoupling.coupling` only own these arrays and call these
functions; the batch simulator calls them directly from its own compiled loops.

Signatures
----------
``pid_step(params, state, x_r, x_i) -> f_i``
    Eq. (3).  ``params``: ``PID_NPARAMS`` slots ``P_*``; ``state``: ``STATE_SIZE``
    slots ``S_*``.
``fuzzy_step(params, state, x_r, x_i, pos_fspec, pos_ispec, neg_fspec, neg_ispec,
X, Y, fwork, iwork) -> F_i``
    Eq. (4).  ``pos_*``/``neg_*`` are ``engine.spec.fspec``/``.ispec`` of the
    engines for x_r > 0 and x_r < 0; ``X`` (1, 2), ``Y`` (1, 1), ``fwork``,
    ``iwork`` come from :func:`make_fuzzy_work` (scratch, reusable across calls
    and couplings with the same engines).
    ``params``: ``FUZZY_NPARAMS`` slots ``P_*``; ``state``: ``STATE_SIZE`` slots.
``spring_damper_step(params, state, a, b) -> force``
    Spring-damper element in impedance causality (``SD_*`` slots).
``spring_damper_admittance_step(params, state, f, a) -> position or velocity``
    The same element in admittance causality.
``passivity_step(params, state, f, a, b) -> force``
    Passivity observer/controller around any force-output coupling (``PC_*``).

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

import math

import numba as nb
import numpy as np

from fuzzycoupling.fuzzy.kernel import infer_row, make_work

# --------------------------------------------------------------------------- PID / fuzzy
# params (float64); PID uses slots 0..6, fuzzy uses 0..10.
P_K = 0  #: proportional gain K (N·m/rad)
P_B = 1  #: derivative gain B (N·m·s/rad)
P_KI = 2  #: integral gain K_i (N·m/(rad·s))
P_T = 3  #: sampling period T (s)
P_OUT_MIN = 4  #: lower output limit (-inf: none)
P_OUT_MAX = 5  #: upper output limit (+inf: none)
P_BUMPLESS = 6  #: 0: Δx(-T) = 0 (zero initial state of eq. 3); 1: Δx(-T) = Δx(0)
PID_NPARAMS = 7
P_ERROR_SCALE = 7  #: Δx normalization (rad): engine input 1 is Δx / error_scale
P_RATE_SCALE = 8  #: Δẋ normalization (rad/s): engine input 2 is Δẋ / rate_scale
P_WEIGHT_GAIN = 9  #: δ = 1 + weight_gain·f
P_NEG_MIRROR = 10  #: 1: x_r < 0 uses f(-e, -ė) of the negative arrays; 0: f(e, ė)
FUZZY_NPARAMS = 11

# state (float64), shared by pid_step and fuzzy_step.
S_E_PREV = 0  #: Δx((n-1)T), the history of both I and D
S_I = 1  #: integral term I(nT) (force)
S_P = 2  #: proportional term of the last tick (force)
S_D = 3  #: derivative term of the last tick (force)
S_OUT = 4  #: last command after saturation (force)
S_STARTED = 5  #: 0 before the first sample, 1 after
S_FAULT = 6  #: latched fault flag (1 after a non-finite input or result)
S_SATURATED = 7  #: 1 if the last command was clipped
S_DELTA = 8  #: set-point weight δ(nT) (fuzzy; PID writes 1)
S_F = 9  #: fuzzy output f(nT) (fuzzy; PID writes 0)
S_RATE = 10  #: Δẋ(nT), backward difference (rad/s)
S_UNSAT = 11  #: command before saturation (force)
STATE_SIZE = 12


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _pid_fault(state: np.ndarray) -> float:
    """Latch the fault and give the safe command (0 force)."""
    state[S_FAULT] = 1.0
    state[S_OUT] = 0.0
    return 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _pid_tail(params: np.ndarray, state: np.ndarray, e: float, rate: float,
              p: float) -> float:
    """I and D terms of eq. (3), saturation with integrator clamping, commit.

    Every intermediate (Δx, Δẋ, P, I, D and the unclipped command) is checked before
    the clip: a clip would otherwise turn an overflow into a full-scale command.
    """
    T = params[P_T]
    e_prev = state[S_E_PREV]
    i_prev = state[S_I]
    i_new = i_prev + params[P_KI] * (0.5 * T) * (e + e_prev)
    d = params[P_B] * rate
    u = p + i_new + d
    if not (math.isfinite(e) and math.isfinite(rate) and math.isfinite(p)
            and math.isfinite(i_new) and math.isfinite(d) and math.isfinite(u)):
        return _pid_fault(state)
    lo = params[P_OUT_MIN]
    hi = params[P_OUT_MAX]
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
    state[S_E_PREV] = e
    state[S_I] = i_new
    state[S_P] = p
    state[S_D] = d
    state[S_OUT] = out
    state[S_UNSAT] = u
    state[S_SATURATED] = sat
    state[S_RATE] = rate
    state[S_STARTED] = 1.0
    return float(out)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _error_and_rate(params: np.ndarray, state: np.ndarray, e: float) -> float:
    """Δẋ(nT) = (Δx(nT) - Δx((n-1)T)) / T; sets the first-sample history."""
    if state[S_STARTED] == 0.0:
        state[S_E_PREV] = e if params[P_BUMPLESS] != 0.0 else 0.0
    return float((e - state[S_E_PREV]) / params[P_T])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def pid_step(params: np.ndarray, state: np.ndarray, x_r: float, x_i: float) -> float:
    """One tick of eq. (3): f_i(nT) from x_r(nT) and x_i(nT); returns the command."""
    e = x_r - x_i
    if state[S_FAULT] != 0.0 or not (math.isfinite(x_r) and math.isfinite(x_i)
                                     and math.isfinite(e)):
        return _pid_fault(state)
    rate = _error_and_rate(params, state, e)
    state[S_DELTA] = 1.0
    state[S_F] = 0.0
    return _pid_tail(params, state, e, rate, params[P_K] * e)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def fuzzy_step(params: np.ndarray, state: np.ndarray, x_r: float, x_i: float,
               pos_fspec: np.ndarray, pos_ispec: np.ndarray, neg_fspec: np.ndarray,
               neg_ispec: np.ndarray, X: np.ndarray, Y: np.ndarray, fwork: np.ndarray,
               iwork: np.ndarray) -> float:
    """One tick of eq. (4): F_i(nT) = K(δ x_r - x_i) + I + D, δ = 1 + g·f.

    The positive spec (Fig. 3 upper) serves x_r > 0, the negative spec (Fig. 3
    lower) x_r < 0; at x_r == 0 the engine is not evaluated, f = 0 and δ = 1
    (δ multiplies x_r = 0, so F_i does not depend on f there).
    """
    e = x_r - x_i
    if state[S_FAULT] != 0.0 or not (math.isfinite(x_r) and math.isfinite(x_i)
                                     and math.isfinite(e)):
        return _pid_fault(state)
    rate = _error_and_rate(params, state, e)
    u_e = e / params[P_ERROR_SCALE]
    u_de = rate / params[P_RATE_SCALE]
    if not (math.isfinite(u_e) and math.isfinite(u_de)):
        return _pid_fault(state)
    f = 0.0
    if x_r > 0.0:
        X[0, 0] = u_e
        X[0, 1] = u_de
        infer_row(X, Y, 0, pos_fspec, pos_ispec, fwork, iwork)
        f = Y[0, 0]
    elif x_r < 0.0:
        if params[P_NEG_MIRROR] != 0.0:
            X[0, 0] = -u_e
            X[0, 1] = -u_de
        else:
            X[0, 0] = u_e
            X[0, 1] = u_de
        infer_row(X, Y, 0, neg_fspec, neg_ispec, fwork, iwork)
        f = Y[0, 0]
    delta = 1.0 + params[P_WEIGHT_GAIN] * f
    if not math.isfinite(delta):
        return _pid_fault(state)
    state[S_DELTA] = delta
    state[S_F] = f
    return _pid_tail(params, state, e, rate, params[P_K] * (delta * x_r - x_i))


def make_fuzzy_work(pos_ispec: np.ndarray,
                    neg_ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                    np.ndarray]:
    """Scratch ``(X, Y, fwork, iwork)`` for :func:`fuzzy_step`, sized for both engines."""
    fa, ia = make_work(pos_ispec)
    fb, ib = make_work(neg_ispec)
    return (np.zeros((1, 2)), np.zeros((1, 1)), fa if fa.size >= fb.size else fb,
            ia if ia.size >= ib.size else ib)


# --------------------------------------------------------------------------- spring-damper
SD_K = 0  #: spring stiffness K (N·m/rad)
SD_B = 1  #: damping B (N·m·s/rad)
SD_T = 2  #: sampling period T (s)
SD_VELOCITY_PORTS = 3  #: 0: port inputs/outputs are positions; 1: velocities
SD_BUMPLESS = 4  #: position ports: 0: Δx(-T) = 0; 1: Δx(-T) = Δx(0)
SD_NPARAMS = 5

SD_DX = 0  #: deflection Δx(nT) = x_r - x_i (rad)
SD_DV = 1  #: deflection rate Δv(nT) (rad/s)
SD_FORCE = 2  #: force through the element K·Δx + B·Δv (N·m)
SD_OUT = 3  #: last command (force, position or velocity)
SD_STARTED = 4  #: 0 before the first sample
SD_FAULT = 5  #: latched fault flag
SD_P = 6  #: spring term K·Δx
SD_D = 7  #: damper term B·Δv
SD_STATE_SIZE = 8


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _sd_fault(params: np.ndarray, state: np.ndarray, admittance: bool) -> float:
    state[SD_FAULT] = 1.0
    if admittance and params[SD_VELOCITY_PORTS] == 0.0:
        return float(state[SD_OUT])  # hold the last valid position
    state[SD_OUT] = 0.0
    return 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def spring_damper_step(params: np.ndarray, state: np.ndarray, a: float, b: float) -> float:
    """Impedance causality: ports ``a`` (VE side) and ``b`` (device side) in, force out.

    Position ports: Δx = a - b, Δv = (Δx - Δx_prev)/T.  Velocity ports:
    Δv = a - b, Δx = Δx_prev + T·Δv (backward Euler; Δx starts at 0).
    Returns K·Δx + B·Δv, the force on the device side.
    """
    if state[SD_FAULT] != 0.0 or not (math.isfinite(a) and math.isfinite(b)):
        return _sd_fault(params, state, False)
    T = params[SD_T]
    if params[SD_VELOCITY_PORTS] != 0.0:
        dv = a - b
        dx = state[SD_DX] + T * dv
    else:
        dx = a - b
        if state[SD_STARTED] == 0.0:
            state[SD_DX] = dx if params[SD_BUMPLESS] != 0.0 else 0.0
        dv = (dx - state[SD_DX]) / T
    p = params[SD_K] * dx
    d = params[SD_B] * dv
    force = p + d
    if not (math.isfinite(dx) and math.isfinite(dv) and math.isfinite(p)
            and math.isfinite(d) and math.isfinite(force)):
        return _sd_fault(params, state, False)
    state[SD_DX] = dx
    state[SD_DV] = dv
    state[SD_P] = p
    state[SD_D] = d
    state[SD_FORCE] = force
    state[SD_OUT] = force
    state[SD_STARTED] = 1.0
    return float(force)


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
    if state[SD_FAULT] != 0.0 or not (math.isfinite(f) and math.isfinite(a)):
        return _sd_fault(params, state, True)
    T = params[SD_T]
    K = params[SD_K]
    B = params[SD_B]
    dx_prev = state[SD_DX]
    # K(dx_prev + T dv) + B dv = f
    dv = (f - K * dx_prev) / (B + K * T)
    dx = dx_prev + T * dv
    out = a - dv if params[SD_VELOCITY_PORTS] != 0.0 else a - dx
    p = K * dx
    d = B * dv
    if not (math.isfinite(out) and math.isfinite(dx) and math.isfinite(dv)
            and math.isfinite(p) and math.isfinite(d)):
        return _sd_fault(params, state, True)
    state[SD_DX] = dx
    state[SD_DV] = dv
    state[SD_P] = p
    state[SD_D] = d
    state[SD_FORCE] = f
    state[SD_OUT] = out
    state[SD_STARTED] = 1.0
    return float(out)


# --------------------------------------------------------------------------- passivity
PC_T = 0  #: sampling period T (s)
PC_ALPHA_MAX = 1  #: cap on the added damping α (N·m·s/rad)
PC_V2_MIN = 2  #: floor on v² in α = -E/(T·v²) ((rad/s)²)
PC_VELOCITY_PORTS = 3  #: 0: v = backward difference of a - b; 1: v = a - b
PC_BUMPLESS = 4  #: position ports: 1: v(0) = 0; 0: (a - b)(-T) = 0, zero initial state
PC_NPARAMS = 5

PC_X_PREV = 0  #: previous port displacement a - b (position ports)
PC_ENERGY = 1  #: corrected energy E(n) (J)
PC_OBSERVED = 2  #: observed energy before this tick's correction (J)
PC_ALPHA = 3  #: damping α(n) added this tick
PC_V = 4  #: port velocity v(n)
PC_F_IN = 5  #: force from the wrapped coupling
PC_OUT = 6  #: corrected force f + α·v
PC_STARTED = 7  #: 0 before the first sample
PC_FAULT = 8  #: latched fault flag
PC_STATE_SIZE = 9


@nb.njit(cache=True, nogil=True, error_model="numpy")
def passivity_step(params: np.ndarray, state: np.ndarray, f: float, a: float,
                   b: float) -> float:
    """Passivity observer and controller (Hannaford & Ryu 2002) at one port.

    E(n) = E(n-1) + T·f(n)·v(n), v = port velocity (power f·v flows into the
    coupling).  If E(n) < 0: α = min(-E/(T·max(v², v²_min)), α_max), the output
    is f + α·v and E(n) += T·α·v² (the energy the added damper dissipates).
    First sample (position ports): v(0) = 0 (``PC_BUMPLESS``), or from the zero
    initial state (a − b)(−T) = 0, so the energy of a step present at n = 0 counts.
    """
    if state[PC_FAULT] != 0.0 or not (math.isfinite(f) and math.isfinite(a)
                                      and math.isfinite(b)):
        state[PC_FAULT] = 1.0
        state[PC_OUT] = 0.0
        return 0.0
    T = params[PC_T]
    x = a - b
    if params[PC_VELOCITY_PORTS] != 0.0:
        v = x
    else:
        x_prev = state[PC_X_PREV]
        if state[PC_STARTED] == 0.0:
            x_prev = x if params[PC_BUMPLESS] != 0.0 else 0.0
        v = (x - x_prev) / T
    energy = state[PC_ENERGY] + T * f * v
    observed = energy
    alpha = 0.0
    if energy < 0.0:
        v2 = v * v
        den = v2 if v2 > params[PC_V2_MIN] else params[PC_V2_MIN]
        alpha = -energy / (T * den)
        if alpha > params[PC_ALPHA_MAX]:
            alpha = params[PC_ALPHA_MAX]
        energy = energy + T * alpha * v2
    out = f + alpha * v
    if not (math.isfinite(v) and math.isfinite(observed) and math.isfinite(alpha)
            and math.isfinite(out) and math.isfinite(energy)):
        state[PC_FAULT] = 1.0
        state[PC_OUT] = 0.0
        return 0.0
    if params[PC_VELOCITY_PORTS] == 0.0:
        state[PC_X_PREV] = x
    state[PC_ENERGY] = energy
    state[PC_OBSERVED] = observed
    state[PC_ALPHA] = alpha
    state[PC_V] = v
    state[PC_F_IN] = f
    state[PC_OUT] = out
    state[PC_STARTED] = 1.0
    return out

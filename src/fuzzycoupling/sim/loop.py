"""The compiled sampled-data loop (numba): one kernel runs a batch of scenarios; a
single simulation is a batch of one, so batch and single runs are the same numbers.

Per tick k (t_k = kT), in order: sense (encoder, velocity estimate, force sensor,
all read at t_k from the left), delay the feedback, read the VE output x_r[k], run
the coupling kernel of :mod:`fuzzycoupling.coupling.kernels`, delay and saturate
the command, advance the VE with f_r[k], then integrate the device over
[t_k, t_k+1) with the command held (zero-order hold).

Device integration: the linear part uses the exact ZOH matrices (Φ, Γ) computed
once per scenario.  Coulomb friction is a constant torque while the sign of the
velocity does not change, so the same exact solution holds piecewise; when the
velocity changes sign within an interval the crossing instant is located (Illinois
regula falsi on the exact solution, using a compiled matrix exponential for the
partial interval), the link stops there, and it sticks for the rest of the interval
if the static torque is within the Coulomb limit, or slips the other way.  A double
velocity reversal inside one period (a mode faster than ~1/(2T)) is not resolved.

Every flat array the loop reads has its slot layout named here or beside its own
kernel (:class:`DeviceParam`, :class:`SensingParam`, :class:`LoopConfig`,
:class:`Signal`; the couplings' layouts in :mod:`fuzzycoupling.coupling.kernels`, the
VE's in :mod:`fuzzycoupling.models.environment`); :mod:`fuzzycoupling.sim.simulate`
packs them.

Speed: numba reference-counts every array a compiled function hands to another, an
atomic add and subtract per array and call, which in this loop cost more than the
physics.  So the per-scenario rows are :func:`~fuzzycoupling.models.kernels.borrowed`
views (no count), the scalar stages (:func:`_sense`, :func:`_estimate`) are inlined
helpers, and the per-tick work that touches arrays (the coupling kernels, the delay
rings, the stores) is written in the step loop of :func:`_run_scenario`.
"""

from __future__ import annotations

import enum
from typing import Any

import numba as nb
import numpy as np

from fuzzycoupling.coupling.kernels import (
    Layout,
    PassivityState,
    PIDState,
    SpringDamperState,
    fuzzy_step,
    passivity_step,
    pid_step,
    spring_damper_step,
)
from fuzzycoupling.coupling.safety import SafetyState, safety_check, safety_hold, safety_output
from fuzzycoupling.models.environment import (
    EnvironmentKind,
    EnvironmentParam,
    environment_advance,
    environment_reference,
)
from fuzzycoupling.models.kernels import (
    borrowed,
    force_profile,
    gaussian,
    quantize,
    ring_push,
    rng_reseed,
)

__all__ = [
    "N_SIGNALS",
    "SIGNALS",
    "DeviceParam",
    "KernelCode",
    "LoopConfig",
    "SensingParam",
    "Signal",
    "device_interval",
    "expm_zoh",
    "run_batch",
]

_STEP = EnvironmentKind.STEP
_DELAYED_WALL = EnvironmentKind.DELAYED_WALL


class KernelCode(enum.IntEnum):
    """Which coupling kernel a scenario's row runs (``LoopConfig.COUPLING``)."""

    NONE = 0
    PID = 1
    FUZZY = 2
    SPRING_DAMPER = 3


class DeviceParam(Layout):
    """The device row: the plant (operator included), friction, torque limit, and the
    exact ZOH matrices of ``M ẍ + b ẋ + k x = u`` over the period."""

    INERTIA = 0  #: M (kg·m²)
    DAMPING = 1  #: b (N·m·s/rad)
    STIFFNESS = 2  #: k (N·m/rad)
    COULOMB_FRICTION = 3  #: Coulomb friction torque (N·m)
    TORQUE_LIMIT = 4  #: motor saturation (N·m)
    PHI00 = 5  #: Φ(T)[0, 0]
    PHI01 = 6  #: Φ(T)[0, 1]
    PHI10 = 7  #: Φ(T)[1, 0]
    PHI11 = 8  #: Φ(T)[1, 1]
    GAMMA0 = 9  #: Γ(T)[0]
    GAMMA1 = 10  #: Γ(T)[1]


class SensingParam(Layout):
    """The sensors and the operator at the finger."""

    ENCODER_RESOLUTION = 0  #: rad per count (0: ideal)
    FORCE_RESOLUTION = 1  #: N (0: ideal)
    FORCE_NOISE = 2  #: standard deviation (N)
    VELOCITY_POLE = 3  #: pole of the velocity filter (0: backward difference)
    OPERATOR_MASS = 4  #: kg
    OPERATOR_DAMPING = 5  #: N·s/m
    OPERATOR_STIFFNESS = 6  #: N/m
    RADIUS = 7  #: sensor radius (m)
    FORCE_SHAPE = 8  #: :class:`~fuzzycoupling.models.operator.ForceShape` code
    FORCE_AMPLITUDE = 9  #: N (N/s for a ramp)
    FORCE_START = 10  #: s
    FORCE_DURATION = 11  #: s
    FORCE_FREQUENCY = 12  #: Hz


class LoopConfig(enum.IntEnum):
    """Slots of a scenario's integer (int64) row."""

    ENVIRONMENT = 0  #: :class:`~fuzzycoupling.models.environment.EnvironmentKind`
    COUPLING = 1  #: :class:`KernelCode`
    FEEDBACK_DELAY = 2  #: samples
    COMPUTATION_DELAY = 3  #: samples
    ENVIRONMENT_DELAY = 4  #: samples (DelayedWall)
    ENGINE = 5  #: index of the rule-table pair (fuzzy)
    SEED = 6  #: force-sensor noise seed
    IMPEDANCE = 7  #: 1: impedance causality, 0: admittance
    SAFETY = 8  #: 1: through the safety layer
    PASSIVITY = 9  #: 1: through the passivity observer/controller


class Signal(enum.IntEnum):
    """Recordable signals; ``Signal.X_R`` is :class:`~fuzzycoupling.sim.Trace`'s
    ``x_r``."""

    T = 0
    X_R = 1
    V_R = 2
    X_I = 3
    V_I = 4
    X_I_MEASURED = 5
    V_I_ESTIMATED = 6
    F_H = 7
    F_H_TRUE = 8
    F_R = 9
    F_I = 10
    TORQUE = 11
    PROPORTIONAL = 12
    INTEGRAL = 13
    DERIVATIVE = 14
    SET_POINT_WEIGHT = 15
    ENERGY_OPERATOR = 16
    ENERGY_ACTUATOR = 17
    ENERGY_ENVIRONMENT = 18


#: recorded signal names, in :class:`Signal` order
SIGNALS = tuple(sig.name.lower() for sig in Signal)
N_SIGNALS = len(SIGNALS)
_SAFETY_OUT = SafetyState.COUPLING_OUT


@nb.njit(cache=True, nogil=True, error_model="numpy")
def expm_zoh(M: float, b: float, k: float,
             tau: float) -> tuple[float, float, float, float, float, float]:
    """Φ(τ), Γ(τ) of ``M ẍ + b ẋ + k x = u`` as (Φ00, Φ01, Φ10, Φ11, Γ0, Γ1):
    exponential of the block matrix ``A = [[0, τ, 0], [-kτ/M, -bτ/M, τ/M], [0, 0, 0]]``
    by scaling and squaring of a degree-20 Taylor polynomial (error below 1e-16
    relative for the scaled norm <= 0.5).

    Written out on the six entries that are not structurally 0 or 1; each sum keeps
    the 3x3 product's order and its leading ``0.0 +``, so the result is the dense
    product's bit for bit (the skipped terms are exact zeros).
    """
    a01 = tau
    a10 = -k / M * tau
    a11 = -b / M * tau
    a12 = tau / M
    nrm = max(max(0.0, 0.0 + 0.0 + abs(a01) + 0.0),
              0.0 + abs(a10) + abs(a11) + abs(a12))
    sq = 0
    while nrm > 0.5:
        nrm *= 0.5
        sq += 1
    scale = 0.5**sq
    a01 *= scale
    a10 *= scale
    a11 *= scale
    a12 *= scale
    # Taylor terms A^n / n!; the first is A itself
    t00, t01, t02 = 0.0, 0.0 + a01, 0.0
    t10, t11, t12 = 0.0 + a10, 0.0 + a11, 0.0 + a12
    e00, e01, e02 = 1.0 + t00, 0.0 + t01, 0.0 + t02
    e10, e11, e12 = 0.0 + t10, 1.0 + t11, 0.0 + t12
    for n in range(2, 21):
        t00, t01, t02, t10, t11, t12 = (
            (0.0 + t01 * a10) / n, (0.0 + t00 * a01 + t01 * a11) / n, (0.0 + t01 * a12) / n,
            (0.0 + t11 * a10) / n, (0.0 + t10 * a01 + t11 * a11) / n, (0.0 + t11 * a12) / n)
        e00 += t00
        e01 += t01
        e02 += t02
        e10 += t10
        e11 += t11
        e12 += t12
    for _ in range(sq):
        e00, e01, e02, e10, e11, e12 = (
            0.0 + e00 * e00 + e01 * e10, 0.0 + e00 * e01 + e01 * e11,
            0.0 + e00 * e02 + e01 * e12 + e02,
            0.0 + e10 * e00 + e11 * e10, 0.0 + e10 * e01 + e11 * e11,
            0.0 + e10 * e02 + e11 * e12 + e12)
    return e00, e01, e10, e11, e02, e12


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _partial(D: np.ndarray, x: float, v: float, u: float, tau: float) -> tuple[float, float]:
    p00, p01, p10, p11, g0, g1 = expm_zoh(D[DeviceParam.INERTIA], D[DeviceParam.DAMPING],
                                          D[DeviceParam.STIFFNESS], tau)
    return (p00 * x + p01 * v + g0 * u, p10 * x + p11 * v + g1 * u)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _reversal(D: np.ndarray, x: float, v: float, ue: float, h: float, ve: float,
              T: float) -> tuple[float, float]:
    """The instant ``tc`` in (0, h) where the velocity from ``(x, v)`` under torque
    ``ue`` crosses 0 (Illinois regula falsi), and the position there."""
    lo, hi = 0.0, h
    glo, ghi = v, ve
    side = 0
    tc = 0.5 * h
    xc = x
    for _it in range(100):
        tc = (lo * ghi - hi * glo) / (ghi - glo)
        xc, g = _partial(D, x, v, ue, tc)
        if g == 0.0 or hi - lo <= 1e-15 * T:
            break
        if g * glo > 0.0:
            lo, glo = tc, g
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi, ghi = tc, g
            if side == 1:
                glo *= 0.5
            side = 1
    return tc, xc


@nb.njit(cache=True, nogil=True, error_model="numpy")
def device_interval(D: np.ndarray, x: float, v: float, u: float,
                    T: float) -> tuple[float, float, float]:
    """Integrate the device (row ``D``, :class:`DeviceParam`) over one period with held
    input torque ``u`` (N·m, motor plus operator profile); returns ``(x, v, a)`` at
    the end (``a``: acceleration from the left)."""
    M = D[DeviceParam.INERTIA]
    b = D[DeviceParam.DAMPING]
    k = D[DeviceParam.STIFFNESS]
    fc = D[DeviceParam.COULOMB_FRICTION]
    p00, p01 = D[DeviceParam.PHI00], D[DeviceParam.PHI01]
    p10, p11 = D[DeviceParam.PHI10], D[DeviceParam.PHI11]
    g0, g1 = D[DeviceParam.GAMMA0], D[DeviceParam.GAMMA1]
    if fc == 0.0:
        xn = p00 * x + p01 * v + g0 * u
        vn = p10 * x + p11 * v + g1 * u
        return xn, vn, (u - b * vn - k * xn) / M
    t = 0.0
    for _ in range(16):
        h = T - t
        if v == 0.0:
            f_static = u - k * x
            if abs(f_static) <= fc:
                return x, 0.0, 0.0  # sticks until the input changes (next sample)
            sgn = 1.0 if f_static > 0.0 else -1.0
        else:
            sgn = 1.0 if v > 0.0 else -1.0
        ue = u - sgn * fc
        if t == 0.0:
            xe = p00 * x + p01 * v + g0 * ue
            ve = p10 * x + p11 * v + g1 * ue
        else:
            xe, ve = _partial(D, x, v, ue, h)
        if v == 0.0 or ve * sgn >= 0.0:
            return xe, ve, (ue - b * ve - k * xe) / M
        # velocity reversal inside (t, T): the link stops there
        tc, x = _reversal(D, x, v, ue, h, ve, T)
        v = 0.0
        t += tc
        if t >= T:
            return x, 0.0, 0.0
    return x, v, 0.0


# --------------------------------------------------------------------------- step stages
@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _sense(sensing: tuple[float, ...], operator: bool, x: float, v: float, a: float,
           f_prof: float, draw: float) -> tuple[float, float, float]:
    """Encoder angle, force-sensor joint torque (quantized, noisy) and the true one;
    ``sensing``: the resolutions, noise, operator mass, damping, stiffness and radius
    (:class:`SensingParam`); ``draw``: this tick's standard normal draw (0 without
    noise)."""
    q_enc, q_force, noise, m_op, b_op, k_op, r = sensing
    x_meas = quantize(x, q_enc)
    f_tip = 0.0
    if operator:
        f_tip = f_prof - b_op * r * v - k_op * r * x - m_op * r * a
    f_noisy = f_tip + noise * draw if noise > 0.0 else f_tip
    return x_meas, r * quantize(f_noisy, q_force), r * f_tip


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _record(o: np.ndarray, sel: np.ndarray, k: int, values: tuple[float, ...]) -> None:
    """Store the selected signals of tick ``k`` (``values`` in :class:`Signal` order).

    Written out: a tuple indexed at run time costs a switch per signal, and a helper
    per store would pass ``o`` (reference-counted) 19 times a tick."""
    if sel[Signal.T] >= 0:
        o[sel[Signal.T], k] = values[0]
    if sel[Signal.X_R] >= 0:
        o[sel[Signal.X_R], k] = values[1]
    if sel[Signal.V_R] >= 0:
        o[sel[Signal.V_R], k] = values[2]
    if sel[Signal.X_I] >= 0:
        o[sel[Signal.X_I], k] = values[3]
    if sel[Signal.V_I] >= 0:
        o[sel[Signal.V_I], k] = values[4]
    if sel[Signal.X_I_MEASURED] >= 0:
        o[sel[Signal.X_I_MEASURED], k] = values[5]
    if sel[Signal.V_I_ESTIMATED] >= 0:
        o[sel[Signal.V_I_ESTIMATED], k] = values[6]
    if sel[Signal.F_H] >= 0:
        o[sel[Signal.F_H], k] = values[7]
    if sel[Signal.F_H_TRUE] >= 0:
        o[sel[Signal.F_H_TRUE], k] = values[8]
    if sel[Signal.F_R] >= 0:
        o[sel[Signal.F_R], k] = values[9]
    if sel[Signal.F_I] >= 0:
        o[sel[Signal.F_I], k] = values[10]
    if sel[Signal.TORQUE] >= 0:
        o[sel[Signal.TORQUE], k] = values[11]
    if sel[Signal.PROPORTIONAL] >= 0:
        o[sel[Signal.PROPORTIONAL], k] = values[12]
    if sel[Signal.INTEGRAL] >= 0:
        o[sel[Signal.INTEGRAL], k] = values[13]
    if sel[Signal.DERIVATIVE] >= 0:
        o[sel[Signal.DERIVATIVE], k] = values[14]
    if sel[Signal.SET_POINT_WEIGHT] >= 0:
        o[sel[Signal.SET_POINT_WEIGHT], k] = values[15]
    if sel[Signal.ENERGY_OPERATOR] >= 0:
        o[sel[Signal.ENERGY_OPERATOR], k] = values[16]
    if sel[Signal.ENERGY_ACTUATOR] >= 0:
        o[sel[Signal.ENERGY_ACTUATOR], k] = values[17]
    if sel[Signal.ENERGY_ENVIRONMENT] >= 0:
        o[sel[Signal.ENERGY_ENVIRONMENT], k] = values[18]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _run_scenario(n_steps: int, T: float, D: np.ndarray, S: np.ndarray, V: np.ndarray,
                  cfg: np.ndarray, control: tuple[Any, ...], engine: tuple[Any, ...],
                  rings: tuple[Any, ...], rng: np.ndarray, o: np.ndarray,
                  sel: np.ndarray, all_paths: bool | None,
                  safety_layer: bool | None) -> None:
    """One scenario, tick by tick (see the module docstring for the order).

    The coupling's dispatch and the stores are written in the loop rather than in
    inlined helpers: numba's inliner passes each array through a reference count per
    tick, which costs more than the physics; the scalar stages are helpers."""
    params, state, pcparams, pcstate, sparams, sstate = control
    pos_f, pos_i, neg_f, neg_i, X, Y, fwork, iwork = engine
    ring_x, ring_c, ring_w, pos = rings
    pos_x, pos_c, pos_w = pos[0:1], pos[1:2], pos[2:3]
    pos[:] = 0
    rng_reseed(rng, cfg[LoopConfig.SEED])
    kind = cfg[LoopConfig.ENVIRONMENT]
    coupling = cfg[LoopConfig.COUPLING]
    safety = cfg[LoopConfig.SAFETY] != 0
    passivity = cfg[LoopConfig.PASSIVITY] != 0
    impedance = cfg[LoopConfig.IMPEDANCE] != 0
    operator = not (S[SensingParam.OPERATOR_MASS] == 0.0 and S[SensingParam.OPERATOR_DAMPING]
                    == 0.0 and S[SensingParam.OPERATOR_STIFFNESS] == 0.0
                    and S[SensingParam.FORCE_SHAPE] == 0.0)
    sensing = (S[SensingParam.ENCODER_RESOLUTION], S[SensingParam.FORCE_RESOLUTION],
               S[SensingParam.FORCE_NOISE], S[SensingParam.OPERATOR_MASS],
               S[SensingParam.OPERATOR_DAMPING], S[SensingParam.OPERATOR_STIFFNESS],
               S[SensingParam.RADIUS])
    noisy = S[SensingParam.FORCE_NOISE] > 0.0
    vpole = S[SensingParam.VELOCITY_POLE]
    r = S[SensingParam.RADIUS]
    shape = int(S[SensingParam.FORCE_SHAPE])
    profile = (S[SensingParam.FORCE_AMPLITUDE], S[SensingParam.FORCE_START],
               S[SensingParam.FORCE_DURATION], S[SensingParam.FORCE_FREQUENCY])
    limit = D[DeviceParam.TORQUE_LIMIT]
    x = v = a = x_meas_prev = v_est = f_prof = 0.0
    xr = xr_prev = 0.0
    vr = V[EnvironmentParam.INITIAL_VELOCITY] if kind != _STEP else 0.0
    e_op = e_act = e_env = p_prev = f_r_prev = 0.0
    for k in range(n_steps + 1):
        t = k * T
        # --- sensing at t_k (from the left), the feedback delay, the VE's output
        draw = gaussian(rng) if noisy else 0.0
        x_meas, f_h, f_h_true = _sense(sensing, operator, x, v, a, f_prof, draw)
        v_est, e_op, p_prev = _estimate(k, T, vpole, x_meas, x_meas_prev, v_est, e_op,
                                        p_prev, f_h_true * v)
        x_meas_prev = x_meas
        x_fb = ring_push(ring_x, pos_x, x_meas)
        if kind == _STEP:
            xr = environment_reference(V, kind, k, xr)
            if k > 0:
                vr = (xr - xr_prev) / T
                e_env += f_r_prev * (xr - xr_prev)
        # --- the coupling, through the safety layer where the scenario has one
        comp_p = comp_i = comp_d = 0.0
        delta = 1.0
        # (safety_layer None: no scenario of the batch has one, and none is compiled)
        if safety_layer is not None and safety and not safety_check(sparams, sstate, k, x_fb,
                                                                    f_h, True, T, -1):
            u = safety_hold(sparams, sstate)
            f_i = sstate[_SAFETY_OUT]
        else:
            f_i = 0.0
            c_fault = False
            if coupling == KernelCode.PID or coupling == KernelCode.FUZZY:
                if coupling == KernelCode.PID:
                    f_i = pid_step(params, state, xr, x_fb)
                else:
                    f_i = fuzzy_step(params, state, xr, x_fb, pos_f, pos_i, neg_f, neg_i, X,
                                     Y, fwork, iwork, all_paths)
                    delta = state[PIDState.DELTA]
                comp_p, comp_i, comp_d = state[PIDState.P], state[PIDState.I], state[PIDState.D]
                c_fault = state[PIDState.FAULT] != 0.0
            elif coupling == KernelCode.SPRING_DAMPER:
                f_i = spring_damper_step(params, state, xr, x_fb)
                comp_p, comp_d = state[SpringDamperState.P], state[SpringDamperState.D]
                c_fault = state[SpringDamperState.FAULT] != 0.0
            if passivity:
                f_i = passivity_step(pcparams, pcstate, f_i, xr, x_fb)
                c_fault = c_fault or pcstate[PassivityState.FAULT] != 0.0
            u = (safety_output(sparams, sstate, k, t, f_i, c_fault)
                 if safety_layer is not None and safety else f_i)
        # --- the computation delay and the motor's saturation
        tau = ring_push(ring_c, pos_c, u)
        if tau > limit:
            tau = limit
        elif tau < -limit:
            tau = -limit
        f_r = -f_i if impedance else f_h
        f_r_prev = f_r
        _record(o, sel, k, (t, xr, vr, x, v, x_meas, v_est, f_h, f_h_true, f_r, f_i, tau,
                            comp_p, comp_i, comp_d, delta, e_op, e_act, e_env))
        if k == n_steps:
            break
        # --- the VE advances with f_r[k]; the device over [t_k, t_k+1)
        xr_prev = xr
        if kind != _STEP:
            x_spring = ring_push(ring_w, pos_w, xr) if kind == _DELAYED_WALL else xr
            xr, vr = environment_advance(V, kind, xr, vr, x_spring, f_r, T)
            e_env += f_r * (xr - xr_prev)
        f_prof = force_profile(shape, *profile, t)
        x_old = x
        x, v, a = device_interval(D, x, v, tau + r * f_prof, T)
        e_act += tau * (x - x_old)


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _estimate(k: int, T: float, vpole: float, x_meas: float, x_meas_prev: float,
              v_est: float, e_op: float, p_prev: float,
              p_now: float) -> tuple[float, float, float]:
    """The velocity estimate (filtered backward difference) and the operator's energy
    (trapezoid of the power ``p_now``): ``(v_est, e_op, p_now)``."""
    v_raw = (x_meas - x_meas_prev) / T if k > 0 else 0.0
    v_est = vpole * v_est + (1.0 - vpole) * v_raw
    if k > 0:
        e_op += 0.5 * T * (p_prev + p_now)
    return v_est, e_op, p_now


@nb.njit(cache=True, nogil=True, error_model="numpy")
def run_batch(n_steps: int, rows: tuple[Any, ...], control: tuple[Any, ...],
              engines: tuple[Any, ...], scratch: tuple[Any, ...], out: np.ndarray,
              sel: np.ndarray, all_paths: bool | None = True,
              safety_layer: bool | None = True) -> None:
    """Simulate scenario j = 0..N-1 for ``n_steps`` periods into ``out[j]``
    (n_recorded, n_steps + 1).

    Parameters
    ----------
    rows
        ``(T, DEV, SEN, ENV, CFG)``: periods (N,) and the rows (N, size) of
        :class:`DeviceParam`, :class:`SensingParam`,
        :class:`~fuzzycoupling.models.environment.EnvironmentParam` and (int64)
        :class:`LoopConfig`.
    control
        ``(CP, CS, PCP, PCS, SFP, SFS)``: coupling, passivity and safety parameters and
        states (N, size) in their kernels' layouts; the states are modified.
    engines
        ``(pos_fspec, pos_ispec, neg_fspec, neg_ispec, X, Y, fwork, iwork)``: the
        rule-table pairs stacked (row ``CFG[j, ENGINE]``) and the fuzzy scratch.
    scratch
        ``(ring, pos, rng)``: delay rings (N, 3, width) zeroed, int64 (3,), uint64 (1,).
    sel
        ``sel[Signal.X]`` is the row of ``out`` that records signal X, or -1 to skip
        it (sweeps record a few signals; every store costs).
    all_paths
        ``None`` when every engine row runs on the grid and Ruspini paths alone
        (:func:`~fuzzycoupling.fuzzy.kernel.ruspini_grid`): only those paths are
        compiled.  ``True`` compiles them all.
    safety_layer
        ``None`` when no scenario of the batch runs through a safety layer: the layer
        is not compiled.  ``True`` compiles it.
    """
    T, DEV, SEN, ENV, CFG = rows
    CP, CS, PCP, PCS, SFP, SFS = control
    pos_f, pos_i, neg_f, neg_i, X, Y, fwork, iwork = engines
    ring, pos, rng = scratch
    X, Y, fwork, iwork = borrowed(X), borrowed(Y), borrowed(fwork), borrowed(iwork)
    pos = borrowed(pos)
    rng = borrowed(rng)
    sel = borrowed(sel)
    for j in range(T.shape[0]):
        cfg = borrowed(CFG[j])
        e = cfg[LoopConfig.ENGINE]
        engine = (borrowed(pos_f[e]), borrowed(pos_i[e]), borrowed(neg_f[e]),
                  borrowed(neg_i[e]), X, Y, fwork, iwork)
        ctl = (borrowed(CP[j]), borrowed(CS[j]), borrowed(PCP[j]), borrowed(PCS[j]),
               borrowed(SFP[j]), borrowed(SFS[j]))
        rings = (borrowed(ring[j, 0, :cfg[LoopConfig.FEEDBACK_DELAY]]),
                 borrowed(ring[j, 1, :cfg[LoopConfig.COMPUTATION_DELAY]]),
                 borrowed(ring[j, 2, :cfg[LoopConfig.ENVIRONMENT_DELAY]]), pos)
        _run_scenario(n_steps, T[j], borrowed(DEV[j]), borrowed(SEN[j]), borrowed(ENV[j]),
                      cfg, ctl, engine, rings, rng, borrowed(out[j]), sel, all_paths,
                      safety_layer)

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
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from fuzzycoupling.coupling.kernels import (
    PC_FAULT,
    S_D,
    S_DELTA,
    S_FAULT,
    S_I,
    S_P,
    SD_D,
    SD_FAULT,
    SD_P,
    fuzzy_step,
    passivity_step,
    pid_step,
    spring_damper_step,
)
from fuzzycoupling.coupling.safety import SafetyState, safety_check, safety_hold, safety_output
from fuzzycoupling.models.kernels import gaussian, quantize, ring_push, rng_seed

SAFETY_OUT = int(SafetyState.COUPLING_OUT)

# coupling codes
C_NONE, C_PID, C_FUZZY, C_SPRING_DAMPER = 0, 1, 2, 3
# environment codes
E_STEP, E_WALL, E_FREE_MASS, E_DELAYED_WALL = 0, 1, 2, 3

# device parameter slots
D_M, D_B, D_K, D_FC, D_LIMIT = 0, 1, 2, 3, 4
D_PHI00, D_PHI01, D_PHI10, D_PHI11, D_G0, D_G1 = 5, 6, 7, 8, 9, 10
D_SIZE = 11

# sensor / operator slots
Q_ENC, Q_FORCE, Q_NOISE, Q_VPOLE = 0, 1, 2, 3
O_MASS, O_DAMPING, O_STIFFNESS, O_RADIUS, O_SHAPE, O_AMP, O_START, O_DUR, O_FREQ = range(9)
SO_SIZE = 13  # sensors 0..3, operator 4..12
SO_OP = 4

# environment slots
V_AMP, V_STEP_K, V_POS, V_STIFF, V_DAMP, V_MASS, V_V0 = range(7)
V_SIZE = 7

# integer config slots
(I_ENV, I_COUPLING, I_FB, I_COMP, I_ENVDELAY, I_ENGINE, I_SEED, I_IMPEDANCE, I_SAFETY,
 I_PASSIVITY) = range(10)
I_SIZE = 10

# recorded signals (rows of the output array)
SIGNALS = (
    "t", "x_r", "v_r", "x_i", "v_i", "x_i_measured", "v_i_estimated", "f_h", "f_h_true",
    "f_r", "f_i", "torque", "proportional", "integral", "derivative", "set_point_weight",
    "energy_operator", "energy_actuator", "energy_environment",
)
(R_T, R_XR, R_VR, R_XI, R_VI, R_XM, R_VE, R_FH, R_FHT, R_FR, R_FI, R_TAU, R_P, R_I, R_D,
 R_DELTA, R_EOP, R_EACT, R_EENV) = range(len(SIGNALS))
N_SIGNALS = len(SIGNALS)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def expm_zoh(M: float, b: float, k: float, tau: float, out: np.ndarray) -> None:
    """Φ(τ), Γ(τ) of ``M ẍ + b ẋ + k x = u`` into ``out`` (6,) as
    (Φ00, Φ01, Φ10, Φ11, Γ0, Γ1): exponential of the 3x3 block matrix by scaling and
    squaring of a degree-20 Taylor polynomial (error below 1e-16 relative for the
    scaled norm <= 0.5)."""
    A = np.zeros((3, 3))
    A[0, 1] = tau
    A[1, 0] = -k / M * tau
    A[1, 1] = -b / M * tau
    A[1, 2] = tau / M
    nrm = 0.0
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += abs(A[i, j])
        nrm = max(nrm, s)
    sq = 0
    while nrm > 0.5:
        nrm *= 0.5
        sq += 1
    scale = 0.5**sq
    for i in range(3):
        for j in range(3):
            A[i, j] *= scale
    E = np.eye(3)
    term = np.eye(3)
    tmp = np.zeros((3, 3))
    for n in range(1, 21):
        for i in range(3):
            for j in range(3):
                s = 0.0
                for m in range(3):
                    s += term[i, m] * A[m, j]
                tmp[i, j] = s / n
        for i in range(3):
            for j in range(3):
                term[i, j] = tmp[i, j]
                E[i, j] += tmp[i, j]
    for _ in range(sq):
        for i in range(3):
            for j in range(3):
                s = 0.0
                for m in range(3):
                    s += E[i, m] * E[m, j]
                tmp[i, j] = s
        for i in range(3):
            for j in range(3):
                E[i, j] = tmp[i, j]
    out[0] = E[0, 0]
    out[1] = E[0, 1]
    out[2] = E[1, 0]
    out[3] = E[1, 1]
    out[4] = E[0, 2]
    out[5] = E[1, 2]


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _partial(D: np.ndarray, x: float, v: float, u: float, tau: float,
             buf: np.ndarray) -> tuple[float, float]:
    expm_zoh(D[D_M], D[D_B], D[D_K], tau, buf)
    return (buf[0] * x + buf[1] * v + buf[4] * u, buf[2] * x + buf[3] * v + buf[5] * u)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def device_interval(D: np.ndarray, x: float, v: float, u: float, T: float,
                    buf: np.ndarray) -> tuple[float, float, float]:
    """Integrate the device over one period with held input torque ``u`` (N·m, motor
    plus operator profile); returns ``(x, v, a)`` at the end (``a``: acceleration
    from the left)."""
    M = D[D_M]
    b = D[D_B]
    k = D[D_K]
    fc = D[D_FC]
    if fc == 0.0:
        xn = D[D_PHI00] * x + D[D_PHI01] * v + D[D_G0] * u
        vn = D[D_PHI10] * x + D[D_PHI11] * v + D[D_G1] * u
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
            xe = D[D_PHI00] * x + D[D_PHI01] * v + D[D_G0] * ue
            ve = D[D_PHI10] * x + D[D_PHI11] * v + D[D_G1] * ue
        else:
            xe, ve = _partial(D, x, v, ue, h, buf)
        if v == 0.0 or ve * sgn >= 0.0:
            return xe, ve, (ue - b * ve - k * xe) / M
        # velocity reversal inside (t, T): locate it (Illinois regula falsi)
        lo, hi = 0.0, h
        glo, ghi = v, ve
        side = 0
        tc = 0.5 * h
        for _it in range(100):
            tc = (lo * ghi - hi * glo) / (ghi - glo)
            _, g = _partial(D, x, v, ue, tc, buf)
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
        x, _ = _partial(D, x, v, ue, tc, buf)
        v = 0.0
        t += tc
        if t >= T:
            return x, 0.0, 0.0
    return x, v, 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _profile(SO: np.ndarray, t: float) -> float:
    shape = int(SO[SO_OP + O_SHAPE])
    amp = float(SO[SO_OP + O_AMP])
    start = float(SO[SO_OP + O_START])
    if shape == 0:
        return 0.0
    if shape == 1:
        return amp
    if t < start:
        return 0.0
    if shape == 2:
        return amp
    if shape == 3:
        return amp * (t - start)
    if shape == 4:
        return amp * math.sin(2.0 * math.pi * float(SO[SO_OP + O_FREQ]) * (t - start))
    return amp if t < start + float(SO[SO_OP + O_DUR]) else 0.0


@nb.njit(cache=True, nogil=True, error_model="numpy")
def run_batch(n_steps: int, T: np.ndarray, DEV: np.ndarray, SO: np.ndarray, ENV: np.ndarray,
              CFG: np.ndarray, CP: np.ndarray, CS: np.ndarray, SFP: np.ndarray,
              SFS: np.ndarray, PCP: np.ndarray, PCS: np.ndarray, pos_fspec: np.ndarray,
              pos_ispec: np.ndarray, neg_fspec: np.ndarray, neg_ispec: np.ndarray,
              X: np.ndarray, Y: np.ndarray, fwork: np.ndarray, iwork: np.ndarray,
              ring: np.ndarray, out: np.ndarray, sel: np.ndarray) -> None:
    """Simulate scenario j = 0..N-1 for ``n_steps`` periods into ``out[j]``
    (n_recorded, n_steps + 1).  ``sel[R_*]`` is the row of ``out`` that records signal
    ``R_*``, or -1 to skip it (sweeps record a few signals; every store costs, since
    the compiler must assume it may alias the parameter arrays).  ``CS`` (coupling
    state), ``SFS`` (safety state, used where ``CFG[j, I_SAFETY]`` is 1, with the
    parameters ``SFP[j]``) and ``ring`` (delay buffers, zeroed, 3 rings of width
    ``ring.shape[2]``) are scratch, modified.  Where ``CFG[j, I_PASSIVITY]`` is 1 the
    coupling's force goes through the passivity observer/controller (parameters
    ``PCP[j]``, state ``PCS[j]``, modified)."""
    s_t, s_xr, s_vr, s_xi, s_vi = sel[R_T], sel[R_XR], sel[R_VR], sel[R_XI], sel[R_VI]
    s_xm, s_ve, s_fh, s_fht, s_fr = sel[R_XM], sel[R_VE], sel[R_FH], sel[R_FHT], sel[R_FR]
    s_fi, s_tau, s_p, s_i, s_d = sel[R_FI], sel[R_TAU], sel[R_P], sel[R_I], sel[R_D]
    s_delta, s_eop, s_eact, s_eenv = sel[R_DELTA], sel[R_EOP], sel[R_EACT], sel[R_EENV]
    buf = np.empty(6)
    pos_x = np.zeros(1, dtype=np.int64)
    pos_c = np.zeros(1, dtype=np.int64)
    pos_w = np.zeros(1, dtype=np.int64)
    for j in range(DEV.shape[0]):
        D = DEV[j]
        S = SO[j]
        V = ENV[j]
        cfg = CFG[j]
        params = CP[j]
        state = CS[j]
        sparams = SFP[j]
        sstate = SFS[j]
        safety = cfg[I_SAFETY] != 0
        pcparams = PCP[j]
        pcstate = PCS[j]
        passivity = cfg[I_PASSIVITY] != 0
        o = out[j]
        Tj = T[j]
        env = cfg[I_ENV]
        coupling = cfg[I_COUPLING]
        eng = cfg[I_ENGINE]
        impedance = cfg[I_IMPEDANCE] != 0
        ring_x = ring[j, 0, :cfg[I_FB]]
        ring_c = ring[j, 1, :cfg[I_COMP]]
        ring_w = ring[j, 2, :cfg[I_ENVDELAY]]
        pos_x[0] = 0
        pos_c[0] = 0
        pos_w[0] = 0
        rng = rng_seed(cfg[I_SEED])
        q_enc = S[Q_ENC]
        q_f = S[Q_FORCE]
        noise = S[Q_NOISE]
        vpole = S[Q_VPOLE]
        m_op = S[SO_OP + O_MASS]
        b_op = S[SO_OP + O_DAMPING]
        k_op = S[SO_OP + O_STIFFNESS]
        r = S[SO_OP + O_RADIUS]
        limit = D[D_LIMIT]
        x = 0.0
        v = 0.0
        a = 0.0
        x_meas_prev = 0.0
        v_est = 0.0
        f_prof_held = 0.0
        # VE state
        xr = 0.0
        vr = V[V_V0] if env != E_STEP else 0.0
        xr_prev = 0.0
        step_k = int(V[V_STEP_K])
        e_op = 0.0
        e_act = 0.0
        e_env = 0.0
        p_prev = 0.0
        f_r_prev = 0.0
        for k in range(n_steps + 1):
            t = k * Tj
            # --- sensing at t_k (from the left)
            x_meas = quantize(x, q_enc)
            v_raw = (x_meas - x_meas_prev) / Tj if k > 0 else 0.0
            v_est = vpole * v_est + (1.0 - vpole) * v_raw
            x_meas_prev = x_meas
            f_tip = f_prof_held - b_op * r * v - k_op * r * x - m_op * r * a
            if m_op == 0.0 and b_op == 0.0 and k_op == 0.0 and S[SO_OP + O_SHAPE] == 0.0:
                f_tip = 0.0
            f_noisy = f_tip + noise * gaussian(rng) if noise > 0.0 else f_tip
            f_h = r * quantize(f_noisy, q_f)
            f_h_true = r * f_tip
            p_now = f_h_true * v
            if k > 0:
                e_op += 0.5 * Tj * (p_prev + p_now)
            p_prev = p_now
            x_fb = ring_push(ring_x, pos_x, x_meas)
            # --- VE output
            if env == E_STEP:
                xr = V[V_AMP] if k >= step_k else 0.0
                if k > 0:
                    vr = (xr - xr_prev) / Tj
                    e_env += f_r_prev * (xr - xr_prev)
            # --- coupling, through the safety layer where the scenario has one
            comp_p = 0.0
            comp_i = 0.0
            comp_d = 0.0
            delta = 1.0
            if safety and not safety_check(sparams, sstate, k, x_fb, f_h, True, Tj, -1):
                u = safety_hold(sparams, sstate)
                f_i = sstate[SAFETY_OUT]
            else:
                f_i = 0.0
                c_fault = False
                if coupling == C_PID:
                    f_i = pid_step(params, state, xr, x_fb)
                    comp_p = state[S_P]
                    comp_i = state[S_I]
                    comp_d = state[S_D]
                    c_fault = state[S_FAULT] != 0.0
                elif coupling == C_FUZZY:
                    f_i = fuzzy_step(params, state, xr, x_fb, pos_fspec[eng], pos_ispec[eng],
                                     neg_fspec[eng], neg_ispec[eng], X, Y, fwork, iwork)
                    comp_p = state[S_P]
                    comp_i = state[S_I]
                    comp_d = state[S_D]
                    delta = state[S_DELTA]
                    c_fault = state[S_FAULT] != 0.0
                elif coupling == C_SPRING_DAMPER:
                    f_i = spring_damper_step(params, state, xr, x_fb)
                    comp_p = state[SD_P]
                    comp_d = state[SD_D]
                    c_fault = state[SD_FAULT] != 0.0
                if passivity:
                    f_i = passivity_step(pcparams, pcstate, f_i, xr, x_fb)
                    c_fault = c_fault or pcstate[PC_FAULT] != 0.0
                u = safety_output(sparams, sstate, k, t, f_i, c_fault) if safety else f_i
            f_cmd = ring_push(ring_c, pos_c, u)
            tau = f_cmd
            if tau > limit:
                tau = limit
            elif tau < -limit:
                tau = -limit
            f_r = -f_i if impedance else f_h
            f_r_prev = f_r
            if s_t >= 0:
                o[s_t, k] = t
            if s_xr >= 0:
                o[s_xr, k] = xr
            if s_vr >= 0:
                o[s_vr, k] = vr
            if s_xi >= 0:
                o[s_xi, k] = x
            if s_vi >= 0:
                o[s_vi, k] = v
            if s_xm >= 0:
                o[s_xm, k] = x_meas
            if s_ve >= 0:
                o[s_ve, k] = v_est
            if s_fh >= 0:
                o[s_fh, k] = f_h
            if s_fht >= 0:
                o[s_fht, k] = f_h_true
            if s_fr >= 0:
                o[s_fr, k] = f_r
            if s_fi >= 0:
                o[s_fi, k] = f_i
            if s_tau >= 0:
                o[s_tau, k] = tau
            if s_p >= 0:
                o[s_p, k] = comp_p
            if s_i >= 0:
                o[s_i, k] = comp_i
            if s_d >= 0:
                o[s_d, k] = comp_d
            if s_delta >= 0:
                o[s_delta, k] = delta
            if s_eop >= 0:
                o[s_eop, k] = e_op
            if s_eact >= 0:
                o[s_eact, k] = e_act
            if s_eenv >= 0:
                o[s_eenv, k] = e_env
            if k == n_steps:
                break
            # --- VE update with f_r[k]
            xr_prev = xr
            if env != E_STEP:
                x_spring = ring_push(ring_w, pos_w, xr) if env == E_DELAYED_WALL else xr
                f_wall = 0.0
                if env != E_FREE_MASS and x_spring > V[V_POS]:
                    f_wall = V[V_STIFF] * (x_spring - V[V_POS])
                if env != E_FREE_MASS and xr > V[V_POS]:
                    f_wall += V[V_DAMP] * vr
                if env == E_FREE_MASS:
                    f_wall = V[V_DAMP] * vr
                vr = vr + Tj * (f_r - f_wall) / V[V_MASS]
                xr = xr + Tj * vr
                e_env += f_r * (xr - xr_prev)
            # --- device over [t_k, t_k+1)
            f_prof_held = _profile(S, t)
            x_old = x
            x, v, a = device_interval(D, x, v, tau + r * f_prof_held, Tj, buf)
            e_act += tau * (x - x_old)

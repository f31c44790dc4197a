"""C99 source of a scenario's coupling and safety layer, from the objects
:func:`fuzzycoupling.sim.build_coupling` and :func:`fuzzycoupling.sim.build_safety`
return: their parameter arrays (slot layouts of
:mod:`fuzzycoupling.coupling.kernels` and :mod:`fuzzycoupling.coupling.safety`) are
printed as named constants, and the step functions are the kernels' statements in
the kernels' order (``pid_step``, ``fuzzy_step``, ``spring_damper_step``,
``safety_check``/``safety_output``/``safety_hold``), so the C step returns the same
doubles as the Python one.
"""

from __future__ import annotations

import math

from fuzzycoupling.coupling import (
    Coupling,
    SafetyLimits,
)
from fuzzycoupling.coupling import kernels as ck
from fuzzycoupling.coupling.base import KernelCoupling
from fuzzycoupling.coupling.safety import SafetyParam
from fuzzycoupling.export.ctext import c_double
from fuzzycoupling.export.fis_c import ExportError
from fuzzycoupling.validate import invalid

__all__ = ["coupling_kind", "coupling_params_c", "coupling_step_c", "header_defines_c",
           "safety_c", "state_fields_c"]


def coupling_kind(coupling: Coupling) -> str:
    """``"pid"``, ``"fuzzy"``, ``"spring_damper"`` (also for Adams-Hannaford on
    positions) or ``"none"``."""
    kind = getattr(coupling, "kernel_name", None)
    if kind in ("fuzzy", "pid", "spring_damper", "none"):
        return str(kind)
    raise invalid("coupling", coupling, "of a type exported; allowed types: pid, fuzzy, "
                  "spring_damper, adams_hannaford, none (passivity: not yet)", ExportError)


def _limit(x: float) -> str:
    """An output limit: a literal, or ``HUGE_VAL`` for none (an infinite slot)."""
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "(-HUGE_VAL)"
    return c_double(x)


def coupling_params_c(prefix: str, coupling: Coupling) -> str:
    """``#define`` lines of the coupling's parameters, one per kernel slot."""
    P = prefix.upper()
    kind = coupling_kind(coupling)
    lines: list[str] = []
    p = coupling.params if isinstance(coupling, KernelCoupling) else None
    if p is not None and kind in ("pid", "fuzzy"):
        lines += [
            f"#define {P}_K {c_double(p[ck.PIDParam.K])}  /* K*g (N*m/rad), eq. (3)-(4) */",
            f"#define {P}_B {c_double(p[ck.PIDParam.B])}  /* B*g (N*m*s/rad) */",
            f"#define {P}_KI {c_double(p[ck.PIDParam.KI])}  /* Ki*g (N*m/(rad*s)) */",
            f"#define {P}_OUT_MIN {_limit(p[ck.PIDParam.OUT_MIN])}  /* output limits (N*m) */",
            f"#define {P}_OUT_MAX {_limit(p[ck.PIDParam.OUT_MAX])}",
            f"#define {P}_BUMPLESS {int(p[ck.PIDParam.BUMPLESS] != 0.0)}  "
            "/* 0: e(-T) = 0, the zero initial state of eq. (3) */",
        ]
    if p is not None and kind == "fuzzy":
        lines += [
            f"#define {P}_ERROR_SCALE {c_double(p[ck.FuzzyParam.ERROR_SCALE])}  "
            "/* engine input 1 = e / error_scale (rad) */",
            f"#define {P}_RATE_SCALE {c_double(p[ck.FuzzyParam.RATE_SCALE])}  "
            "/* engine input 2 = de / rate_scale (rad/s) */",
            f"#define {P}_WEIGHT_GAIN {c_double(p[ck.FuzzyParam.WEIGHT_GAIN])}  "
            "/* delta = 1 + weight_gain * f, eq. (4) */",
            f"#define {P}_NEG_MIRROR {int(p[ck.FuzzyParam.NEG_MIRROR] != 0.0)}  "
            "/* 1: x_r < 0 uses f(-e, -de) */",
        ]
    if p is not None and kind == "spring_damper":
        lines += [
            f"#define {P}_K {c_double(p[ck.SpringDamperParam.K])}  /* spring K*g (N*m/rad) */",
            f"#define {P}_B {c_double(p[ck.SpringDamperParam.B])}  /* damper B*g (N*m*s/rad) */",
            f"#define {P}_BUMPLESS {int(p[ck.SpringDamperParam.BUMPLESS] != 0.0)}",
        ]
    return "\n".join(lines) + "\n"


def header_defines_c(prefix: str, coupling: Coupling) -> str:
    """What a caller needs beside the API: the period, the coupling type, whether the
    state has the PID terms ``p``, ``i``, ``d``, ``delta``."""
    P = prefix.upper()
    kind = coupling_kind(coupling)
    return (f"#define {P}_T {c_double(coupling.T)}  /* sampling period T the coupling was "
            "tuned for (s): call NAME_step every T */\n".replace("NAME", prefix)
            + f'#define {P}_COUPLING "{kind}"\n'
            + f"#define {P}_HAS_PID_TERMS {int(kind in ('pid', 'fuzzy'))}  "
            "/* state has p, i, d, delta */\n")


def state_fields_c(kind: str) -> str:
    """Members of the state struct for the coupling part."""
    if kind in ("pid", "fuzzy"):
        return """    double e_prev;    /* e((n-1)T) = x_r - x_i of the last tick (rad) */
    double i;         /* integral term I(nT) (N*m) */
    double p, d;      /* proportional and derivative terms of the last tick (N*m) */
    double out;       /* last command after saturation (N*m) */
    double unsat;     /* command before saturation (N*m) */
    double rate;      /* de(nT), backward difference (rad/s) */
    double delta;     /* set-point weight delta(nT) (1 for pid) */
    double f;         /* fuzzy output f(nT) (0 for pid) */
    int started;      /* 0 before the first sample */
    int saturated;    /* 1 if the last command was clipped */
    int fault;        /* latched: a NaN/inf input or result */
"""
    if kind == "spring_damper":
        return """    double dx, dv;    /* deflection (rad) and its rate (rad/s) */
    double p, d;      /* spring and damper terms (N*m) */
    double out;       /* last force (N*m) */
    int started;
    int fault;        /* latched: a NaN/inf input or result */
"""
    return "    int fault;        /* never set: the null coupling commands 0 */\n"


_PID_TAIL = r"""
/* I and D terms of eq. (3), saturation with integrator clamping, commit */
static double @P@_pid_tail(@P@_state *s, double e, double rate, double p)
{
    const double T = @PU@_T;
    double e_prev = s->e_prev, i_prev = s->i;
    double i_new = i_prev + @PU@_KI * (0.5 * T) * (e + e_prev);
    double d = @PU@_B * rate, u = p + i_new + d, lo = @PU@_OUT_MIN, hi = @PU@_OUT_MAX;
    double out = u;
    int sat = 0;
    if (u > hi || u < lo) {
        sat = 1;
        /* anti-windup: the integrator moves at most to where the command meets the
         * limit, never further into it */
        if (u > hi && i_new > i_prev) {
            double lim = hi - p - d;
            i_new = i_prev > lim ? i_prev : lim;   /* max(i_prev, lim) */
            u = p + i_new + d;
        } else if (u < lo && i_new < i_prev) {
            double lim = lo - p - d;
            i_new = i_prev < lim ? i_prev : lim;   /* min(i_prev, lim) */
            u = p + i_new + d;
        }
        out = u > hi ? hi : (u < lo ? lo : u);
    }
    if (!isfinite(out) || !isfinite(i_new)) {
        s->fault = 1;
        s->out = 0.0;
        return 0.0;
    }
    s->e_prev = e;
    s->i = i_new;
    s->p = p;
    s->d = d;
    s->out = out;
    s->unsat = u;
    s->saturated = sat;
    s->rate = rate;
    s->started = 1;
    return out;
}

/* de(nT) = (e(nT) - e((n-1)T)) / T; sets the first-sample history */
static double @P@_rate(@P@_state *s, double e)
{
    if (!s->started) s->e_prev = @PU@_BUMPLESS ? e : 0.0;
    return (e - s->e_prev) / @PU@_T;
}
"""

_PID_STEP = r"""
double @P@_step(@P@_state *s, double x_r, double x_i)
{
    double e, rate;
    if (s->fault || !(isfinite(x_r) && isfinite(x_i))) {
        s->fault = 1;
        s->out = 0.0;
        return 0.0;
    }
    e = x_r - x_i;
    rate = @P@_rate(s, e);
    s->delta = 1.0;
    s->f = 0.0;
    return @P@_pid_tail(s, e, rate, @PU@_K * e);   /* eq. (3) */
}
"""

_FUZZY_STEP = r"""
double @P@_step(@P@_state *s, double x_r, double x_i)
{
    double e, rate, u_e, u_de, f = 0.0, delta, in[2];
    if (s->fault || !(isfinite(x_r) && isfinite(x_i))) {
        s->fault = 1;
        s->out = 0.0;
        return 0.0;
    }
    e = x_r - x_i;
    rate = @P@_rate(s, e);
    u_e = e / @PU@_ERROR_SCALE;
    u_de = rate / @PU@_RATE_SCALE;
    if (x_r > 0.0) {            /* Fig. 3, upper table */
        in[0] = u_e;
        in[1] = u_de;
        @P@_up_infer(in, &f);
    } else if (x_r < 0.0) {     /* Fig. 3, lower table */
        in[0] = @PU@_NEG_MIRROR ? -u_e : u_e;
        in[1] = @PU@_NEG_MIRROR ? -u_de : u_de;
        @NEG_INFER@(in, &f);
    }                           /* x_r == 0: f = 0, delta = 1 (delta multiplies 0) */
    delta = 1.0 + @PU@_WEIGHT_GAIN * f;   /* eq. (4) */
    s->delta = delta;
    s->f = f;
    return @P@_pid_tail(s, e, rate, @PU@_K * (delta * x_r - x_i));
}
"""

_SD_STEP = r"""
double @P@_step(@P@_state *s, double x_r, double x_i)
{
    double dx, dv, p, d, force;
    if (s->fault || !(isfinite(x_r) && isfinite(x_i))) {
        s->fault = 1;
        s->out = 0.0;
        return 0.0;
    }
    dx = x_r - x_i;
    if (!s->started) s->dx = @PU@_BUMPLESS ? dx : 0.0;
    dv = (dx - s->dx) / @PU@_T;
    p = @PU@_K * dx;
    d = @PU@_B * dv;
    force = p + d;
    if (!isfinite(force)) {
        s->fault = 1;
        s->out = 0.0;
        return 0.0;
    }
    s->dx = dx;
    s->dv = dv;
    s->p = p;
    s->d = d;
    s->out = force;
    s->started = 1;
    return force;
}
"""

_NULL_STEP = r"""
double @P@_step(@P@_state *s, double x_r, double x_i)
{
    (void)s;
    (void)x_r;
    (void)x_i;
    return 0.0;
}
"""


def coupling_step_c(prefix: str, kind: str, mirror_only: bool) -> str:
    """The coupling's ``{prefix}_step`` (and the PID helpers it uses)."""
    if kind == "pid":
        text = _PID_TAIL + _PID_STEP
    elif kind == "fuzzy":
        neg = "@P@_up_infer" if mirror_only else "@P@_lo_infer"
        text = _PID_TAIL + _FUZZY_STEP.replace("@NEG_INFER@", neg)
    elif kind == "spring_damper":
        text = _SD_STEP
    else:
        text = _NULL_STEP
    return text.replace("@PU@", prefix.upper()).replace("@P@", prefix)


# --------------------------------------------------------------------------- safety
def safety_params_c(prefix: str, limits: SafetyLimits, source: str) -> str:
    """``#define`` lines of the safety layer's parameters (``SafetyParam`` slots)."""
    P = prefix.upper()
    p = limits.kernel_params()
    vlim = p[SafetyParam.VELOCITY_LIMIT]
    return "\n".join([
        f"/* safety limits: {source} */",
        f"#define {P}_TORQUE_LIMIT {c_double(p[SafetyParam.TORQUE_LIMIT])}  "
        "/* clamp (N*m) */",
        f"#define {P}_RAMP_TIME {c_double(p[SafetyParam.RAMP_TIME])}  "
        "/* start ramp (s), 0: none */",
        f"#define {P}_VELOCITY_LIMIT {_limit(vlim)}  /* rad/s */",
        f"#define {P}_BRAKE_DAMPING {c_double(p[SafetyParam.BRAKE_DAMPING])}  "
        "/* N*m*s/rad while over-speed is latched */",
        f"#define {P}_WATCHDOG_PERIODS {int(p[SafetyParam.WATCHDOG_PERIODS])}  "
        "/* ticks without a fresh sample that latch WATCHDOG */",
    ]) + "\n"


SAFETY_FIELDS = """    /* safety layer (coupling/safety.py, SafetyState) */
    unsigned fault_bits;   /* latched NAME_FAULT_* bits */
    long fault_tick;       /* tick of the first latch since the last reset */
    long fault_count;      /* latch events since init (survives reset) */
    long stale;            /* ticks since the last fresh sample */
    int have_prev;         /* 1 once a fresh finite sample was seen */
    double prev_x;         /* its position (rad) */
    long prev_tick;        /* its tick */
    double velocity;       /* last velocity estimate (rad/s) */
    int ramp_started;      /* 1 once the coupling ran since the last reset */
    double ramp_start;     /* the time it first ran (s) */
    double coupling_out;   /* last raw coupling output f_i (N*m) */
    long clamped;          /* ticks whose command was clamped (survives reset) */
    double peak;           /* largest |command| (N*m; survives reset) */
    long tick;             /* ticks run since init (t = tick * T) */
"""

_SAFETY = r"""
void @P@_latch(@P@_state *s, unsigned bits)
{
    if (s->fault_bits == 0u) {
        s->fault_tick = s->tick;
        s->fault_count += 1;
    }
    s->fault_bits |= bits;
}

static void @P@_latch_at(@P@_state *s, unsigned bits, long tick)
{
    if (s->fault_bits == 0u) {
        s->fault_tick = tick;
        s->fault_count += 1;
    }
    s->fault_bits |= bits;
}

unsigned @P@_safety_fault(const @P@_state *s) { return s->fault_bits; }

void @P@_skip_ticks(@P@_state *s, long n)
{
    if (n <= 0) return;
    s->tick += n;    /* the schedule moved on: ramp time and velocity use tick * T */
    s->stale += n;   /* and the watchdog counts the skipped periods */
}

static double @P@_clamp(@P@_state *s, double tau)
{
    const double lim = @PU@_TORQUE_LIMIT;
    double a;
    if (tau > lim) {
        tau = lim;
        s->clamped += 1;
    } else if (tau < -lim) {
        tau = -lim;
        s->clamped += 1;
    }
    a = fabs(tau);
    if (a > s->peak) s->peak = a;
    return tau;
}

/* stages 1-3: watchdog, non-finite sample, velocity limit; 1 when the coupling may run */
static int @P@_safety_check(@P@_state *s, long tick, double x, int fresh)
{
    if (fresh) s->stale = 0;
    else s->stale += 1;
    if (!fresh && s->stale >= @PU@_WATCHDOG_PERIODS) @P@_latch_at(s, @PU@_FAULT_WATCHDOG, tick);
    if (!isfinite(x)) {
        @P@_latch_at(s, @PU@_FAULT_SAMPLE_NOT_FINITE, tick);
    } else if (fresh) {
        double dt = (double)(tick - s->prev_tick) * @PU@_T;
        if (s->have_prev && dt > 0.0) {
            double vel = (x - s->prev_x) / dt;
            s->velocity = vel;
            if (fabs(vel) > @PU@_VELOCITY_LIMIT) @P@_latch_at(s, @PU@_FAULT_OVERSPEED, tick);
        }
        s->prev_x = x;
        s->prev_tick = tick;
        s->have_prev = 1;
    }
    return s->fault_bits == 0u;
}

/* the command while a fault is latched: 0, or the brake for over-speed alone */
static double @P@_safety_hold(@P@_state *s)
{
    double tau = 0.0;
    if (s->fault_bits == @PU@_FAULT_OVERSPEED && @PU@_BRAKE_DAMPING > 0.0
        && isfinite(s->velocity)) {
        tau = -@PU@_BRAKE_DAMPING * s->velocity;
    }
    return @P@_clamp(s, tau);
}

/* stages 5-6: non-finite output or coupling fault, start ramp, torque clamp */
static double @P@_safety_output(@P@_state *s, long tick, double t, double u, int cfault)
{
    s->coupling_out = u;
    if (!isfinite(u) || cfault) {
        @P@_latch_at(s, @PU@_FAULT_OUTPUT_NOT_FINITE, tick);
        return 0.0;
    }
    if (!s->ramp_started) {
        s->ramp_started = 1;
        s->ramp_start = t;
    }
    if (@PU@_RAMP_TIME > 0.0) {
        double r = (t - s->ramp_start) / @PU@_RAMP_TIME;
        u *= r < 1.0 ? r : 1.0;   /* min(1, (t - t0) / ramp_time) */
    }
    return @P@_clamp(s, u);
}

double @P@_guarded_step(@P@_state *s, double x_r, double x_i, int fresh_sample)
{
    long k = s->tick;
    double tau;
    s->tick = k + 1;
    if (!@P@_safety_check(s, k, x_i, fresh_sample != 0)) return @P@_safety_hold(s);
    tau = @P@_step(s, x_r, x_i);
    return @P@_safety_output(s, k, (double)k * @PU@_T, tau, @P@_fault(s));
}
"""


def safety_c(prefix: str) -> str:
    """The safety layer's functions and ``{prefix}_guarded_step``."""
    return _SAFETY.replace("@PU@", prefix.upper()).replace("@P@", prefix)

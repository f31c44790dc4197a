// safety.c: the safety layer (coupling.safety: safety_check, safety_hold, safety_output)
// and tpl_guarded_step.
int tpl_fault(const tpl_state *s) { return s->fault; }

void tpl_latch(tpl_state *s, unsigned bits)
{
    if (s->fault_bits == 0u) {
        s->fault_tick = s->tick;
        s->fault_count += 1;
    }
    s->fault_bits |= bits;
}

static void tpl_latch_at(tpl_state *s, unsigned bits, long tick)
{
    if (s->fault_bits == 0u) {
        s->fault_tick = tick;
        s->fault_count += 1;
    }
    s->fault_bits |= bits;
}

unsigned tpl_safety_fault(const tpl_state *s) { return s->fault_bits; }

void tpl_skip_ticks(tpl_state *s, long n)
{
    if (n <= 0) return;
    s->tick += n;    /* the schedule moved on: ramp time and velocity use tick * T */
    s->stale += n;   /* and the watchdog counts the skipped periods */
}

static double tpl_clamp(tpl_state *s, double tau)
{
    const double lim = TPL_TORQUE_LIMIT;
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
static int tpl_safety_check(tpl_state *s, long tick, double x, int fresh)
{
    if (fresh) s->stale = 0;
    else s->stale += 1;
    if (!fresh && s->stale >= TPL_WATCHDOG_PERIODS) tpl_latch_at(s, TPL_FAULT_WATCHDOG, tick);
    if (!isfinite(x)) {
        tpl_latch_at(s, TPL_FAULT_SAMPLE_NOT_FINITE, tick);
    } else if (fresh) {
        double dt = (double)(tick - s->prev_tick) * TPL_T;
        if (s->have_prev && dt > 0.0) {
            double vel = (x - s->prev_x) / dt;
            s->velocity = vel;
            if (fabs(vel) > TPL_VELOCITY_LIMIT) tpl_latch_at(s, TPL_FAULT_OVERSPEED, tick);
        }
        s->prev_x = x;
        s->prev_tick = tick;
        s->have_prev = 1;
    }
    return s->fault_bits == 0u;
}

/* the command while a fault is latched: 0, or the brake for over-speed alone */
static double tpl_safety_hold(tpl_state *s)
{
    double tau = 0.0;
    if (s->fault_bits == TPL_FAULT_OVERSPEED && TPL_BRAKE_DAMPING > 0.0
        && isfinite(s->velocity)) {
        tau = -TPL_BRAKE_DAMPING * s->velocity;
    }
    return tpl_clamp(s, tau);
}

/* stages 5-6: non-finite output or coupling fault, start ramp, torque clamp */
static double tpl_safety_output(tpl_state *s, long tick, double t, double u, int cfault)
{
    s->coupling_out = u;
    if (!isfinite(u) || cfault) {
        tpl_latch_at(s, TPL_FAULT_OUTPUT_NOT_FINITE, tick);
        return 0.0;
    }
    if (!s->ramp_started) {
        s->ramp_started = 1;
        s->ramp_start = t;
    }
    if (TPL_RAMP_TIME > 0.0) {
        double r = (t - s->ramp_start) / TPL_RAMP_TIME;
        u *= r < 1.0 ? r : 1.0;   /* min(1, (t - t0) / ramp_time) */
    }
    return tpl_clamp(s, u);
}

double tpl_guarded_step(tpl_state *s, double x_r, double x_i, int fresh_sample)
{
    long k = s->tick;
    double tau;
    s->tick = k + 1;
    if (!tpl_safety_check(s, k, x_i, fresh_sample != 0)) return tpl_safety_hold(s);
    tau = tpl_step(s, x_r, x_i);
    return tpl_safety_output(s, k, (double)k * TPL_T, tau, tpl_fault(s));
}

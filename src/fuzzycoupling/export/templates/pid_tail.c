// pid_tail.c: the I and D terms, saturation and commit of coupling.kernels.pid_step,
// shared by the pid and fuzzy couplings.  tpl_ / TPL_ become the export's prefix.

/* I and D terms of eq. (3), saturation with integrator clamping, commit */
static double tpl_pid_tail(tpl_state *s, double e, double rate, double p)
{
    const double T = TPL_T;
    double e_prev = s->e_prev, i_prev = s->i;
    double i_new = i_prev + TPL_KI * (0.5 * T) * (e + e_prev);
    double d = TPL_B * rate, u = p + i_new + d, lo = TPL_OUT_MIN, hi = TPL_OUT_MAX;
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
/*@ latch_fault @*/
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
static double tpl_rate(tpl_state *s, double e)
{
    if (!s->started) s->e_prev = TPL_BUMPLESS ? e : 0.0;
    return (e - s->e_prev) / TPL_T;
}

// pid_step.c: tpl_step of the pid coupling (eq. 3).

double tpl_step(tpl_state *s, double x_r, double x_i)
{
    double e, rate;
    if (s->fault || !(isfinite(x_r) && isfinite(x_i))) {
/*@ latch_fault @*/
    }
    e = x_r - x_i;
    rate = tpl_rate(s, e);
    s->delta = 1.0;
    s->f = 0.0;
    return tpl_pid_tail(s, e, rate, TPL_K * e);   /* eq. (3) */
}

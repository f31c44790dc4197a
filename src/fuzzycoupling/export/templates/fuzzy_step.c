// fuzzy_step.c: tpl_step of the fuzzy coupling (eq. 4); tpl_lo_infer becomes tpl_up_infer
// when both signs of x_r use one table (the mirror).

double tpl_step(tpl_state *s, double x_r, double x_i)
{
    double e, rate, u_e, u_de, f = 0.0, delta, in[2];
    if (s->fault || !(isfinite(x_r) && isfinite(x_i))) {
/*@ latch_fault @*/
    }
    e = x_r - x_i;
    rate = tpl_rate(s, e);
    u_e = e / TPL_ERROR_SCALE;
    u_de = rate / TPL_RATE_SCALE;
    if (x_r > 0.0) {            /* Fig. 3, upper table */
        in[0] = u_e;
        in[1] = u_de;
        tpl_up_infer(in, &f);
    } else if (x_r < 0.0) {     /* Fig. 3, lower table */
        in[0] = TPL_NEG_MIRROR ? -u_e : u_e;
        in[1] = TPL_NEG_MIRROR ? -u_de : u_de;
        tpl_lo_infer(in, &f);
    }                           /* x_r == 0: f = 0, delta = 1 (delta multiplies 0) */
    delta = 1.0 + TPL_WEIGHT_GAIN * f;   /* eq. (4) */
    s->delta = delta;
    s->f = f;
    return tpl_pid_tail(s, e, rate, TPL_K * (delta * x_r - x_i));
}

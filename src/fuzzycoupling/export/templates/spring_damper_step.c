// spring_damper_step.c: tpl_step of the spring-damper coupling.

double tpl_step(tpl_state *s, double x_r, double x_i)
{
    double dx, dv, p, d, force;
    if (s->fault || !(isfinite(x_r) && isfinite(x_i))) {
/*@ latch_fault @*/
    }
    dx = x_r - x_i;
    if (!s->started) s->dx = TPL_BUMPLESS ? dx : 0.0;
    dv = (dx - s->dx) / TPL_T;
    p = TPL_K * dx;
    d = TPL_B * dv;
    force = p + d;
    if (!isfinite(force)) {
/*@ latch_fault @*/
    }
    s->dx = dx;
    s->dv = dv;
    s->p = p;
    s->d = d;
    s->out = force;
    s->started = 1;
    return force;
}

// none_step.c: tpl_step of the null coupling.

double tpl_step(tpl_state *s, double x_r, double x_i)
{
    (void)s;
    (void)x_r;
    (void)x_i;
    return 0.0;
}

// fis_output_sugeno.c: one output of a Sugeno system.

/* Sugeno output o: weighted average (or sum) of the fired rules' consequents */
static double tpl_sys_output(tpl_sys_work *w, int nfired, int o)
{
    int vo = tpl_sys_N_IN + o, qq, i;
    double num = 0.0, den = 0.0;
    for (qq = 0; qq < nfired; ++qq) {
        int r = w->ifired[qq], idx = tpl_sys_RULE[r][vo], t;
        double a = w->fired[qq], z;
        const double *p;
        if (idx == 0) continue;
        t = idx > 0 ? idx - 1 : -idx - 1;
        p = tpl_sys_PAR[vo][t];
        if (tpl_sys_KIND[vo][t] == tpl_CONST) {
            z = p[0];
        } else {
            z = p[tpl_sys_N_IN];
            for (i = 0; i < tpl_sys_N_IN; ++i) z += p[i] * w->xin[i];
        }
        num += a * z;
        den += a;
    }
    if (den == 0.0) return tpl_sys_VAR[vo][2];
    if (tpl_sys_DEFUZZ == tpl_DEF_WTSUM) return num;
    return num / den;
}

// fis_infer.c: the evaluation of one system (kernel.infer_row, exact mode).

/* infer_row of the kernel, exact mode: inputs x[0..N_IN-1] (a NaN input gives every
 * output its default; out-of-range inputs are clamped when CLAMP), outputs y */
static void tpl_sys_infer(const double *x, double *y)
{
    tpl_sys_work w;
    int i, t, g, qq, o, nfired = 0;
    for (i = 0; i < tpl_sys_N_IN; ++i) {
        double xi = x[i];
        if (xi != xi) {
            for (o = 0; o < tpl_sys_N_OUT; ++o) y[o] = tpl_sys_VAR[tpl_sys_N_IN + o][2];
            return;
        }
        if (tpl_sys_CLAMP) {
            if (xi < tpl_sys_VAR[i][0]) xi = tpl_sys_VAR[i][0];
            else if (xi > tpl_sys_VAR[i][1]) xi = tpl_sys_VAR[i][1];
        }
        w.xin[i] = xi;
        for (t = 0; t < tpl_sys_NTERM[i]; ++t) {
            const double *p = tpl_sys_PAR[i][t];
            w.mu[i][t] = tpl_mf_value(tpl_sys_KIND[i][t], p[0], p[1], p[2], p[3], xi);
        }
    }
    /* firing strengths (eq. of the rule base: AND = ${ANDNAME}, OR = ${ORNAME}) */
    for (g = 0; g < tpl_sys_T0 + 1; ++g) {
        if (g < tpl_sys_T0 && !(w.mu[0][g] > 0.0)) continue;
        for (qq = tpl_sys_GROUP[g]; qq < tpl_sys_GROUP[g + 1]; ++qq) {
            int r = tpl_sys_RLIST[qq], is_or = tpl_sys_RULEOR[r] != 0;
            double acc = is_or ? 0.0 : 1.0, a;
            for (i = 0; i < tpl_sys_N_IN; ++i) {
                int idx = tpl_sys_RULE[r][i];
                double m;
                if (idx == 0) continue;
                m = idx > 0 ? w.mu[i][idx - 1] : 1.0 - w.mu[i][-idx - 1];
                if (is_or) {
                    acc = tpl_sys_OR == tpl_OR_MAX ? (acc > m ? acc : m) : acc + m - acc * m;
                    if (acc == 1.0) break;
                } else {
                    acc = tpl_sys_AND == tpl_AND_MIN ? (acc < m ? acc : m) : acc * m;
                    if (acc == 0.0) break;
                }
            }
            a = acc * tpl_sys_RULEW[r];
            if (a > 0.0) {
                w.ifired[nfired] = r;
                w.fired[nfired] = a;
                ++nfired;
            }
        }
    }
    for (o = 0; o < tpl_sys_N_OUT; ++o) {
        y[o] = tpl_sys_output(&w, nfired, o);
    }
}

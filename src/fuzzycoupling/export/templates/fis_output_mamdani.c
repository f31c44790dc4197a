// fis_output_mamdani.c: one output of a Mamdani system; the defuzzifier's call (and the
// Ruspini path's, if on) are pasted at the markers from fis_defuzz_calls.c.

/* Mamdani output o: implied sets merged per term, then exact defuzzification */
static double tpl_sys_output(tpl_sys_work *w, int nfired, int o)
{
    int vo = tpl_sys_N_IN + o, nset = 0, qq, j, npc = 0;
    double lo = tpl_sys_VAR[vo][0], hi = tpl_sys_VAR[vo][1], dflt = tpl_sys_VAR[vo][2];
    const int merge = tpl_sys_AGG == tpl_AGG_MAX || (tpl_sys_AGG == tpl_AGG_SUM && tpl_sys_IMP == tpl_IMP_PROD);
    for (qq = 0; qq < nfired; ++qq) {
        int r = w->ifired[qq], idx = tpl_sys_RULE[r][vo], t, ng, merged = 0, pi;
        double a = w->fired[qq];
        if (idx == 0) continue;
        t = idx > 0 ? idx - 1 : -idx - 1;
        ng = idx < 0 ? 1 : 0;
        if (merge) {
            for (j = 0; j < nset; ++j) {
                if (w->term[j] == t && w->neg[j] == ng) {
                    if (tpl_sys_AGG == tpl_AGG_MAX) {
                        if (a > w->alpha[j]) w->alpha[j] = a;
                    } else {
                        w->alpha[j] += a;
                    }
                    merged = 1;
                    break;
                }
            }
        }
        if (!merged && nset < tpl_sys_KMAX) {
            w->kind[nset] = tpl_sys_KIND[vo][t];
            w->neg[nset] = ng;
            w->term[nset] = t;
            w->alpha[nset] = a;
            for (pi = 0; pi < 4; ++pi) w->spar[nset][pi] = tpl_sys_PAR[vo][t][pi];
            ++nset;
        }
    }
    if (nset == 0) return dflt;
    if (tpl_sys_DEFUZZ == tpl_DEF_CENTROID && nset == 1 && w->neg[0] == 0
        && (tpl_sys_IMP == tpl_IMP_MIN ? w->alpha[0] >= 1.0 : w->alpha[0] == 1.0)
        && tpl_sys_TCENT_HAS[o][w->term[0]]) {
        /* one full, unclipped set: its centroid, computed when the system was built */
        return tpl_sys_TCENT[o][w->term[0]];
    }
    w->nset = nset;
/*@ ruspini_call @*/
/*@ defuzz_call @*/
}

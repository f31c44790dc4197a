// fis_maxima.c: mom, som and lom of the stored pieces.

/* mean, smallest or largest of the maximal set (exact at linear piece ends) */
static double tpl_sys_maxima(const tpl_sys_work *w, int npc)
{
    double best = -1.0, tol, lo_pt = 1e308, hi_pt = -1e308, plate_len = 0.0;
    double plate_mean = 0.0, pt_sum = 0.0, last_pt = -1e308;
    int pt_n = 0, i, seen_last = 0;
    for (i = 0; i < npc; ++i) {
        double a = w->pc[i][2], b = w->pc[i][3];
        double mx = best > a ? best : a;
        best = mx > b ? mx : b;
    }
    tol = 8.0 * 2.220446049250313e-16 * (best > 1e-300 ? best : 1e-300);
    for (i = 0; i < npc; ++i) {
        double u = w->pc[i][0], v = w->pc[i][1];
        int atu = w->pc[i][2] >= best - tol, atv = w->pc[i][3] >= best - tol;
        if (atu && atv) {
            tpl_plateau_add(&plate_len, &plate_mean, u, v);
            if (u < lo_pt) lo_pt = u;
            if (v > hi_pt) hi_pt = v;
            continue;
        }
        if (atu) {
            if (u < lo_pt) lo_pt = u;
            if (u > hi_pt) hi_pt = u;
            if (!seen_last || u != last_pt) { pt_sum += u; ++pt_n; last_pt = u; seen_last = 1; }
        }
        if (atv) {
            if (v < lo_pt) lo_pt = v;
            if (v > hi_pt) hi_pt = v;
            if (!seen_last || v != last_pt) { pt_sum += v; ++pt_n; last_pt = v; seen_last = 1; }
        }
    }
    if (tpl_sys_DEFUZZ == tpl_DEF_SOM) return lo_pt;
    if (tpl_sys_DEFUZZ == tpl_DEF_LOM) return hi_pt;
    if (plate_len > 0.0) return plate_mean;
    if (pt_n > 0) return pt_sum / pt_n;
    return 0.5 * (lo_pt + hi_pt);
}

// fis_pieces.c: breakpoints of the output range and the linear pieces of one
// elementary interval (kernel.build_pieces).
static int tpl_sys_envelope(tpl_sys_work *w, int nset, double u, double v, double m,
                         int dir, double (*out)[4]);

static int tpl_sys_add_bp(tpl_sys_work *w, int nb, double x, double lo, double hi)
{
    if (lo < x && x < hi && nb < tpl_sys_NBP) w->bp[nb++] = x;
    return nb;
}

/* the sorted breakpoints of [lo, hi] (the kernel's build_pieces): lo, hi, 0, every
 * vertex and clip point of the implied sets; returns their number.  The points are
 * generated nearly in order (sets by left foot, each set's points left to right) so
 * that the insertion sort has little to move; the sorted array does not depend on
 * the order they were generated in (equal doubles are interchangeable). */
static int tpl_sys_breakpoints(tpl_sys_work *w, int nset, double lo, double hi)
{
    int nb = 0, j, q, order[tpl_sys_KMAX];
    for (j = 0; j < nset; ++j) {   /* set indices by left foot (insertion) */
        for (q = j; q > 0 && w->spar[order[q - 1]][0] > w->spar[j][0]; --q)
            order[q] = order[q - 1];
        order[q] = j;
    }
    w->bp[nb++] = lo;
    if (lo < 0.0 && 0.0 < hi) w->bp[nb++] = 0.0;
    for (q = 0; q < nset; ++q) {
        const double *p;
        double level, rise = 0.0, fall = 0.0;
        int tri, clip_rise = 0, clip_fall = 0;
        j = order[q];
        p = w->spar[j];
        tri = w->kind[j] == tpl_TRI;
        level = w->neg[j] ? 1.0 - w->alpha[j] : w->alpha[j];
        if (tpl_sys_IMP == tpl_IMP_MIN && 0.0 < level && level < 1.0) {
            double fb = tri ? p[1] : p[2], fc = tri ? p[2] : p[3];
            clip_rise = p[1] > p[0];
            clip_fall = fc > fb;
            if (clip_rise) rise = p[0] + level * (p[1] - p[0]);
            if (clip_fall) fall = fc - level * (fc - fb);
        }
        nb = tpl_sys_add_bp(w, nb, p[0], lo, hi);
        if (clip_rise) nb = tpl_sys_add_bp(w, nb, rise, lo, hi);
        nb = tpl_sys_add_bp(w, nb, p[1], lo, hi);
        if (!tri) nb = tpl_sys_add_bp(w, nb, p[2], lo, hi);
        if (clip_fall) nb = tpl_sys_add_bp(w, nb, fall, lo, hi);
        nb = tpl_sys_add_bp(w, nb, tri ? p[2] : p[3], lo, hi);
    }
    w->bp[nb++] = hi;
    tpl_sort(w->bp, nb);
    return nb;
}

/* the pieces of the elementary interval [u, v] (u < v) on which the aggregated set is
 * linear, left to right, into out (at most KMAX); dir: the direction the intervals
 * are visited in (+1 left to right, -1 right to left), for the envelope's reuse of
 * values at shared ends */
static int tpl_sys_interval(tpl_sys_work *w, int nset, double u, double v, int dir, double (*out)[4])
{
    const double m = 0.5 * (u + v);
    if (tpl_sys_AGG == tpl_AGG_PROBOR) {   /* a polynomial piece, integrated by Gauss-Legendre */
        out[0][0] = u;
        out[0][1] = v;
        out[0][2] = 0.0;
        out[0][3] = 0.0;
        return 1;
    }
    if (tpl_sys_AGG == tpl_AGG_SUM) {
        out[0][0] = u;
        out[0][1] = v;
        out[0][2] = tpl_agg_piece(u, m, nset, tpl_sys_IMP, tpl_sys_AGG, w->alpha,
                                 (const double (*)[4])w->spar, w->kind, w->neg);
        out[0][3] = tpl_agg_piece(v, m, nset, tpl_sys_IMP, tpl_sys_AGG, w->alpha,
                                 (const double (*)[4])w->spar, w->kind, w->neg);
        return 1;
    }
    return tpl_sys_envelope(w, nset, u, v, m, dir, out);
}

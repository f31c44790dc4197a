// fis_centroid.c: the centroid summed piece by piece without storing the pieces
// (max or sum aggregation).

/* centroid without storing the pieces: area and moment summed outward from 0 as the
 * kernel's _centroid does (right half left to right; left half right to left, the
 * pieces of each interval reversed), exactly mirror-symmetric; 0 on no area */
static int tpl_sys_centroid(tpl_sys_work *w, int nset, double lo, double hi, double *c)
{
    double buf[tpl_sys_KMAX][4], ar = 0.0, mr = 0.0, al = 0.0, ml = 0.0, area, moment;
    int nb = tpl_sys_breakpoints(w, nset, lo, hi), z = nb - 1, i, j, n, q;
    for (i = 0; i + 1 < nb; ++i) {
        if (w->bp[i] >= 0.0) { z = i; break; }
    }
    for (j = 0; j < nset; ++j) w->seg[j] = 0;
    for (i = z; i + 1 < nb; ++i) {
        double u = w->bp[i], v = w->bp[i + 1];
        if (!(v > u)) continue;
        n = tpl_sys_interval(w, nset, u, v, 1, buf);
        for (q = 0; q < n; ++q) {
            double pu = buf[q][0], pv = buf[q][1], gu = buf[q][2], gv = buf[q][3];
            double h = pv - pu;
            ar += 0.5 * h * (gu + gv);
            mr += h / 6.0 * (gu * (2.0 * pu + pv) + gv * (pu + 2.0 * pv));
        }
    }
    for (j = 0; j < nset; ++j) w->seg[j] = 0;
    for (i = z - 1; i >= 0; --i) {
        double u = w->bp[i], v = w->bp[i + 1];
        if (!(v > u)) continue;
        n = tpl_sys_interval(w, nset, u, v, -1, buf);
        for (q = n - 1; q >= 0; --q) {
            double pu = buf[q][0], pv = buf[q][1], gu = buf[q][2], gv = buf[q][3];
            double h = pv - pu;
            al += 0.5 * h * (gu + gv);
            ml += h / 6.0 * (gu * (2.0 * pu + pv) + gv * (pu + 2.0 * pv));
        }
    }
    area = al + ar;
    moment = ml + mr;
    if (!(area > 0.0)) return 0;
    *c = moment / area;
    return 1;
}

// fis_bisector.c: the bisector of the stored pieces.

/* bisector: the point splitting the area in halves (stable root on a linear piece) */
static double tpl_sys_bisector(const tpl_sys_work *w, int npc, double total, double lo, double hi)
{
    double half_area = 0.5 * total, cum = 0.0;
    int i;
    for (i = 0; i < npc; ++i) {
        double u = w->pc[i][0], v = w->pc[i][1], gu = w->pc[i][2], gv = w->pc[i][3];
        double a0, a1, need, s, disc, den, t, x;
        tpl_sys_piece_integrals(w, i, v, &a0, &a1);
        if (cum + a0 < half_area || a0 <= 0.0) { cum += a0; continue; }
        need = half_area - cum;
        if (tpl_sys_AGG == tpl_AGG_PROBOR) {   /* bisection inside the polynomial piece */
            double a = u, b = v;
            int it;
            for (it = 0; it < 200; ++it) {
                double c = 0.5 * (a + b), p0, p1;
                if (c <= a || c >= b) break;
                tpl_sys_piece_integrals(w, i, c, &p0, &p1);
                if (p0 < need) a = c;
                else b = c;
            }
            return 0.5 * (a + b);
        }
        s = (gv - gu) / (v - u);
        disc = gu * gu + 2.0 * s * need;
        disc = disc > 0.0 ? disc : 0.0;
        den = gu + sqrt(disc);
        t = den > 0.0 ? 2.0 * need / den : 0.0;
        x = u + t;
        x = x > u ? x : u;   /* min(max(x, u), v) */
        return x < v ? x : v;
    }
    return npc > 0 ? w->pc[npc - 1][1] : 0.5 * (lo + hi);
}

// fis_envelope.c: the upper envelope of the implied lines under max aggregation.

/* max aggregation on [u, v]: the upper envelope of nset lines, left to right into
 * out (at most nset pieces: each line is on top over one stretch); returns their number */
static int tpl_sys_envelope(tpl_sys_work *w, int nset, double u, double v, double m, int dir,
                       double (*out)[4])
{
    int npc = 0;
    const double (*sp)[4] = (const double (*)[4])w->spar;
    int j, q, ju = 0, dominated = 1, walk;
    double x0, g0, gv;
    for (j = 0; j < nset; ++j) {
        const double *p = w->spar[j];
        double right = w->kind[j] == tpl_TRI ? p[2] : p[3], fu, fv;
        if (!w->neg[j] && (v <= p[0] || u >= right)) {
            fu = 0.0;
            fv = 0.0;
            w->seg[j] = 0;
        } else {
            tpl_set_pl2(w->kind[j], p, w->neg[j], w->alpha[j], tpl_sys_IMP, u, v, m, dir,
                       &w->seg[j], &w->s_prev[j], &fu, &fv);
        }
        w->fu[j] = fu;
        w->fv[j] = fv;
        if (fu > w->fu[ju] || (fu == w->fu[ju] && fv > w->fv[ju])) ju = j;
    }
    for (j = 0; j < nset; ++j) {
        if (w->fv[j] > w->fv[ju]) { dominated = 0; break; }
    }
    if (dominated) {
        out[0][0] = u;
        out[0][1] = v;
        out[0][2] = w->fu[ju] > 0.0 ? w->fu[ju] : 0.0;
        out[0][3] = w->fv[ju] > 0.0 ? w->fv[ju] : 0.0;
        return 1;
    }
    /* walk the envelope: from the top line at u, jump to the earliest line that
     * overtakes it (mirror-exact crossing formula on [u, v]) */
    j = ju;
    x0 = u;
    /* the aggregate at u and at v is the largest of the values just computed there
     * (agg_piece would recompute each, to the same doubles) */
    g0 = 0.0;
    gv = 0.0;
    for (q = 0; q < nset; ++q) {
        if (w->fu[q] > g0) g0 = w->fu[q];
        if (w->fv[q] > gv) gv = w->fv[q];
    }
    for (walk = 0; walk < nset; ++walk) {
        double bx = v, g1;
        int bq = -1;
        for (q = 0; q < nset; ++q) {
            double du, dv;
            if (q == j) continue;
            du = w->fu[j] - w->fu[q];
            dv = w->fv[j] - w->fv[q];
            if ((dv < 0.0 && 0.0 < du) || (du == 0.0 && dv < 0.0 && x0 == u)) {
                double x = (u * dv - v * du) / (dv - du);
                if ((x0 <= x && x < bx) || (x == bx && bq >= 0 && w->fv[q] > w->fv[bq])) {
                    bx = x;
                    bq = q;
                }
            }
        }
        g1 = bx == v ? gv
                     : tpl_agg_piece(bx, m, nset, tpl_sys_IMP, tpl_sys_AGG, w->alpha, sp, w->kind, w->neg);
        if (bx > x0 && npc < tpl_sys_KMAX) {
            out[npc][0] = x0;
            out[npc][1] = bx;
            out[npc][2] = g0;
            out[npc][3] = g1;
            ++npc;
        }
        if (bq < 0) break;
        x0 = bx;
        g0 = g1;
        j = bq;
    }
    return npc;
}

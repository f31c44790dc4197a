// fis_defuzz.c: integrals of the stored pieces and the centroid's area and moment.

/* integrals of mu and y*mu over [u, c] of piece i (c = its end, or inside it for the
 * bisection): closed form on a linear piece, Gauss-Legendre with (nset + 3) / 2 nodes
 * (exact for the polynomial pieces of probor aggregation) */
static void tpl_sys_piece_integrals(const tpl_sys_work *w, int i, double c, double *a0, double *a1)
{
    double u = w->pc[i][0];
#if tpl_sys_AGG == tpl_AGG_PROBOR
    const double (*sp)[4] = (const double (*)[4])w->spar;
    double mid = 0.5 * (u + c), half = 0.5 * (c - u), s0 = 0.0, s1 = 0.0;
    int n = (w->nset + 3) / 2, q;
    if (n > tpl_sys_GLMAX) n = tpl_sys_GLMAX;
    for (q = 0; q < n; ++q) {
        double x = mid + half * tpl_sys_GLX[n][q];
        double g = tpl_agg_piece(x, mid, w->nset, tpl_sys_IMP, tpl_sys_AGG, w->alpha, sp, w->kind,
                                w->neg);
        s0 += tpl_sys_GLW[n][q] * g;
        s1 += tpl_sys_GLW[n][q] * g * x;
    }
    *a0 = half * s0;
    *a1 = half * s1;
#else
    double v = c, gu = w->pc[i][2], gv = w->pc[i][3], h = v - u;
    *a0 = 0.5 * h * (gu + gv);
    *a1 = h / 6.0 * (gu * (2.0 * u + v) + gv * (u + 2.0 * v));
#endif
}

/* centroid: area and moment of the pieces summed outward from 0 (right half left to
 * right, left half right to left), exactly mirror-symmetric */
static void tpl_sys_area_moment(const tpl_sys_work *w, int npc, double *area, double *moment)
{
    int z = npc, i;
    double ar = 0.0, mr = 0.0, al = 0.0, ml = 0.0;
    for (i = 0; i < npc; ++i) {
        if (w->pc[i][0] >= 0.0) { z = i; break; }
    }
    for (i = z; i < npc; ++i) {
        double a0, a1;
        tpl_sys_piece_integrals(w, i, w->pc[i][1], &a0, &a1);
        ar += a0;
        mr += a1;
    }
    for (i = z - 1; i >= 0; --i) {
        double a0, a1;
        tpl_sys_piece_integrals(w, i, w->pc[i][1], &a0, &a1);
        al += a0;
        ml += a1;
    }
    *area = al + ar;
    *moment = ml + mr;
}

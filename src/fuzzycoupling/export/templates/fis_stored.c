// fis_stored.c: all pieces of the output range stored, for the bisector, the maxima
// and probor aggregation.

/* all pieces of [lo, hi], left to right, into w->pc (for the bisector, the maxima and
 * probor); returns their number */
static int tpl_sys_pieces(tpl_sys_work *w, int nset, double lo, double hi)
{
    int nb = tpl_sys_breakpoints(w, nset, lo, hi), npc = 0, i, j;
    for (j = 0; j < nset; ++j) w->seg[j] = 0;
    for (i = 0; i + 1 < nb; ++i) {
        double u = w->bp[i], v = w->bp[i + 1];
        if (!(v > u)) continue;
        npc += tpl_sys_interval(w, nset, u, v, 1, &w->pc[npc]);
    }
    return npc;
}

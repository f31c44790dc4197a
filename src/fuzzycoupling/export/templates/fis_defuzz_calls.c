// fis_defuzz_calls.c: the ends of tpl_sys_output (fis_output_mamdani.c), one section per
// defuzzifier (centroid: without stored pieces; centroid_stored: with them) and the
// Ruspini path's call.  The function around them exists only here, so that a compiler
// checks them in this file.
static double tpl_sys_output_end(tpl_sys_work *w, int nset, int o, double lo, double hi,
                                 double dflt, int npc)
{
/*@ section ruspini @*/
    if (tpl_sys_RUSP[o][0]) {
        double area, moment, c;
        tpl_sys_rusp_centroid(w, nset, o, &area, &moment);
        if (!(area > 0.0)) return dflt;
        c = moment / area;
        c = c > lo ? c : lo;   /* min(max(c, lo), hi) */
        return c < hi ? c : hi;
    }
/*@ section centroid @*/
    {
        double c;
        (void)npc;
        if (!tpl_sys_centroid(w, nset, lo, hi, &c)) return dflt;
        c = c > lo ? c : lo;   /* min(max(c, lo), hi) */
        return c < hi ? c : hi;
    }
/*@ section centroid_stored @*/
    {
        double area, moment, c;
        npc = tpl_sys_pieces(w, nset, lo, hi);
        tpl_sys_area_moment(w, npc, &area, &moment);
        if (!(area > 0.0)) return dflt;
        c = moment / area;
        c = c > lo ? c : lo;   /* min(max(c, lo), hi) */
        return c < hi ? c : hi;
    }
/*@ section bisector @*/
    {
        double area, moment;
        npc = tpl_sys_pieces(w, nset, lo, hi);
        tpl_sys_area_moment(w, npc, &area, &moment);
        if (!(area > 0.0)) return dflt;
        return tpl_sys_bisector(w, npc, area, lo, hi);
    }
/*@ section maxima @*/
    npc = tpl_sys_pieces(w, nset, lo, hi);
    return tpl_sys_maxima(w, npc);
/*@ end @*/
}

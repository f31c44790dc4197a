// fis_ruspini_tables.c: the generated tables of the Ruspini path.

/* Ruspini path (kernel.ruspini_interval / ruspini_centroid): output sets forming a
 * Ruspini partition of triangles over the sorted peaks RUSPP; on each interval between
 * two peaks only its two end sets are nonzero, and their max is integrated in closed
 * form in the coordinate s in [0, 1] from the interval's inner end (nearer 0) */
static const int tpl_sys_RUSP[tpl_sys_N_OUT][tpl_sys_TMAX + 1] = {
${RUSP}
};
static const double tpl_sys_RUSPP[tpl_sys_N_OUT][tpl_sys_TMAX] = {
${RUSPP}
};

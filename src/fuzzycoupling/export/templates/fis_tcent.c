// fis_tcent.c: the centroids of the full output terms (generated, Mamdani only).
/* centroid of each full output term over its range (has: 0 where none) */
static const double tpl_sys_TCENT[tpl_sys_N_OUT][tpl_sys_TMAX] = {
${TCENT}
};
static const int tpl_sys_TCENT_HAS[tpl_sys_N_OUT][tpl_sys_TMAX] = {
${TCENT_HAS}
};


// fis_gl.c: the kernel's Gauss-Legendre nodes and weights (generated; probor only).

#define tpl_sys_GLMAX ${GLMAX}
/* Gauss-Legendre nodes on [-1, 1] and weights, row n = n nodes (numpy.polynomial.legendre.leggauss, as the kernel) */
static const double tpl_sys_GLX[tpl_sys_GLMAX + 1][tpl_sys_GLMAX] = {
${GLX}
};
static const double tpl_sys_GLW[tpl_sys_GLMAX + 1][tpl_sys_GLMAX] = {
${GLW}
};

// fis_tables.c: one system's generated constants and tables (fis_c.fis_system_c fills
// every ${...}; tpl_sys_ becomes PREFIX_SYSTEM_).

/* ---- fuzzy system ${NAME} -------------------------------------------------------
 * ${DESC}
 * Worst case of one evaluation: ${OPS} loop iterations (a few flops each); every
 * loop runs at most one of the constants below times.  The scratch space lives on
 * the caller's stack (${STACK} bytes). */
enum {
    tpl_sys_N_IN = ${N_IN}, tpl_sys_N_OUT = ${N_OUT}, tpl_sys_N_VAR = ${N_VAR}, tpl_sys_TMAX = ${TMAX},
    tpl_sys_PMAX = ${PMAX}, tpl_sys_N_RULE = ${N_RULE}, tpl_sys_RULE_ROWS = ${RULE_ROWS},
    tpl_sys_KMAX = ${KMAX}, tpl_sys_NBP = ${NBP}, tpl_sys_NPIECE = ${NPIECE}, tpl_sys_T0 = ${T0}
};
#define tpl_sys_AND ${AND}        /* AND: ${ANDNAME} */
#define tpl_sys_OR ${OR}         /* OR: ${ORNAME} */
#define tpl_sys_IMP ${IMP}        /* implication: ${IMPNAME} */
#define tpl_sys_AGG ${AGG}        /* aggregation: ${AGGNAME} */
#define tpl_sys_DEFUZZ ${DEFUZZ}     /* defuzzifier: ${DEFNAME} */
#define tpl_sys_CLAMP ${CLAMP}      /* 1: inputs are clamped to their ranges */

/* per variable (inputs, then outputs): lo, hi, default */
static const double tpl_sys_VAR[tpl_sys_N_VAR][3] = {
${VAR}
};
static const int tpl_sys_NTERM[tpl_sys_N_VAR] = { ${NTERM} };
/* shape of each term (tpl_TRI, tpl_TRAP, ...), and its parameters in MATLAB order */
static const int tpl_sys_KIND[tpl_sys_N_VAR][tpl_sys_TMAX] = {
${KIND}
};
static const double tpl_sys_PAR[tpl_sys_N_VAR][tpl_sys_TMAX][tpl_sys_PMAX] = {
${PAR}
};
/* rules in MATLAB index form (1-based term, 0 don't care, negative NOT), weights,
 * OR flags; rule groups by the first input's term (last group: always visited) */
static const int tpl_sys_RULE[tpl_sys_RULE_ROWS][tpl_sys_N_VAR] = {
${RULE}
};
static const double tpl_sys_RULEW[tpl_sys_RULE_ROWS] = { ${RULEW} };
static const int tpl_sys_RULEOR[tpl_sys_RULE_ROWS] = { ${RULEOR} };
static const int tpl_sys_GROUP[tpl_sys_T0 + 2] = { ${GROUP} };
static const int tpl_sys_RLIST[tpl_sys_RULE_ROWS] = { ${RLIST} };

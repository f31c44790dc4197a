// fis_work.c: the scratch struct of one evaluation, on the caller's stack.
typedef struct tpl_sys_work {
    double alpha[tpl_sys_KMAX];       /* firing level of each implied set */
    double spar[tpl_sys_KMAX][4];     /* its term's parameters */
    int kind[tpl_sys_KMAX], neg[tpl_sys_KMAX], term[tpl_sys_KMAX];
    double fu[tpl_sys_KMAX], fv[tpl_sys_KMAX];
    int seg[tpl_sys_KMAX];            /* envelope: each set's piece on the last interval */
    double s_prev[tpl_sys_KMAX];      /* and its membership at that interval's end */
    double bp[tpl_sys_NBP];           /* breakpoints of the output range */
#if tpl_sys_STORE_PIECES
    double pc[tpl_sys_NPIECE][4];     /* linear pieces: u, v, mu(u), mu(v) */
#endif
    double mu[tpl_sys_N_IN][tpl_sys_TMAX]; /* input memberships */
    double xin[tpl_sys_N_IN];         /* inputs after clamping */
    double fired[tpl_sys_RULE_ROWS];  /* strengths of the rules that fire */
    int ifired[tpl_sys_RULE_ROWS];
    int nset;                    /* implied sets of the output being defuzzified */
} tpl_sys_work;


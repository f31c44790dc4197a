// fis.c: NAME.c of a .fis export (c.export_fis): the shared helpers and the system
// tpl_sys_ (generated, ${fuzzy}), and the public evaluator around it.
/* ${prefix}.c: see ${prefix}.h. */
#include "${prefix}.h"
#include <math.h>

#define TPL_OUT_OF_RANGE_IS_ERROR ${out_of_range_is_error}
${fuzzy}
int tpl_eval_status(const double *inputs, double *outputs)
{
    int i, o, status = 0;
    for (i = 0; i < tpl_sys_N_IN; ++i) {
        double x = inputs[i];
        if (!isfinite(x)) status |= TPL_STATUS_NOT_FINITE;
        else if (x < tpl_sys_VAR[i][0] || x > tpl_sys_VAR[i][1]) status |= TPL_STATUS_OUT_OF_RANGE;
    }
    if ((status & TPL_STATUS_NOT_FINITE) || (TPL_OUT_OF_RANGE_IS_ERROR && status)) {
        for (o = 0; o < tpl_sys_N_OUT; ++o) outputs[o] = tpl_sys_VAR[tpl_sys_N_IN + o][2];
        return status;
    }
    tpl_sys_infer(inputs, outputs);
    return status;
}

void tpl_eval(const double *inputs, double *outputs)
{
    (void)tpl_eval_status(inputs, outputs);
}

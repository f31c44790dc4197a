// fis.h: NAME.h of a .fis export (c.export_fis): provenance, policy and the API.  The
// ${...} are generated.
/* ${prefix}.h: fuzzy system ${name} exported to C99 (fuzzycoupling ${version}).
 * Source: ${source}
 * ${type}, and = ${and_method}, or = ${or_method}, implication = ${implication},
 * aggregation = ${aggregation}, defuzzifier = ${defuzzifier} (exact, as the Python engine).
 * Inputs: ${inputs}
 * Outputs: ${outputs}
 * Worst case per evaluation: ${ops} loop iterations.
 * Policy (the Python exact mode, without exceptions): a NaN/inf input gives every
 * output its declared default and status NOT_FINITE (Python raises); ${policy};
 * when no rule fires an output takes its declared default (as Python).
 * Build: cc ${cflags} -c ${prefix}.c${link}
 */
#ifndef TPL_H
#define TPL_H

#ifdef __cplusplus
extern "C" {
#endif

#define TPL_N_INPUTS ${n_in}
#define TPL_N_OUTPUTS ${n_out}
#define TPL_STATUS_NOT_FINITE 1   /* an input was NaN or inf */
#define TPL_STATUS_OUT_OF_RANGE 2 /* an input lay outside its range */

void tpl_eval(const double *inputs, double *outputs);
int tpl_eval_status(const double *inputs, double *outputs); /* 0 or STATUS bits */

#ifdef __cplusplus
}
#endif

#endif /* TPL_H */

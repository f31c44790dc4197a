// scenario.h: NAME.h of a scenario export (c.export_scenario): provenance, constants,
// the state and the API.  The ${...} are generated; the state's members are pasted
// from state_fields.h.
/* ${prefix}.h: the virtual coupling of scenario ${scenario}, exported to C99.
 *
${provenance} *
 * tpl_step(s, x_r, x_i) returns f_i (joint N*m): the simulator's coupling output for
 * the VE reference x_r and the measured (delayed) device angle x_i (rad), called every
 * T.  A NaN/inf input latches tpl_fault() and returns 0 until tpl_reset.
 * tpl_guarded_step adds the safety layer (watchdog, NaN guard, velocity limit, start
 * ramp, torque clamp) and returns the torque to send; a NaN/inf force sample or an
 * E-stop is latched by the caller with tpl_latch.  No heap, no global mutable state:
 * all of it is in tpl_state.
 */
#ifndef TPL_H
#define TPL_H

#ifdef __cplusplus
extern "C" {
#endif

${defines}
typedef struct tpl_state {
/*@ coupling_fields @*/
/*@ safety_fields @*/
} tpl_state;

void tpl_init(tpl_state *s);      /* zero state, counters included */
void tpl_reset(tpl_state *s);     /* leave a fault: coupling and safety latch, ramp restarts */
double tpl_step(tpl_state *s, double x_r, double x_i);  /* f_i (N*m), eq. (3)/(4) */
int tpl_fault(const tpl_state *s); /* nonzero once the coupling latched */
double tpl_guarded_step(tpl_state *s, double x_r, double x_i, int fresh_sample);
void tpl_latch(tpl_state *s, unsigned bits);  /* latch TPL_FAULT_* bits */
unsigned tpl_safety_fault(const tpl_state *s); /* latched TPL_FAULT_* bits */
void tpl_skip_ticks(tpl_state *s, long n);  /* n periods passed without a call (a stall) */

#ifdef __cplusplus
}
#endif

#endif /* TPL_H */

// coupling_fault.c: the fault epilogue of every coupling step, pasted at each
// /*@ latch_fault @*/ line of pid_tail.c, pid_step.c, fuzzy_step.c and
// spring_damper_step.c: latch the fault (until tpl_reset), command 0.  The function
// around it exists only here, so that a compiler checks it in this file.
static double tpl_latch_fault(tpl_state *s)
{
    {
/*@ section latch_fault @*/
        s->fault = 1;
        s->out = 0.0;
        return 0.0;
/*@ end @*/
    }
}

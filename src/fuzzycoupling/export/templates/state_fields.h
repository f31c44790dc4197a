// state_fields.h: the members of tpl_state (scenario.h), one section per coupling type
// (pid also for fuzzy) and the safety layer's.  The structs around them exist only
// here, so that a compiler checks them in this file.
typedef struct tpl_pid_fields {
/*@ section pid @*/
    double e_prev;    /* e((n-1)T) = x_r - x_i of the last tick (rad) */
    double i;         /* integral term I(nT) (N*m) */
    double p, d;      /* proportional and derivative terms of the last tick (N*m) */
    double out;       /* last command after saturation (N*m) */
    double unsat;     /* command before saturation (N*m) */
    double rate;      /* de(nT), backward difference (rad/s) */
    double delta;     /* set-point weight delta(nT) (1 for pid) */
    double f;         /* fuzzy output f(nT) (0 for pid) */
    int started;      /* 0 before the first sample */
    int saturated;    /* 1 if the last command was clipped */
    int fault;        /* latched: a NaN/inf input or result */
/*@ end @*/
} tpl_pid_fields;
typedef struct tpl_spring_damper_fields {
/*@ section spring_damper @*/
    double dx, dv;    /* deflection (rad) and its rate (rad/s) */
    double p, d;      /* spring and damper terms (N*m) */
    double out;       /* last force (N*m) */
    int started;
    int fault;        /* latched: a NaN/inf input or result */
/*@ end @*/
} tpl_spring_damper_fields;
typedef struct tpl_none_fields {
/*@ section none @*/
    int fault;        /* never set: the null coupling commands 0 */
/*@ end @*/
} tpl_none_fields;
typedef struct tpl_safety_fields {
/*@ section safety @*/
    /* safety layer (coupling/safety.py, SafetyState) */
    unsigned fault_bits;   /* latched TPL_FAULT_* bits */
    long fault_tick;       /* tick of the first latch since the last reset */
    long fault_count;      /* latch events since init (survives reset) */
    long stale;            /* ticks since the last fresh sample */
    int have_prev;         /* 1 once a fresh finite sample was seen */
    double prev_x;         /* its position (rad) */
    long prev_tick;        /* its tick */
    double velocity;       /* last velocity estimate (rad/s) */
    int ramp_started;      /* 1 once the coupling ran since the last reset */
    double ramp_start;     /* the time it first ran (s) */
    double coupling_out;   /* last raw coupling output f_i (N*m) */
    long clamped;          /* ticks whose command was clamped (survives reset) */
    double peak;           /* largest |command| (N*m; survives reset) */
    long tick;             /* ticks run since init (t = tick * T) */
/*@ end @*/
} tpl_safety_fields;

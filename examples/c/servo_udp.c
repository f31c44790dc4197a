/* servo_udp.c: a fixed-rate haptic servo loop in C around an exported coupling.
 *
 * It speaks the fuzzycoupling device protocol (docs/packet-format.md, version 1: UDP
 * datagrams, little-endian, f32 payloads, CRC-32) to `fuzzycoupling device serve`,
 * renders a step virtual environment (x_r = AMPLITUDE from STEP_TIME on: the paper's
 * experiment 1), runs fc_guarded_step (the exported coupling and safety layer) once
 * per period on a CLOCK_MONOTONIC schedule kept with clock_nanosleep(TIMER_ABSTIME),
 * and writes a recording that `fuzzycoupling replay` reads (runtime/recording.py's
 * columns, header and footer).
 *
 * Build (NAME = fc; DIR holds the output of `fuzzycoupling export c`):
 *   cc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -ffp-contract=off -IDIR \
 *      examples/c/servo_udp.c DIR/fc.c -lm -o servo_udp
 * Run:
 *   servo_udp --device HOST:PORT --scenario FILE.toml --record REC.csv \
 *             --amplitude 1.744 [--step-time 0] [--duration 3] [--rate HZ]
 *             [--device-timeout 1] [--cpu N] [--realtime] [--name NAME]
 *
 * Per tick k (deadline t0 + k*T): drain the socket keeping the newest valid sample
 * (a NaN/inf one in the same read wins, so the safety layer sees it), latch
 * SAMPLE_NOT_FINITE for a NaN/inf force, tau = fc_guarded_step(x_r, x_i, fresh),
 * send the command, keep the row in memory.  A tick more than one period late is
 * skipped (the recording shows the gap).  The run ends after the duration or when
 * no fresh sample came for the device timeout; then three zero-torque commands with
 * the E-stop flag go out and the recording is written.
 */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <errno.h>
#include <math.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "fc.h"

#if !FC_HAS_PID_TERMS
#error "servo_udp records the PID terms: export a pid or fuzzy coupling"
#endif

enum { SAMPLE_SIZE = 32, COMMAND_SIZE = 28, KIND_SAMPLE = 1, KIND_COMMAND = 2,
       FLAG_ESTOP = 1, VERSION = 1 };

/* ------------------------------------------------------------------ wire format */
static uint32_t crc32_ieee(const unsigned char *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int b;
    for (i = 0; i < n; ++i) {
        c ^= p[i];
        for (b = 0; b < 8; ++b) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

static void put_u16(unsigned char *p, uint16_t v) { p[0] = (unsigned char)v; p[1] = (unsigned char)(v >> 8); }
static void put_u32(unsigned char *p, uint32_t v)
{
    int i;
    for (i = 0; i < 4; ++i) p[i] = (unsigned char)(v >> (8 * i));
}
static void put_u64(unsigned char *p, uint64_t v)
{
    int i;
    for (i = 0; i < 8; ++i) p[i] = (unsigned char)(v >> (8 * i));
}
static uint32_t get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static uint64_t get_u64(const unsigned char *p) { return (uint64_t)get_u32(p) | ((uint64_t)get_u32(p + 4) << 32); }
static float get_f32(const unsigned char *p)
{
    uint32_t u = get_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

typedef struct sample {
    uint32_t seq;
    uint64_t t_ns;     /* device timestamp (CLOCK_MONOTONIC of this host, ns) */
    double x, force;   /* rad, N*m */
} sample;

/* decode one datagram; 1 if it is a valid sample */
static int decode_sample(const unsigned char *d, ssize_t n, sample *out)
{
    if (n != SAMPLE_SIZE || memcmp(d, "FZCP", 4) != 0 || d[4] != VERSION || d[5] != KIND_SAMPLE)
        return 0;
    if (crc32_ieee(d, SAMPLE_SIZE - 4) != get_u32(d + SAMPLE_SIZE - 4)) return 0;
    out->seq = get_u32(d + 8);
    out->t_ns = get_u64(d + 12);
    out->x = get_f32(d + 20);
    out->force = get_f32(d + 24);
    return 1;
}

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static uint32_t cmd_seq = 0;

static void send_command(int fd, double torque, uint16_t flags)
{
    unsigned char b[COMMAND_SIZE];
    float f = (float)torque;
    uint32_t u;
    memcpy(b, "FZCP", 4);
    b[4] = VERSION;
    b[5] = KIND_COMMAND;
    put_u16(b + 6, flags);
    put_u32(b + 8, ++cmd_seq);
    put_u64(b + 12, now_ns());
    memcpy(&u, &f, sizeof u);
    put_u32(b + 20, u);
    put_u32(b + 24, crc32_ieee(b, COMMAND_SIZE - 4));
    (void)send(fd, b, sizeof b, 0);
}

/* newer in serial-number arithmetic (RFC 1982) */
static int newer(uint32_t seq, uint32_t last) { uint32_t d = seq - last; return d != 0u && d < 0x80000000u; }

/* drain the socket: the newest valid sample (a non-finite one wins); counts drops */
static int drain(int fd, sample *latest, int *have, long *drops)
{
    unsigned char buf[256];
    int got = 0, bad_kept = 0;
    for (;;) {
        sample s;
        ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n < 0) break;
        if (!decode_sample(buf, n, &s) || (*have && !newer(s.seq, latest->seq))) {
            ++*drops;
            continue;
        }
        if (bad_kept && isfinite(s.x) && isfinite(s.force)) {
            latest->seq = s.seq;   /* keep the NaN sample, but remember the sequence */
            continue;
        }
        *latest = s;
        *have = 1;
        got = 1;
        bad_kept = !(isfinite(s.x) && isfinite(s.force));
    }
    return got;
}

/* ------------------------------------------------------------------ recording */
typedef struct row {
    long tick;
    double wall_t, sample_age, x_r, x_i, f_h, f_i, torque, p, i, d, delta, velocity;
    long seq;
    int fresh;
    unsigned fault;
} row;

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; ++s) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c == '\n') fputs("\\n", f);
        else if (c == '\t') fputs("\\t", f);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    long n;
    char *buf;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); buf = NULL; }
    if (buf) buf[n] = '\0';
    fclose(f);
    return buf;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ------------------------------------------------------------------ main */
typedef struct options {
    const char *device, *scenario, *record, *name;
    double amplitude, step_time, duration, rate, device_timeout;
    int cpu, realtime;
} options;

static int parse(int argc, char **argv, options *o)
{
    int i;
    o->device = o->scenario = o->record = NULL;
    o->name = "scenario";
    o->amplitude = 1.744;
    o->step_time = 0.0;
    o->duration = 3.0;
    o->rate = 1.0 / FC_T;
    o->device_timeout = 1.0;
    o->cpu = -1;
    o->realtime = 0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--realtime")) { o->realtime = 1; continue; }
        if (!v) { fprintf(stderr, "error: %s needs a value\n", a); return 0; }
        ++i;
        if (!strcmp(a, "--device")) o->device = v;
        else if (!strcmp(a, "--scenario")) o->scenario = v;
        else if (!strcmp(a, "--record")) o->record = v;
        else if (!strcmp(a, "--name")) o->name = v;
        else if (!strcmp(a, "--amplitude")) o->amplitude = atof(v);
        else if (!strcmp(a, "--step-time")) o->step_time = atof(v);
        else if (!strcmp(a, "--duration")) o->duration = atof(v);
        else if (!strcmp(a, "--rate")) o->rate = atof(v);
        else if (!strcmp(a, "--device-timeout")) o->device_timeout = atof(v);
        else if (!strcmp(a, "--cpu")) o->cpu = atoi(v);
        else { fprintf(stderr, "error: unknown option %s\n", a); return 0; }
    }
    if (!o->device || !o->scenario || !o->record) {
        fprintf(stderr, "error: --device HOST:PORT, --scenario FILE and --record FILE are needed\n");
        return 0;
    }
    if (fabs(o->rate * FC_T - 1.0) > 1e-9) {
        fprintf(stderr, "error: --rate %g Hz: the exported coupling was tuned for %g Hz "
                        "(re-export the scenario at the rate you run)\n", o->rate, 1.0 / FC_T);
        return 0;
    }
    return 1;
}

static int open_socket(const char *hostport)
{
    char host[64];
    const char *colon = strrchr(hostport, ':');
    struct sockaddr_in a;
    int fd;
    size_t n;
    if (!colon || (n = (size_t)(colon - hostport)) >= sizeof host) return -1;
    memcpy(host, hostport, n);
    host[n] = '\0';
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)atoi(colon + 1));
    if (inet_pton(AF_INET, host, &a.sin_addr) != 1) return -1;
    fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a) != 0) return -1;
    return fd;
}

static const char *enter_realtime(const options *o)
{
    static char note[128];
    note[0] = '\0';
    if (o->cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(o->cpu, &set);
        if (sched_setaffinity(0, sizeof set, &set) != 0) strcat(note, "cpu refused; ");
    }
    if (o->realtime) {
        struct sched_param sp;
        sp.sched_priority = 80;
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) strcat(note, "SCHED_FIFO refused");
        else strcat(note, "SCHED_FIFO");
    }
    return note;
}

static void write_recording(const options *o, const char *toml, const row *rows, long n,
                            long drops, long skipped, const char *ended, const fc_state *s,
                            const char *rt, double *jit, long njit)
{
    FILE *f = fopen(o->record, "w");
    double med = 0.0, p99 = 0.0, mx = 0.0;
    long k;
    if (!f) { perror(o->record); return; }
    fputs("# fuzzycoupling: servo recording\n# version: c-servo_udp\n", f);
    fprintf(f, "# scenario: %s\n# rate: %.17g\n# device: udp://%s\n", o->name, o->rate, o->device);
    fprintf(f, "# coupling: %s (exported C, fc_guarded_step)\n# scenario_toml: ", FC_COUPLING);
    json_string(f, toml);
    fputs("\ntick,t,wall_t,seq,sample_age,fresh,x_r,x_i,f_h,f_i,torque,p,i,d,delta,velocity,fault\n", f);
    for (k = 0; k < n; ++k) {
        const row *r = &rows[k];
        fprintf(f, "%ld,%.17g,%.17g,%ld,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                   "%.17g,%.17g,%.17g,%u\n", r->tick, (double)r->tick / o->rate, r->wall_t,
                r->seq, r->sample_age, r->fresh, r->x_r, r->x_i, r->f_h, r->f_i, r->torque,
                r->p, r->i, r->d, r->delta, r->velocity, r->fault);
    }
    if (njit > 0) {
        qsort(jit, (size_t)njit, sizeof *jit, cmp_double);
        med = jit[njit / 2];
        p99 = jit[(long)(0.99 * (double)(njit - 1))];
        mx = jit[njit - 1];
    }
    fprintf(f, "# records: %ld\n# dropped: 0\n# summary: {\"ended\": \"%s\", \"fault\": %u, "
               "\"fault_tick\": %ld, \"peak_torque\": %.17g, \"clamped_ticks\": %ld, "
               "\"packet_drops\": {\"total\": %ld}, \"timing\": {\"ticks\": %ld, "
               "\"skipped\": %ld, \"period_error_us\": {\"median\": %.6g, \"p99\": %.6g, "
               "\"max\": %.6g}}, \"realtime\": \"%s\"}\n",
            n, ended, s->fault_bits, s->fault_bits ? s->fault_tick : -1L, s->peak, s->clamped,
            drops, n, skipped, med * 1e6, p99 * 1e6, mx * 1e6, rt);
    fclose(f);
    fprintf(stderr, "jitter |period error| at %g Hz: median %.3g us, p99 %.3g us, max %.3g us; "
                    "%ld ticks, %ld skipped, ended: %s\n", o->rate, med * 1e6, p99 * 1e6,
            mx * 1e6, n, skipped, ended);
}

int main(int argc, char **argv)
{
    options o;
    fc_state s;
    sample latest;
    int have = 0, fd;
    long drops = 0, n_ticks, k, nrows = 0, skipped = 0, njit = 0;
    uint32_t last_seq = 0;
    uint64_t period_ns, t0, last_fresh_ns, prev_start = 0, timeout_ns;
    row *rows;
    double *jit;
    char *toml;
    const char *rt, *ended = "duration";
    struct pollfd pfd;

    if (!parse(argc, argv, &o)) return 2;
    toml = read_file(o.scenario);
    if (!toml) { perror(o.scenario); return 2; }
    fd = open_socket(o.device);
    if (fd < 0) { fprintf(stderr, "error: --device %s: not an IPv4 HOST:PORT\n", o.device); return 2; }
    n_ticks = (long)floor(o.duration * o.rate + 0.5);
    period_ns = (uint64_t)floor(1e9 / o.rate + 0.5);
    timeout_ns = (uint64_t)(o.device_timeout * 1e9);
    rows = malloc((size_t)n_ticks * sizeof *rows);   /* all allocation before tick 0 */
    jit = malloc((size_t)n_ticks * sizeof *jit);
    if (!rows || !jit) { fputs("error: out of memory\n", stderr); return 2; }
    memset(rows, 0, (size_t)n_ticks * sizeof *rows);
    fc_init(&s);
    rt = enter_realtime(&o);

    send_command(fd, 0.0, 0);   /* hello: the device streams to the last commander */
    pfd.fd = fd;
    pfd.events = POLLIN;
    if (poll(&pfd, 1, 2000) <= 0) { fputs("error: no sample within 2 s\n", stderr); return 4; }
    drain(fd, &latest, &have, &drops);
    if (!have) { fputs("error: no valid sample\n", stderr); return 4; }
    last_seq = latest.seq;
    if (!(isfinite(latest.x) && isfinite(latest.force))) fc_latch(&s, FC_FAULT_SAMPLE_NOT_FINITE);

    printf("running %g Hz\n", o.rate);
    fflush(stdout);
    t0 = now_ns();
    last_fresh_ns = t0;
    for (k = 0; k < n_ticks; ++k) {
        uint64_t deadline = t0 + (uint64_t)k * period_ns, start, sent;
        struct timespec ts;
        int fresh;
        double x_r, tau;
        row *r;
        ts.tv_sec = (time_t)(deadline / 1000000000u);
        ts.tv_nsec = (long)(deadline % 1000000000u);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
        }
        start = now_ns();
        if (start > deadline + period_ns) {   /* a stall: skip to the current tick */
            long late = (long)((start - t0) / period_ns);
            skipped += late - k;
            fc_skip_ticks(&s, late - k);
            k = late;
            if (k >= n_ticks) break;
        }
        if (prev_start) jit[njit++] = fabs((double)(start - prev_start) - (double)period_ns) * 1e-9;
        prev_start = start;
        drain(fd, &latest, &have, &drops);
        fresh = latest.seq != last_seq;
        if (fresh) {
            last_seq = latest.seq;
            last_fresh_ns = start;
        } else if (start - last_fresh_ns > timeout_ns) {
            ended = "device lost";
            break;
        }
        if (!isfinite(latest.force)) fc_latch(&s, FC_FAULT_SAMPLE_NOT_FINITE);
        x_r = (double)k / o.rate >= o.step_time ? o.amplitude : 0.0;
        tau = fc_guarded_step(&s, x_r, latest.x, fresh);
        send_command(fd, tau, 0);
        sent = now_ns();
        r = &rows[nrows++];
        r->tick = k;
        r->wall_t = (double)(start - t0) * 1e-9;
        r->seq = (long)latest.seq;
        r->sample_age = ((double)sent - (double)latest.t_ns) * 1e-9;
        r->fresh = fresh;
        r->x_r = x_r;
        r->x_i = latest.x;
        r->f_h = latest.force;
        r->f_i = s.coupling_out;
        r->torque = tau;
        r->p = s.p;
        r->i = s.i;
        r->d = s.d;
        r->delta = s.delta;
        r->velocity = s.velocity;
        r->fault = s.fault_bits;
    }
    send_command(fd, 0.0, FLAG_ESTOP);   /* E-stop: three zero-torque commands */
    send_command(fd, 0.0, FLAG_ESTOP);
    send_command(fd, 0.0, FLAG_ESTOP);
    write_recording(&o, toml, rows, nrows, drops, skipped, ended, &s, rt, jit, njit);
    close(fd);
    free(rows);
    free(jit);
    free(toml);
    return strcmp(ended, "duration") ? 4 : (s.fault_bits ? 3 : 0);
}

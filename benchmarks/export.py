"""The exported C coupling: ``python -m benchmarks export``.

1. ns per ``fc_step`` of the paper's fuzzy coupling (``paper_exp1_fuzzy``), timed
   inside C (``clock_gettime(CLOCK_MONOTONIC)`` around each call of a compiled
   harness; the clock's own cost is measured and shown), beside the Python
   controller's ``step`` (the numba kernel behind ``build_coupling``) on the same
   inputs in the same run.  Inputs keep the fuzzy engine active (outside the dead
   zone) on most ticks.  Target: C median <= 300 ns.
2. Jitter of ``examples/c/servo_udp.c`` against ``fuzzycoupling device serve`` over
   loopback at 1 kHz and 10 kHz (the scenario exported at each rate; SCHED_FIFO and
   one CPU each where permitted): |period error| between consecutive tick starts,
   median, p99 and max, and skipped ticks (host stalls), ``FUZZYCOUPLING_BENCH_SECONDS``
   (default 3) s each.
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from fuzzycoupling.export import export_c, export_scenario
from fuzzycoupling.export.c import CFLAGS
from fuzzycoupling.sim import build_coupling, load_scenario, shipped_scenario_text

N_CALLS = 200_000
ROOT = Path(__file__).resolve().parents[1]

HARNESS = r"""
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fc.h"

static long long ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

int main(int argc, char **argv)
{
    long n = atol(argv[1]), k, active = 0;
    double *x = malloc(2 * (size_t)n * sizeof *x), sink = 0.0;
    long long *dt = malloc((size_t)n * sizeof *dt);
    FILE *f = fopen(argv[2], "rb");
    fc_state s;
    (void)argc;
    if (!x || !dt || !f || fread(x, sizeof *x, 2 * (size_t)n, f) != 2 * (size_t)n) return 1;
    fclose(f);
    fc_init(&s);
    for (k = 0; k < n; ++k) {       /* warm-up pass: caches, branch predictors */
        sink += fc_step(&s, x[2 * k], x[2 * k + 1]);
        active += s.f != 0.0;
    }
    fc_reset(&s);
    for (k = 0; k < n; ++k) {
        long long t0 = ns();
        sink += fc_step(&s, x[2 * k], x[2 * k + 1]);
        dt[k] = ns() - t0;
    }
    {
        long long c0 = ns(), c1 = ns();
        printf("%lld %ld %.17g\n", c1 - c0, active, sink);
    }
    f = fopen(argv[3], "wb");
    fwrite(dt, sizeof *dt, (size_t)n, f);
    fclose(f);
    return 0;
}
"""


def _inputs(n: int) -> np.ndarray:
    """(n, 2) rows x_r, x_i (rad): the 1.744 rad step held, the device oscillating
    around it with errors and rates beyond the dead zone."""
    rng = np.random.default_rng(0)
    t = np.arange(n) * 1e-3
    x_r = 1.744 + 0.2 * np.sin(2 * np.pi * 0.5 * t)
    x_i = x_r - 0.6 * np.sin(2 * np.pi * 1.7 * t) - rng.normal(0, 1e-3, n)
    return np.stack([x_r, x_i], axis=1)


def _cc() -> str:
    cc = shutil.which("cc")
    if cc is None:
        raise SystemExit("benchmark export needs a C compiler (cc)")
    return cc


def _c_step_ns(tmp: Path, X: np.ndarray, flags: list[str]
               ) -> tuple[np.ndarray, float, float]:
    """Per-call ns of fc_step in C built with ``flags``, the clock-pair overhead, the
    active fraction."""
    sc = load_scenario("paper_exp1_fuzzy")
    export_scenario(sc, prefix="fc").write(tmp / "fc")
    (tmp / "harness.c").write_text(HARNESS, encoding="utf-8")
    exe = tmp / "harness"
    subprocess.run([_cc(), *flags, f"-I{tmp / 'fc'}", str(tmp / "harness.c"),
                    str(tmp / "fc" / "fc.c"), "-lm", "-o", str(exe)], check=True)
    X.astype(np.float64).tofile(tmp / "in.bin")
    out = subprocess.run([str(exe), str(len(X)), str(tmp / "in.bin"), str(tmp / "out.bin")],
                         check=True, capture_output=True, text=True).stdout.split()
    return (np.fromfile(tmp / "out.bin", dtype=np.int64), float(out[0]),
            int(out[1]) / len(X))


def _python_step_ns(X: np.ndarray) -> np.ndarray:
    c = build_coupling(load_scenario("paper_exp1_fuzzy"))
    rows = X.tolist()
    for a, b in rows[:2000]:
        c.step(a, b)
    c.reset()
    clock = time.perf_counter_ns
    out = np.empty(len(rows), dtype=np.int64)
    step = c.step
    for n, (a, b) in enumerate(rows):
        t0 = clock()
        step(a, b)
        out[n] = clock() - t0
    return out


def _jitter(tmp: Path, rate: float, seconds: float) -> dict[str, str]:
    """Run the C servo at ``rate`` against device serve; its jitter line."""
    scen = tmp / f"exp1_{int(rate)}.toml"
    text = shipped_scenario_text("reproduce_exp1_adaptive").replace("period = 0.001",
                                                            f"period = {1.0 / rate!r}")
    scen.write_text(text + "\n[safety]\nramp_time = 0.0\nwatchdog_periods = 1000\n"
                    "device_timeout = 2.0\n", encoding="utf-8")
    out = tmp / f"fc{int(rate)}"
    export_c(scen, out, prefix="fc")
    exe = tmp / f"servo{int(rate)}"
    subprocess.run([_cc(), *CFLAGS.split(), f"-I{out}", str(ROOT / "examples" / "c" /
                                                          "servo_udp.c"),
                    str(out / "fc.c"), "-lm", "-o", str(exe)], check=True)
    cli = [sys.executable, "-c", "from fuzzycoupling.cli import main; main()"]
    cpus = sorted(os.sched_getaffinity(0))
    srv = subprocess.Popen([*cli, "device", "serve", "--udp", "0", "--scenario", str(scen),
                            "--duration", str(seconds + 20), "--realtime", "--cpu",
                            str(cpus[0])], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        assert srv.stdout is not None
        ready, _, _ = select.select([srv.stdout], [], [], 30.0)
        if not ready:
            raise RuntimeError("device server did not start")
        addr = srv.stdout.readline().split()[2]   # "listening udp HOST:PORT"
        res = subprocess.run([str(exe), "--device", addr, "--scenario", str(scen),
                              "--record", str(tmp / f"rec{int(rate)}.csv"), "--duration",
                              str(seconds), "--realtime", "--cpu", str(cpus[-1])],
                             capture_output=True, text=True, timeout=seconds + 30)
    finally:
        srv.terminate()
        srv.communicate(timeout=15)
    line = [ln for ln in res.stderr.splitlines() if ln.startswith("jitter")]
    return {"rate": f"{rate:g} Hz", "line": line[0] if line else res.stderr.strip()}


def main() -> None:
    X = _inputs(N_CALLS)
    console = Console()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        c_ns, clock_ns, active = _c_step_ns(tmp, X, CFLAGS.split())
        c3_ns, _, _ = _c_step_ns(tmp, X, [*CFLAGS.split(), "-O3", "-march=native"])
        py_ns = _python_step_ns(X)
        table = Table(title=f"export: one tick of the paper's fuzzy coupling "
                            f"(paper_exp1_fuzzy), {N_CALLS} calls, same inputs")
        for col in ("call", "median ns", "p99 ns", "mean ns", "max ns"):
            table.add_column(col, justify="right" if col != "call" else "left")
        for name, ns in ((f"C fc_step (timed in C; clock pair {clock_ns:.0f} ns "
                          "included)", c_ns),
                         ("C fc_step, -O3 -march=native (no contraction: same doubles)",
                          c3_ns),
                         ("Python build_coupling(...).step (numba kernel)", py_ns)):
            table.add_row(name, f"{np.median(ns):.0f}", f"{np.percentile(ns, 99):.0f}",
                          f"{ns.mean():.0f}", f"{ns.max():.0f}")
        console.print(table)
        med = float(np.median(c_ns))
        console.print(f"fuzzy engine active (f != 0) on {active:.0%} of the ticks; target "
                      f"C median <= 300 ns: {'met' if med <= 300 else 'NOT met'} "
                      f"({med:.0f} ns; {np.median(py_ns) / med:.0f}x faster than Python)")
        seconds = float(os.environ.get("FUZZYCOUPLING_BENCH_SECONDS", "3"))
        for rate in (1000.0, 10000.0):
            r = _jitter(tmp, rate, seconds)
            console.print(f"C servo_udp at {r['rate']}: {r['line']}")


if __name__ == "__main__":
    main()

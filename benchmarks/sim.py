"""Simulator speed: a 10 s, 1 kHz scenario (paper experiment 1's device: Coulomb
friction, encoder and force quantization), one at a time and in batches recording
x_r and x_i (what a sweep's IAE and stability criterion need), with the fuzzy coupling,
PID alone and the null coupling; beside a plain Python loop (the peer) and beside the
previous simulator, all measured in the same run.

The previous simulator is measured in a subprocess when ``FUZZYCOUPLING_BASELINE``
names a Python interpreter whose ``fuzzycoupling`` is the previous version (e.g. the
main checkout's venv); the subprocess runs this file's own measurement.

Targets (one core): fuzzy >= 4,000,000 and PID >= 8,000,000 scenario-steps/s; one
scenario <= 50 ms.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

N_BATCH = 2_000
CHUNK = 1_000  # scenarios per simulate_signals call (2 x 10,001 samples each)
SIGNALS = ("x_r", "x_i")
KINDS = ("fuzzy", "pid", "none")
TARGETS = {"fuzzy": ">= 4,000,000", "pid": ">= 8,000,000", "none": ""}


def _scenario(kind: str):  # type: ignore[no-untyped-def]
    from fuzzycoupling.sim import load_scenario

    return load_scenario("paper_exp1_fuzzy").with_values(sim__duration=10.0,
                                                         coupling__type=kind)


def measure() -> dict[str, float]:
    """Scenario-steps/s of each batch kind and the single-run time (s), best of two."""
    from fuzzycoupling.sim import simulate, simulate_signals

    out: dict[str, float] = {}
    s = _scenario("fuzzy")
    simulate(s)  # compile / load the cache
    out["single"] = min(_timed(lambda: simulate(s)) for _ in range(5))
    for kind in KINDS:
        s = _scenario(kind)
        scen = [s.with_values(coupling__K=0.5 + 3.0 * i / N_BATCH,
                              coupling__dead_zone=0.05 + 0.1 * (i % 7) / 7)
                for i in range(N_BATCH)]
        simulate_signals(scen[:2], SIGNALS)
        best = min(_batch_time(scen) for _ in range(2))
        out[kind] = N_BATCH * s.sim.n_steps / best
    return out


def _python_loop(seconds: float) -> float:
    """The fuzzy loop in plain Python (ideal sensors, no friction events): s per step."""
    from fuzzycoupling.coupling import FuzzyCoupling
    from fuzzycoupling.fuzzy import paper_engine
    from fuzzycoupling.models import discretize

    s = _scenario("fuzzy")
    c = s.coupling
    T = s.sim.period
    fc = FuzzyCoupling(c.K, c.B, c.Ki, T, engine=paper_engine(c.dead_zone),
                       negative_engine=paper_engine(c.dead_zone, reference_sign=-1),
                       error_scale=c.error_scale, rate_scale=c.rate_scale,
                       weight_gain=c.weight_gain)
    op = s.operator
    plant = s.device.plant(extra_inertia=op.mass * op.radius**2)
    Phi, Gam = discretize(plant, T)
    p00, p01, p10, p11 = Phi.ravel().tolist()
    g0, g1 = Gam.ravel().tolist()
    lim = s.device.torque_limit
    n = round(seconds / T)
    x = v = 0.0
    t0 = time.perf_counter()
    for _ in range(n):
        f = fc.step(1.744, x)
        u = min(max(f, -lim), lim)
        x, v = p00 * x + p01 * v + g0 * u, p10 * x + p11 * v + g1 * u
    return (time.perf_counter() - t0) / n


def _baseline() -> dict[str, float] | None:
    python = os.environ.get("FUZZYCOUPLING_BASELINE")
    if not python:
        return None
    code = "import json, benchmarks.sim as b; print(json.dumps(b.measure()))"
    done = subprocess.run([python, "-c", code], cwd=Path(__file__).resolve().parents[1],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        print(f"baseline failed: {done.stderr.strip()[-400:]}", file=sys.stderr)
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main() -> None:
    from rich.console import Console
    from rich.table import Table

    ours = measure()
    before = _baseline()
    ours_again = measure()  # after the baseline, so load drift shows in both
    for key in ours:
        ours[key] = min(ours[key], ours_again[key]) if key == "single" \
            else max(ours[key], ours_again[key])
    steps = _scenario("fuzzy").sim.n_steps
    py_step = _python_loop(1.0)
    table = Table(title="Simulator: 10 s at 1 kHz, x_r and x_i recorded (one core)")
    for col in ("run", "scenario-steps/s", "previous", "speed-up", "target"):
        table.add_column(col, justify="left" if col == "run" else "right")
    for kind in KINDS:
        prev = before[kind] if before else None
        table.add_row(f"simulate_signals ({N_BATCH:,}), {kind}", f"{ours[kind]:,.0f}",
                      f"{prev:,.0f}" if prev else "-",
                      f"{ours[kind] / prev:.2f}x" if prev else "-", TARGETS[kind])
    prev_single = before["single"] if before else None
    table.add_row("simulate (1 scenario, fuzzy)", f"{ours['single'] * 1e3:.1f} ms",
                  f"{prev_single * 1e3:.1f} ms" if prev_single else "-",
                  f"{prev_single / ours['single']:.2f}x" if prev_single else "-", "<= 50 ms")
    table.add_row("plain Python loop, fuzzy (peer)", f"{1 / py_step:,.0f}",
                  f"{py_step * steps * 1e3:.0f} ms / run", "", "")
    Console().print(table)
    if before is None:
        print("previous: set FUZZYCOUPLING_BASELINE to the previous version's python "
              "to measure it in this run")


def _batch_time(scen: list) -> float:  # type: ignore[type-arg]
    from fuzzycoupling.sim import simulate_signals

    t0 = time.perf_counter()
    for i in range(0, len(scen), CHUNK):
        simulate_signals(scen[i:i + CHUNK], SIGNALS)
    return time.perf_counter() - t0


def _timed(fn: object) -> float:
    t0 = time.perf_counter()
    fn()  # type: ignore[operator]
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()

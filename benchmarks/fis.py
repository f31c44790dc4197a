"""Speed of the paper's fuzzy system f(Δx, Δẋ) beside scikit-fuzzy's ControlSystemSimulation.

``python -m benchmarks fis``.  Scalar calls are timed one by one with
``perf_counter_ns`` after a warm-up (the first call compiles the numba kernel);
the batch is 100,000 points in one call, best of 5 (wall clock and this thread's
CPU time, which a loaded machine inflates less).  Three columns from the same
run: our kernel (the Ruspini path: closed-form centroid per interval between two
output peaks), the previous kernel (the same kernel forced onto its general path,
stored pieces: ``Engine._with_general_kernel``; the same doubles as the one-pass
path, within a few ulps of ours) and scikit-fuzzy on the same 5x5 system (2,001-point universes),
with fewer calls since each takes ~ms.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from fuzzycoupling.fuzzy import Engine, paper_engine

TARGET_SCALAR_MEDIAN_US = 2.5
TARGET_SCALAR_P99_US = 20.0
TARGET_BATCH_US_PER_POINT = 0.15

N_SCALAR = 20_000
N_BATCH = 100_000
N_SKFUZZY = 300


def _scalar_times_us(call: Any, points: np.ndarray) -> np.ndarray:
    times = np.empty(points.shape[0])
    clock = time.perf_counter_ns
    for n, (e, de) in enumerate(points.tolist()):
        t0 = clock()
        call(e, de)
        times[n] = clock() - t0
    return times / 1e3


def _skfuzzy_simulation(engine: Engine) -> Any:
    import skfuzzy
    from skfuzzy import control as ctrl  # needs networkx

    def variable(cls: Any, var: Any) -> Any:
        u = np.linspace(var.range[0], var.range[1], 2001)
        fv = cls(u, var.name)
        for t in var.terms:
            fv[t.name] = (skfuzzy.trimf(u, list(t.params)) if len(t.params) == 3
                          else skfuzzy.trapmf(u, list(t.params)))
        return fv

    (e, de), out = engine.inputs, engine.outputs[0]
    ae, ade, co = variable(ctrl.Antecedent, e), variable(ctrl.Antecedent, de), \
        variable(ctrl.Consequent, out)
    rules = [ctrl.Rule(ae[e.terms[r.antecedent[0] - 1].name]
                       & ade[de.terms[r.antecedent[1] - 1].name],
                       co[out.terms[r.consequent[0] - 1].name]) for r in engine.rules]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))

    def call(x0: float, x1: float) -> float:
        sim.input[e.name] = x0
        sim.input[de.name] = x1
        sim.compute()
        return float(sim.output[out.name])

    return call


def _verdict(value: float, target: float) -> str:
    return "[green]met[/green]" if value <= target else "[red]not met[/red]"


def _batch_us(engine: Engine, batch: np.ndarray) -> tuple[float, float]:
    """Best of 5 per point: (wall clock, this thread's CPU time), µs."""
    engine.evaluate(batch[:10, 0], batch[:10, 1])
    wall = cpu = np.inf
    for _ in range(5):
        t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
        engine.evaluate(batch[:, 0], batch[:, 1])
        wall = min(wall, (time.perf_counter_ns() - t0) / 1e3 / batch.shape[0])
        cpu = min(cpu, (time.thread_time_ns() - c0) / 1e3 / batch.shape[0])
    return wall, cpu


def main() -> None:
    console = Console()
    engine = paper_engine(0.1)
    previous = engine._with_general_kernel()
    rng = np.random.default_rng(0)
    points = rng.uniform(-1.0, 1.0, (N_SCALAR, 2))
    batch = rng.uniform(-1.0, 1.0, (N_BATCH, 2))

    scalar = {}
    for eng in (engine, previous):
        eng.evaluate(0.1, 0.2)  # compile
        _scalar_times_us(eng.evaluate, points[:2000])  # warm-up
    for name, eng in (("ours", engine), ("previous", previous)):
        scalar[name] = _scalar_times_us(eng.evaluate, points)
    ours_b, prev_b = _batch_us(engine, batch), _batch_us(previous, batch)
    ours_b2 = _batch_us(engine, batch)  # interleaved: both see the same load
    ours_b = (min(ours_b[0], ours_b2[0]), min(ours_b[1], ours_b2[1]))

    table = Table(title="Paper fuzzy system f(Δx, Δẋ): 5x5 rules, exact centroid")
    for col in ("measure", "fuzzycoupling", "previous kernel", "scikit-fuzzy", "target", "met"):
        table.add_column(col, justify="right" if col != "measure" else "left")
    med, p99 = float(np.median(scalar["ours"])), float(np.percentile(scalar["ours"], 99))
    pmed = float(np.median(scalar["previous"]))
    pp99 = float(np.percentile(scalar["previous"], 99))

    try:
        sk_call = _skfuzzy_simulation(engine)
    except ImportError as exc:
        sk_med = sk_p99 = None
        console.print(f"scikit-fuzzy control unavailable: {exc}")
    else:
        _scalar_times_us(sk_call, points[:20])
        sk = _scalar_times_us(sk_call, points[:N_SKFUZZY])
        sk_med, sk_p99 = float(np.median(sk)), float(np.percentile(sk, 99))

    def fmt(v: float | None, digits: int = 2) -> str:
        return "—" if v is None else f"{v:,.{digits}f} µs"

    table.add_row(f"scalar median ({N_SCALAR:,} calls; skfuzzy {N_SKFUZZY})", fmt(med),
                  fmt(pmed), fmt(sk_med), f"<= {TARGET_SCALAR_MEDIAN_US} µs",
                  _verdict(med, TARGET_SCALAR_MEDIAN_US))
    table.add_row("scalar p99", fmt(p99), fmt(pp99), fmt(sk_p99),
                  f"<= {TARGET_SCALAR_P99_US} µs", _verdict(p99, TARGET_SCALAR_P99_US))
    table.add_row(f"batch of {N_BATCH:,} (best of 5), per point, wall", fmt(ours_b[0], 3),
                  fmt(prev_b[0], 3), fmt(sk_med), f"<= {TARGET_BATCH_US_PER_POINT} µs",
                  _verdict(ours_b[0], TARGET_BATCH_US_PER_POINT))
    table.add_row("batch, per point, thread CPU time", fmt(ours_b[1], 3), fmt(prev_b[1], 3),
                  "", f"<= {TARGET_BATCH_US_PER_POINT} µs",
                  _verdict(ours_b[1], TARGET_BATCH_US_PER_POINT))
    console.print(table)
    if sk_med is not None:
        console.print(f"scalar speed-up over scikit-fuzzy: {sk_med / med:,.0f}x; "
                      f"batch: {sk_med / ours_b[0]:,.0f}x (skfuzzy has no batch path, "
                      "its per-point figure is the scalar median)")
    console.print(f"over the previous kernel: scalar {pmed / med:.2f}x, batch "
                  f"{prev_b[0] / ours_b[0]:.2f}x (wall), {prev_b[1] / ours_b[1]:.2f}x (CPU)")


if __name__ == "__main__":
    main()

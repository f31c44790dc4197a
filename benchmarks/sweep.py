"""Sweep speed and ``--workers`` scaling: a 16 × 16 grid over (K, dead zone) of the
paper's experiment 2 with the fuzzy coupling (256 runs of 5 s at 1 kHz, chunks of 16,
metrics on), written to a results folder as ``fuzzycoupling sweep`` does.

Rows: ``workers=1`` (one process), the default (every core; local fork-ed worker
processes) and the peer, a process-based Dask ``LocalCluster`` of as many one-thread
workers, started for the sweep as the default pool is (its start-up counted, as a
user who starts one for the sweep pays it).  Best of ``REPEAT`` alternating runs; the
results files are compared byte for byte.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from rich.console import Console
from rich.table import Table

from benchmarks.zwidth import load_note
from fuzzycoupling.analysis import default_workers, parse_sweep, run_sweep

N = 16
REPEAT = 2
SWEEP = {
    "scenario": "paper_exp2_fuzzy", "method": "grid", "chunk_size": 16,
    "parameters": {"coupling.K": {"start": 0.2, "stop": 4.0, "num": N},
                   "coupling.dead_zone": {"start": 0.0, "stop": 0.5, "num": N}},
}


def main() -> None:
    from distributed import Client, LocalCluster

    s = parse_sweep(SWEEP)
    spec = type(s)(scenario=s.scenario.with_values(sim__duration=5.0), method=s.method,
                   keys=s.keys, points=s.points, chunk_size=s.chunk_size,
                   criterion=s.criterion)
    n = default_workers()
    steps = len(spec.points) * spec.scenario.sim.n_steps
    load = os.getloadavg()
    best: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        small = type(spec)(scenario=spec.scenario, method=spec.method, keys=spec.keys,
                           points=spec.points[:2], chunk_size=2, criterion=spec.criterion)
        run_sweep(small, root / "warm", workers=1, progress=False, maps=False)
        k = [0]

        def sweep(name: str, **kw: object) -> Callable[[], None]:
            def f() -> None:
                k[0] += 1
                run_sweep(spec, root / f"{name}{k[0]}", progress=False, maps=False,
                          **kw)  # type: ignore[arg-type]
                (root / f"{name}{k[0]}" / "results.csv").replace(root / f"{name}.csv")
            return f

        def dask() -> None:
            k[0] += 1
            with LocalCluster(processes=True, n_workers=n, threads_per_worker=1,
                              dashboard_address=None) as cluster, Client(cluster) as c:
                run_sweep(spec, root / f"dask{k[0]}", scheduler=c, progress=False,
                          maps=False)
            (root / f"dask{k[0]}" / "results.csv").replace(root / "dask.csv")

        fns = {"1": sweep("w1", workers=1), "default": sweep("wd"), "dask": dask}
        best = dict.fromkeys(fns, float("inf"))
        for _ in range(REPEAT):
            for name, fn in fns.items():
                t0 = time.perf_counter()
                fn()
                best[name] = min(best[name], time.perf_counter() - t0)
        ref = (root / "w1.csv").read_bytes()
        same = [(root / f).read_bytes() == ref for f in ("wd.csv", "dask.csv")]
    table = Table(title=f"sweep {N}×{N} of paper_exp2_fuzzy, 5 s at 1 kHz "
                        f"({steps:.3g} steps; {n} cores; best of {REPEAT})")
    table.add_column("run")
    table.add_column("time (s)", justify="right")
    table.add_column("M steps/s", justify="right")
    table.add_column("vs --workers 1", justify="right")
    for name, label in (("1", "--workers 1 (one process)"),
                        ("default", f"default ({n} local workers)"),
                        ("dask", f"peer: Dask LocalCluster, {n} processes, started")):
        t = best[name]
        table.add_row(label, f"{t:.2f}", f"{steps / t / 1e6:.2f}", f"{best['1'] / t:.2f}x")
    Console().print(table)
    print(f"results.csv identical to --workers 1: default {same[0]}, Dask {same[1]}; "
          f"{load_note(load)}")


if __name__ == "__main__":
    main()

"""Z-width map speed: a 100 × 100 map of a directly rendered wall at T = 1 ms, 2 s per
point (2000 steps), on the batch simulator in one process and on every core (local
worker processes), beside the same map run point by point with ``simulate`` (measured
on a subset of points and scaled to the 10 000; the table says so).

``--workers`` scaling: the 40 × 40 map (the CLI's default grid) with ``workers=1``
against the default (every core), best of ``REPEAT`` alternating runs, in this warm
process (the pool's start-up counted), and end to end as the CLI runs it (a fresh
process: import, kernel load, map, CSV and PNG).  Target: the default >= 1.6x faster
than ``--workers 1`` on 2 cores.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from fuzzycoupling.analysis import (
    StabilityCriterion,
    default_workers,
    zwidth_map,
    zwidth_scenario,
)
from fuzzycoupling.analysis._evaluate import apply_values
from fuzzycoupling.sim import simulate

N = 100
N_SCALING = 40
SUBSET = 300
REPEAT = 3


def _cpu() -> float:
    """CPU seconds of this process and of its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _best(fns: dict[str, Callable[[], object]], repeat: int = REPEAT,
          cpu: dict[str, float] | None = None) -> dict[str, float]:
    """Best wall time of each function over ``repeat`` rounds, run alternately (so
    a load that comes and goes hits both alike); ``cpu`` gets the CPU seconds (this
    process and its workers) of each function's best run."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(repeat):
        for name, fn in fns.items():
            c0, t0 = _cpu(), time.perf_counter()
            fn()
            t, c = time.perf_counter() - t0, _cpu() - c0
            if t < best[name]:
                best[name] = t
                if cpu is not None:
                    cpu[name] = c
    return best


def load_note(start: tuple[float, float, float]) -> str:
    """The 1-minute load average at the start and end of a measurement, beside the
    number of cores: other work on the machine takes the cores the workers need."""
    return (f"load average {start[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the "
            f"end, on {os.cpu_count()} cores (a busy machine hides the gain)")


def _cli(out: Path, workers: str | None) -> None:
    cmd = [sys.executable, "-m", "fuzzycoupling.cli", "zwidth", "--out", str(out), "--n",
           str(N_SCALING)] + ([] if workers is None else ["--workers", workers])
    subprocess.run(cmd, check=True, capture_output=True)


def scaling() -> None:
    """workers=1 against the default on the 40 × 40 map (module docstring)."""
    base = zwidth_scenario(period=1e-3, duration=2.0, device_damping=0.05)
    Ks = np.linspace(300.0 / N_SCALING, 300.0, N_SCALING)
    Bs = np.linspace(0.0, 0.1, N_SCALING)
    n = default_workers()
    zwidth_map(base, Ks[:2], Bs[:2], workers=1)  # load the kernels outside the timing
    maps: dict[str, object] = {}

    def run(workers: int | None) -> Callable[[], object]:
        def f() -> object:
            maps[str(workers)] = z = zwidth_map(base, Ks, Bs, workers=workers)
            return z
        return f

    load = os.getloadavg()
    cpu: dict[str, float] = {}
    lib = _best({"1": run(1), "default": run(None)}, cpu=cpu)
    z1, zd = maps["1"], maps["None"]
    same = bool(np.array_equal(z1.status, zd.status)  # type: ignore[attr-defined]
                and np.array_equal(z1.growth, zd.growth))  # type: ignore[attr-defined]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        cli = _best({"1": lambda: _cli(out / "w1", "1"),
                     "default": lambda: _cli(out / "wd", None)}, repeat=2)
        csv_same = (out / "w1" / "zwidth.csv").read_bytes() == \
            (out / "wd" / "zwidth.csv").read_bytes()
    table = Table(title=f"z-width map {N_SCALING}×{N_SCALING}, --workers scaling "
                        f"({n} cores; best of {REPEAT} in process, of 2 by the CLI)")
    table.add_column("run")
    table.add_column("--workers 1 (s)", justify="right")
    table.add_column(f"default, {n} workers (s)", justify="right")
    table.add_column("speed-up", justify="right")
    table.add_row("zwidth_map, warm process", f"{lib['1']:.2f}", f"{lib['default']:.2f}",
                  f"{lib['1'] / lib['default']:.2f}x")
    table.add_row("  CPU seconds (this process + workers)", f"{cpu['1']:.2f}",
                  f"{cpu['default']:.2f}", "")
    table.add_row("fuzzycoupling zwidth (CLI, fresh process)", f"{cli['1']:.2f}",
                  f"{cli['default']:.2f}", f"{cli['1'] / cli['default']:.2f}x")
    Console().print(table)
    print(f"target >= 1.6x on 2 cores; maps identical: {same}; CSV files identical: "
          f"{csv_same}; {load_note(load)}")


def main() -> None:
    base = zwidth_scenario(period=1e-3, duration=2.0, device_damping=0.05)
    Ks = np.linspace(3.0, 300.0, N)
    Bs = np.linspace(0.0, 0.1, N)
    zwidth_map(base, Ks[:2], Bs[:2], workers=1)  # compile / load the kernels
    t0 = time.perf_counter()
    z = zwidth_map(base, Ks, Bs, workers=1)
    t_batch = time.perf_counter() - t0
    t0 = time.perf_counter()
    z_all = zwidth_map(base, Ks, Bs)
    t_all = time.perf_counter() - t0
    same = bool(np.array_equal(z.status, z_all.status))
    crit = StabilityCriterion()
    rng = np.random.default_rng(0)
    idx = rng.choice(N * N, SUBSET, replace=False)
    t0 = time.perf_counter()
    agree = 0
    for i in idx:
        K, B = Ks[i // N], Bs[i % N]
        tr = simulate(apply_values(base, {"coupling.K": float(K), "coupling.B": float(B)}))
        agree += crit.assess(tr).stable == bool(z.stable[i // N, i % N])
    t_point = (time.perf_counter() - t0) * (N * N) / SUBSET
    table = Table(title=f"z-width map {N}×{N}, T = 1 ms, 2 s per point "
                        f"({N * N * 2000:.2g} steps)")
    table.add_column("method")
    table.add_column("time (s)", justify="right")
    table.add_column("points/s", justify="right")
    table.add_row("batch, one process (--workers 1)", f"{t_batch:.1f}",
                  f"{N * N / t_batch:.0f}")
    table.add_row(f"batch, every core (default, {default_workers()} workers)",
                  f"{t_all:.1f}", f"{N * N / t_all:.0f}")
    table.add_row(f"point by point (simulate; {SUBSET} points, scaled)", f"{t_point:.1f}",
                  f"{N * N / t_point:.0f}")
    Console().print(table)
    print(f"speed-up {t_point / t_batch:.1f}x (one process), {t_point / t_all:.1f}x (every "
          f"core); renderable {int(z.stable.sum())} of {N * N}; point-by-point verdicts "
          f"agree on {agree}/{SUBSET}; maps identical: {same}")
    scaling()


if __name__ == "__main__":
    main()

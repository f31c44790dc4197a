"""A new user's first run: ``python -m benchmarks coldstart``.

numba compiles the simulator on first use and caches the machine code; a user's first
command pays the compilation.  Each figure here is a fresh process with numba's cache
in a temporary folder (``NUMBA_CACHE_DIR``): *cold* starts from an empty folder,
*warm* runs again on the folder the cold run filled.

* ``fuzzycoupling run reproduce_exp1_adaptive``: cold, the time to its first line of
  output (the compile notice), and warm;
* ``fuzzycoupling reproduce``: cold and warm (``FUZZYCOUPLING_BENCH_SKIP_REPRODUCE=1``
  leaves it out: it takes minutes cold on 2 cores);
* ``fuzzycoupling scenarios list`` beside ``python -c pass``.

Peer, in the same run: python-control's first ``forced_response`` of a PID loop on the
test bed's plant (5 s at 1 kHz), cold in a fresh process: what a python-control user
pays before a first trace.  Cold figures are single runs
(``FUZZYCOUPLING_BENCH_COLD_RUNS``, default 1, the median of that many); warm ones the
median of 3.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import IO

from rich.console import Console
from rich.table import Table

TARGET_COLD_RUN_S = 15.0
TARGET_FIRST_LINE_S = 2.0
TARGET_REPRODUCE_COLD_OVER_WARM = 2.0
TARGET_LIST_OVER_BARE_S = 0.3

PEER = """
import control as ct
import numpy as np
J, b, Kp, Kd = 1e-3, 5e-3, 3.5, 0.12
plant = ct.tf([1.0], [J, b, 0.0])
pid = ct.tf([Kd, Kp], [1.0])
loop = ct.feedback(pid * plant, 1)
t = np.arange(0.0, 5.0, 1e-3)
ct.forced_response(loop, t, np.full_like(t, 0.5))
"""


def _ours() -> list[str]:
    script = Path(sys.executable).with_name("fuzzycoupling")
    if script.is_file():
        return [str(script)]
    return [sys.executable, "-c", "from fuzzycoupling.cli import main; main()"]


def _timed(cmd: list[str], cache: Path | None, cwd: Path) -> tuple[float, float]:
    """(wall time, time to the first line on stdout or stderr) of one fresh process."""
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    first: list[float] = []
    tail: list[str] = []
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)

    def watch(stream: IO[str]) -> None:
        for line in stream:
            if not first:
                first.append(time.perf_counter() - t0)
            tail[:] = [*tail[-5:], line]

    assert proc.stdout is not None and proc.stderr is not None
    threads = [threading.Thread(target=watch, args=(s,)) for s in (proc.stdout, proc.stderr)]
    for th in threads:
        th.start()
    code = proc.wait()
    dt = time.perf_counter() - t0
    for th in threads:
        th.join()
    if code != 0:
        raise RuntimeError(f"{cmd} exited {code}: {''.join(tail)}")
    return dt, (first[0] if first else dt)


def _cold_warm(cmd: list[str], tmp: Path, runs: int) -> tuple[float, float, float]:
    """Median cold time, median first-line time of the cold runs, median warm time."""
    cold, firsts = [], []
    cache = tmp / "cache-0"
    for i in range(runs):
        cache = tmp / f"cache-{i}"
        cache.mkdir()
        dt, first = _timed(cmd, cache, tmp)
        cold.append(dt)
        firsts.append(first)
    warm = [_timed(cmd, cache, tmp)[0] for _ in range(3)]
    return statistics.median(cold), statistics.median(firsts), statistics.median(warm)


def main() -> None:
    console = Console()
    ours = _ours()
    runs = max(1, int(os.environ.get("FUZZYCOUPLING_BENCH_COLD_RUNS", "1")))
    skip_reproduce = os.environ.get("FUZZYCOUPLING_BENCH_SKIP_REPRODUCE") == "1"
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        (tmp / "r").mkdir()
        run = _cold_warm([*ours, "run", "reproduce_exp1_adaptive", "--out", str(tmp / "run")],
                         tmp / "r", runs)
        rep = None
        if not skip_reproduce:
            (tmp / "p").mkdir()
            rep = _cold_warm([*ours, "reproduce", "--out", str(tmp / "rep")], tmp / "p", runs)
        bare = statistics.median(_timed([sys.executable, "-c", "pass"], None, tmp)[0]
                                 for _ in range(5))
        listing = statistics.median(_timed([*ours, "scenarios", "list"], None, tmp)[0]
                                    for _ in range(5))
        peer = statistics.median(_timed([sys.executable, "-c", PEER], None, tmp)[0]
                                 for _ in range(runs))

    def verdict(ok: bool) -> str:
        return "[green]met[/green]" if ok else "[red]not met[/red]"

    table = Table(title="First run, empty numba cache (NUMBA_CACHE_DIR in a temporary folder)")
    for col in ("command", "cold", "warm", "target", "met"):
        table.add_column(col, justify="left" if col == "command" else "right")
    table.add_row("run reproduce_exp1_adaptive", f"{run[0]:.1f} s", f"{run[2]:.1f} s",
                  f"cold ≤ {TARGET_COLD_RUN_S:g} s", verdict(run[0] <= TARGET_COLD_RUN_S))
    table.add_row("  its first line of output", f"{run[1]:.1f} s", "",
                  f"≤ {TARGET_FIRST_LINE_S:g} s", verdict(run[1] <= TARGET_FIRST_LINE_S))
    if rep is not None:
        table.add_row("reproduce", f"{rep[0]:.1f} s", f"{rep[2]:.1f} s",
                      f"cold ≤ {TARGET_REPRODUCE_COLD_OVER_WARM:g} × warm",
                      verdict(rep[0] <= TARGET_REPRODUCE_COLD_OVER_WARM * rep[2]))
    table.add_row("scenarios list", f"{listing:.2f} s", "",
                  f"python start-up + {TARGET_LIST_OVER_BARE_S:g} s",
                  verdict(listing - bare <= TARGET_LIST_OVER_BARE_S))
    table.add_row("python -c pass (start-up)", f"{bare:.2f} s", "", "", "")
    table.add_section()
    table.add_row("peer: python-control, first PID step response", f"{peer:.1f} s", "", "",
                  "")
    console.print(table)


if __name__ == "__main__":
    main()

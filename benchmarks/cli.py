"""Start-up time of the command line: ``python -m benchmarks cli``.

Each figure is the median wall time of ``FUZZYCOUPLING_BENCH_CLI_RUNS`` (default 9)
fresh processes, the commands taking turns within each round (in reverse order every
other round, each beside its previous version) so that they share the machine's load:

* ``python -c pass``, the floor every command pays;
* ``fuzzycoupling --help``, ``fuzzycoupling version``;
* ``fuzzycoupling fis eval`` of two points of the paper's system (a ``.fis`` written
  for the run) on a warm numba cache (one untimed run first).

Peers, in the same rounds: ``python -c "import skfuzzy"`` and ``python -c "import
control"`` (what a user of scikit-fuzzy or python-control pays before any work), and a
scikit-fuzzy script that builds MATLAB's tipper and evaluates two points, beside ``fis
eval``.  ``python -c "import numba"`` is shown as the floor of any command that runs a
numba kernel.

The *previous* column is another installation's console script, timed the same way:
set ``FUZZYCOUPLING_BENCH_PREVIOUS_CLI`` to its path (for example
``/path/to/old/checkout/.venv/bin/fuzzycoupling``); without it the column is empty.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

TARGET_HELP_OVER_BARE_S = 0.35
TARGET_FIS_EVAL_S = 1.0

SKFUZZY_TIPPER = """
import numpy as np
import skfuzzy as fuzz
from skfuzzy import control as ctrl
u = np.arange(0, 10.01, 0.01)
service, food = ctrl.Antecedent(u, "service"), ctrl.Antecedent(u, "food")
tip = ctrl.Consequent(np.arange(0, 30.01, 0.01), "tip")
service["poor"] = fuzz.gaussmf(u, 0, 1.5)
service["good"] = fuzz.gaussmf(u, 5, 1.5)
service["excellent"] = fuzz.gaussmf(u, 10, 1.5)
food["rancid"] = fuzz.trapmf(u, [0, 0, 1, 3])
food["delicious"] = fuzz.trapmf(u, [7, 9, 10, 10])
tip["cheap"] = fuzz.trimf(tip.universe, [0, 5, 10])
tip["average"] = fuzz.trimf(tip.universe, [10, 15, 20])
tip["generous"] = fuzz.trimf(tip.universe, [20, 25, 30])
sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem([
    ctrl.Rule(service["poor"] | food["rancid"], tip["cheap"]),
    ctrl.Rule(service["good"], tip["average"]),
    ctrl.Rule(service["excellent"] | food["delicious"], tip["generous"])]))
for s, f in ((2.0, 1.0), (7.0, 8.0)):
    sim.input["service"], sim.input["food"] = s, f
    sim.compute()
"""


def _runs() -> int:
    return max(1, int(os.environ.get("FUZZYCOUPLING_BENCH_CLI_RUNS", "9")))


def _previous() -> Path | None:
    value = os.environ.get("FUZZYCOUPLING_BENCH_PREVIOUS_CLI")
    return Path(value) if value else None


def _ours() -> list[str]:
    """Our console script: beside this interpreter, else the entry point through it."""
    script = Path(sys.executable).with_name("fuzzycoupling")
    if script.is_file():
        return [str(script)]
    return [sys.executable, "-c", "from fuzzycoupling.cli import main; main()"]


def _time(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"{cmd} exited {r.returncode}: {r.stderr.decode()[-400:]}")
    return dt


def _fis_eval_args(tmp: Path) -> list[str]:
    from fuzzycoupling.fuzzy import paper_engine, write_fis

    engine = paper_engine(0.1)
    fis = tmp / "paper.fis"
    write_fis(engine, fis)
    points = tmp / "points.csv"
    names = [v.name for v in engine.inputs]
    points.write_text(",".join(names) + "\n0.1,0.2\n-0.3,0.05\n", encoding="utf-8")
    return ["fis", "eval", str(fis), "--points", str(points), "--out", str(tmp / "out.csv")]


def _measure(commands: dict[str, list[str]]) -> dict[str, float]:
    """Median wall time of each command; one untimed run of each first (warm caches)."""
    for cmd in commands.values():
        _time(cmd)
    times: dict[str, list[float]] = {k: [] for k in commands}
    order = list(commands)
    for _ in range(_runs()):
        for key in order:
            times[key].append(_time(commands[key]))
        order.reverse()  # no command always runs after the same one
    return {k: statistics.median(v) for k, v in times.items()}


def main() -> None:
    console = Console()
    py = sys.executable
    ours = _ours()
    previous = _previous()
    if previous is not None and not previous.is_file():
        console.print(f"FUZZYCOUPLING_BENCH_PREVIOUS_CLI={previous} is not a file; "
                      "no previous column")
        previous = None
    with tempfile.TemporaryDirectory() as tmp:
        fis_eval = _fis_eval_args(Path(tmp))
        cmds = {"bare": [py, "-c", "pass"], "help": [*ours, "--help"],
                "version": [*ours, "version"], "fis": [*ours, *fis_eval]}
        if previous is not None:  # each beside ours
            cmds = {"bare": cmds["bare"],
                    "help": cmds["help"], "p_help": [str(previous), "--help"],
                    "version": cmds["version"], "p_version": [str(previous), "version"],
                    "fis": cmds["fis"], "p_fis": [str(previous), *fis_eval]}
        cmds |= {"skfuzzy": [py, "-c", "import skfuzzy"],
                 "control": [py, "-c", "import control"],
                 "numba": [py, "-c", "import numba"],
                 "tipper": [py, "-c", SKFUZZY_TIPPER]}
        t = _measure(cmds)

    def s(key: str) -> str:
        return f"{t[key]:.3f} s" if key in t else "—"

    def verdict(ok: bool) -> str:
        return "[green]met[/green]" if ok else "[red]not met[/red]"

    table = Table(title=f"CLI start-up: median of {_runs()} fresh processes")
    for col in ("command", "ours", "previous", "target", "met"):
        table.add_column(col, justify="left" if col == "command" else "right")
    help_over = t["help"] - t["bare"]
    table.add_row("python -c pass (the floor)", s("bare"), "", "", "")
    table.add_row("fuzzycoupling --help", s("help"), s("p_help"),
                  f"floor + {TARGET_HELP_OVER_BARE_S} s",
                  verdict(help_over <= TARGET_HELP_OVER_BARE_S))
    table.add_row("fuzzycoupling version", s("version"), s("p_version"), "", "")
    table.add_row("fis eval, 2 points, warm", s("fis"), s("p_fis"), f"{TARGET_FIS_EVAL_S} s",
                  verdict(t["fis"] <= TARGET_FIS_EVAL_S))
    table.add_section()
    table.add_row("peer: import skfuzzy", s("skfuzzy"), "", "", "")
    table.add_row("peer: import control", s("control"), "", "", "")
    table.add_row("peer: skfuzzy tipper, 2 pts", s("tipper"), "", "", "")
    table.add_row("kernel floor: import numba", s("numba"), "", "", "")
    console.print(table)
    line = f"--help beyond the floor: {help_over:.3f} s"
    if previous is not None:
        line += f" (previous: {t['p_help'] - t['bare']:.3f} s, {previous})"
    console.print(line)


if __name__ == "__main__":
    main()

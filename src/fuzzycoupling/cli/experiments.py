"""``fuzzycoupling reproduce`` and ``fuzzycoupling calibrate``: the paper's experiments."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Annotated

import typer

from fuzzycoupling.cli.errors import fail
from fuzzycoupling.cli.progress import compiles

__all__ = ["register"]


def _reproduce(
    out: Annotated[Path, typer.Option("--out", help="Directory for the figures, "
                                      "table2.json/.md and report.md.")],
    duration: Annotated[float | None, typer.Option(
        "--duration", help="Shorten every run to this many seconds (quick check; "
        "not the protocol's IAE window).", min=0.001)] = None,
) -> None:
    """Reproduce Section 4: Fig. 6, Fig. 7, experiment 3 and Table 2 with the committed
    calibration."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
    from rich.table import Table

    from fuzzycoupling.experiments import reproduce
    from fuzzycoupling.sim import ScenarioError

    if duration is not None and not math.isfinite(duration):
        fail(f"--duration {duration!r}: must be finite")
    console = Console()
    t0 = time.perf_counter()
    with Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(),
                  TimeElapsedColumn(), console=console, transient=False) as bar:
        task = bar.add_task("loading the calibration", total=1.0)

        def progress(msg: str, frac: float) -> None:
            bar.update(task, description=msg, completed=frac)

        try:
            res = reproduce(out, duration=duration, progress=progress)
        except (ArithmeticError, MemoryError, ValueError, ScenarioError, OSError) as exc:
            bar.stop()
            fail(f"reproduce failed: {type(exc).__name__}: {exc}", 1)
    table = Table(title="Table 2: IAE (rad·s), paper vs. simulated test bed")
    table.caption = "a = adaptive, c = constant; ratio = a/c"
    for col in ("exp.", "paper a", "paper c", "ratio", "ours a", "ours c", "ratio",
                "overshoot a / c"):
        table.add_column(col, justify="left" if col == "exp." else "right")
    for r in res.runs:
        p = r.experiment.paper
        ma, mc = r.metrics["adaptive"], r.metrics["constant"]
        table.add_row(str(r.experiment.number),
                      f"{p['adaptive']:.3f}" if p else "–", f"{p['constant']:.3f}" if p else "–",
                      f"{p['adaptive'] / p['constant']:.3f}" if p else "–",
                      f"{ma.iae:.3f}", f"{mc.iae:.3f}", f"{r.ratio:.3f}",
                      f"{100 * ma.overshoot:.0f} % / {100 * mc.overshoot:.0f} %")
    console.print(table)
    for name, t in res.table2["targets"].items():
        console.print(f"  {'[green]met[/green]' if t['met'] else '[red]not met[/red]'}  {name}")
    console.print(f"wrote {len(res.files)} files to {out} in "
                  f"{time.perf_counter() - t0:.1f} s")


def _calibrate(
    out: Annotated[Path, typer.Option("--out", help="Directory for calibration.json and "
                                      "the reproduce_exp*.toml scenarios.")],
    workers: Annotated[int | None, typer.Option(
        "--workers", min=1, help="Worker processes; default every core, 1 runs in "
        "this process.")] = None,
) -> None:
    """Re-run the calibration protocol (plant from the constant rows, Ki rule, fuzzy
    scalings on experiment 1) and write calibration.json and the scenario files
    (the baselines' too: spring-damper, Adams-Hannaford, PO/PC, tuned)."""
    from rich.console import Console

    from fuzzycoupling.experiments import (
        COUPLINGS,
        EXPERIMENTS,
        Calibration,
        calibrate,
        calibrated_scenario_text,
        scenario_name,
    )
    from fuzzycoupling.experiments.baselines import baseline_files
    from fuzzycoupling.files import write_json, write_text

    console = Console()
    t0 = time.perf_counter()
    try:
        out.mkdir(parents=True, exist_ok=True)  # before the minutes of calibration
        with console.status("calibrating") as status:
            def progress(msg: str) -> None:
                status.update(msg)
                console.log(msg)

            record = calibrate(progress, workers=workers)
        write_json(out / "calibration.json", record)
        cal = Calibration.from_record(record)
        for e in EXPERIMENTS:
            for c in COUPLINGS:
                write_text(out / f"{scenario_name(e, c)}.toml",
                           calibrated_scenario_text(e, c, cal))
        console.log("tuning the constant coupling of each experiment (tuned baselines)")
        for fname, text in baseline_files(cal, workers=workers).items():
            write_text(out / fname, text)
    except (ArithmeticError, MemoryError, ValueError, OSError) as exc:
        fail(f"calibration failed: {type(exc).__name__}: {exc}", 1)
    console.print(f"actuator_gain = {cal.actuator_gain:.6g} N·m/unit, coulomb_friction = "
                  f"{cal.coulomb_friction:.6g} N·m, Ki = {cal.Ki:g}, error_scale = "
                  f"{cal.error_scale:.6g} rad, rate_scale = {cal.rate_scale:.6g} rad/s, "
                  f"weight_gain = {cal.weight_gain:.6g}; experiment 1 adaptive IAE "
                  f"{record['fuzzy']['objective_value']:.6f} rad·s")
    console.print(f"wrote {out / 'calibration.json'} and the scenarios in "
                  f"{time.perf_counter() - t0:.1f} s; to commit them copy calibration.json "
                  "to src/fuzzycoupling/experiments/ and the .toml files to "
                  "src/fuzzycoupling/scenarios/")


def register(app: typer.Typer) -> None:
    """Add ``reproduce`` and ``calibrate`` to the ``fuzzycoupling`` application."""
    app.command("reproduce")(compiles()(_reproduce))
    app.command("calibrate")(compiles()(_calibrate))

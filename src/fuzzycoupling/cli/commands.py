"""The ``fuzzycoupling`` app and its fuzzy-system and simulation commands; each other
area registers its commands from a sibling module (``runtime``, ``analysis``,
``experiments``)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Annotated

import typer

from fuzzycoupling import __version__

app = typer.Typer(
    name="fuzzycoupling",
    help="Fuzzy virtual coupling for stable, high-performance haptic display.",
    no_args_is_help=True,
    add_completion=False,
)


@app.command()
def version() -> None:
    """Print the installed version."""
    typer.echo(__version__)


fis_app = typer.Typer(help="MATLAB .fis fuzzy systems.", no_args_is_help=True)
app.add_typer(fis_app, name="fis")


def _read_points(path: Path, names: list[str]) -> tuple[list[str], list[list[float]]]:
    """Header and rows of a CSV of input points; raises ``ValueError`` with a clear message."""
    with path.open(newline="", encoding="utf-8-sig") as fh:
        table = list(csv.reader(fh))
    if not table:
        raise ValueError(f"{path}: empty file; expected a header row of input names {names}")
    header = [h.strip() for h in table[0]]
    missing = [n for n in names if n not in header]
    unknown = [h for h in header if h not in names]
    dup = sorted({h for h in header if header.count(h) > 1})
    if missing or unknown or dup:
        parts = []
        if missing:
            parts.append(f"missing input columns {missing}")
        if unknown:
            parts.append(f"unknown columns {unknown}")
        if dup:
            parts.append(f"repeated columns {dup}")
        raise ValueError(f"{path}: {'; '.join(parts)}; the system's inputs are {names}")
    rows = []
    for line_no, row in enumerate(table[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise ValueError(f"{path}, line {line_no}: {len(row)} cells, expected {len(header)}")
        values = []
        for col, cell in zip(header, row, strict=True):
            text = cell.strip()
            try:
                values.append(float(text) if text else math.nan)
            except ValueError:
                raise ValueError(f"{path}, line {line_no}, column {col!r}: {cell!r} is not a "
                                 "number") from None
        rows.append(values)
    return header, rows


@fis_app.command("eval")
def fis_eval(
    fis_file: Annotated[Path, typer.Argument(metavar="FILE.fis", help="MATLAB .fis file.")],
    points: Annotated[Path, typer.Option("--points",
                                         help="CSV of inputs; header = input names.")],
    out: Annotated[Path, typer.Option("--out",
                                      help="CSV to write: the inputs, then the outputs.")],
    matlab: Annotated[bool, typer.Option("--matlab",
                                         help="Reproduce MATLAB's evalfis.")] = False,
) -> None:
    """Evaluate a .fis system at the points of a CSV file (an empty cell is NaN)."""
    import numpy as np

    from fuzzycoupling.fuzzy.fis import read_fis

    try:
        engine = read_fis(fis_file).with_options(matlab=matlab)
        names = [v.name for v in engine.inputs]
        header, rows = _read_points(points, names)
        X = np.array([[row[header.index(n)] for n in names] for row in rows], dtype=float)
        Y = engine.evaluate_rows(X.reshape(len(rows), len(names)))
        with out.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(header + [v.name for v in engine.outputs])
            for row, y in zip(rows, Y, strict=True):
                writer.writerow([repr(v) for v in row] + [repr(float(v)) for v in y])
    except (OSError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    typer.echo(f"wrote {len(rows)} rows to {out}")


# --------------------------------------------------------------------------- simulation
scenarios_app = typer.Typer(help="Shipped example scenarios.", no_args_is_help=True)
app.add_typer(scenarios_app, name="scenarios")


@app.command()
def run(
    scenario: Annotated[str, typer.Argument(help="Scenario TOML file or shipped name.")],
    out: Annotated[Path, typer.Option("--out", help="Directory for trace.csv, metrics.json.")],
) -> None:
    """Simulate a scenario; write DIR/trace.csv and DIR/metrics.json."""
    import json

    from rich.console import Console
    from rich.table import Table

    from fuzzycoupling.sim import ScenarioError, compute_metrics, load_scenario, simulate

    try:
        sc = load_scenario(scenario)
    except ScenarioError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    trace = simulate(sc)
    metrics = compute_metrics(trace)
    out.mkdir(parents=True, exist_ok=True)
    trace.to_csv(out / "trace.csv")
    (out / "metrics.json").write_text(json.dumps(metrics.as_dict(), indent=2) + "\n",
                                      encoding="utf-8")
    table = Table(title=f"{sc.name}: {sc.coupling.type} coupling, {sc.sim.duration:g} s")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key in ("iae", "ise", "itae", "overshoot", "settling_time", "peak_force"):
        table.add_row(key, f"{getattr(metrics, key):.6g}")
    Console().print(table)
    typer.echo(f"wrote {out / 'trace.csv'} and {out / 'metrics.json'}")


@scenarios_app.command("list")
def scenarios_list() -> None:
    """List the shipped scenarios."""
    from fuzzycoupling.sim import load_scenario, scenario_names

    for name in scenario_names():
        typer.echo(f"{name}: {load_scenario(name).description}")


@scenarios_app.command("show")
def scenarios_show(name: Annotated[str, typer.Argument(help="A shipped scenario.")]) -> None:
    """Print a shipped scenario's TOML."""
    from fuzzycoupling.sim import ScenarioError, scenario_text

    try:
        typer.echo(scenario_text(name))
    except ScenarioError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None


def _register_areas() -> None:
    from fuzzycoupling.cli import analysis, experiments, runtime, studio

    for area in (experiments, runtime, analysis, studio):
        area.register(app)


_register_areas()


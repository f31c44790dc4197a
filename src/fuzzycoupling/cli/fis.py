"""Command line of :mod:`fuzzycoupling.fuzzy`: ``fis eval``, ``fis convert`` and
``fis examples``.

A thin layer: numpy and the fuzzy package load inside the commands, so that the
command line starts without them.
"""

from __future__ import annotations

import csv
import io
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import typer

from fuzzycoupling.cli.errors import fail
from fuzzycoupling.cli.progress import compiles

__all__ = ["PointsError", "register"]

fis_app = typer.Typer(help="Fuzzy systems: MATLAB .fis, fuzzylite .fll, IEC 61131-7 .fcl.",
                      no_args_is_help=True)

MAX_POINTS_BYTES = 256 * 2**20
"""Largest points CSV ``fis eval`` reads (256 MiB)."""


class PointsError(ValueError):
    """A points CSV cannot be read; the message names the file (and line)."""


def _match_columns(path: Path, header: list[str], names: list[str]) -> list[str]:
    """Header cells as input names: exact, as MATLAB compares names, else the one name
    equal to the cell once both are stripped of surrounding white space."""
    stripped: dict[str, list[str]] = {}
    for n in names:
        stripped.setdefault(n.strip(), []).append(n)
    out = []
    for h in header:
        if h in names:
            out.append(h)
        elif len(stripped.get(h.strip(), [])) == 1 and stripped[h.strip()][0] not in header:
            out.append(stripped[h.strip()][0])
        else:
            out.append(h)
    missing = [n for n in names if n not in out]
    unknown = [h for h, m in zip(header, out, strict=True) if m not in names]
    counts = Counter(out)
    dup = sorted(h for h, c in counts.items() if c > 1)
    if missing or unknown or dup:
        parts = []
        if missing:
            parts.append(f"missing input columns {missing}")
        if unknown:
            parts.append(f"unknown columns {unknown}")
        if dup:
            parts.append(f"repeated columns {dup}")
        raise PointsError(f"{path}: {'; '.join(parts)}; the system's inputs are {names}")
    return out


@dataclass(frozen=True)
class _Points:
    """A points CSV read: its header (as input names), one list of floats per data row
    (a missing value NaN), and the rows with missing values: ``(line, columns)``, the
    line of the CSV file (the header is line 1) and the columns whose cell is empty or
    not a number."""

    header: list[str]
    rows: list[list[float]]
    missing: list[tuple[int, list[str]]]


def _missing_cells(path: Path, missing: list[tuple[int, list[str]]], *,
                  most: int = 10) -> str:
    """``PATH: N rows with an empty or non-numeric cell: line 3 (column 'food'), ...``
    (the first ``most`` rows named)."""
    parts = [f"line {line} ({'column' if len(cols) == 1 else 'columns'} "
             f"{', '.join(repr(c) for c in cols)})" for line, cols in missing[:most]]
    if len(missing) > most:
        parts.append(f"and {len(missing) - most} more")
    n = len(missing)
    return (f"{path}: {n} row{'s' if n != 1 else ''} with an empty or non-numeric cell: "
            + ", ".join(parts))


def _read_points(path: Path, names: list[str]) -> _Points:
    """The points of a CSV of inputs; raises :class:`PointsError` naming the file and
    line for anything it cannot read (a missing value is not such a thing: it is
    listed in :attr:`_Points.missing`)."""
    from fuzzycoupling.files import decode_utf8, read_bytes

    data = read_bytes(path, PointsError, what="points file", max_bytes=MAX_POINTS_BYTES)
    reader = csv.reader(io.StringIO(decode_utf8(data, str(path), PointsError,
                                                what="points file"), newline=""))
    table: list[tuple[int, list[str]]] = []
    try:
        for row in reader:
            table.append((reader.line_num, row))
    except csv.Error as exc:
        raise PointsError(f"{path}, line {reader.line_num}: {exc}") from None
    if not table:
        raise PointsError(f"{path}: empty file; expected a header row of input names {names}")
    header = _match_columns(path, table[0][1], names)
    rows, missing = [], []
    for line_no, row in table[1:]:
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise PointsError(f"{path}, line {line_no}: {len(row)} cells, expected {len(header)}")
        values, bad = [], []
        for col, cell in zip(header, row, strict=True):
            try:
                v = float(cell.strip())
            except ValueError:  # empty, or not a number
                v = math.nan
            values.append(v)
            if math.isnan(v):
                bad.append(col)
        rows.append(values)
        if bad:
            missing.append((line_no, bad))
    return _Points(header, rows, missing)


@fis_app.command("eval")
@compiles("the fuzzy engine")
def fis_eval(
    fis_file: Annotated[str, typer.Argument(
        metavar="FILE", help="A .fis, .fll or .fcl fuzzy system, or the name of a shipped "
                             "example (`fuzzycoupling fis examples`).")],
    points: Annotated[Path, typer.Option("--points",
                                         help="CSV of inputs; header = input names.")],
    out: Annotated[Path, typer.Option(
        "--out", help="Output: CSV (the inputs, then the outputs), or fuzzylite's .fld "
                      "dataset by extension.")],
    compat: Annotated[str, typer.Option(
        "--compat", help="Evaluation mode: exact, matlab (MATLAB's evalfis) or "
                         "fuzzylite.")] = "exact",
    strict: Annotated[bool, typer.Option(
        "--strict", help="Refuse a points file with an empty or non-numeric cell "
                         "(exit 2), naming its lines and columns.")] = False,
) -> None:
    """Evaluate a fuzzy system at the points of a CSV file.

    Every row is evaluated.  A cell that is empty, not a number or `nan` is a missing
    value: its row's outputs are NaN (written `nan`, as a NaN input is), except with
    `--compat matlab` or `fuzzylite`, which evaluate a NaN input as that tool does
    (MATLAB's evalfis: the middle of each output range).  A warning on stderr names
    those rows by their line in the CSV file (the header is line 1) and their columns,
    and the exit code is 0; `--strict` refuses such a file instead (exit 2).
    """
    import numpy as np

    from fuzzycoupling.files import atomic_write, write_text
    from fuzzycoupling.fuzzy import dumps_fld, load_system

    try:
        engine = load_system(fis_file).with_options(compat=compat)
        names = [v.name for v in engine.inputs]
        pts = _read_points(points, names)
        col = {h: j for j, h in enumerate(pts.header)}
        X = np.array([[row[col[n]] for n in names] for row in pts.rows], dtype=float)
        X = X.reshape(len(pts.rows), len(names))
    except (OSError, ValueError) as exc:
        fail(exc)
    if pts.missing:
        if strict:
            fail(_missing_cells(points, pts.missing) + " (--strict)")
        what = ("evaluated as NaN inputs" if compat != "exact"
                else "their outputs are NaN")
        typer.echo(f"warning: {_missing_cells(points, pts.missing)}; {what}", err=True)
    try:
        if compat == "exact":  # NaN is not an input of the exact engine: skip those rows
            good = ~np.isnan(X).any(axis=1)
            Y = np.full((len(pts.rows), len(engine.outputs)), np.nan)
            Y[good] = np.asarray(engine.evaluate_rows(X[good]), dtype=float).reshape(
                int(good.sum()), len(engine.outputs))
        else:
            Y = engine.evaluate_rows(X)
        if out.suffix.lower() == ".fld":
            write_text(out, dumps_fld(engine, X, Y))
        else:
            with atomic_write(out) as fh:
                writer = csv.writer(fh, lineterminator="\n")
                writer.writerow(pts.header + [v.name for v in engine.outputs])
                for row, y in zip(pts.rows, Y, strict=True):
                    writer.writerow([repr(v) for v in row] + [repr(float(v)) for v in y])
    except (OSError, ArithmeticError, MemoryError, ValueError) as exc:
        fail(exc, 1)
    typer.echo(f"wrote {len(pts.rows)} rows to {out}")


@fis_app.command("convert")
def fis_convert(
    source: Annotated[str, typer.Argument(
        metavar="IN", help="A .fis, .fll or .fcl file, or the name of a shipped example.")],
    target: Annotated[Path, typer.Argument(metavar="OUT", help="A .fis, .fll or .fcl file.")],
) -> None:
    """Convert a fuzzy system between .fis, .fll and .fcl (chosen by extension).

    Numbers are written exactly; what the target format cannot hold is refused.
    """
    from fuzzycoupling.fuzzy import load_system, write_system

    try:
        system = load_system(source)
    except (OSError, ValueError) as exc:
        fail(exc)
    try:
        write_system(system, target)
    except ValueError as exc:  # what the target format cannot hold, or its extension
        fail(exc)
    except OSError as exc:
        fail(exc, 1)
    typer.echo(f"wrote {target}")


@fis_app.command("examples")
def fis_examples() -> None:
    """List the example fuzzy systems shipped with the package: name, inputs -> outputs,
    what it is.  Every command that reads a fuzzy system (`fis eval`, `fis convert`,
    `export c`) takes the name in place of a file; a file of that name wins."""
    from fuzzycoupling.fuzzy.examples import EXAMPLES, build_example

    for name, ex in EXAMPLES.items():
        engine = build_example(name)
        ins = ", ".join(v.name for v in engine.inputs)
        outs = ", ".join(v.name for v in engine.outputs)
        typer.echo(f"{name}: {ins} -> {outs}: {ex.description}")


def register(app: typer.Typer) -> None:
    """Add the ``fis`` group (``eval``, ``convert``, ``examples``) to ``app``."""
    app.add_typer(fis_app, name="fis")

"""Command line of :mod:`fuzzycoupling.fuzzy`: ``fis eval`` and ``fis convert``.

A thin layer: numpy and the fuzzy package load inside the commands, so that the
command line starts without them.
"""

from __future__ import annotations

import csv
import io
import math
from collections import Counter
from pathlib import Path
from typing import Annotated

import typer

from fuzzycoupling.cli.errors import fail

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


def _read_points(path: Path, names: list[str]) -> tuple[list[str], list[list[float]]]:
    """Header and rows of a CSV of input points; raises :class:`PointsError` naming
    the file and line for anything it cannot read."""
    with path.open("rb") as fh:
        data = fh.read(MAX_POINTS_BYTES + 1)
    if len(data) > MAX_POINTS_BYTES:
        raise PointsError(f"{path}: larger than {MAX_POINTS_BYTES} bytes; allowed: at most that")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise PointsError(f"{path}, line {line}: not UTF-8 text ({exc.reason} at byte "
                         f"{exc.start})") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        table = list(reader)
    except csv.Error as exc:
        raise PointsError(f"{path}, line {reader.line_num}: {exc}") from None
    if not table:
        raise PointsError(f"{path}: empty file; expected a header row of input names {names}")
    header = _match_columns(path, table[0], names)
    rows = []
    for line_no, row in enumerate(table[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise PointsError(f"{path}, line {line_no}: {len(row)} cells, expected {len(header)}")
        values = []
        for col, cell in zip(header, row, strict=True):
            text = cell.strip()
            try:
                values.append(float(text) if text else math.nan)
            except ValueError:
                raise PointsError(f"{path}, line {line_no}, column {col!r}: {cell[:40]!r} is "
                                 "not a number") from None
        rows.append(values)
    return header, rows


@fis_app.command("eval")
def fis_eval(
    fis_file: Annotated[Path, typer.Argument(metavar="FILE",
                                             help="A .fis, .fll or .fcl fuzzy system.")],
    points: Annotated[Path, typer.Option("--points",
                                         help="CSV of inputs; header = input names.")],
    out: Annotated[Path, typer.Option(
        "--out", help="Output: CSV (the inputs, then the outputs), or fuzzylite's .fld "
                      "dataset by extension.")],
    compat: Annotated[str, typer.Option(
        "--compat", help="Evaluation mode: exact, matlab (MATLAB's evalfis) or "
                         "fuzzylite.")] = "exact",
) -> None:
    """Evaluate a fuzzy system at the points of a CSV file (an empty cell is NaN)."""
    import numpy as np

    from fuzzycoupling.files import atomic_write, write_text
    from fuzzycoupling.fuzzy import dumps_fld, read_system

    try:
        engine = read_system(fis_file).with_options(compat=compat)
        names = [v.name for v in engine.inputs]
        header, rows = _read_points(points, names)
        col = {h: j for j, h in enumerate(header)}
        X = np.array([[row[col[n]] for n in names] for row in rows], dtype=float)
        X = X.reshape(len(rows), len(names))
    except (OSError, ValueError) as exc:
        fail(exc)
    try:
        Y = engine.evaluate_rows(X)
        if out.suffix.lower() == ".fld":
            write_text(out, dumps_fld(engine, X, Y))
        else:
            with atomic_write(out) as fh:
                writer = csv.writer(fh, lineterminator="\n")
                writer.writerow(header + [v.name for v in engine.outputs])
                for row, y in zip(rows, Y, strict=True):
                    writer.writerow([repr(v) for v in row] + [repr(float(v)) for v in y])
    except (OSError, ArithmeticError, MemoryError, ValueError) as exc:
        fail(exc, 1)
    typer.echo(f"wrote {len(rows)} rows to {out}")


@fis_app.command("convert")
def fis_convert(
    source: Annotated[Path, typer.Argument(metavar="IN", help="A .fis, .fll or .fcl file.")],
    target: Annotated[Path, typer.Argument(metavar="OUT", help="A .fis, .fll or .fcl file.")],
) -> None:
    """Convert a fuzzy system between .fis, .fll and .fcl (chosen by extension).

    Numbers are written exactly; what the target format cannot hold is refused.
    """
    from fuzzycoupling.fuzzy import read_system, write_system

    try:
        system = read_system(source)
    except (OSError, ValueError) as exc:
        fail(exc)
    try:
        write_system(system, target)
    except ValueError as exc:  # what the target format cannot hold, or its extension
        fail(exc)
    except OSError as exc:
        fail(exc, 1)
    typer.echo(f"wrote {target}")


def register(app: typer.Typer) -> None:
    """Add ``fis eval`` and ``fis convert`` to ``app``."""
    app.add_typer(fis_app, name="fis")

"""``fuzzycoupling fis eval``, run in-process."""

from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import invoke as run

from fuzzycoupling.fuzzy import read_fis, read_system
from fuzzycoupling.fuzzy.examples import example_path

TIPPER = "01_tipper_mathworks_old.fis"


def write_csv(path: Path, rows: list[list[str]]) -> Path:
    with path.open("w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    return path


@pytest.mark.parametrize("matlab", [False, True])
def test_eval_writes_inputs_then_outputs(fis_dir: Path, tmp_path: Path, matlab: bool) -> None:
    points = write_csv(tmp_path / "in.csv", [["food", "service"], ["1", "2"], ["8", "7"],
                                             ["2.5", "0.1"]])
    out = tmp_path / "out.csv"
    args: list[str | Path] = ["fis", "eval", fis_dir / TIPPER, "--points", points, "--out", out]
    code, text = run(*args, *(["--compat", "matlab"] if matlab else []))
    assert code == 0, text
    rows = list(csv.reader(out.read_text(encoding="utf-8").splitlines()))
    assert rows[0] == ["food", "service", "tip"]
    engine = read_fis(fis_dir / TIPPER).with_options(compat="matlab" if matlab else "exact")
    for row in rows[1:]:
        food, service, tip = (float(v) for v in row)
        assert tip == engine.evaluate(service, food)  # repr-exact: equal, not close
    if matlab:
        assert abs(float(rows[2][2]) - 20.3414) <= 0.5e-4  # SOURCES.md section A, [7 8]


def test_eval_nan_cell_in_matlab_mode(fis_dir: Path, tmp_path: Path) -> None:
    points = write_csv(tmp_path / "in.csv", [["service", "food"], ["", "3"]])
    out = tmp_path / "out.csv"
    code, _ = run("fis", "eval", fis_dir / TIPPER, "--points", points, "--out", out,
                  "--compat", "matlab")
    assert code == 0
    rows = list(csv.reader(out.read_text(encoding="utf-8").splitlines()))
    assert rows[1] == ["nan", "3.0", "15.0"]
    code, text = run("fis", "eval", fis_dir / TIPPER, "--points", points, "--out", out)
    assert code == 0 and "line 2 (column 'service'); their outputs are NaN" in text
    rows = list(csv.reader(out.read_text(encoding="utf-8").splitlines()))
    assert rows[1] == ["nan", "3.0", "nan"]  # the exact mode takes no NaN input


def test_eval_names_missing_and_unknown_columns(fis_dir: Path, tmp_path: Path) -> None:
    points = write_csv(tmp_path / "in.csv", [["service", "fud"], ["1", "2"]])
    code, text = run("fis", "eval", fis_dir / TIPPER, "--points", points, "--out",
                     tmp_path / "o.csv")
    assert code != 0
    assert "missing input columns ['food']" in text and "unknown columns ['fud']" in text


def test_eval_reports_bad_cells(fis_dir: Path, tmp_path: Path) -> None:
    points = write_csv(tmp_path / "in.csv", [["service", "food"], ["1", "2"], ["x", "2"]])
    code, text = run("fis", "eval", fis_dir / TIPPER, "--points", points, "--out",
                     tmp_path / "o.csv", "--strict")
    assert code == 2 and "line 3 (column 'service') (--strict)" in text


def test_eval_reports_bad_fis_files(fis_dir: Path, tmp_path: Path) -> None:
    points = write_csv(tmp_path / "in.csv", [["E", "delE"], ["0", "0"]])
    code, text = run("fis", "eval", fis_dir / "24_type2_version3.fis", "--points", points,
                     "--out", tmp_path / "o.csv")
    assert code != 0 and "line 4: type-2 fuzzy systems are not supported" in text
    code, text = run("fis", "eval", tmp_path / "missing.fis", "--points", points, "--out",
                     tmp_path / "o.csv")
    assert code != 0 and "missing.fis" in text


def test_eval_passes_reader_warnings_through(fis_dir: Path, tmp_path: Path) -> None:
    points = write_csv(tmp_path / "in.csv", [["Angle", "obstacle.pos", "Sensor"],
                                             ["10", "0", "50"]])
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        code, text = run("fis", "eval", fis_dir / "22_sugeno_neg_singletons.fis", "--points",
                         points, "--out", tmp_path / "o.csv")
    assert code == 0, text


def test_convert_between_the_three_formats(fis_dir: Path, tmp_path: Path) -> None:
    src = fis_dir / TIPPER
    engine = read_fis(src)
    for ext in (".fll", ".fcl", ".fis"):
        out = tmp_path / f"t{ext}"
        code, text = run("fis", "convert", src, out)
        assert code == 0, text
        back = read_system(out)
        assert back.rules == engine.rules and back.inputs == engine.inputs
        X = np.array([[2.0, 1.0], [7.0, 8.0], [4.0, 5.0]])
        assert np.array_equal(back.evaluate_rows(X), engine.evaluate_rows(X))


def test_convert_refuses_what_the_target_cannot_hold(fuzzylite_dir: Path,
                                                     tmp_path: Path) -> None:
    code, text = run("fis", "convert", fuzzylite_dir / "mamdani" / "SimpleDimmer.fll",
                     tmp_path / "x.fcl")
    assert code == 2 and "no field for the integral resolution 200" in text
    code, text = run("fis", "convert", fuzzylite_dir / "mamdani" / "SimpleDimmer.fll",
                     tmp_path / "x.txt")
    assert code == 2 and "unknown extension '.txt'" in text


def test_eval_fll_in_fuzzylite_mode_writes_a_dataset(fuzzylite_dir: Path,
                                                    tmp_path: Path) -> None:
    base = fuzzylite_dir / "mamdani" / "SimpleDimmer"
    ref = np.loadtxt(base.with_suffix(".fld"), skiprows=1)
    points = write_csv(tmp_path / "in.csv", [["Ambient"]] + [[repr(float(x))] for x in ref[:50, 0]])
    out = tmp_path / "out.fld"
    code, text = run("fis", "eval", base.with_suffix(".fll"), "--points", points, "--out",
                     out, "--compat", "fuzzylite")
    assert code == 0, text
    lines = out.read_text().splitlines()
    assert lines[0] == "Ambient Power"
    got = np.loadtxt(out, skiprows=1)
    assert np.array_equal(np.isnan(got[:, 1]), np.isnan(ref[:50, 1]))
    # 9 printed decimals (5e-10) plus the inputs' rounding times the slope (<= 4 here)
    np.testing.assert_allclose(got[:, 1], ref[:50, 1], rtol=0, atol=5e-9)


def test_eval_evaluates_every_good_row_and_warns_of_the_rest(tmp_path: Path) -> None:
    """Empty and non-numeric cells: NaN outputs in their rows, a warning naming the
    CSV lines (header = line 1) and columns, exit 0; ``--strict`` refuses (exit 2)."""
    points = write_csv(tmp_path / "in.csv", [["service", "food"], ["2", "1"], ["4", ""],
                                             ["x", "y"], ["7", "8"], ["nan", "3"]])
    out = tmp_path / "out.csv"
    code, text = run("fis", "eval", "tipper", "--points", points, "--out", out)
    assert code == 0, text
    warning = (f"warning: {points}: 3 rows with an empty or non-numeric cell: line 3 "
               "(column 'food'), line 4 (columns 'service', 'food'), line 6 (column "
               "'service'); their outputs are NaN")
    assert warning in text.splitlines(), text
    rows = list(csv.reader(out.read_text(encoding="utf-8").splitlines()))
    engine = read_system(Path(str(example_path("tipper"))))
    assert rows[1] == ["2.0", "1.0", repr(engine.evaluate(2.0, 1.0))]
    assert rows[4] == ["7.0", "8.0", repr(engine.evaluate(7.0, 8.0))]
    assert [r[2] for r in rows[1:]] == [rows[1][2], "nan", "nan", rows[4][2], "nan"]
    assert rows[3][:2] == ["nan", "nan"]  # the CSV's NaN convention, as the help says
    code, text = run("fis", "eval", "tipper", "--points", points, "--out", tmp_path / "s.csv",
                     "--strict")
    assert code == 2 and not (tmp_path / "s.csv").exists()
    assert text.splitlines()[0] == ("error: " + warning[len("warning: "):].replace(
        "; their outputs are NaN", " (--strict)")), text


def test_eval_help_says_what_a_missing_value_does() -> None:
    code, text = run("fis", "eval", "--help", env={"COLUMNS": "500"})
    assert code == 0
    flat = " ".join(text.replace("│", " ").split())
    assert "its row's outputs are NaN (written `nan`" in flat
    assert "names those rows by their line in the CSV file (the header is line 1)" in flat
    assert "--strict" in flat and "<bool>" not in flat


def test_eval_reads_missing_points_through_the_files_layer(tmp_path: Path) -> None:
    code, text = run("fis", "eval", "tipper", "--points", tmp_path / "none.csv", "--out",
                     tmp_path / "o.csv")
    assert code == 2 and f"error: no such file: {tmp_path / 'none.csv'}" in text, text
    code, text = run("fis", "eval", tmp_path / "none.fis", "--points", tmp_path / "p.csv",
                     "--out", tmp_path / "o.csv")
    assert code == 2 and f"error: no such file: {tmp_path / 'none.fis'}" in text, text

"""The example systems shipped with the package: each file is what the .fis writer
makes of the code that defines it, evaluates as that code does, and the tipper as
MATLAB's evalfis; the lookup by name every command uses."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.fuzzy import (
    FisFormatError,
    dumps_fis,
    load_system,
    paper_engine,
    read_fis,
    system_path,
)
from fuzzycoupling.fuzzy.examples import EXAMPLES, build_example, example_path

GRID = np.linspace(-1.0, 1.0, 41)


def _run(*args: object) -> tuple[int, str]:
    r = CliRunner().invoke(app, [str(a) for a in args])
    if r.exit_code != 0:
        assert isinstance(r.exception, SystemExit), r.exception
    return r.exit_code, r.output + (getattr(r, "stderr", "") or "")


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_file_is_what_the_writer_makes_now(name: str) -> None:
    """Regenerate with ``example_path(n).write_text(dumps_fis(build_example(n)))``."""
    text = example_path(name).read_bytes().decode("utf-8")
    assert text == dumps_fis(build_example(name)), f"{name}: the shipped file drifted"


@pytest.mark.parametrize(("name", "sign"), [("paper_positive", 1), ("paper_negative", -1)])
def test_paper_files_evaluate_as_the_paper_system(name: str, sign: int) -> None:
    paper = paper_engine(0.1, reference_sign=sign)
    shipped = read_fis(example_path(name))
    e, de = np.meshgrid(GRID, GRID)
    np.testing.assert_array_equal(shipped.evaluate(e, de), paper.evaluate(e, de))
    # the two Fig. 3 tables differ: the same point, opposite signs
    assert shipped.evaluate(0.6, 0.6) == -paper_engine(0.1, reference_sign=-sign).evaluate(
        0.6, 0.6) != 0.0


@pytest.mark.parametrize(("service", "food", "matlab", "check"), [
    # SOURCES.md section A: the evalfis documentation's outputs and the 101-point check
    (2.0, 1.0, 7.0169, 7.016879), (4.0, 5.0, 14.4585, 14.458472), (7.0, 8.0, 20.3414, 20.341366),
    (1.0, 2.0, 5.5586, 5.558586),
])
def test_tipper_evaluates_as_matlab(service: float, food: float, matlab: float,
                                    check: float) -> None:
    tip = load_system("tipper").with_options(compat="matlab").evaluate(service, food)
    assert isinstance(tip, float)
    assert abs(tip - matlab) <= 0.5e-4 and abs(tip - check) <= 0.5e-6


def test_tipper_is_the_mathworks_tipper(fis_dir: Path) -> None:
    """Our tipper (written from the published definition) evaluates as MathWorks' own
    file of the corpus, exactly."""
    ours, theirs = load_system("tipper"), read_fis(fis_dir / "01_tipper_mathworks_old.fis")
    s, f = np.meshgrid(np.linspace(0.0, 10.0, 21), np.linspace(0.0, 10.0, 21))
    for compat in ("exact", "matlab"):
        np.testing.assert_array_equal(ours.with_options(compat=compat).evaluate(s, f),
                                      theirs.with_options(compat=compat).evaluate(s, f))


def test_a_file_of_that_name_wins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert system_path("tipper") == example_path("tipper")
    assert system_path("tipper.fis") == example_path("tipper")
    Path("tipper.fis").write_text(dumps_fis(paper_engine(0.2)), encoding="utf-8")
    assert system_path("tipper.fis") == Path("tipper.fis")
    assert load_system("tipper.fis").name == "fuzzy_virtual_coupling"
    assert load_system("tipper").name == "tipper"  # no file named "tipper"


@pytest.mark.parametrize(("source", "message"), [
    ("tiper", "no such file or shipped example: tiper; did you mean 'tipper'?"),
    ("tiper.fis", "no such file or shipped example: tiper.fis; did you mean 'tipper.fis'?"),
    ("zzz", "no such file or shipped example: zzz; the shipped examples: paper_positive, "
            "paper_negative, tipper"),
    ("nothere.fis", "no such file: nothere.fis"),
    ("sub/tipper.fis", "no such file: sub/tipper.fis"),
])
def test_an_unknown_name_suggests(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                  source: str, message: str) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FisFormatError) as info:
        load_system(source)
    assert str(info.value).startswith(message), str(info.value)


def test_cli_lists_and_takes_shipped_names(tmp_path: Path) -> None:
    code, out = _run("fis", "examples")
    assert code == 0
    assert ("tipper: service, food -> tip: MATLAB's classic tipper" in out.splitlines()[2])
    assert out.splitlines()[0].startswith(
        "paper_positive: displacement_error, displacement_error_rate -> set_point_weight: ")
    points = tmp_path / "p.csv"
    with points.open("w", newline="") as fh:
        csv.writer(fh).writerows([["service", "food"], ["7", "8"]])
    code, out = _run("fis", "eval", "tipper", "--points", points, "--out", tmp_path / "o.csv",
                     "--compat", "matlab")
    assert code == 0, out
    assert (tmp_path / "o.csv").read_text(encoding="utf-8").splitlines()[1].startswith(
        "7.0,8.0,20.3413")
    code, out = _run("fis", "convert", "paper_negative", tmp_path / "n.fll")
    assert code == 0, out
    assert load_system(tmp_path / "n.fll").evaluate(0.6, 0.6) == build_example(
        "paper_negative").evaluate(0.6, 0.6)
    code, out = _run("fis", "eval", "tiper", "--points", points, "--out", tmp_path / "x.csv")
    assert code == 2 and "did you mean 'tipper'?" in out, out


def test_export_c_takes_a_shipped_name(tmp_path: Path) -> None:
    code, out = _run("export", "c", "tipper", "--out", tmp_path / "a", "--prefix", "tip")
    assert code == 0, out
    code, out = _run("export", "c", example_path("tipper"), "--out", tmp_path / "b",
                     "--prefix", "tip")
    assert code == 0, out
    assert (tmp_path / "a" / "tip.c").read_bytes() == (tmp_path / "b" / "tip.c").read_bytes()
    code, out = _run("export", "c", "tipr", "--out", tmp_path / "c")
    assert code == 2 and "did you mean 'tipper'?" in out, out
    code, out = _run("export", "c", "reproduce_exp1_adaptve", "--out", tmp_path / "c")
    assert code == 2 and "did you mean 'reproduce_exp1_adaptive'" in out, out

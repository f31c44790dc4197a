"""``fuzzycoupling export c`` in-process: files written, errors name what is wrong."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from fuzzycoupling.cli.commands import app
from fuzzycoupling.fuzzy import paper_engine

runner = CliRunner()


def test_export_scenario_writes_three_files(tmp_path: Path) -> None:
    res = runner.invoke(app, ["export", "c", "reproduce_exp1_adaptive", "--out",
                              str(tmp_path), "--prefix", "vc"])
    assert res.exit_code == 0, res.output
    for name in ("vc.h", "vc.c", "README.md"):
        assert (tmp_path / name).stat().st_size > 100
    h = (tmp_path / "vc.h").read_text()
    assert "double vc_guarded_step(vc_state *s, double x_r, double x_i, int fresh_sample);" in h
    assert 'extern "C"' in h


def test_export_fis_file(tmp_path: Path) -> None:
    fis = tmp_path / "paper.fis"
    fis.write_text(str(paper_engine(0.1)), encoding="utf-8")
    res = runner.invoke(app, ["export", "c", str(fis), "--out", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    assert "void fc_eval(const double *inputs, double *outputs);" in (
        tmp_path / "o" / "fc.h").read_text()


def test_bad_prefix_and_unknown_scenario(tmp_path: Path) -> None:
    res = runner.invoke(app, ["export", "c", "paper_exp1_pid", "--out", str(tmp_path),
                              "--prefix", "9x"])
    assert res.exit_code == 2 and "prefix = '9x'" in res.output
    res = runner.invoke(app, ["export", "c", "no_such_scenario", "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert "scenario = 'no_such_scenario': must be a file or a shipped scenario" in res.output

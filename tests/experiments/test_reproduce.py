"""``reproduce`` on a short horizon, the shipped calibrated scenarios, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

import fuzzycoupling.experiments as ex
from fuzzycoupling.cli import app
from fuzzycoupling.experiments import (
    COUPLINGS,
    EXPERIMENTS,
    calibrated_scenario,
    load_calibration,
    reproduce,
    scenario_name,
    scenario_toml,
)
from fuzzycoupling.experiments.baselines import baseline_scenario
from fuzzycoupling.sim import (
    compute_metrics,
    load_scenario,
    scenario_names,
    scenario_text,
    simulate,
)

FILES = ("fig6.png", "fig6.svg", "fig7.png", "fig7.svg", "fig_exp3.png", "fig_exp3.svg",
         "fig_baselines.png", "fig_baselines.svg", "fig_robustness.png",
         "fig_robustness.svg", "robustness.json", "table2.json", "table2.md", "report.md")
KEYS = ("no_delay", "feedback_delay_0.1s", "computation_delay")


def test_all_names_exist() -> None:
    for name in ex.__all__:
        assert hasattr(ex, name)


def _check_table2(doc: dict[str, object]) -> None:
    for key in KEYS:
        row = doc[key]
        assert isinstance(row, dict)
        for c in ("adaptive", "constant"):
            entry = row[c]
            assert isinstance(entry["iae"], float) and entry["iae"] > 0.0
            assert "overshoot" in entry and "settling_time" in entry
    assert doc["paper"] == {"no_delay": {"adaptive": 0.918, "constant": 1.213},
                            "feedback_delay_0.1s": {"adaptive": 1.003, "constant": 1.308}}


def test_reproduce_short_horizon_writes_everything(tmp_path: Path) -> None:
    res = reproduce(tmp_path, duration=0.3, robustness_grid=3)
    for f in FILES:
        assert (tmp_path / f).is_file() and (tmp_path / f).stat().st_size > 0, f
    doc = json.loads((tmp_path / "table2.json").read_text(encoding="utf-8"))
    _check_table2(doc)
    assert doc["iae_window_s"] == [0.0, 0.3]
    assert doc == json.loads(json.dumps(res.table2))
    md = (tmp_path / "table2.md").read_text(encoding="utf-8")
    assert "0.918" in md and "1.213" in md and "ratio" in md
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    for word in ("actuator gain", "Coulomb friction", "IAE window", "fuzzycoupling reproduce",
                 "differential_evolution", "Short run", "Beyond the paper",
                 "How robust is the claim"):
        assert word in report
    # the numbers are simulate's: every table entry against a run of its own scenario
    cal = load_calibration()
    for e in EXPERIMENTS:
        for c in COUPLINGS:
            m = compute_metrics(simulate(calibrated_scenario(e, c, cal, duration=0.3)))
            assert doc[e.key][c]["iae"] == m.iae
        for k, row in doc["baselines"][e.key].items():
            m = compute_metrics(simulate(baseline_scenario(e, k, cal, duration=0.3)))
            assert row["iae"] == m.iae, (e.key, k)
            assert row["peak_force"] == m.peak_force
    rob = json.loads((tmp_path / "robustness.json").read_text(encoding="utf-8"))
    assert set(rob["fraction_adaptive_better"]) == {"committed", "second"}
    assert len(rob["grid"]["error_scale_rad"]) == 3
    assert rob == json.loads(json.dumps(res.robustness))


def test_cli_reproduce(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["reproduce", "--out", str(tmp_path), "--duration", "0.2"])
    assert res.exit_code == 0, res.output
    assert "Table 2" in res.output and "wrote" in res.output
    _check_table2(json.loads((tmp_path / "table2.json").read_text(encoding="utf-8")))


@pytest.mark.parametrize("exp", EXPERIMENTS, ids=lambda e: e.key)
@pytest.mark.parametrize("coupling", COUPLINGS)
def test_shipped_scenarios_agree_with_calibration(exp: ex.Experiment,
                                                  coupling: ex.CouplingKind) -> None:
    cal = load_calibration()
    name = scenario_name(exp, coupling)
    assert name in scenario_names()
    assert scenario_text(name) == scenario_toml(exp, coupling, cal)
    assert load_scenario(name) == calibrated_scenario(exp, coupling, cal).replace(
        name=name)


def test_cli_run_accepts_experiment_scenario(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["run", "reproduce_exp3_adaptive", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "metrics.json").is_file()

"""``reproduce`` on a short horizon, the shipped calibrated scenarios, the CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import fuzzycoupling.experiments as ex
from fuzzycoupling.analysis import port_energy
from fuzzycoupling.cli import app
from fuzzycoupling.experiments import (
    COUPLINGS,
    EXPERIMENTS,
    PAPER_TABLE2,
    calibrated_scenario,
    calibrated_scenario_text,
    load_calibration,
    reproduce,
    scenario_name,
)
from fuzzycoupling.sim import (
    SUMMARY_METRICS,
    Metrics,
    Trace,
    compute_metrics,
    load_scenario,
    scenario_names,
    shipped_scenario_text,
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


SHORT = 0.3  # s: the short horizon of the reproduce test


def _null(v: float) -> float | None:
    """How table2.json and metrics.json write a figure (NaN: null)."""
    return v if math.isfinite(v) else None


def _shipped_run(name: str, **values: float) -> tuple[Metrics, Trace]:
    """The independent reference: the shipped scenario file, shortened (and changed)
    through the public scenario API, simulated on its own."""
    s = load_scenario(name).with_values(sim__duration=SHORT, **values)
    tr = simulate(s)
    return compute_metrics(tr), tr


def _check_metrics_entry(entry: dict[str, object], m: Metrics) -> None:
    for field in ("iae", "overshoot", "settling_time", "rise_time", "steady_state_error",
                  "peak_force", "ise", "itae"):
        assert entry[field] == _null(getattr(m, field)), field


def _md_rows(md: str, n_cells: int) -> list[list[str]]:
    rows = [[c.strip() for c in line.strip("|").split("|")]
            for line in md.splitlines() if line.startswith("| ")]
    return [r for r in rows if len(r) == n_cells]


def _check_numbers_against_simulate(doc: dict[str, Any], md: str) -> None:
    """Every number of table2.json and table2.md against simulate of the shipped
    scenario of the same run."""
    table = [r for r in _md_rows(md, 8) if r[0].startswith("Haptic display")]
    figures = {(r[0], r[1]): r for r in _md_rows(md, 6)}
    assert len(table) == len(EXPERIMENTS)
    for e, md_row in zip(EXPERIMENTS, table, strict=True):
        m = {c: _shipped_run(scenario_name(e, c))[0] for c in COUPLINGS}
        for c in COUPLINGS:
            _check_metrics_entry(doc[e.key][c], m[c])
            row = figures[(str(e.number), c)]
            assert row[2] == f"{m[c].iae:.3f}"
            assert row[3] == f"{100 * m[c].overshoot:.1f} %"
        ratio = m["adaptive"].iae / m["constant"].iae
        assert doc[e.key]["ratio_adaptive_over_constant"] == ratio
        assert doc["targets"]["adaptive_below_constant_all"]["ratios"][e.key] == ratio
        if e.key in PAPER_TABLE2:
            assert doc["targets"][f"ratio_within_0.1_{e.key}"]["ours"] == ratio
        assert md_row[4:7] == [f"{m['adaptive'].iae:.3f}", f"{m['constant'].iae:.3f}",
                               f"{ratio:.3f}"]
        for k, row in doc["baselines"][e.key].items():
            bm, tr = _shipped_run(f"reproduce_exp{e.number}_{k}")
            for field in ("iae", "overshoot", "settling_time", "peak_force"):
                assert row[field] == _null(getattr(bm, field)), (e.key, k, field)
            assert row["display_energy_J"] == float(port_energy(tr).display[-1])
            coupling = load_scenario(f"reproduce_exp{e.number}_{k}").coupling
            assert (row["parameters"]["K"], row["parameters"]["B"]) == (coupling.K,
                                                                       coupling.B)


def _check_robustness_against_simulate(rob: dict[str, Any]) -> None:
    """A corner of each map: the constant IAE and the ratio at (error_scale[0],
    rate_scale[-1]) from the shipped scenarios with that plant and those scalings."""
    es, rs = rob["grid"]["error_scale_rad"][0], rob["grid"]["rate_scale_rad_per_s"][-1]
    exps = {e.key: e for e in EXPERIMENTS}
    for p, plant in rob["plants"].items():
        dev = {"device__actuator_gain": plant["actuator_gain"],
               "device__coulomb_friction": plant["coulomb_friction"]}
        for key, ratios in plant["ratio"].items():
            e = exps[key]
            mc = _shipped_run(scenario_name(e, "constant"), **dev)[0]
            ma = _shipped_run(scenario_name(e, "adaptive"), coupling__error_scale=es,
                              coupling__rate_scale=rs,
                              coupling__weight_gain=rob["weight_gain"], **dev)[0]
            # the maps sum the same samples in one 2-D reduction: last-bit differences
            assert plant["constant_iae"][key] == pytest.approx(mc.iae, rel=1e-13), (p, key)
            assert ratios[-1][0] == pytest.approx(ma.iae / mc.iae, rel=1e-13), (p, key)


def test_reproduce_short_horizon_writes_everything(tmp_path: Path) -> None:
    res = reproduce(tmp_path, duration=SHORT, robustness_grid=3)
    for f in FILES:
        assert (tmp_path / f).is_file() and (tmp_path / f).stat().st_size > 0, f
    doc = json.loads((tmp_path / "table2.json").read_text(encoding="utf-8"))
    _check_table2(doc)
    assert doc["iae_window_s"] == [0.0, SHORT]
    assert doc == json.loads(json.dumps(res.table2))
    md = (tmp_path / "table2.md").read_text(encoding="utf-8")
    assert "0.918" in md and "1.213" in md and "ratio" in md
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    for word in ("actuator gain", "Coulomb friction", "IAE window", "fuzzycoupling reproduce",
                 "differential_evolution", "Short run", "Beyond the paper",
                 "How robust is the claim"):
        assert word in report
    _check_numbers_against_simulate(doc, md)
    rob = json.loads((tmp_path / "robustness.json").read_text(encoding="utf-8"))
    assert set(rob["fraction_adaptive_better"]) == {"committed", "second"}
    assert len(rob["grid"]["error_scale_rad"]) == 3
    assert rob == json.loads(json.dumps(res.robustness))
    _check_robustness_against_simulate(rob)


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
    assert shipped_scenario_text(name) == calibrated_scenario_text(exp, coupling, cal)
    assert load_scenario(name) == calibrated_scenario(exp, coupling, cal).replace(
        name=name)


def test_cli_run_writes_simulates_metrics(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["run", "reproduce_exp3_adaptive", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    got = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    m = compute_metrics(simulate(load_scenario("reproduce_exp3_adaptive")))
    assert got == {k: _null(v) for k, v in m.as_dict().items()}
    for key in SUMMARY_METRICS:  # the printed table
        assert f"{getattr(m, key):.6g}" in res.output

"""What a person reads of a run's metrics: ``run``'s table (short title, every summary
metric with its unit from :data:`~fuzzycoupling.sim.METRIC_UNITS`), and a run that
never settles read as ``not settled`` everywhere: console, studio, sweep CSV (an
empty cell), JSON (``null`` and a ``settling_time_note``) and report.md."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from cli_helpers import invoke

from fuzzycoupling.sim import (
    METRIC_UNITS,
    NOT_SETTLED,
    SUMMARY_METRICS,
    Metrics,
    compute_metrics,
    dumps_scenario,
    load_scenario,
    metric_notes,
    metric_text,
    scenario_names,
    simulate,
)

#: a run too short to settle (the step is still rising at 0.2 s)
SHORT = load_scenario("reproduce_exp1_constant").with_values(sim__duration=0.2)


@pytest.fixture(scope="module")
def short_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("short") / "short.toml"
    p.write_text(dumps_scenario(SHORT), encoding="utf-8")
    return p


def test_summary_has_every_step_figure_and_a_unit_for_each() -> None:
    assert {"rise_time", "steady_state_error"} <= set(SUMMARY_METRICS)
    assert set(METRIC_UNITS) == set(Metrics.__dataclass_fields__)


def test_run_table_fits_80_columns_with_units(tmp_path: Path) -> None:
    name = max(scenario_names(), key=len)
    code, text = invoke("run", name, "--out", tmp_path, env={"COLUMNS": "80"})
    assert code == 0, text
    lines = text.splitlines()
    assert lines[0].strip() == name  # the title on one line
    assert all(len(line) <= 80 for line in lines if "│" in line or "┃" in line)
    m = compute_metrics(simulate(load_scenario(name)))
    for key in SUMMARY_METRICS:
        row = next(line for line in lines if line.startswith(f"│ {key} "))
        cells = [c.strip() for c in row.strip("│").split("│")]
        assert cells == [key, metric_text(key, getattr(m, key)), METRIC_UNITS[key]], row


def test_not_settled_on_the_console_and_in_json(short_file: Path, tmp_path: Path) -> None:
    m = compute_metrics(simulate(SHORT))
    assert math.isnan(m.settling_time)
    code, text = invoke("run", short_file, "--out", tmp_path)
    assert code == 0, text
    row = next(line for line in text.splitlines() if line.startswith("│ settling_time "))
    assert NOT_SETTLED in row and "nan" not in row
    doc = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    assert doc["settling_time"] is None and doc["settling_time_note"] == NOT_SETTLED
    assert metric_notes({"settling_time": 1.0, "rise_time": math.nan}) == {}


def test_not_settled_in_the_sweep_csv(short_file: Path, tmp_path: Path) -> None:
    from fuzzycoupling.analysis import read_results

    sweep = tmp_path / "sw.toml"
    sweep.write_text(f'scenario = "{short_file.as_posix()}"\n[parameters]\n'
                     '"coupling.K" = [3.5]\n', encoding="utf-8")
    code, text = invoke("sweep", sweep, "--out", tmp_path / "o", "--scheduler", "sync",
                        "--no-progress")
    assert code == 0, text
    csv_text = (tmp_path / "o" / "results.csv").read_text(encoding="utf-8")
    header, row = csv_text.splitlines()[:2]
    cell = row.split(",")[header.split(",").index("settling_time")]
    assert cell == ""  # the documented empty cell
    assert math.isnan(read_results(tmp_path / "o" / "results.csv")[0]["settling_time"])


def test_not_settled_in_the_studio_and_the_report() -> None:
    from fuzzycoupling.experiments import report
    from fuzzycoupling.studio import app, run_pair

    pair = run_pair(load_scenario("reproduce_exp1_adaptive").with_values(sim__duration=0.2))
    table = app._metrics_table(pair)
    cell = next(c for row in table.children[1:] for c in row.children
                if getattr(c, "id", "") == "metric-settling_time-constant")
    assert cell.children == NOT_SETTLED
    assert report._settle(math.nan) == report._settle(None) == NOT_SETTLED

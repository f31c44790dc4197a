"""Scenario files: shipped examples, validation errors, and the CLI."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

import fuzzycoupling.sim as sim
from fuzzycoupling.cli import app
from fuzzycoupling.sim import ScenarioError, load_scenario, parse_scenario, scenario_names


def test_all_names_exist() -> None:
    for name in sim.__all__:
        assert hasattr(sim, name)


def test_paper_scenarios_ship_and_load() -> None:
    names = scenario_names()
    for n in ("paper_exp1_pid", "paper_exp1_fuzzy", "paper_exp2_pid", "paper_exp2_fuzzy"):
        assert n in names
    e1 = load_scenario("paper_exp1_fuzzy")
    assert (e1.coupling.type, e1.coupling.K, e1.coupling.B) == ("fuzzy", 3.5, 0.12)
    assert e1.delay.feedback == 0.0 and e1.environment.amplitude == 1.744  # type: ignore[union-attr]
    e2 = load_scenario("paper_exp2_pid")
    assert (e2.coupling.type, e2.coupling.K, e2.delay.feedback) == ("pid", 0.5, 0.1)
    assert e2.delay.samples(e2.sim.period) == (100, 0)
    assert e2.operator.mass == 0.1 and e2.device.inertia == 2.438e-2


def test_load_from_path(tmp_path: Path) -> None:
    p = tmp_path / "mine.toml"
    p.write_text('[coupling]\ntype = "spring_damper"\nK = 2.0\nB = 0.1\n'
                 '[environment]\ntype = "wall"\nposition = 0.5\n', encoding="utf-8")
    s = load_scenario(p)
    assert s.name == "mine" and s.coupling.type == "spring_damper"
    assert s.environment.type == "wall"


@pytest.mark.parametrize(("text", "pattern"), [
    ("[sim]\nperiod = -0.001\n", r"\[sim\] period = -0.001: must be > 0"),
    ("[sim]\nperiod = 'fast'\n", r"\[sim\] period = 'fast': must be a number"),
    ("[sim]\nduration = 1.0005\n", r"\[sim\] duration = 1.0005: must be a whole number"),
    ("[device]\ninertia = 1\ncolour = 'red'\n", r"\[device\] unknown key 'colour'.*allowed"),
    ("[operator]\ntype = 'robot'\n", r"\[operator\] type = 'robot': must be one of"),
    ("[environment]\ntype = 'step'\nstiffness = 3.0\n", r"\[environment\] unknown key 'stif"),
    ("[coupling]\ntype = 'pid'\ndead_zone = 0.2\n", r"\[coupling\] unknown key 'dead_zone'"),
    ("[coupling]\ntype = 'fuzzy'\ndead_zone = 1.5\n", r"\[coupling\] dead_zone = 1.5"),
    ("[delay]\nfeedback = 0.0015\n", r"\[delay\] feedback = 0.0015: must be a whole number"),
    ("[sensors]\nencoder_ppr = 500.5\n", r"\[sensors\] encoder_ppr = 500.5: must be an int"),
    ("[sensors]\nquadrature = 1\n", r"\[sensors\] quadrature = 1: must be true or false"),
    ("colour = 1\n", r"unknown top-level key 'colour'"),
    ("sim = 3\n", r"sim = 3: must be a table"),
])
def test_bad_scenarios_name_key_value_and_allowed(text: str, pattern: str) -> None:
    with pytest.raises(ScenarioError, match=pattern):
        parse_scenario(tomllib.loads(text))


def test_missing_file_and_unknown_name() -> None:
    with pytest.raises(ScenarioError, match=r"^no such file: nowhere/none.toml$"):
        load_scenario("nowhere/none.toml")
    with pytest.raises(ScenarioError, match=r"^scenario = 'paper_exp9': must be a file or a "
                                            r"shipped scenario; did you mean 'paper_exp"):
        load_scenario("paper_exp9")
    with pytest.raises(ScenarioError, match=r"^scenario = 'zzz': must be a file or a "
                                            r"shipped scenario; the shipped ones: "
                                            r"paper_exp1_fuzzy, "):
        load_scenario("zzz")


def test_cli_run_writes_trace_and_metrics(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["run", "paper_exp1_pid", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "iae" in res.output
    header = (tmp_path / "trace.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    for col in ("t", "x_r", "x_i", "v_i", "f_h", "f_i"):
        assert col in header
    m = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    for key in ("iae", "ise", "itae", "overshoot", "settling_time", "peak_force"):
        assert key in m
    assert m["iae"] > 0


def test_cli_scenarios_list_show_and_bad_file(tmp_path: Path) -> None:
    r = CliRunner().invoke(app, ["scenarios", "list"])
    assert r.exit_code == 0 and "paper_exp2_fuzzy" in r.output
    r = CliRunner().invoke(app, ["scenarios", "show", "paper_exp2_fuzzy"])
    assert r.exit_code == 0 and "feedback = 0.1" in r.output
    bad = tmp_path / "bad.toml"
    bad.write_text("[sim]\nperiod = -1\n", encoding="utf-8")
    r = CliRunner().invoke(app, ["run", str(bad), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2


def test_one_rule_tells_a_file_from_a_shipped_name(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzycoupling.analysis import parse_sweep
    from fuzzycoupling.sim import scenario_source, shipped_scenario_text

    monkeypatch.chdir(tmp_path)
    assert scenario_source("paper_exp1_pid") == "paper_exp1_pid"
    assert scenario_source("missing.toml") == Path("missing.toml")
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "mine").write_text(shipped_scenario_text("paper_exp2_pid"), encoding="utf-8")
    (sub / "paper_exp1_pid").write_text(shipped_scenario_text("paper_exp2_pid"), encoding="utf-8")
    # an existing file without the suffix is a file, relative to base_dir when given
    assert scenario_source("mine", base_dir=sub) == sub / "mine"
    assert scenario_source("sub/mine") == Path("sub/mine")
    assert scenario_source("mine") == "mine"
    # the sweep file follows the same rule as the command line
    table = {"scenario": "paper_exp1_pid", "parameters": {"coupling.K": [1.0]}}
    assert parse_sweep(table, base_dir=sub).scenario.coupling.K == 0.5  # the file
    assert parse_sweep(table).scenario.coupling.K == 3.5  # the shipped one
    assert load_scenario("sub/mine").coupling.K == 0.5

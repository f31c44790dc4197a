"""What a new user's scenario file meets: a file must say which coupling it runs;
every error starts with the file's path; misspelt keys, sections and shipped names
get the close names; the shipped files say whether they are calibrated."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.runtime import load_servo_scenario
from fuzzycoupling.scenarios import catalogue
from fuzzycoupling.sim import (
    ScenarioError,
    load_scenario,
    scenario_names,
    shipped_scenario_text,
)

NO_COUPLING = "a scenario must say which coupling it runs ([coupling] type = \"none\" | " \
              "\"pid\" | \"fuzzy\""


def invoke(*args: str | Path) -> tuple[int, str]:
    """``fuzzycoupling ARGS`` in-process: the exit code and stdout then stderr (a
    clean exit, never a traceback)."""
    r = CliRunner().invoke(app, [str(a) for a in args])
    if r.exit_code != 0:
        assert isinstance(r.exception, SystemExit), r.exception
    return r.exit_code, r.output + (getattr(r, "stderr", "") or "")


def _file(tmp: Path, text: str, name: str = "my.toml") -> Path:
    p = tmp / name
    p.write_text(text, encoding="utf-8")
    return p


@pytest.mark.parametrize(("text", "what"), [
    ("", "an empty file"),
    ("# only a comment\n", "an empty file"),
    ("[sim]\nduration = 1.0\n", "no [coupling] table"),
    ('name = "x"\n[environment]\ntype = "wall"\n', "no [coupling] table"),
])
def test_a_file_without_coupling_is_refused(tmp_path: Path, text: str, what: str) -> None:
    p = _file(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value).startswith(f"{p}: {what}: {NO_COUPLING}")
    with pytest.raises(ScenarioError, match=r"no \[coupling\] table|an empty file"):
        load_servo_scenario(p)
    code, out = invoke("run", p, "--out", tmp_path / "o")
    assert code == 2 and f"error: {p}: {what}: " in out, out


def test_every_shipped_scenario_states_its_coupling_and_loads() -> None:
    for name in scenario_names():
        assert "coupling" in tomllib.loads(shipped_scenario_text(name)), name
        assert load_scenario(name).name == name


@pytest.mark.parametrize(("text", "message"), [
    ('[coupling]\ntype = "fuzzy"\ndead_zon = 0.2\n',
     "my.toml: [coupling] unknown key 'dead_zon' = 0.2: must be left out; allowed keys: "
     "K, B, Ki, dead_zone, error_scale, rate_scale, weight_gain; did you mean "
     "'dead_zone'?"),
    ('[couplng]\ntype = "pid"\n',
     "my.toml: unknown section [couplng]; did you mean [coupling]? (sections: [sim], "),
    ('[coupling]\n[devise]\ninertia = 1.0\n',
     "my.toml: unknown section [devise]; did you mean [device]?"),
    ('[coupling]\n[operator]\ntype = "hand"\n[operator.forse]\nshape = "step"\n',
     "my.toml: unknown section [operator.forse]; did you mean [operator.force]?"),
    ('descripton = "x"\n[coupling]\n',
     "my.toml: unknown top-level key 'descripton' = 'x': must be left out; allowed: name, "
     "description, calibrated, sim, "),
    ('[coupling]\ntype = "fuzy"\n',
     "my.toml: [coupling] type = 'fuzy': must be one of"),
    ("[coupling]\nK = -1\n", "my.toml: [coupling] K = -1: must be >= 0"),
    ("calibrated = 1\n[coupling]\n", "my.toml: calibrated = 1: must be true or false"),
])
def test_errors_start_with_the_path_and_suggest(tmp_path: Path, text: str,
                                                message: str) -> None:
    p = _file(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value).startswith(str(tmp_path / message)), str(info.value)
    if "unknown key" in message or "unknown top-level" in message:
        assert str(info.value).endswith("?")  # the suggestion closes the message
    assert "{" not in str(info.value)  # a table is named, never printed as a dict
    code, out = invoke("run", p, "--out", tmp_path / "o")
    assert code == 2 and out.startswith(f"error: {tmp_path / message}"), out


def test_a_misspelt_shipped_name_suggests_the_close_names() -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario("reproduce_exp1_adaptve")
    text = str(info.value)
    assert "did you mean 'reproduce_exp1_adaptive'" in text
    assert "paper_exp1_pid" not in text  # not all 22
    code, out = invoke("scenarios", "show", "paper_exp1_fuzy")
    assert code == 2 and "did you mean 'paper_exp1_fuzzy'" in out, out
    with pytest.raises(ScenarioError, match="the shipped ones: paper_exp1_fuzzy, "):
        load_scenario("zzz")  # nothing close: all of them


def test_a_missing_file_is_no_such_file(tmp_path: Path) -> None:
    code, out = invoke("run", tmp_path / "none.toml", "--out", tmp_path / "o")
    assert code == 2
    assert out.splitlines()[0] == f"error: no such file: {tmp_path / 'none.toml'}"
    assert "Errno" not in out


def test_calibrated_marks() -> None:
    marks = {s.name: s.calibrated for s in catalogue()}
    assert set(marks) == set(scenario_names())
    assert all(marks[n] is n.startswith("reproduce_") for n in marks), marks
    assert catalogue()[0].description == load_scenario(catalogue()[0].name).description
    code, out = invoke("scenarios", "list")
    assert code == 0
    lines = dict(line.split(" ", 1) for line in out.splitlines())
    assert lines["reproduce_exp1_adaptive"].startswith("[calibrated]: Experiment 1")
    assert lines["paper_exp1_fuzzy"].startswith("[sketch]: Experiment 1")


def test_calibrated_is_metadata_of_the_file_not_the_scenario(tmp_path: Path) -> None:
    text = shipped_scenario_text("reproduce_exp1_adaptive")
    assert "\ncalibrated = true\n" in text
    unmarked = _file(tmp_path, text.replace("\ncalibrated = true\n", "\n"), "x.toml")
    assert load_scenario(unmarked) == load_scenario("reproduce_exp1_adaptive").replace(
        name="reproduce_exp1_adaptive")

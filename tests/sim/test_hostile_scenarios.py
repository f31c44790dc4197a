"""Hostile scenario files: too big, overflowing, damaged; and what ``run`` writes.

Each case ends in a :class:`ScenarioError` naming the section, key, value and what
is allowed (exit 2 from the CLI, one ``error:`` line, no traceback), or in a correct
result.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.files import atomic_write, json_text
from fuzzycoupling.sim import (
    Scenario,
    ScenarioError,
    Trace,
    load_scenario,
    parse_scenario,
    shipped_scenario_text,
)
from fuzzycoupling.sim.budget import TRACE_SIGNALS, memory_budget, run_bytes
from strategies import damaged_bytes, huge_numbers

runner = CliRunner()


def _run_cli(*args: str | Path) -> tuple[int, str]:
    r = runner.invoke(app, [str(a) for a in args])
    text = r.output + (getattr(r, "stderr", "") or "")
    if r.exit_code != 0:
        assert isinstance(r.exception, SystemExit), r.exception  # not a traceback
    return r.exit_code, text


@pytest.mark.parametrize(("toml", "match"), [
    ("[sim]\nduration = 1e9", r"^\[sim\] duration = 1000000000\.0: must be shorter: at "
                              r"period = 0\.001 s it is 1000000000000 steps, .* GiB, more than "
                              r"the memory budget"),
    ("[sim]\nduration = 1e7", r"\[sim\] duration .* memory budget"),
    ("[delay]\nfeedback = 1e6", r"^\[delay\] feedback = 1000000\.0: must be shorter: it is "
                                r"1000000000 samples, .*22\.4 GiB"),
    ("[delay]\ncomputation = 1e6", r"^\[delay\] computation = 1000000\.0: must be shorter: "),
    ("[environment]\ntype = 'delayed_wall'\ndelay = 1e6", r"\[environment\] delay = "),
    ("[sim]\nperiod = 5e-324", r"\[sim\] duration = 5\.0: .*5e-324"),
    ("[sim]\nperiod = 1e-300", r"^\[sim\] duration = 5\.0: must be shorter: at period = 1e-300 s"),
    ("[device]\ngear_ratio = 1e300", r"\[device\] gear_ratio = 1e\+300: .*overflows"),
    ("[device]\ngear_ratio = 1e160", r"\[device\] gear_ratio = 1e\+160"),
    ("[device]\nrotor_inertia = 1e308\ngear_ratio = 100.0", r"\[device\] gear_ratio = 100\.0"),
    ("[operator]\nmass = 1e300\nradius = 1e10", r"^\[operator\] \(mass, radius\) = \(1e\+300, "
                                                r"10000000000\.0\): "
                                            r"must be smaller: mass · radius² overflows"),
    ("[device]\ninertia = 1e-320\nrotor_inertia = 0.0\nviscous_friction = 1e10\n"
     "[operator]\ntype = 'none'", r"\[device\] the plant"),
    ("[environment]\namplitude = 1e200", r"^\[environment\] amplitude = 1e\+200: must be "
                                         r"smaller with \[sim\] duration = 5\.0 s: the error "
                                         r"integrals"),
    ("[environment]\namplitude = -1e160", r"\[environment\] amplitude = -1e\+160"),
    ("[environment]\ntype = 'wall'\nposition = 1e300", r"\[environment\] position = 1e\+300"),
    ("[environment]\ntype = 'free_mass'\ninitial_velocity = 1e300",
     r"\[environment\] initial_velocity = 1e\+300"),
    ("[operator]\ntype = 'hand'\n[operator.force]\nshape = 'step'\namplitude = 1e300\n"
     "duration = 1.0", r"\[operator\.force\] amplitude = 1e\+300"),
    ("[coupling]\nK = 1e300\n[device]\nactuator_gain = 1e300",
     r"^\[coupling\] K = 1e\+300: must be smaller with \[device\] actuator_gain = "
     r"1e\+300: K·actuator_gain overflows"),
    ("[sim]\nduration = 1e-12", r"^\[sim\] duration = 1e-12: must be >= period = 0\.001 s "
                                r"\(a run needs at least one step\)$"),
    ("[sim]\nduration = 0.0005", r"\[sim\] duration = 0\.0005"),
    ("[sim]\nperiod = 1e308\nduration = 1.0", r"^\[sim\] duration = 1\.0: must be >= "
                                              r"period = 1e\+308 s \(a run needs at least "
                                              r"one step\)$"),
])
def test_unrunnable_scenarios_are_refused_at_load(toml: str, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        parse_scenario(tomllib.loads(toml))


def test_memory_budget_is_overridable(monkeypatch: pytest.MonkeyPatch) -> None:
    s = Scenario()
    need = run_bytes(s.sim.n_steps, 1)
    monkeypatch.setenv("FUZZYCOUPLING_MEMORY_BUDGET", str(need - 1))
    with pytest.raises(ScenarioError, match=r"memory budget"):
        Scenario()
    monkeypatch.setenv("FUZZYCOUPLING_MEMORY_BUDGET", str(need))
    assert Scenario().sim.n_steps == 5000
    monkeypatch.setenv("FUZZYCOUPLING_MEMORY_BUDGET", "lots")
    with pytest.raises(ValueError, match=r"FUZZYCOUPLING_MEMORY_BUDGET = 'lots'"):
        memory_budget()


def test_budget_counts_every_trace_signal() -> None:
    assert TRACE_SIGNALS == len(Trace.signal_names())


def test_a_run_of_one_step_is_allowed() -> None:
    s = parse_scenario({"sim": {"period": 1e-3, "duration": 1e-3}})
    assert s.sim.n_steps == 1


@pytest.mark.parametrize(("data", "match"), [
    ("[sim]\nduration = 5.0\n".encode("utf-16"), r"line 1: UTF-16 text; save it as UTF-8"),
    (b"[sim]\nduration = 5.0\n# caf\xe9\n", r"line 3: not UTF-8 text \(byte 0xe9"),
    (b"[sim]\nduration = 5.0\n\0", r"not valid TOML"),
    (b"[sim\n", r"not valid TOML"),
    (b"a = " + b"[" * 100_000, r"not valid TOML"),
    (b"[sim]\nduration = 1e309\n", r"\[sim\] duration = inf: must be finite"),
    (b"[sim]\nseed = " + b"9" * 5000 + b"\n", r"not valid TOML|seed"),
])
def test_damaged_scenario_files(tmp_path: Path, data: bytes, match: str) -> None:
    p = tmp_path / "s.toml"
    p.write_bytes(data)
    with pytest.raises(ScenarioError, match=match):
        load_scenario(p)
    code, text = _run_cli("run", p, "--out", tmp_path / "out")
    assert code == 2 and text.startswith("error: ") and "Traceback" not in text


def test_size_cap_on_scenario_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    p = tmp_path / "s.toml"
    p.write_text("# padding\n" * 200 + "[sim]\nduration = 1.0\n[coupling]\n", encoding="utf-8")
    monkeypatch.setenv("FUZZYCOUPLING_MAX_INPUT_BYTES", "1000")
    with pytest.raises(ScenarioError, match=r"larger than the 1000-byte limit"):
        load_scenario(p)
    monkeypatch.setenv("FUZZYCOUPLING_MAX_INPUT_BYTES", str(p.stat().st_size))
    assert load_scenario(p).sim.duration == 1.0


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"^no such file: .*nope.toml$"):
        load_scenario(tmp_path / "nope.toml")
    (tmp_path / "d.toml").mkdir()
    with pytest.raises(ScenarioError, match=r"^cannot read .*d.toml: Is a directory$"):
        load_scenario(tmp_path / "d.toml")


@given(data=damaged_bytes(shipped_scenario_text("paper_exp2_fuzzy").encode()))
@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_damaged_shipped_scenario_loads_or_refuses(tmp_path: Path, data: bytes) -> None:
    p = tmp_path / "damaged.toml"
    p.write_bytes(data)
    try:
        s = load_scenario(p)
    except ScenarioError as exc:
        assert str(exc)
    else:
        assert s.sim.n_steps >= 1


@given(value=huge_numbers())
@settings(max_examples=80, deadline=None)
def test_huge_values_load_or_refuse(value: float) -> None:
    for section, key in [("sim", "period"), ("sim", "duration"), ("device", "gear_ratio"),
                         ("device", "inertia"), ("environment", "amplitude"),
                         ("delay", "feedback"), ("coupling", "K"),
                         ("operator", "mass"), ("operator", "radius")]:
        try:
            s = parse_scenario({section: {key: value}})
        except ScenarioError as exc:
            assert f"[{section}]" in str(exc)
        else:
            assert s.sim.n_steps >= 1


# --------------------------------------------------------------------------- outputs
def test_run_writes_strict_json_with_null(tmp_path: Path) -> None:
    code, text = _run_cli("run", "paper_exp2_pid", "--out", tmp_path)
    assert code == 0, text
    raw = (tmp_path / "metrics.json").read_text(encoding="utf-8")
    m = json.loads(raw, parse_constant=lambda c: pytest.fail(f"bare {c} in metrics.json"))
    assert m["settling_time"] is None  # this run never settles within ±2 %
    assert math.isfinite(m["iae"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.json", "trace.csv"]


def test_json_text_is_strict() -> None:
    doc = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": {"d": (math.nan,)}}
    assert json.loads(json_text(doc)) == {"a": None, "b": [None, None, 1.5],
                                          "c": {"d": [None]}}


def test_atomic_write_leaves_old_file_or_none(tmp_path: Path) -> None:
    p = tmp_path / "trace.csv"
    p.write_text("old\n", encoding="utf-8")
    with pytest.raises(RuntimeError), atomic_write(p) as fh:
        fh.write("partial")
        raise RuntimeError("killed")
    assert p.read_text(encoding="utf-8") == "old\n"
    assert [q.name for q in tmp_path.iterdir()] == ["trace.csv"]  # no temp file left
    with atomic_write(tmp_path / "new.csv") as fh:
        fh.write("x\n")
    assert (tmp_path / "new.csv").read_text(encoding="utf-8") == "x\n"


def test_run_failure_is_exit_1(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import fuzzycoupling.sim as sim

    def boom(_: object) -> None:
        raise MemoryError("cannot allocate")

    monkeypatch.setattr(sim, "simulate", boom)
    code, text = _run_cli("run", "paper_exp1_pid", "--out", tmp_path)
    assert code == 1 and "MemoryError" in text
    assert not (tmp_path / "trace.csv").exists()

"""``tune``: every tuned value within the documented bounds, and what the command
writes (where, under which name, with which description)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from fuzzycoupling.analysis import tune
from fuzzycoupling.analysis.tuning import BOUNDS
from fuzzycoupling.cli import app
from fuzzycoupling.sim import dumps_scenario, load_scenario

FUZZY = load_scenario("reproduce_exp1_adaptive").with_values(sim__duration=0.3)


def _within(params: dict[str, float]) -> None:
    for k, v in params.items():
        lo, hi, _ = BOUNDS[k]
        assert lo <= v <= hi, (k, v, (lo, hi))


@settings(max_examples=4, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(starts=st.integers(0, 1), seed=st.integers(0, 3),
       weight_gain=st.floats(0.0, 5.0), K=st.floats(0.001, 1000.0))
def test_every_tuned_value_is_within_its_bounds(starts: int, seed: int, weight_gain: float,
                                                K: float) -> None:
    """Whatever the start (the scenario's own gains may lie outside the bounds) and
    however few starts, the result is inside them."""
    sc = FUZZY.with_values(coupling__weight_gain=weight_gain, coupling__K=K)
    r = tune(sc, starts=starts, seed=seed, screen=4, max_evaluations=6, workers=1)
    _within(r.parameters)
    for start in r.starts:
        _within({k.partition(".")[2]: v for k, v in start.items()})


def test_weight_gain_keeps_delta_in_0_2() -> None:
    """δ = 1 + g·f with f in [-1, 1]: g above 1 would reverse the set point."""
    assert BOUNDS["weight_gain"][:2] == (0.0, 1.0)


def test_the_help_states_the_bounds() -> None:
    res = CliRunner().invoke(app, ["tune", "--help"], env={"COLUMNS": "200"})
    text = " ".join(res.output.split())
    for k, (lo, hi, _) in BOUNDS.items():
        assert re.search(rf"{k} {lo:g}–{hi:g}\b", text), (k, text)
    assert "0: those two only" in text and "current folder" in text


def test_starts_below_0_is_refused() -> None:
    res = CliRunner().invoke(app, ["tune", "paper_exp1_pid", "--starts", "-1"])
    assert res.exit_code == 2


def test_cli_tune_writes_where_asked_and_says_so(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    src = tmp_path / "s.toml"
    src.write_text(dumps_scenario(load_scenario("paper_exp1_pid")
                                  .with_values(sim__duration=0.3)), encoding="utf-8")
    args = ["tune", str(src), "--starts", "0", "--workers", "1"]
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, args)  # no --out: the current folder
    assert res.exit_code == 0, res.output
    default = Path("paper_exp1_pid_tuned.toml")
    assert f"wrote {default}" in res.output and (tmp_path / default).is_file()
    tuned = load_scenario(tmp_path / default)
    d = tuned.description
    assert "K = 3.5" not in d and "B = 0.12" not in d
    for k in ("K", "B", "Ki"):
        assert f"{k} = {getattr(tuned.coupling, k):.6g}" in d, d
    folder = tmp_path / "out"
    folder.mkdir()
    for out, want in ((folder, folder / default.name),                 # an existing folder
                      (f"{tmp_path / 'new'}/", tmp_path / "new" / default.name),  # ends in /
                      (tmp_path / "mine.toml", tmp_path / "mine.toml")):          # a file
        res = CliRunner().invoke(app, [*args, "--out", str(out)])
        assert res.exit_code == 0, res.output
        assert f"wrote {want}" in res.output and want.is_file()

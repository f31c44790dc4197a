"""The scenario writer: what :func:`dumps_scenario` / :func:`write_scenario` write reads
back (:func:`parse_scenario`, :func:`load_scenario`) to an equal scenario, floats exact
(``repr``) and strings escaped as TOML requires."""

from __future__ import annotations

import math
import tempfile
import tomllib
from pathlib import Path

import pytest
from hypothesis import given, settings

from fuzzycoupling.sim import (
    Scenario,
    dumps_scenario,
    load_scenario,
    parse_scenario,
    scenario_names,
    scenario_table,
    write_scenario,
)
from strategies import TOML_HARD_CHARACTERS, scenario_strings, scenarios


@settings(max_examples=150, deadline=None)
@given(s=scenarios())
def test_a_written_scenario_reads_back_equal(s: Scenario) -> None:
    text = dumps_scenario(s)
    assert parse_scenario(tomllib.loads(text), name="elsewhere") == s
    assert dumps_scenario(scenario_table(s)) == text


@settings(max_examples=25, deadline=None)
@given(s=scenarios(), header=scenario_strings().filter(
    lambda h: not any((c < " " and c != "\t") or c == "\x7f" for c in h)))
def test_a_written_file_loads_equal(s: Scenario, header: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.toml"
        write_scenario(path, s, header=header)
        assert load_scenario(path) == s
        if header:
            assert path.read_text(encoding="utf-8").startswith(f"# {header}\n")


@given(name=scenario_strings(), description=scenario_strings())
def test_strings_that_need_escapes_come_back(name: str, description: str) -> None:
    data = tomllib.loads(dumps_scenario(Scenario(name=name, description=description)))
    assert (data["name"], data["description"]) == (name, description)


def test_every_hard_character_and_full_precision_floats() -> None:
    s = Scenario(name=TOML_HARD_CHARACTERS, description=TOML_HARD_CHARACTERS[::-1])
    s = s.with_values(device__inertia=0.1 + 0.2, device__torque_limit=math.inf,
                      coupling__K=5e-324, coupling__B=1 / 3)
    back = parse_scenario(tomllib.loads(dumps_scenario(s)))
    assert back == s and back.device.inertia == 0.30000000000000004
    assert back.coupling.K == 5e-324 and back.device.torque_limit == math.inf


@pytest.mark.parametrize("name", scenario_names())
def test_shipped_scenarios_round_trip(name: str) -> None:
    s = load_scenario(name)
    assert parse_scenario(tomllib.loads(dumps_scenario(s)), name=name) == s


@pytest.mark.parametrize("header", ["two\nlines", "a\rb", "nul\x00", "del\x7f"])
def test_a_header_is_one_line_of_text(header: str) -> None:
    with pytest.raises(ValueError, match=r"header = .*one line"):
        dumps_scenario(Scenario(), header=header)

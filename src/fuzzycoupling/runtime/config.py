"""Scenario files for the servo loop: the simulator's scenario plus a ``[safety]`` table.

:func:`fuzzycoupling.sim.load_scenario` rejects unknown top-level keys, so
:func:`load_servo_scenario` reads the TOML itself, takes ``[safety]`` out (validated
by :func:`~fuzzycoupling.runtime.safety.read_safety`) and hands the rest to
:func:`fuzzycoupling.sim.parse_scenario`.  The ``[delay]`` section describes the
link, which on a real device is the transport itself: the servo loop does not add
it in software (inject it with ``device serve --delay``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from fuzzycoupling.coupling import (
    Coupling,
    FuzzyCoupling,
    PIDCoupling,
    SpringDamperCoupling,
)
from fuzzycoupling.files import parse_toml, read_text
from fuzzycoupling.fuzzy import paper_engine
from fuzzycoupling.runtime.safety import SafetyLimits, read_safety
from fuzzycoupling.sim import Scenario, ScenarioError, parse_scenario, scenario_text

__all__ = ["NullCoupling", "ServoScenario", "build_coupling", "load_servo_scenario",
           "parse_servo_scenario"]


@dataclass(frozen=True)
class ServoScenario:
    """A scenario, its safety limits (torque limit resolved) and its TOML text."""

    scenario: Scenario
    safety: SafetyLimits
    text: str


def load_servo_scenario(source: str | Path) -> ServoScenario:
    """Load a scenario file (or shipped name) with an optional ``[safety]`` table."""
    path = Path(source)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ScenarioError(f"scenario file {str(path)!r} not found")
        text = read_text(path, ScenarioError, what="scenario file")
        name = path.stem
    else:
        text = scenario_text(str(source))
        name = str(source)
    return parse_servo_scenario(text, name=name, source=str(source))


def parse_servo_scenario(text: str, *, name: str = "scenario",
                         source: str = "<text>") -> ServoScenario:
    """:func:`load_servo_scenario` of TOML ``text``."""
    data = parse_toml(text, source, ScenarioError)
    table = data.pop("safety", {})
    if not isinstance(table, dict):
        raise ScenarioError(f"safety = {table!r}: must be a table [safety]")
    limits = read_safety(table)
    scenario = parse_scenario(data, name=name)
    return ServoScenario(scenario, limits.resolved(scenario.device.torque_limit), text)


class NullCoupling:
    """``type = "none"``: always zero torque (still guarded by the safety layer)."""

    def __init__(self, T: float) -> None:
        self._T = T
        self._fault = False

    @property
    def T(self) -> float:
        return self._T

    def reset(self) -> None:
        self._fault = False

    def step(self, a: float, b: float, /) -> float:
        return 0.0

    @property
    def components(self) -> object:
        return None

    @property
    def fault(self) -> bool:
        return self._fault


def build_coupling(scenario: Scenario, T: float | None = None) -> Coupling:
    """The scenario's coupling at period ``T`` (default the scenario's), configured as
    :func:`fuzzycoupling.sim.simulate` configures its compiled kernel (output limits
    at the device's torque limit, zero initial state, Fig. 3's two rule tables)."""
    c = scenario.coupling
    T = scenario.sim.period if T is None else T
    lim = scenario.device.torque_limit
    limits = (-lim, lim)
    if c.type == "pid":
        return PIDCoupling(c.K, c.B, c.Ki, T, output_limits=limits)
    if c.type == "fuzzy":
        return FuzzyCoupling(c.K, c.B, c.Ki, T, engine=paper_engine(c.dead_zone),
                             negative_engine=paper_engine(c.dead_zone, reference_sign=-1),
                             error_scale=c.error_scale, rate_scale=c.rate_scale,
                             weight_gain=c.weight_gain, output_limits=limits)
    if c.type == "spring_damper":
        return SpringDamperCoupling(c.K, c.B, T)
    return NullCoupling(T)

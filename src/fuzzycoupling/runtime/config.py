"""Scenario files for the servo loop: the simulator's own schema, ``[safety]`` included.

``servo`` and ``run`` read the same file the same way (:func:`fuzzycoupling.sim.load_scenario`)
and build the same controller (:func:`fuzzycoupling.sim.build_coupling`).  One
difference is kept on purpose: a file without a ``[safety]`` table runs in the servo
with the default limits of :class:`~fuzzycoupling.coupling.SafetyLimits` (a 0.25 s
start ramp, 30 rad/s velocity limit, 10-period watchdog), because a device is never
driven unguarded, while ``run`` simulates no safety layer for it.  Lockstep
equivalence of ``servo`` and ``run`` therefore holds for a file that states its
``[safety]`` table.

The ``[delay]`` section describes the link, which on a real device is the transport
itself: the servo loop does not add it in software (``device serve --delay`` injects
it; the in-process ``sim://`` device simulates the scenario's own).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from fuzzycoupling.coupling import SafetyLimits
from fuzzycoupling.files import parse_toml
from fuzzycoupling.sim import (
    Scenario,
    ScenarioError,
    build_safety,
    parse_scenario,
    parse_scenario_text,
    read_scenario_text,
)

__all__ = ["SERVO_DEFAULT_SAFETY", "ServoScenario", "load_servo_scenario",
           "parse_servo_scenario"]

#: the limits the servo applies to a scenario without a ``[safety]`` table
SERVO_DEFAULT_SAFETY = SafetyLimits()


@dataclass(frozen=True)
class ServoScenario:
    """A scenario, the safety limits the servo runs (torque limit resolved) and its
    TOML text."""

    scenario: Scenario
    safety: SafetyLimits
    text: str


def load_servo_scenario(source: str | Path) -> ServoScenario:
    """Load a scenario file (or shipped name) with an optional ``[safety]`` table; the
    file must have a ``[coupling]`` table (:func:`fuzzycoupling.sim.parse_scenario_text`)."""
    text, name = read_scenario_text(source)
    return _servo_scenario(parse_scenario_text(text, source=str(source), name=name), text)


def parse_servo_scenario(text: str, *, name: str = "scenario",
                         source: str = "<text>") -> ServoScenario:
    """:func:`load_servo_scenario` of TOML ``text`` as the servo ran it (a
    recording's): its sections as the file gave them, a missing one at its defaults."""
    data = parse_toml(text, source, ScenarioError)
    return _servo_scenario(parse_scenario(data, name=name), text)


def _servo_scenario(scenario: Scenario, text: str) -> ServoScenario:
    """``scenario`` with the limits the servo runs (its ``[safety]`` or the default)."""
    limits = build_safety(scenario, SERVO_DEFAULT_SAFETY)
    if limits is None:  # unreachable: a default is given
        raise ScenarioError("no safety limits")
    return ServoScenario(scenario, limits, text)

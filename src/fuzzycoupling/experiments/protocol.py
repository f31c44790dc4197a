"""The three experiments of Section 4.2 and every parameter they use, with its source.

The paper gives the test bed (Section 4.1), the wall step, the gains and Table 2.  What
it leaves out is either fixed here by a stated physical assumption (:data:`FIXED`) or
calibrated by the protocol of :mod:`fuzzycoupling.experiments.calibration` and read
from ``calibration.json`` (:class:`Calibration`).  :func:`build_scenario` combines the
two into the :class:`~fuzzycoupling.sim.Scenario` of one run; the shipped scenario
files ``reproduce_exp*_*.toml`` are :func:`calibrated_scenario_text` of the same.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from fuzzycoupling.files import read_text
from fuzzycoupling.models import PAPER_WALL_ANGLE, Delays, Device, PointMass, Sensors, Step
from fuzzycoupling.sim import CouplingSpec, Scenario, SimSettings, dumps_scenario, scenario_table

__all__ = [
    "COUPLINGS",
    "EXPERIMENTS",
    "FIXED",
    "PAPER_TABLE2",
    "PROTOCOL_VERSION",
    "Calibration",
    "CouplingKind",
    "Experiment",
    "FixedParameter",
    "build_scenario",
    "calibrated_scenario",
    "calibrated_scenario_text",
    "experiment",
    "generated_scenario_text",
    "load_calibration",
    "scenario_name",
]

#: Bumped whenever the protocol (fixed values, unknowns, bounds, objective) changes.
PROTOCOL_VERSION = 1

CouplingKind = Literal["adaptive", "constant"]
#: adaptive = the fuzzy set-point-weighted coupling of eq. (4); constant = eq. (3).
COUPLINGS: tuple[CouplingKind, ...] = ("adaptive", "constant")
_COUPLING_TYPE = {"adaptive": "fuzzy", "constant": "pid"}

#: Table 2 of the paper (IAE, rad·s).
PAPER_TABLE2: dict[str, dict[str, float]] = {
    "no_delay": {"adaptive": 0.918, "constant": 1.213},
    "feedback_delay_0.1s": {"adaptive": 1.003, "constant": 1.308},
}


@dataclass(frozen=True)
class Experiment:
    """One experiment of Section 4.2: the wall step with gains K (N·m/rad per unit),
    B (N·m·s/rad per unit) and delays (s)."""

    key: str
    number: int
    title: str
    figure: str
    K: float
    B: float
    feedback_delay: float
    computation_delay: float

    @property
    def paper(self) -> dict[str, float] | None:
        """The paper's Table 2 row, or None (experiment 3 has none)."""
        return PAPER_TABLE2.get(self.key)


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("no_delay", 1, "Interaction with no time delay", "fig6",
               K=3.5, B=0.12, feedback_delay=0.0, computation_delay=0.0),
    Experiment("feedback_delay_0.1s", 2, "Interaction with 0.1 s feedback-signal delay",
               "fig7", K=0.5, B=0.12, feedback_delay=0.1, computation_delay=0.0),
    # Section 4.1 names a computational delay besides the feedback delay but reports no
    # figure for it: the same 0.1 s and the same gains as experiment 2, so the two
    # differ only in where the delay sits (command path instead of measurement path).
    Experiment("computation_delay", 3, "Interaction with 0.1 s computational delay",
               "fig_exp3", K=0.5, B=0.12, feedback_delay=0.0, computation_delay=0.1),
)


def experiment(key: str) -> Experiment:
    """The experiment with ``key`` (``"no_delay"``, ``"feedback_delay_0.1s"``,
    ``"computation_delay"``)."""
    for e in EXPERIMENTS:
        if e.key == key:
            return e
    raise ValueError(f"experiment {key!r}: must be one of {[e.key for e in EXPERIMENTS]}")


@dataclass(frozen=True)
class FixedParameter:
    """A parameter the protocol fixes rather than calibrates: its value, unit, where
    it comes from (``"paper"`` or ``"assumption"``) and why."""

    value: float | int | str | bool
    unit: str
    source: str
    reason: str


#: Every parameter that is not calibrated.  Keys are ``section.field`` of a Scenario.
FIXED: dict[str, FixedParameter] = {
    "device.inertia": FixedParameter(2.438e-2, "kg·m²", "paper", "Section 4.1, link inertia"),
    "device.gear_ratio": FixedParameter(80.0, "-", "paper", "Section 4.1, gearbox 1:80"),
    "sensors.encoder_ppr": FixedParameter(500, "pulses/rev", "paper", "Section 4.1"),
    "sensors.force_resolution": FixedParameter(0.005, "N", "paper", "Section 4.1"),
    "operator.mass": FixedParameter(0.1, "kg", "paper", "Section 4.1: point mass replaces the "
                               "operator"),
    "environment.amplitude": FixedParameter(PAPER_WALL_ANGLE, "rad", "paper",
                                       f"Section 4.2: wall met at θ = {PAPER_WALL_ANGLE}, "
                                       "a displacement step of the VE"),
    "sim.period": FixedParameter(1e-3, "s", "assumption",
                            "1 kHz servo rate, the usual rate of a DS1103-class DSP "
                            "haptic loop; the paper does not state T"),
    "sim.duration": FixedParameter(5.0, "s", "assumption",
                              "IAE window [0, 5) s from the step: long enough for both "
                              "constant couplings to come to rest (the paper states no "
                              "window or figure length)"),
    "device.rotor_inertia": FixedParameter(1.08e-6, "kg·m²", "assumption",
                                      "Maxon RE 25 class motor (10.8 g·cm²); reflected "
                                      "×80² = 6.9e-3 kg·m², 28 % of the link"),
    "device.viscous_friction": FixedParameter(0.01, "N·m·s/rad", "assumption",
                                         "small joint-side viscous term of a gearmotor; "
                                         "Coulomb friction, not viscous, is identified"),
    "device.torque_limit": FixedParameter(2.8, "N·m", "assumption",
                                     "80 · 23.4 mN·m/A · 1.5 A: continuous current of a "
                                     "25 mm motor, gearbox efficiency 1"),
    "device.torque_constant": FixedParameter(23.4e-3, "N·m/A", "assumption",
                                        "Maxon RE 25 class; used only to interpret the "
                                        "identified actuator gain as an amplifier gain"),
    "operator.radius": FixedParameter(0.15, "m", "assumption",
                                 "force sensor near the end of a 0.3 m link (a uniform "
                                 "0.81 kg bar of 0.3 m has the paper's inertia)"),
    "sensors.encoder_location": FixedParameter("motor", "-", "assumption",
                                          "500-line encoders are motor-mounted"),
    "sensors.quadrature": FixedParameter(True, "-", "assumption",
                                    "the DSP's encoder interface decodes ×4"),
    "sensors.velocity_cutoff": FixedParameter(0.0, "Hz", "assumption",
                                         "eq. (3)'s plain backward difference"),
    "coupling.dead_zone": FixedParameter(0.1, "-", "assumption",
                                    "rule: the engine default d = 0.1 of the normalized "
                                    "inputs (Fig. 4); f = 0 exactly for inputs within ±0.05"),
}


@dataclass(frozen=True)
class Calibration:
    """The calibrated values (see ``calibration.json`` for their provenance).

    Attributes
    ----------
    actuator_gain : joint N·m per unit of coupling output (identified, constant rows)
    coulomb_friction : joint-side Coulomb friction, N·m (identified, constant rows)
    Ki : integral gain, N·m/(rad·s) per unit (rule)
    error_scale : Δx mapped to fuzzy input 1, rad (tuned on experiment 1)
    rate_scale : Δẋ mapped to fuzzy input 1, rad/s (tuned on experiment 1)
    weight_gain : g in δ = 1 + g·f (tuned on experiment 1)
    record : the whole JSON record (provenance)
    """

    actuator_gain: float
    coulomb_friction: float
    Ki: float
    error_scale: float
    rate_scale: float
    weight_gain: float
    record: dict[str, Any]

    @classmethod
    def from_record(cls, record: dict[str, Any]) -> Calibration:
        """From the ``calibration.json`` record; ValueError names a missing key."""
        try:
            plant = record["plant"]["solution"]
            fz = record["fuzzy"]["solution"]
            ki = record["ki"]["value"]
            return cls(actuator_gain=float(plant["actuator_gain"]),
                       coulomb_friction=float(plant["coulomb_friction"]), Ki=float(ki),
                       error_scale=float(fz["error_scale"]),
                       rate_scale=float(fz["rate_scale"]),
                       weight_gain=float(fz["weight_gain"]), record=record)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"calibration record: missing or malformed entry {exc}") from None


def _packaged_calibration() -> Path:
    return Path(str(resources.files("fuzzycoupling.experiments") / "calibration.json"))


def load_calibration(path: str | Path | None = None) -> Calibration:
    """The committed calibration (package data), or the one in ``path``."""
    p = _packaged_calibration() if path is None else Path(path)
    text = read_text(p, ValueError, what="calibration file")
    try:
        record = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"calibration file {str(p)!r}: not valid JSON: {exc}") from None
    return Calibration.from_record(record)


def _fixed(key: str) -> Any:
    return FIXED[key].value


def build_scenario(exp: Experiment, coupling: CouplingKind, *,
                   actuator_gain: float, coulomb_friction: float, Ki: float,
                   error_scale: float = 1.0, rate_scale: float = 1.0,
                   weight_gain: float = 0.0, duration: float | None = None) -> Scenario:
    """The scenario of one run from the fixed values and the given calibrated ones."""
    dur = float(_fixed("sim.duration")) if duration is None else duration
    ctype = _COUPLING_TYPE[coupling]
    if ctype == "pid":  # the fuzzy values do not apply: leave the schema's defaults
        spec = CouplingSpec(type=ctype, K=exp.K, B=exp.B, Ki=Ki)
    else:
        spec = CouplingSpec(type=ctype, K=exp.K, B=exp.B, Ki=Ki,
                            dead_zone=float(_fixed("coupling.dead_zone")),
                            error_scale=error_scale, rate_scale=rate_scale,
                            weight_gain=weight_gain)
    device = Device(inertia=float(_fixed("device.inertia")),
                    gear_ratio=float(_fixed("device.gear_ratio")),
                    torque_constant=float(_fixed("device.torque_constant")),
                    rotor_inertia=float(_fixed("device.rotor_inertia")),
                    viscous_friction=float(_fixed("device.viscous_friction")),
                    coulomb_friction=coulomb_friction,
                    torque_limit=float(_fixed("device.torque_limit")),
                    actuator_gain=actuator_gain)
    sensors = Sensors(encoder_ppr=int(_fixed("sensors.encoder_ppr")),
                      encoder_location=str(_fixed("sensors.encoder_location")),
                      quadrature=bool(_fixed("sensors.quadrature")),
                      gear_ratio=device.gear_ratio,
                      force_resolution=float(_fixed("sensors.force_resolution")),
                      velocity_cutoff=float(_fixed("sensors.velocity_cutoff")))
    return Scenario(
        name=scenario_name(exp, coupling),
        description=(f"Experiment {exp.number} ({exp.title}), {coupling} coupling: "
                     f"K = {exp.K:g}, B = {exp.B:g}; calibrated per calibration.json"),
        sim=SimSettings(period=float(_fixed("sim.period")), duration=dur, seed=0),
        device=device, sensors=sensors,
        operator=PointMass(mass=float(_fixed("operator.mass")),
                           radius=float(_fixed("operator.radius"))),
        environment=Step(amplitude=float(_fixed("environment.amplitude"))),
        coupling=spec,
        delay=Delays(feedback=exp.feedback_delay, computation=exp.computation_delay),
    )


def calibrated_scenario(exp: Experiment, coupling: CouplingKind, cal: Calibration, *,
                        duration: float | None = None) -> Scenario:
    """:func:`build_scenario` with every calibrated value from ``cal``."""
    return build_scenario(exp, coupling, actuator_gain=cal.actuator_gain,
                          coulomb_friction=cal.coulomb_friction, Ki=cal.Ki,
                          error_scale=cal.error_scale, rate_scale=cal.rate_scale,
                          weight_gain=cal.weight_gain, duration=duration)


def scenario_name(exp: Experiment, coupling: str) -> str:
    """Shipped scenario name, e.g. ``reproduce_exp1_adaptive``."""
    return f"reproduce_exp{exp.number}_{coupling}"


def calibrated_scenario_text(exp: Experiment, coupling: CouplingKind,
                             cal: Calibration) -> str:
    """The TOML text of the calibrated scenario (what ``reproduce_exp*_*.toml`` holds)."""
    return generated_scenario_text(calibrated_scenario(exp, coupling, cal), cal)


def generated_scenario_text(s: Scenario, cal: Calibration,
                            generator: str = "fuzzycoupling calibrate") -> str:
    """The TOML text of a scenario built on the calibrated test bed, with a header
    naming its generator and the calibration protocol version, marked ``calibrated =
    true`` (:mod:`fuzzycoupling.sim.scenario`).  The VE's keys at the
    schema's defaults besides its amplitude (the step's start and causality, which
    the protocol never sets) are left out, as they always were."""
    table = {"name": s.name, "description": s.description, "calibrated": True,
             **scenario_table(s)}  # calibrated: the mark `scenarios list` shows
    defaults = scenario_table(Scenario())["environment"]
    table["environment"] = {k: v for k, v in table["environment"].items()
                            if k in ("type", "amplitude") or defaults.get(k) != v}
    return dumps_scenario(table, header=(
        f"Generated by `{generator}` from calibration.json (protocol "
        f"v{cal.record.get('protocol_version', '?')}); do not edit by hand."))

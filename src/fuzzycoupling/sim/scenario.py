"""Scenario files: TOML, validated on load into frozen dataclasses.

Schema (a file must have a ``[coupling]`` table; every other section and key is
optional, its default the paper's test bed)::

    name = "..."          description = "..."
    calibrated = true | false   (metadata: the file is calibrated to Table 2, see below)
    [sim]         period (s, > 0), duration (s, > 0, whole periods), seed (int >= 0)
    [device]      inertia, gear_ratio, torque_constant, amplifier_gain, rotor_inertia,
                  viscous_friction, coulomb_friction, torque_limit (inf allowed),
                  actuator_gain (N·m of joint torque per unit of coupling output)
    [sensors]     encoder_ppr (0 = ideal), encoder_location ("motor" | "joint"),
                  quadrature, force_resolution (0 = ideal), force_noise, velocity_cutoff
    [operator]    type = "point_mass" | "none" | "hand"; mass, radius, damping, stiffness
    [operator.force]  shape, amplitude, start, duration, frequency (hand only)
    [environment] type = "step" | "wall" | "free_mass" | "delayed_wall"; amplitude,
                  step_time, position, stiffness, damping, mass, initial_velocity,
                  delay, causality ("admittance" | "impedance")
    [coupling]    type = "pid" | "fuzzy" | "spring_damper" | "adams_hannaford" |
                  "passivity" | "none"; K, B, Ki; fuzzy: dead_zone, error_scale,
                  rate_scale, weight_gain; adams_hannaford: K, B (absent: chosen by
                  the Adams-Hannaford rule from the device, see below); passivity:
                  wraps = "fuzzy" | "pid", alpha_max, v2_floor, and the keys of the
                  wrapped type
    [delay]       feedback, computation (s; whole numbers of periods, else refused)
    [safety]      torque_limit, ramp_time, velocity_limit, brake_damping,
                  watchdog_periods, device_timeout (optional: without the table the
                  simulation has no safety layer; with it, the layer the servo runs
                  is simulated, see :mod:`fuzzycoupling.coupling.safety`)

A bad file raises :class:`ScenarioError` starting with the file's path (or the
shipped name), then naming the section and key, the value, and what is allowed (an
unknown key, section or shipped name with the close names,
:func:`fuzzycoupling.validate.did_you_mean`); so does a file without a ``[coupling]``
table, one that is not UTF-8 TOML (with its line), one larger than the input-file cap
or missing (:mod:`fuzzycoupling.files`), and a run that would exceed the memory budget
or overflow (:mod:`fuzzycoupling.sim.budget`).

``calibrated = true`` marks a file whose test bed, gains and fuzzy scalings come from
the calibration protocol (``fuzzycoupling calibrate`` writes the shipped
``reproduce_*`` files so); the ``paper_*`` files are uncalibrated sketches of the
paper's set-up (actuator gain 1).  It describes the file, not the physics: it is not
part of :class:`Scenario`, and :func:`shipped_scenarios` reads it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fuzzycoupling.coupling import (
    SafetyError,
    SafetyLimits,
    adams_hannaford_design,
    colgate_design,
    parse_safety,
)
from fuzzycoupling.files import parse_toml, read_text
from fuzzycoupling.models import (
    DelayedWall,
    Delays,
    Device,
    Environment,
    ForceProfile,
    FreeMass,
    Hand,
    NoOperator,
    Operator,
    PointMass,
    Sensors,
    Step,
    Wall,
    delay_samples,
)
from fuzzycoupling.scenarios import shipped_files, shipped_text
from fuzzycoupling.sim.budget import RunShape, check_run
from fuzzycoupling.validate import check_choice, check_int, check_real, did_you_mean, invalid

__all__ = [
    "COUPLING_TYPES",
    "DESIGN_RULES",
    "PASSIVITY_WRAPS",
    "CouplingSpec",
    "Scenario",
    "ScenarioError",
    "SimSettings",
    "coupling_keys",
    "designed_gains",
    "load_scenario",
    "parse_scenario",
    "parse_scenario_text",
    "read_scenario_text",
    "scenario_names",
    "scenario_source",
    "shipped_scenario_text",
]

COUPLING_TYPES = ("none", "pid", "fuzzy", "spring_damper", "adams_hannaford", "passivity")
#: what a passivity observer/controller may wrap
PASSIVITY_WRAPS = ("fuzzy", "pid")
_OPERATORS: dict[str, type[Any]] = {"none": NoOperator, "point_mass": PointMass,
                                    "hand": Hand}
_ENVIRONMENTS: dict[str, type[Any]] = {"step": Step, "wall": Wall, "free_mass": FreeMass,
                                       "delayed_wall": DelayedWall}
_COUPLING_KEYS = {
    "none": (),
    "pid": ("K", "B", "Ki"),
    "fuzzy": ("K", "B", "Ki", "dead_zone", "error_scale", "rate_scale", "weight_gain"),
    "spring_damper": ("K", "B"),
    "adams_hannaford": ("K", "B"),
}
_PASSIVITY_KEYS = ("wraps", "alpha_max", "v2_floor")


class ScenarioError(ValueError):
    """A scenario file or table that does not fit the schema."""


@dataclass(frozen=True)
class SimSettings:
    """Sampling period T (s), duration (s) and random seed."""

    period: float = 1e-3
    duration: float = 5.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "period", check_real("period", self.period, positive=True))
        object.__setattr__(self, "duration",
                           check_real("duration", self.duration, positive=True))
        check_int("seed", self.seed, nonnegative=True)
        if delay_samples("duration", self.duration, self.period) < 1:
            raise invalid("duration", self.duration, f">= period = {self.period!r} s (a run "
                          "needs at least one step)")

    @property
    def n_steps(self) -> int:
        """Number of sampling periods in the run."""
        return delay_samples("duration", self.duration, self.period)


@dataclass(frozen=True)
class CouplingSpec:
    """Which coupling and its gains.

    Parameters the paper does not give are placeholders for calibration:
    ``Ki = 0.1`` N·m/(rad·s) (integral time K/Ki = 35 s at K = 3.5: removes the
    Coulomb-friction offset without touching the transient the paper compares);
    ``dead_zone = 0.1`` (the engine default, normalized); ``error_scale = 2.0`` rad
    (the 1.744 rad step maps inside [-1, 1]); ``rate_scale = 10`` rad/s (the speed of
    a hand-driven link; faster rates saturate the input term); ``weight_gain = 1``
    (δ = 1 + f exactly as eq. 4).

    ``passivity`` wraps the coupling ``wraps`` (its own keys as above) in Hannaford and
    Ryu's passivity observer/controller with damping cap ``alpha_max``
    (N·m·s/rad, inf: none) and v² floor ``v2_floor`` ((rad/s)²).  For
    ``adams_hannaford`` without K and B in the file, :func:`parse_scenario` fills
    them from :func:`fuzzycoupling.coupling.adams_hannaford_design` of the device's
    mass and damping (operator included) and T, divided by the actuator gain, and
    sets ``design = "adams_hannaford"``.
    """

    type: str = "pid"
    K: float = 3.5
    B: float = 0.12
    Ki: float = 0.1
    dead_zone: float = 0.1
    error_scale: float = 2.0
    rate_scale: float = 10.0
    weight_gain: float = 1.0
    wraps: str = "fuzzy"
    alpha_max: float = math.inf
    v2_floor: float = 1e-6
    design: str = ""

    def __post_init__(self) -> None:
        check_choice("type", self.type, COUPLING_TYPES)
        check_choice("wraps", self.wraps, PASSIVITY_WRAPS)
        check_choice("design", self.design, ("", "adams_hannaford"))
        a = self.alpha_max
        if not (isinstance(a, int | float) and not isinstance(a, bool) and a == math.inf):
            object.__setattr__(self, "alpha_max", check_real("alpha_max", a, positive=True))
        else:
            object.__setattr__(self, "alpha_max", math.inf)
        object.__setattr__(self, "v2_floor", check_real("v2_floor", self.v2_floor,
                                                        positive=True))
        for name in ("K", "B", "Ki", "weight_gain"):
            object.__setattr__(self, name, check_real(name, getattr(self, name),
                                                      nonnegative=True))
        for name in ("error_scale", "rate_scale"):
            object.__setattr__(self, name, check_real(name, getattr(self, name),
                                                      positive=True))
        d = check_real("dead_zone", self.dead_zone, nonnegative=True)
        if not d < 1.0:
            raise invalid("dead_zone", self.dead_zone, "in [0, 1)")
        object.__setattr__(self, "dead_zone", d)


@dataclass(frozen=True)
class Scenario:
    """Everything one simulation needs; see the module docstring for the file form."""

    name: str = "scenario"
    description: str = ""
    sim: SimSettings = field(default_factory=SimSettings)
    device: Device = field(default_factory=Device)
    sensors: Sensors = field(default_factory=Sensors)
    operator: Operator = field(default_factory=PointMass)
    environment: Environment = field(default_factory=Step)
    coupling: CouplingSpec = field(default_factory=CouplingSpec)
    delay: Delays = field(default_factory=Delays)
    safety: SafetyLimits | None = None

    def __post_init__(self) -> None:
        if self.sensors.gear_ratio != self.device.gear_ratio:
            object.__setattr__(self, "sensors",
                               dataclasses.replace(self.sensors,
                                                   gear_ratio=self.device.gear_ratio))
        T = self.sim.period
        self.delay.samples(T)
        if isinstance(self.environment, DelayedWall):
            delay_samples("environment.delay", self.environment.delay, T)
        _refuse_unrunnable(self)

    def replace(self, **changes: Any) -> Scenario:
        """A copy with whole sections replaced, e.g. ``s.replace(coupling=...)``."""
        return dataclasses.replace(self, **changes)

    def with_values(self, **dotted: Any) -> Scenario:
        """A copy with single values changed by ``section__key``, e.g.
        ``s.with_values(coupling__K=2.0, sim__seed=3)``; ``safety__*`` on a scenario
        without a ``[safety]`` table adds one with the other limits at their defaults."""
        sections: dict[str, dict[str, Any]] = {}
        for key, value in dotted.items():
            sec, _, name = key.partition("__")
            sections.setdefault(sec, {})[name] = value
        out: dict[str, Any] = {}
        for sec, vals in sections.items():
            current = getattr(self, sec)
            if sec == "safety" and current is None:
                current = SafetyLimits()  # a first safety value adds the table
            if sec == "coupling" and ("K" in vals or "B" in vals) and "design" not in vals:
                vals = {**vals, "design": ""}  # gains given: no longer the rule's
            out[sec] = dataclasses.replace(current, **vals)
        return dataclasses.replace(self, **out)


def _refuse_unrunnable(s: Scenario) -> None:
    """ScenarioError if ``s`` would exceed the memory budget or overflow
    (:mod:`fuzzycoupling.sim.budget`)."""
    c = s.coupling
    why = check_run(RunShape(period=s.sim.period, duration=s.sim.duration, device=s.device,
                             operator=s.operator, environment=s.environment, delay=s.delay,
                             gains={"K": c.K, "B": c.B, "Ki": c.Ki}))
    if why is not None:
        raise ScenarioError(why)


# --------------------------------------------------------------------------- parsing
def _fields(cls: type[Any]) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls) if f.init)


def _unknown_key(section: str, key: str, value: object,
                 allowed: tuple[str, ...]) -> Exception:
    """The error for ``key`` of ``[section]`` that the schema does not have: a table
    is named as a table (``[operator.forse]``), never printed as a dict; the close
    allowed names are suggested."""
    listed = f"allowed keys: {', '.join(allowed)}" if allowed else "the table takes no keys"
    if isinstance(value, Mapping):
        hint = did_you_mean(key, allowed, show=f"[{section}.{{}}]".format)
        return ScenarioError(f"unknown section [{section}.{key}]"
                             + (f"; {hint}" if hint else "") + f" ({listed})")
    hint = did_you_mean(key, allowed)
    return invalid(f"[{section}] unknown key {key!r}", value,
                   f"left out; {listed}" + (f"; {hint}" if hint else ""), ScenarioError)


def _build(section: str, cls: type[Any], table: Mapping[str, Any],
           allowed: tuple[str, ...], skip: tuple[str, ...] = ()) -> Any:
    unknown = [k for k in table if k not in allowed and k not in skip]
    if unknown:
        raise _unknown_key(section, unknown[0], table[unknown[0]], allowed)
    kwargs = {k: v for k, v in table.items() if k in allowed}
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"[{section}] {exc}") from None


def _table(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    t = data.get(key, {})
    if not isinstance(t, Mapping):
        raise invalid(key, t, f"a table [{key}]", ScenarioError)
    return t


def _typed(section: str, table: Mapping[str, Any], registry: Mapping[str, type[Any]],
           default: str) -> tuple[str, type[Any]]:
    kind = table.get("type", default)
    if not isinstance(kind, str) or kind not in registry:
        raise invalid(f"[{section}] type", kind, f"one of {sorted(registry)}", ScenarioError)
    return kind, registry[kind]


#: the tables of a scenario file, and its top-level values
_SECTIONS = ("sim", "device", "sensors", "operator", "environment", "coupling", "delay",
             "safety")
_TOP_VALUES = ("name", "description", "calibrated")


def _check_top_level(data: Mapping[str, Any]) -> None:
    """Unknown top-level names (a misspelt section named as a section, with the close
    section names), and the types of ``name``, ``description`` and ``calibrated``."""
    for k, v in data.items():
        if k in _SECTIONS or k in _TOP_VALUES:
            continue
        if isinstance(v, Mapping):
            hint = did_you_mean(k, _SECTIONS, show="[{}]".format)
            raise ScenarioError(f"unknown section [{k}]" + (f"; {hint}" if hint else "")
                                + f" (sections: {', '.join(f'[{n}]' for n in _SECTIONS)})")
        hint = did_you_mean(k, _TOP_VALUES + _SECTIONS)
        raise invalid(f"unknown top-level key {k!r}", v,
                      f"left out; allowed: {', '.join(_TOP_VALUES + _SECTIONS)}"
                      + (f"; {hint}" if hint else ""), ScenarioError)
    for k in ("name", "description"):
        if k in data and not isinstance(data[k], str):
            raise invalid(k, data[k], "a string", ScenarioError)
    if "calibrated" in data and not isinstance(data["calibrated"], bool):
        raise invalid("calibrated", data["calibrated"], "true or false", ScenarioError)


def parse_scenario(data: Mapping[str, Any], *, name: str = "scenario") -> Scenario:
    """Validate a scenario table (as ``tomllib`` returns it) into a :class:`Scenario`;
    a missing section takes its defaults (a file must have ``[coupling]``:
    :func:`parse_scenario_text`)."""
    _check_top_level(data)
    sim = _build("sim", SimSettings, _table(data, "sim"), _fields(SimSettings))
    device = _build("device", Device, _table(data, "device"), _fields(Device))
    sens_fields = tuple(f for f in _fields(Sensors) if f != "gear_ratio")
    sensors = _build("sensors", Sensors, _table(data, "sensors"), sens_fields)
    op_t = _table(data, "operator")
    kind, cls = _typed("operator", op_t, _OPERATORS, "point_mass")
    op_fields = _fields(cls)
    if "force" in op_t:
        if kind != "hand":
            raise invalid("[operator] type", kind, "'hand' when [operator.force] is given",
                          ScenarioError)
        force = _build("operator.force", ForceProfile, _table(op_t, "force"),
                       _fields(ForceProfile))
        op_t = {**op_t, "force": force}
    operator = _build("operator", cls, op_t, op_fields, skip=("type",))
    env_t = _table(data, "environment")
    _, ecls = _typed("environment", env_t, _ENVIRONMENTS, "step")
    environment = _build("environment", ecls, env_t, _fields(ecls), skip=("type",))
    coupling = _coupling(_table(data, "coupling"), device, operator, sim)
    delay = _build("delay", Delays, _table(data, "delay"), _fields(Delays))
    safety = None
    if "safety" in data:
        try:
            safety = parse_safety(_table(data, "safety"))
        except SafetyError as exc:
            raise ScenarioError(str(exc)) from None
    nm = data.get("name", name)
    try:
        return Scenario(name=nm, description=data.get("description", ""), sim=sim,
                        device=device, sensors=sensors, operator=operator,
                        environment=environment, coupling=coupling, delay=delay,
                        safety=safety)
    except ScenarioError:
        raise
    except ValueError as exc:
        section = "environment" if "environment." in str(exc) else (
            "sim" if str(exc).startswith("duration") else "delay")
        raise ScenarioError(f"[{section}] {exc}".replace("environment.", "")) from None


def _coupling(c_t: Mapping[str, Any], device: Device, operator: Operator,
              sim: SimSettings) -> CouplingSpec:
    """The ``[coupling]`` table: the keys its type allows (a passivity table: the
    wrapped type's too), and the Adams-Hannaford rule where K and B are absent."""
    ckind = c_t.get("type", "pid")
    if not isinstance(ckind, str) or ckind not in COUPLING_TYPES:
        raise invalid("[coupling] type", ckind, f"one of {sorted(COUPLING_TYPES)}",
                      ScenarioError)
    if ckind == "passivity":
        inner = c_t.get("wraps", "fuzzy")
        if not isinstance(inner, str) or inner not in PASSIVITY_WRAPS:
            raise invalid("[coupling] wraps", inner, f"one of {list(PASSIVITY_WRAPS)}",
                          ScenarioError)
        allowed = _COUPLING_KEYS[inner] + _PASSIVITY_KEYS
    else:
        allowed = _COUPLING_KEYS[ckind]
    spec: CouplingSpec = _build("coupling", CouplingSpec, c_t, allowed, skip=("type",))
    spec = dataclasses.replace(spec, type=ckind)
    if ckind == "adams_hannaford" and not ("K" in c_t and "B" in c_t):
        if "K" in c_t or "B" in c_t:
            given = "K" if "K" in c_t else "B"
            raise invalid(f"[coupling] adams_hannaford {given}", c_t[given],
                          "given with the other of K and B, or neither (then the "
                          "Adams-Hannaford rule chooses them)", ScenarioError)
        K, B = designed_gains("adams_hannaford", device, operator, sim.period)
        spec = dataclasses.replace(spec, K=K, B=B, design="adams_hannaford")
    return spec


def coupling_keys(spec: CouplingSpec) -> tuple[str, ...]:
    """The ``[coupling]`` keys (besides ``type``) a file states for ``spec``: its
    type's gains, a passivity table's own keys and its wrapped type's, and nothing for
    an Adams-Hannaford coupling whose gains the rule chose (``design``), so that the
    file reloads to the same scenario."""
    if spec.type == "passivity":
        return _PASSIVITY_KEYS + _COUPLING_KEYS[spec.wraps]
    if spec.type == "adams_hannaford" and spec.design == "adams_hannaford":
        return ()
    return _COUPLING_KEYS[spec.type]


#: the published design rules :func:`designed_gains` applies
DESIGN_RULES = ("adams_hannaford", "colgate")


def designed_gains(rule: str, device: Device, operator: Operator, period: float
                   ) -> tuple[float, float]:
    """``(K, B)`` in the scenario's units (coupling output per rad, per rad/s) chosen
    by a published rule (:func:`~fuzzycoupling.coupling.adams_hannaford_design` or
    :func:`~fuzzycoupling.coupling.colgate_design`) from the device's mass and damping
    with the operator's, and the period T (s); the joint-side gains the rule gives are
    divided by the actuator gain.  Raises :class:`ScenarioError`."""
    check_choice("rule", rule, DESIGN_RULES)
    r = operator.radius
    plant = device.plant(extra_inertia=operator.mass * r * r,
                         extra_damping=operator.damping * r * r)
    try:
        d = (adams_hannaford_design(plant.inertia, plant.damping, period)
             if rule == "adams_hannaford" else colgate_design(plant.damping, period))
    except ValueError as exc:
        raise ScenarioError(f"[coupling] {rule} rule: {exc}") from None
    g = device.actuator_gain
    return d.K / g, d.B / g


# --------------------------------------------------------------------------- files
def scenario_names() -> list[str]:
    """Names of the scenarios shipped in the package, sorted."""
    return sorted(shipped_files())


def shipped_scenario_text(name: str) -> str:
    """The TOML text of the scenario shipped as ``name``, as the file holds it; an
    unknown name is refused with the close shipped names (all of them when none is
    close)."""
    return shipped_text(name, ScenarioError)


def scenario_source(source: str | Path, *, base_dir: Path | None = None) -> Path | str:
    """What ``source`` names: a scenario file (a path ending in ``.toml``, or one that
    exists; a relative path is taken from ``base_dir`` when given), else the name of
    a shipped scenario.  The one rule every loader of a scenario follows."""
    path = Path(source)
    if base_dir is not None and not path.is_absolute():
        path = base_dir / path
    if path.suffix == ".toml" or path.exists():
        return path
    return str(source)


def read_scenario_text(source: str | Path) -> tuple[str, str]:
    """``(toml_text, default_name)`` of a scenario file or a shipped name
    (:func:`scenario_source`)."""
    where = scenario_source(source)
    if isinstance(where, Path):
        return read_text(where, ScenarioError, what="scenario file"), where.stem
    return shipped_scenario_text(where), where


def parse_scenario_text(text: str, *, source: str = "<text>",
                        name: str = "scenario") -> Scenario:
    """The scenario of a file's TOML ``text``: :func:`parse_scenario`, and the file must
    have a ``[coupling]`` table.  Every error starts with ``source`` (the file's path,
    or the shipped name), e.g. ``my.toml: [coupling] K = -1.0: must be >= 0``."""
    data = parse_toml(text, source, ScenarioError)
    try:
        scenario = parse_scenario(data, name=name)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    if "coupling" not in data:
        what = "an empty file" if not data else "no [coupling] table"
        raise ScenarioError(
            f"{source}: {what}: a scenario must say which coupling it runs ([coupling] "
            f"type = {' | '.join(repr(t).replace(chr(39), chr(34)) for t in COUPLING_TYPES)}"
            ", with its gains)")
    return scenario


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a TOML file path or a shipped scenario's name
    (:func:`parse_scenario_text`)."""
    text, default_name = read_scenario_text(source)
    return parse_scenario_text(text, source=str(source), name=default_name)

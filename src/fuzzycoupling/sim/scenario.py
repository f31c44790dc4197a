"""Scenario files: TOML, validated on load into frozen dataclasses.

Schema (every section and key optional; defaults are the paper's test bed)::

    name = "..."          description = "..."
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
    [coupling]    type = "pid" | "fuzzy" | "spring_damper" | "none"; K, B, Ki;
                  fuzzy: dead_zone, error_scale, rate_scale, weight_gain
    [delay]       feedback, computation (s; whole numbers of periods, else refused)

A bad file raises :class:`ScenarioError` naming the section and key, the value,
and what is allowed; so does a file that is not UTF-8 TOML (with its line), one
larger than the input-file cap (:mod:`fuzzycoupling.files`), and a run that would
exceed the memory budget or overflow (:mod:`fuzzycoupling.sim.budget`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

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
from fuzzycoupling.models._validate import check_choice, check_int, check_real

__all__ = [
    "COUPLING_TYPES",
    "CouplingSpec",
    "Scenario",
    "ScenarioError",
    "SimSettings",
    "load_scenario",
    "parse_scenario",
    "scenario_names",
    "scenario_text",
]

COUPLING_TYPES = ("none", "pid", "fuzzy", "spring_damper")
_OPERATORS: dict[str, type[Any]] = {"none": NoOperator, "point_mass": PointMass,
                                    "hand": Hand}
_ENVIRONMENTS: dict[str, type[Any]] = {"step": Step, "wall": Wall, "free_mass": FreeMass,
                                       "delayed_wall": DelayedWall}
_COUPLING_KEYS = {
    "none": (),
    "pid": ("K", "B", "Ki"),
    "fuzzy": ("K", "B", "Ki", "dead_zone", "error_scale", "rate_scale", "weight_gain"),
    "spring_damper": ("K", "B"),
}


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
            raise ValueError(f"duration = {self.duration!r}: a run needs at least one "
                             f"step (duration >= period = {self.period!r} s)")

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
    """

    type: str = "pid"
    K: float = 3.5
    B: float = 0.12
    Ki: float = 0.1
    dead_zone: float = 0.1
    error_scale: float = 2.0
    rate_scale: float = 10.0
    weight_gain: float = 1.0

    def __post_init__(self) -> None:
        check_choice("type", self.type, COUPLING_TYPES)
        for name in ("K", "B", "Ki", "weight_gain"):
            object.__setattr__(self, name, check_real(name, getattr(self, name),
                                                      nonnegative=True))
        for name in ("error_scale", "rate_scale"):
            object.__setattr__(self, name, check_real(name, getattr(self, name),
                                                      positive=True))
        d = check_real("dead_zone", self.dead_zone, nonnegative=True)
        if not d < 1.0:
            raise ValueError(f"dead_zone = {self.dead_zone!r}: must satisfy 0 <= d < 1")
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
        ``s.with_values(coupling__K=2.0, sim__seed=3)``."""
        sections: dict[str, dict[str, Any]] = {}
        for key, value in dotted.items():
            sec, _, name = key.partition("__")
            sections.setdefault(sec, {})[name] = value
        out: dict[str, Any] = {}
        for sec, vals in sections.items():
            out[sec] = dataclasses.replace(getattr(self, sec), **vals)
        return dataclasses.replace(self, **out)


def _refuse_unrunnable(s: Scenario) -> None:
    """ScenarioError if ``s`` would exceed the memory budget or overflow
    (:mod:`fuzzycoupling.sim.budget`)."""
    from fuzzycoupling.sim.budget import check_run

    why = check_run(s)
    if why is not None:
        raise ScenarioError(why)


# --------------------------------------------------------------------------- parsing
def _fields(cls: type[Any]) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls) if f.init)


def _build(section: str, cls: type[Any], table: Mapping[str, Any],
           allowed: tuple[str, ...], skip: tuple[str, ...] = ()) -> Any:
    unknown = [k for k in table if k not in allowed and k not in skip]
    if unknown:
        k = unknown[0]
        raise ScenarioError(f"[{section}] unknown key {k!r} = {table[k]!r}; allowed keys: "
                            f"{', '.join(allowed)}")
    kwargs = {k: v for k, v in table.items() if k in allowed}
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"[{section}] {exc}") from None


def _table(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    t = data.get(key, {})
    if not isinstance(t, Mapping):
        raise ScenarioError(f"{key} = {t!r}: must be a table [{key}]")
    return t


def _typed(section: str, table: Mapping[str, Any], registry: Mapping[str, type[Any]],
           default: str) -> tuple[str, type[Any]]:
    kind = table.get("type", default)
    if not isinstance(kind, str) or kind not in registry:
        raise ScenarioError(f"[{section}] type = {kind!r}: must be one of "
                            f"{sorted(registry)}")
    return kind, registry[kind]


def parse_scenario(data: Mapping[str, Any], *, name: str = "scenario") -> Scenario:
    """Validate a scenario table (as ``tomllib`` returns it) into a :class:`Scenario`."""
    top = ("name", "description", "sim", "device", "sensors", "operator", "environment",
           "coupling", "delay")
    for k in data:
        if k not in top:
            raise ScenarioError(f"unknown top-level key {k!r}; allowed: {', '.join(top)}")
    for k in ("name", "description"):
        if k in data and not isinstance(data[k], str):
            raise ScenarioError(f"{k} = {data[k]!r}: must be a string")
    sim = _build("sim", SimSettings, _table(data, "sim"), _fields(SimSettings))
    device = _build("device", Device, _table(data, "device"), _fields(Device))
    sens_fields = tuple(f for f in _fields(Sensors) if f != "gear_ratio")
    sensors = _build("sensors", Sensors, _table(data, "sensors"), sens_fields)
    op_t = _table(data, "operator")
    kind, cls = _typed("operator", op_t, _OPERATORS, "point_mass")
    op_fields = _fields(cls)
    if "force" in op_t:
        if kind != "hand":
            raise ScenarioError(f"[operator.force] is only allowed for type = 'hand', "
                                f"not {kind!r}")
        force = _build("operator.force", ForceProfile, _table(op_t, "force"),
                       _fields(ForceProfile))
        op_t = {**op_t, "force": force}
    operator = _build("operator", cls, op_t, op_fields, skip=("type",))
    env_t = _table(data, "environment")
    _, ecls = _typed("environment", env_t, _ENVIRONMENTS, "step")
    environment = _build("environment", ecls, env_t, _fields(ecls), skip=("type",))
    c_t = _table(data, "coupling")
    ckind = c_t.get("type", "pid")
    if not isinstance(ckind, str) or ckind not in _COUPLING_KEYS:
        raise ScenarioError(f"[coupling] type = {ckind!r}: must be one of "
                            f"{sorted(_COUPLING_KEYS)}")
    coupling = _build("coupling", CouplingSpec, c_t, _COUPLING_KEYS[ckind], skip=("type",))
    coupling = dataclasses.replace(coupling, type=ckind)
    delay = _build("delay", Delays, _table(data, "delay"), _fields(Delays))
    nm = data.get("name", name)
    try:
        return Scenario(name=nm, description=data.get("description", ""), sim=sim,
                        device=device, sensors=sensors, operator=operator,
                        environment=environment, coupling=coupling, delay=delay)
    except ScenarioError:
        raise
    except ValueError as exc:
        section = "environment" if "environment." in str(exc) else (
            "sim" if str(exc).startswith("duration") else "delay")
        raise ScenarioError(f"[{section}] {exc}".replace("environment.", "")) from None


# --------------------------------------------------------------------------- files
def _packaged() -> dict[str, Any]:
    root = resources.files("fuzzycoupling.scenarios")
    return {p.name[:-5]: p for p in root.iterdir() if p.name.endswith(".toml")}


def scenario_names() -> list[str]:
    """Names of the scenarios shipped in the package, sorted."""
    return sorted(_packaged())


def scenario_text(name: str) -> str:
    """The TOML text of a shipped scenario."""
    files = _packaged()
    if name not in files:
        raise ScenarioError(f"no shipped scenario {name!r}; available: "
                            f"{', '.join(sorted(files))}")
    text: str = files[name].read_text(encoding="utf-8")
    return text


def load_scenario(source: str | Path) -> Scenario:
    """Load a scenario from a TOML file path or a shipped scenario's name."""
    path = Path(source)
    if path.suffix == ".toml" or path.exists():
        text = read_text(path, ScenarioError, what="scenario file")
        default_name = path.stem
    else:
        text = scenario_text(str(source))
        default_name = str(source)
    data = parse_toml(text, str(source), ScenarioError)
    return parse_scenario(data, name=default_name)

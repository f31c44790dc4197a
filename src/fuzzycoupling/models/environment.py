"""Virtual environments (VE), in joint coordinates (rad, N·m, kg·m²).

Admittance causality (Fig. 1, the paper's case): the VE takes the force
``f_r = f_h`` measured at the operator and returns the motion ``x_r, v_r`` that the
virtual coupling makes the device follow.  Impedance causality (the arrows of Fig. 1
reversed): the VE's proxy is driven by the coupling's reaction ``f_r = −f_i`` (the
coupling spring pulls the proxy toward the device) and the device feels ``f_i``.

The VE runs in discrete time at the sampling period, as it does on the DSP:
``x_r[k]`` is used by the coupling at tick k, then the VE advances with ``f_r[k]``
by semi-implicit Euler (``v += T a(x, v, f); x += T v``), which keeps a lossless
virtual mass-spring bounded.

Environments
------------
``Step``
    The paper's ideal wall contact (Section 4.2): ``x_r`` jumps to ``amplitude``
    (1.744 rad) at ``step_time`` (rounded to the nearest sample).  ``v_r`` is the
    backward difference of ``x_r``.
``Wall``
    A proxy of inertia ``mass`` meeting a unilateral spring-damper wall at
    ``position``: wall torque ``stiffness (x − position) + damping v`` while
    ``x > position``, 0 otherwise.
``FreeMass``
    A free virtual inertia with viscous ``damping``.
``DelayedWall``
    Like ``Wall`` but the spring acts on the proxy position of ``delay`` seconds
    earlier (a whole number of samples): a non-passive VE that generates energy,
    for stability studies.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fuzzycoupling.validate import check_choice, check_real

__all__ = [
    "CAUSALITIES",
    "PAPER_WALL_ANGLE",
    "DelayedWall",
    "Environment",
    "FreeMass",
    "Step",
    "Wall",
]

CAUSALITIES = ("admittance", "impedance")

#: Step amplitude of Section 4.2 (rad): the virtual finger meets the wall at θ = 1.744.
PAPER_WALL_ANGLE = 1.744


def _causality(value: object) -> str:
    return check_choice("causality", value, CAUSALITIES)


@dataclass(frozen=True)
class Step:
    """Displacement step ``x_r = amplitude`` (rad) from ``step_time`` (s)."""

    type: str = field(default="step", init=False)
    amplitude: float = PAPER_WALL_ANGLE
    step_time: float = 0.0
    causality: str = "admittance"

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", check_real("amplitude", self.amplitude))
        object.__setattr__(self, "step_time",
                           check_real("step_time", self.step_time, nonnegative=True))
        _causality(self.causality)


@dataclass(frozen=True)
class Wall:
    """A virtual proxy (kg·m²) meeting a spring (N·m/rad) - damper (N·m·s/rad) wall."""

    type: str = field(default="wall", init=False)
    position: float = PAPER_WALL_ANGLE
    stiffness: float = 20.0
    damping: float = 0.1
    mass: float = 0.01
    initial_velocity: float = 0.0
    causality: str = "admittance"

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", check_real("position", self.position))
        for name in ("stiffness", "damping"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), nonnegative=True))
        object.__setattr__(self, "mass", check_real("mass", self.mass, positive=True))
        object.__setattr__(self, "initial_velocity",
                           check_real("initial_velocity", self.initial_velocity))
        _causality(self.causality)


@dataclass(frozen=True)
class FreeMass:
    """A free virtual inertia (kg·m²) with viscous damping (N·m·s/rad)."""

    type: str = field(default="free_mass", init=False)
    mass: float = 0.01
    damping: float = 0.0
    initial_velocity: float = 0.0
    causality: str = "admittance"

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check_real("mass", self.mass, positive=True))
        object.__setattr__(self, "damping",
                           check_real("damping", self.damping, nonnegative=True))
        object.__setattr__(self, "initial_velocity",
                           check_real("initial_velocity", self.initial_velocity))
        _causality(self.causality)


@dataclass(frozen=True)
class DelayedWall(Wall):
    """``Wall`` whose spring sees the proxy position ``delay`` seconds late (non-passive)."""

    type: str = field(default="delayed_wall", init=False)
    delay: float = 0.01

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "delay", check_real("delay", self.delay, nonnegative=True))


Environment = Step | Wall | FreeMass | DelayedWall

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

The VE is written once here: its flat row (:class:`EnvironmentParam`, packed by
:func:`environment_row`), the compiled per-tick kernels :func:`environment_reference`
and :func:`environment_advance` that the simulator's loop inlines, and
:class:`VirtualEnvironment`, the same kernels stepped one tick at a time by the
real-time servo.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numba as nb
import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.models.delay import DelayLine, delay_samples
from fuzzycoupling.validate import check_choice, check_real

__all__ = [
    "CAUSALITIES",
    "PAPER_WALL_ANGLE",
    "DelayedWall",
    "Environment",
    "EnvironmentKind",
    "EnvironmentParam",
    "EnvironmentRow",
    "FreeMass",
    "Step",
    "VirtualEnvironment",
    "Wall",
    "environment_advance",
    "environment_reference",
    "environment_row",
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


# --------------------------------------------------------------------------- compiled VE
class EnvironmentKind(enum.IntEnum):
    """Which VE a row describes (the kernels' ``kind`` argument)."""

    STEP = 0
    WALL = 1
    FREE_MASS = 2
    DELAYED_WALL = 3


class EnvironmentParam(enum.IntEnum):
    """Slots of a VE's float64 row (zero where a kind has no such field)."""

    AMPLITUDE = 0  #: step amplitude (rad)
    STEP_K = 1  #: tick of the step, ``round(step_time / T)``
    POSITION = 2  #: wall position (rad; inf for a free mass)
    STIFFNESS = 3  #: wall stiffness (N·m/rad)
    DAMPING = 4  #: wall or free-mass damping (N·m·s/rad)
    MASS = 5  #: proxy inertia (kg·m²)
    INITIAL_VELOCITY = 6  #: proxy velocity at t = 0 (rad/s)


_KINDS = {Step: EnvironmentKind.STEP, Wall: EnvironmentKind.WALL,
          FreeMass: EnvironmentKind.FREE_MASS, DelayedWall: EnvironmentKind.DELAYED_WALL}


class EnvironmentRow(NamedTuple):
    """A VE packed for the kernels at one sampling period."""

    params: NDArray[np.float64]  #: the :class:`EnvironmentParam` row
    kind: EnvironmentKind
    delay: int  #: spring delay of a ``DelayedWall`` (samples; 0 otherwise)
    impedance: bool  #: causality: True for impedance (f_r = -f_i), False for admittance


def environment_row(environment: Environment, T: float) -> EnvironmentRow:
    """Pack ``environment`` for the kernels at sampling period ``T`` (s)."""
    env = environment
    V = np.zeros(len(EnvironmentParam))
    if isinstance(env, Step):
        V[EnvironmentParam.AMPLITUDE] = env.amplitude
        V[EnvironmentParam.STEP_K] = math.floor(env.step_time / T + 0.5)
    else:
        V[EnvironmentParam.POSITION] = getattr(env, "position", math.inf)
        V[EnvironmentParam.STIFFNESS] = getattr(env, "stiffness", 0.0)
        V[EnvironmentParam.DAMPING] = env.damping
        V[EnvironmentParam.MASS] = env.mass
        V[EnvironmentParam.INITIAL_VELOCITY] = env.initial_velocity
    delay = (delay_samples("environment.delay", env.delay, T)
             if isinstance(env, DelayedWall) else 0)
    return EnvironmentRow(V, _KINDS[type(env)], delay, env.causality == "impedance")


@nb.njit(cache=True, nogil=True, error_model="numpy")
def environment_reference(V: np.ndarray, kind: int, k: int, x_r: float) -> float:
    """x_r at tick ``k`` (rad): the step's value for a ``Step``, else the proxy
    position ``x_r`` the last :func:`environment_advance` left."""
    if kind == EnvironmentKind.STEP:
        return V[EnvironmentParam.AMPLITUDE] if k >= int(V[EnvironmentParam.STEP_K]) else 0.0
    return x_r


@nb.njit(cache=True, nogil=True, error_model="numpy")
def environment_advance(V: np.ndarray, kind: int, x_r: float, v_r: float,
                        x_spring: float, f_r: float, T: float) -> tuple[float, float]:
    """One period of the proxy with force ``f_r`` (N·m) into the VE: semi-implicit
    Euler, returns the new ``(x_r, v_r)``.  ``x_spring`` is the position the wall
    spring sees (``x_r``; ``DelayedWall``: ``x_r`` of ``delay`` ticks ago).  A ``Step``
    does not move."""
    if kind == EnvironmentKind.STEP:
        return x_r, v_r
    pos = V[EnvironmentParam.POSITION]
    f_wall = 0.0
    if kind != EnvironmentKind.FREE_MASS and x_spring > pos:
        f_wall = V[EnvironmentParam.STIFFNESS] * (x_spring - pos)
    if kind != EnvironmentKind.FREE_MASS and x_r > pos:
        f_wall += V[EnvironmentParam.DAMPING] * v_r
    if kind == EnvironmentKind.FREE_MASS:
        f_wall = V[EnvironmentParam.DAMPING] * v_r
    v_r = v_r + T * (f_r - f_wall) / V[EnvironmentParam.MASS]
    return x_r + T * v_r, v_r


class VirtualEnvironment:
    """The VE of a scenario at sampling period ``T`` (s), stepped tick by tick with the
    simulator's kernels (the real-time servo's VE).

    ``reference(k)`` is x_r at tick k (rad); ``advance(f_r)`` moves the VE on with the
    force into it (N·m): ``f_h`` in admittance causality, ``−f_i`` in impedance.
    """

    def __init__(self, environment: Environment, T: float) -> None:
        self.environment = environment
        self.T = T
        row = environment_row(environment, T)
        self._row = row.params
        self._kind = int(row.kind)
        self.impedance = row.impedance
        self.x = 0.0
        self.v = float(row.params[EnvironmentParam.INITIAL_VELOCITY])
        self._ring = DelayLine(row.delay)

    def reference(self, k: int) -> float:
        """x_r at tick ``k``."""
        self.x = float(environment_reference(self._row, self._kind, k, self.x))
        return self.x

    def advance(self, f_r: float) -> None:
        """One period with force ``f_r`` (N·m) into the VE (no-op for a step)."""
        if self._kind == EnvironmentKind.STEP:
            return
        x_spring = self._ring.push(self.x) if self._kind == EnvironmentKind.DELAYED_WALL \
            else self.x
        self.x, self.v = environment_advance(self._row, self._kind, self.x, self.v, x_spring,
                                             float(f_r), self.T)

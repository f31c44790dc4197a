"""The operator at the finger: nobody, the 0.1 kg point mass of Section 4.1 that
replaces the human in the experiments, or a mass-spring-damper hand driven by a force
profile.

The operator is rigidly attached to the force sensor at ``radius`` from the joint,
so it adds ``m r²`` inertia, ``b r²`` damping and ``k r²`` stiffness (joint side) to
the device, and the profile's force ``F(t)`` acts as the joint torque ``r F(t)``
(evaluated at each sample and held over the sample period).  The force sensor
reads the force the operator exerts on the link (N, tangential)::

    F_sensor = F(t) − b r ẋ − k r x − m r ẍ

For the point mass that is just ``−m r ẍ``: the sensor carries the mass, so it
reads the mass's inertial reaction.  It is read at the sample instant from the
left (the acceleration at the end of the previous hold interval).

``radius`` is not given in the paper; 0.15 m is the default (a desktop link: a
uniform 0.81 kg bar of 0.3 m has the paper's 2.438e-2 kg·m², and the sensor sits
near its middle-to-end; a placeholder for calibration).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from fuzzycoupling.validate import check_choice, check_real

__all__ = [
    "DEFAULT_RADIUS",
    "FORCE_SHAPES",
    "ForceProfile",
    "ForceShape",
    "Hand",
    "NoOperator",
    "Operator",
    "PointMass",
]

DEFAULT_RADIUS = 0.15


class ForceShape(enum.IntEnum):
    """The compiled loop's code of a :class:`ForceProfile` shape
    (:func:`fuzzycoupling.models.kernels.force_profile`)."""

    NONE = 0
    CONSTANT = 1
    STEP = 2
    RAMP = 3
    SINE = 4
    PULSE = 5


FORCE_SHAPES = tuple(shape.name.lower() for shape in ForceShape)


@dataclass(frozen=True)
class ForceProfile:
    """The force a hand applies (N) as a function of time.

    ``"constant"``: ``amplitude``; ``"step"``: ``amplitude`` from ``start``;
    ``"ramp"``: rises at ``amplitude`` N/s from ``start``; ``"sine"``:
    ``amplitude sin(2π frequency (t − start))`` from ``start``; ``"pulse"``:
    ``amplitude`` on ``[start, start + duration)``.
    """

    shape: str = "none"
    amplitude: float = 0.0
    start: float = 0.0
    duration: float = 0.0
    frequency: float = 0.0

    def __post_init__(self) -> None:
        check_choice("shape", self.shape, FORCE_SHAPES)
        object.__setattr__(self, "amplitude", check_real("amplitude", self.amplitude))
        for name in ("start", "duration", "frequency"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), nonnegative=True))

    @property
    def code(self) -> int:
        """Shape code for the compiled loop (a :class:`ForceShape`)."""
        return int(ForceShape[self.shape.upper()])


@dataclass(frozen=True)
class NoOperator:
    """Nothing at the finger: the sensor reads 0."""

    type: str = field(default="none", init=False)
    radius: float = DEFAULT_RADIUS

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_real("radius", self.radius, positive=True))

    mass = 0.0
    damping = 0.0
    stiffness = 0.0
    force = ForceProfile()


@dataclass(frozen=True)
class PointMass:
    """The point mass on the force sensor (Section 4.1: 0.1 kg), kg at ``radius`` m."""

    type: str = field(default="point_mass", init=False)
    mass: float = 0.1
    radius: float = DEFAULT_RADIUS

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check_real("mass", self.mass, nonnegative=True))
        object.__setattr__(self, "radius", check_real("radius", self.radius, positive=True))

    damping = 0.0
    stiffness = 0.0
    force = ForceProfile()


@dataclass(frozen=True)
class Hand:
    """A mass-spring-damper hand (kg, N·s/m, N/m at the finger) driven by ``force``.

    Defaults are a relaxed finger grasp of the order reported in the haptics
    literature (Hajian & Howe 1997 give 0.5-3 kg, 2-8 N·s/m, 50-300 N/m for the
    index finger); placeholders.
    """

    type: str = field(default="hand", init=False)
    mass: float = 0.5
    damping: float = 3.0
    stiffness: float = 100.0
    radius: float = DEFAULT_RADIUS
    force: ForceProfile = field(default_factory=ForceProfile)

    def __post_init__(self) -> None:
        for name in ("mass", "damping", "stiffness"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), nonnegative=True))
        object.__setattr__(self, "radius", check_real("radius", self.radius, positive=True))
        if not isinstance(self.force, ForceProfile):
            raise TypeError(f"force = {self.force!r}: must be a ForceProfile")


Operator = NoOperator | PointMass | Hand

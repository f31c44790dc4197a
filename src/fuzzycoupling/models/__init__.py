"""Models of the simulated test bed (Section 4.1): the device, its sensors, the
operator, virtual environments and delays.  All in joint coordinates (rad, N·m)."""

from fuzzycoupling.models.delay import DelayLine, Delays, delay_samples
from fuzzycoupling.models.device import LINK_INERTIA, Device, LinearPlant, discretize
from fuzzycoupling.models.environment import (
    CAUSALITIES,
    PAPER_WALL_ANGLE,
    DelayedWall,
    Environment,
    EnvironmentKind,
    EnvironmentParam,
    EnvironmentRow,
    FreeMass,
    Step,
    VirtualEnvironment,
    Wall,
    environment_advance,
    environment_reference,
    environment_row,
)
from fuzzycoupling.models.operator import (
    DEFAULT_RADIUS,
    FORCE_SHAPES,
    ForceProfile,
    ForceShape,
    Hand,
    NoOperator,
    Operator,
    PointMass,
)
from fuzzycoupling.models.sensors import ENCODER_LOCATIONS, Sensors, quantize_array

__all__ = [
    "CAUSALITIES",
    "DEFAULT_RADIUS",
    "ENCODER_LOCATIONS",
    "FORCE_SHAPES",
    "LINK_INERTIA",
    "PAPER_WALL_ANGLE",
    "DelayLine",
    "DelayedWall",
    "Delays",
    "Device",
    "Environment",
    "EnvironmentKind",
    "EnvironmentParam",
    "EnvironmentRow",
    "ForceProfile",
    "ForceShape",
    "FreeMass",
    "Hand",
    "LinearPlant",
    "NoOperator",
    "Operator",
    "PointMass",
    "Sensors",
    "Step",
    "VirtualEnvironment",
    "Wall",
    "delay_samples",
    "discretize",
    "environment_advance",
    "environment_reference",
    "environment_row",
    "quantize_array",
]

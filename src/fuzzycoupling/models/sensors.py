"""Sensors of the test bed (Section 4.1): optical encoder, finger force sensor, and the
velocity estimate the controller derives from the encoder.

Choices the paper leaves open
-----------------------------
*Encoder location and decoding.*  "An optical encoder, with a resolution of 500
pulses per revolution, measures the joint angular displacement."  500 counts per
turn is the line count of the motor-mounted encoders sold with small DC motors
(e.g. Maxon HEDL 5540), and the DSP board's incremental-encoder interface (dSPACE
DS1103) decodes quadrature ×4.  The default is therefore an encoder on the motor
shaft, before the 1:80 gear, decoded ×4: joint resolution 2π / (500·4·80)
≈ 3.93e-5 rad.  ``location="joint"`` and ``quadrature=False`` give the coarsest
reading of the sentence (2π/500 ≈ 1.26e-2 rad).  Quantization rounds to the nearest
count (the index sits mid-count at the start), so the error is at most half a count.

*Force sensor.*  Resolution 0.005 N (Section 4.1) on the tangential force at the
finger, which sits at ``radius`` from the joint; the controller uses the joint
torque ``radius · F``.  Optional white Gaussian noise (N, standard deviation) is
added before quantization, drawn from a seeded generator.

*Velocity.*  Backward difference of the quantized angle, optionally through a
first-order low-pass ``v ← a v + (1 − a) v_raw`` with ``a = exp(−2π f_c T)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzycoupling.models.kernels import quantize
from fuzzycoupling.validate import check_choice, check_int, check_real

__all__ = ["ENCODER_LOCATIONS", "Sensors", "quantize_array"]

ENCODER_LOCATIONS = ("motor", "joint")


def quantize_array(x: ArrayLike, q: float) -> NDArray[np.float64]:
    """Round every element of ``x`` to the nearest multiple of ``q`` (the compiled
    per-sample :func:`~fuzzycoupling.models.kernels.quantize`)."""
    xa = np.asarray(x, dtype=np.float64)
    out = np.empty_like(xa)
    flat_in, flat_out = xa.reshape(-1), out.reshape(-1)
    for i in range(flat_in.shape[0]):
        flat_out[i] = quantize(flat_in[i], q)
    return out


@dataclass(frozen=True)
class Sensors:
    """Encoder, force sensor and velocity estimator.

    Parameters
    ----------
    encoder_ppr
        Encoder pulses per revolution of the shaft it sits on; 0 = ideal angle.
    encoder_location
        ``"motor"`` (before the gear, default) or ``"joint"``.
    quadrature
        Count all four quadrature edges (×4).
    gear_ratio
        Motor turns per joint turn, for a motor-side encoder.
    force_resolution
        Force-sensor resolution (N); 0 = ideal.
    force_noise
        Standard deviation of additive Gaussian force noise (N); 0 = none.
    velocity_cutoff
        Cut-off of the velocity low-pass (Hz); 0 = plain backward difference.
    """

    encoder_ppr: int = 500
    encoder_location: str = "motor"
    quadrature: bool = True
    gear_ratio: float = 80.0
    force_resolution: float = 0.005
    force_noise: float = 0.0
    velocity_cutoff: float = 0.0

    def __post_init__(self) -> None:
        check_int("encoder_ppr", self.encoder_ppr, nonnegative=True)
        check_choice("encoder_location", self.encoder_location, ENCODER_LOCATIONS)
        if not isinstance(self.quadrature, bool):
            raise TypeError(f"quadrature = {self.quadrature!r}: must be true or false")
        object.__setattr__(self, "gear_ratio",
                           check_real("gear_ratio", self.gear_ratio, positive=True))
        for name in ("force_resolution", "force_noise", "velocity_cutoff"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), nonnegative=True))

    @property
    def counts_per_joint_rev(self) -> float:
        """Encoder counts per joint revolution (0 for an ideal encoder)."""
        c = self.encoder_ppr * (4 if self.quadrature else 1)
        return c * (self.gear_ratio if self.encoder_location == "motor" else 1.0)

    @property
    def encoder_resolution(self) -> float:
        """Joint angle per count (rad); 0 for an ideal encoder."""
        c = self.counts_per_joint_rev
        return 2.0 * math.pi / c if c > 0 else 0.0

    def velocity_pole(self, period: float) -> float:
        """The low-pass coefficient ``a`` for sampling period ``period`` (0 = no filter)."""
        if self.velocity_cutoff <= 0.0:
            return 0.0
        return math.exp(-2.0 * math.pi * self.velocity_cutoff * period)

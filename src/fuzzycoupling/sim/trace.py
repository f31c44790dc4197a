"""The result of a simulation: a frozen object with one named array per signal."""

from __future__ import annotations

import csv
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.files import atomic_write
from fuzzycoupling.sim.scenario import Scenario

__all__ = ["Trace"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Trace:
    """Every signal of one run, sampled at t_k = kT, k = 0..n (read-only arrays).

    Positions in rad, velocities rad/s, forces as joint torques N·m, energies J.
    Sampled signals are the values at t_k; sensed ones are read from the left.

    Attributes
    ----------
    t : time (s)
    x_r, v_r : VE output (reference) displacement and velocity
    x_i, v_i : true joint angle and velocity of the device
    x_i_measured, v_i_estimated : encoder reading and velocity estimate
    f_h : measured operator force (force sensor × radius); f_h_true: noise-free, exact
    f_r : force into the VE (f_h in admittance causality, −f_i in impedance)
    f_i : coupling output (eq. 1/4) in joint N·m (gains × device.actuator_gain),
          before delay and torque limit
    torque : torque the motor applies (delayed, saturated)
    proportional, integral, derivative : coupling components (P, I, D terms)
    set_point_weight : δ(nT) of eq. (4) (1 for other couplings)
    energy_operator : work done by the operator on the device (trapezoid rule)
    energy_actuator : work done by the motor on the device (exact: Σ τ_k Δx_k)
    energy_environment : work done by f_r on the VE (Σ f_r,k Δx_r,k)
    scenario : the scenario it came from
    """

    t: Array
    x_r: Array
    v_r: Array
    x_i: Array
    v_i: Array
    x_i_measured: Array
    v_i_estimated: Array
    f_h: Array
    f_h_true: Array
    f_r: Array
    f_i: Array
    torque: Array
    proportional: Array
    integral: Array
    derivative: Array
    set_point_weight: Array
    energy_operator: Array
    energy_actuator: Array
    energy_environment: Array
    scenario: Scenario

    @classmethod
    def signal_names(cls) -> tuple[str, ...]:
        """Names of the array attributes, in CSV column order."""
        return tuple(f.name for f in fields(cls) if f.name != "scenario")

    @property
    def period(self) -> float:
        """Sampling period T (s)."""
        return self.scenario.sim.period

    @property
    def displacement_error(self) -> Array:
        """Δx = x_r − x_i (rad), true angle."""
        return self.x_r - self.x_i

    @property
    def components(self) -> dict[str, Array]:
        """The coupling's P, I, D terms and the set-point weight δ."""
        return {"proportional": self.proportional, "integral": self.integral,
                "derivative": self.derivative, "set_point_weight": self.set_point_weight}

    def to_csv(self, path: str | Path) -> None:
        """Write every signal as a CSV column with a header row (full precision),
        atomically: a killed run leaves no partial file."""
        names = self.signal_names()
        cols = np.column_stack([getattr(self, n) for n in names])
        with atomic_write(path) as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for row in cols:
                w.writerow([repr(float(v)) for v in row])

    def __repr__(self) -> str:
        return (f"Trace(scenario={self.scenario.name!r}, n={self.t.shape[0]}, "
                f"period={self.period!r})")

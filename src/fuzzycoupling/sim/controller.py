"""The one way from a scenario to its controller: :func:`build_coupling` and
:func:`build_safety`.  The simulator packs its compiled loop from the objects these
return (their ``params`` and ``state`` arrays), and so do the servo runtime and the
C export: what is tuned in simulation is what runs on the device.

Units on the way from the coupling to the motor
-----------------------------------------------
- inputs: ``x_r`` and ``x_i`` in rad at the joint (``x_i``: the encoder angle as the
  coupling receives it, after any feedback delay);
- the scenario's ``[coupling]`` gains K (N·m/rad), B (N·m·s/rad) and Ki
  (N·m/(rad·s)) are in units of coupling output per rad; ``device.actuator_gain`` g
  is joint N·m per unit of coupling output.  The coupling built here has gains
  K·g, B·g, Ki·g (eq. 1-4 are linear in the gains for a given δ, and δ depends only
  on Δx and Δẋ), so its output ``f_i`` is already a **joint torque (N·m)**;
- the coupling's output limits are ±``device.torque_limit`` (N·m; anti-windup
  clamps the integrator there);
- the safety layer (when the scenario has a ``[safety]`` table, or in the servo)
  ramps and clamps that torque at ``safety.torque_limit`` (N·m);
- the computation delay and the link carry it unchanged; the motor saturates at
  ``device.torque_limit`` and applies it at the joint (N·m).  Nothing downstream
  applies a gain again.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

from fuzzycoupling.coupling import (
    AdamsHannafordCoupling,
    Coupling,
    FuzzyCoupling,
    NullCoupling,
    PassivityController,
    PIDCoupling,
    SafetyLimits,
    SpringDamperCoupling,
)
from fuzzycoupling.fuzzy import Engine, paper_engine
from fuzzycoupling.sim.scenario import Scenario

__all__ = ["build_coupling", "build_safety", "paper_engines"]


@lru_cache(maxsize=256)
def paper_engines(dead_zone: float) -> tuple[Engine, Engine]:
    """Fig. 3's two rule tables with the dead zone of Fig. 4: ``(upper, lower)``, the
    engines for x_r > 0 and x_r < 0 (built once per dead zone)."""
    return paper_engine(dead_zone), paper_engine(dead_zone, reference_sign=-1)


def build_coupling(scenario: Scenario, T: float | None = None) -> Coupling:
    """The coupling of ``scenario`` at period ``T`` (s; default the scenario's).

    Gains times the actuator gain (f_i in joint N·m), output limits at the device's
    torque limit with integrator clamping, zero initial state of eq. (3)
    (``first_sample="zero"``), and for ``fuzzy`` both tables of Fig. 3 (the lower
    one explicit, not derived by reflection).  ``adams_hannaford`` is Adams and
    Hannaford's network on the sampled positions; ``passivity`` the observer/controller
    around the coupling ``wraps`` built by this same function.
    """
    c = scenario.coupling
    T = scenario.sim.period if T is None else T
    g = scenario.device.actuator_gain
    lim = scenario.device.torque_limit
    limits = (-lim, lim) if math.isfinite(lim) else None
    if c.type == "pid":
        return PIDCoupling(c.K * g, c.B * g, c.Ki * g, T, output_limits=limits)
    if c.type == "fuzzy":
        upper, lower = paper_engines(c.dead_zone)
        return FuzzyCoupling(c.K * g, c.B * g, c.Ki * g, T, engine=upper,
                             negative_engine=lower, error_scale=c.error_scale,
                             rate_scale=c.rate_scale, weight_gain=c.weight_gain,
                             output_limits=limits)
    if c.type == "spring_damper":
        return SpringDamperCoupling(c.K * g, c.B * g, T)
    if c.type == "adams_hannaford":
        return AdamsHannafordCoupling(c.K * g, c.B * g, T, ports="position")
    if c.type == "passivity":
        inner = build_coupling(scenario.replace(coupling=replace(c, type=c.wraps)), T)
        return PassivityController(inner, alpha_max=c.alpha_max, v2_floor=c.v2_floor,
                                   first_sample="zero")
    return NullCoupling(T)


def build_safety(scenario: Scenario, default: SafetyLimits | None = None
                 ) -> SafetyLimits | None:
    """The scenario's ``[safety]`` limits with the torque limit resolved from the
    device; ``default`` (resolved likewise) when the scenario has no table, None when
    neither is given (the simulation then runs without a safety layer, as before the
    table existed)."""
    limits = scenario.safety if scenario.safety is not None else default
    if limits is None:
        return None
    return limits.resolved(scenario.device.torque_limit)

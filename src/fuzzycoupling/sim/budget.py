"""What a run may cost, checked when a scenario is built (so at load time).

Memory budget
    A run holds its trace (19 float64 signals × (n + 1) samples), one more copy of it
    while the metrics or ``trace.csv`` are computed, and three delay rings of the
    longest delay in samples.  :func:`run_bytes` is that total; a scenario whose
    run would exceed :func:`memory_budget` is refused, with the size.  The budget is
    a quarter of the machine's physical memory (4 GiB where that cannot be read),
    or ``$FUZZYCOUPLING_MEMORY_BUDGET`` bytes when that variable is set.

Arithmetic
    A run has at least one step; the steps and delays in samples are finite
    numbers; the device's plant (joint inertia with the reflected rotor
    ``gear_ratio² · rotor_inertia`` and the operator's ``mass · radius²``, damping,
    stiffness, and the rates ``b/M``, ``k/M``, ``1/M``) is finite; and the error
    integrals of a response up to twice its excursion stay finite:
    ``(2·x)² · duration`` and ``2·x · duration²`` below :data:`INTEGRAL_LIMIT`, with
    ``x`` (rad) the step amplitude, the wall position, an initial velocity times the
    duration, or a hand force's F·r·duration²/M; and the gains times the actuator
    gain are finite.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass

from fuzzycoupling.models import DelayedWall, Delays, Device, Environment, Operator, delay_samples
from fuzzycoupling.validate import must_be

__all__ = ["INTEGRAL_LIMIT", "TRACE_SIGNALS", "RunShape", "check_run", "memory_budget",
           "run_bytes"]

#: Signals of a full trace (:meth:`fuzzycoupling.sim.Trace.signal_names`).
TRACE_SIGNALS = 19
#: Largest error integral bound accepted (far below the float64 overflow at 1.8e308).
INTEGRAL_LIMIT = 1e300
_BUDGET_ENV = "FUZZYCOUPLING_MEMORY_BUDGET"
_FALLBACK = 4 * 1024**3


def memory_budget() -> int:
    """Bytes one run may use: ``$FUZZYCOUPLING_MEMORY_BUDGET`` or a quarter of the
    physical memory; a bad value of the variable raises ``ValueError``."""
    text = os.environ.get(_BUDGET_ENV)
    if text is not None:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value >= 1.0):
            raise ValueError(must_be(_BUDGET_ENV, text, "a number of bytes >= 1"))
        return int(value)
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")) // 4
    except (AttributeError, OSError, ValueError):
        return _FALLBACK


def _gib(n: float) -> str:
    return f"{n / 1024**3:.3g} GiB"


def run_bytes(n_steps: int, ring_samples: int, *, signals: int = TRACE_SIGNALS) -> int:
    """Bytes of one run of ``n_steps`` steps with delay rings of ``ring_samples``:
    the trace twice (it and one working copy) plus three rings, float64."""
    return 8 * (2 * signals * (n_steps + 1) + 3 * max(1, ring_samples))


@dataclass(frozen=True)
class RunShape:
    """What :func:`check_run` reads of a scenario: the period T and the duration (s),
    the device, operator, environment and delays, and the coupling's gains ``K``,
    ``B``, ``Ki`` by name.  A :class:`~fuzzycoupling.sim.Scenario` builds one from its
    sections when it is made, so this module needs nothing of :mod:`.scenario`."""

    period: float
    duration: float
    device: Device
    operator: Operator
    environment: Environment
    delay: Delays
    gains: Mapping[str, float]

    @property
    def n_steps(self) -> int:
        """Sampling periods in the run."""
        return delay_samples("duration", self.duration, self.period)


def _check_size(s: RunShape) -> str | None:
    T = s.period
    n = s.n_steps
    fb, comp = s.delay.samples(T)
    rings = {"delay.feedback": fb, "delay.computation": comp}
    if isinstance(s.environment, DelayedWall):
        rings["environment.delay"] = round(s.environment.delay / T)
    ring_key = max(rings, key=lambda k: rings[k])
    need = run_bytes(n, rings[ring_key])
    budget = memory_budget()
    if need <= budget:
        return None
    trace = run_bytes(n, 1)
    if trace > budget:
        return must_be("[sim] duration", s.duration,
                       f"shorter: at period = {T!r} s it is {n} steps, and the run needs "
                       f"{_gib(need)}, more than the memory budget of {_gib(budget)} (set "
                       f"{_BUDGET_ENV} in bytes to change it)")
    section, _, key = ring_key.partition(".")
    value = getattr(getattr(s, section), key)
    return must_be(f"[{section}] {key}", value,
                   f"shorter: it is {rings[ring_key]} samples, and its delay rings and the "
                   f"trace need {_gib(need)}, more than the memory budget of {_gib(budget)} "
                   f"(set {_BUDGET_ENV} in bytes to change it)")


def _check_plant(s: RunShape) -> str | None:
    d = s.device
    op = s.operator
    reflected = d.gear_ratio**2 * d.rotor_inertia if d.gear_ratio < 1e154 else math.inf
    if not math.isfinite(reflected):
        return must_be("[device] gear_ratio", d.gear_ratio, "smaller: the reflected rotor "
                       "inertia gear_ratio² · rotor_inertia overflows; need a finite product")
    extra = op.mass * op.radius * op.radius
    if not math.isfinite(extra):
        return must_be("[operator] (mass, radius)", (op.mass, op.radius), "smaller: "
                       "mass · radius² overflows; need a finite inertia")
    r2 = op.radius * op.radius
    plant = d.plant(extra_inertia=extra, extra_damping=op.damping * r2,
                    stiffness=op.stiffness * r2)
    M = plant.inertia
    rates = (M, plant.damping, plant.stiffness, 1.0 / M, plant.damping / M,
             plant.stiffness / M, plant.damping / M * s.period)
    if not all(math.isfinite(v) for v in rates):
        return must_be("[device] the plant (M, b, k)", (M, plant.damping, plant.stiffness),
                       "such that b/M, k/M and 1/M are finite (M kg·m², b N·m·s/rad, "
                       "k N·m/rad, device plus operator)")
    return None


def _excursions(s: RunShape) -> list[tuple[str, str, float, float]]:
    """``(section, key, value, displacement bound in rad)`` of every input that sets
    how far the reference or the device moves: the step amplitude, the wall position,
    an initial velocity over the run, a hand force over the run (F·duration²/M)."""
    env = s.environment
    dur = s.duration
    out = [("environment", k, float(getattr(env, k)), abs(float(getattr(env, k))))
           for k in ("amplitude", "position") if hasattr(env, k)]
    if hasattr(env, "initial_velocity"):
        v0 = float(env.initial_velocity)
        out.append(("environment", "initial_velocity", v0, abs(v0) * dur))
    force = getattr(s.operator, "force", None)
    if force is not None and force.amplitude != 0.0:
        op = s.operator
        M = s.device.joint_inertia + op.mass * op.radius * op.radius
        F = float(force.amplitude)
        out.append(("operator.force", "amplitude", F, abs(F) * op.radius * dur * dur / M))
    return out


def _check_integrals(s: RunShape) -> str | None:
    dur = s.duration
    for section, key, value, x in _excursions(s):
        span = 2.0 * x
        ise = span * span * dur if span < 1e154 else math.inf
        itae = span * dur * dur
        if not (ise < INTEGRAL_LIMIT and itae < INTEGRAL_LIMIT):
            return must_be(f"[{section}] {key}", value,
                           f"smaller with [sim] duration = {dur!r} s: the error integrals "
                           f"would overflow (displacement up to {x:.3g} rad); need "
                           f"(2·x)²·duration and 2·x·duration² below {INTEGRAL_LIMIT:g}")
    g = s.device.actuator_gain
    for key, v in s.gains.items():
        if not math.isfinite(v * g):
            return must_be(f"[coupling] {key}", v, f"smaller with [device] actuator_gain = "
                           f"{g!r}: {key}·actuator_gain overflows; need a finite product")
    return None


def check_run(s: RunShape) -> str | None:
    """Why ``s`` cannot be run (a message naming the section, key, value and what is
    allowed), or None; see the module docstring."""
    return _check_plant(s) or _check_size(s) or _check_integrals(s)

"""What the tuning studio computes, without any web framework: the editable
parameters, a scenario with the page's values, the adaptive/constant pair and their
metrics, the fuzzy surface and the rules that fire, the stability figures.

Every number comes from the library's own path: a page's values become a scenario
through :func:`fuzzycoupling.sim.parse_scenario` (so a bad value gets the schema's
own :class:`~fuzzycoupling.sim.ScenarioError`), the controller from
:func:`fuzzycoupling.sim.build_coupling` inside :func:`fuzzycoupling.sim.simulate`,
and the figures from :func:`fuzzycoupling.sim.compute_metrics` — what
``fuzzycoupling run`` does with the same file.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.analysis import (
    analytic_boundary,
    device_damping_of,
    haptic_two_port,
    llewellyn,
    nyquist_grid,
    wall_passivity,
)
from fuzzycoupling.analysis.sweep import SweepSpec
from fuzzycoupling.analysis.zwidth import zwidth_map, zwidth_scenario
from fuzzycoupling.coupling import PIDCoupling
from fuzzycoupling.fuzzy import Engine
from fuzzycoupling.sim import (
    CouplingSpec,
    Metrics,
    Scenario,
    ScenarioError,
    Trace,
    compute_metrics,
    paper_engines,
    parse_scenario,
    scenario_table,
    simulate,
)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class EditableParameter:
    """One value the page edits: TOML ``section`` and ``key`` (the page's field is
    ``param-<key>``), a label with its unit, and a slider range (None: no slider)."""

    section: str
    key: str
    label: str
    slider: tuple[float, float] | None = None


#: K, B and Ki are in the scenario's units: coupling output per rad, turned into joint
#: torque by ``device.actuator_gain`` g (:mod:`fuzzycoupling.sim.controller`); the page
#: shows the joint-side value g·K beside each (:func:`joint_gains`)
PARAMETERS: tuple[EditableParameter, ...] = (
    EditableParameter("coupling", "K", "K (coupling output per rad)", (0.0, 10.0)),
    EditableParameter("coupling", "B", "B (coupling output per rad/s)", (0.0, 0.5)),
    EditableParameter("coupling", "Ki", "Ki (coupling output per rad·s)", (0.0, 2.0)),
    EditableParameter("coupling", "dead_zone", "dead zone d (normalized)", (0.0, 0.95)),
    EditableParameter("coupling", "error_scale", "error scale (rad)"),
    EditableParameter("coupling", "rate_scale", "rate scale (rad/s)"),
    EditableParameter("coupling", "weight_gain", "weight gain g", (0.0, 2.0)),
    EditableParameter("delay", "feedback", "feedback delay (s)"),
    EditableParameter("delay", "computation", "computation delay (s)"),
    EditableParameter("device", "actuator_gain",
                      "actuator gain g (joint N·m per unit of coupling output)"),
    EditableParameter("device", "coulomb_friction", "Coulomb friction (N·m)"),
    EditableParameter("device", "viscous_friction", "viscous friction (N·m·s/rad)"),
    EditableParameter("device", "torque_limit", "torque limit (N·m)"),
)

_FUZZY_ONLY = ("dead_zone", "error_scale", "rate_scale", "weight_gain")
#: the gains whose joint-side value g·value the page shows, and its unit
JOINT_UNITS = {"K": "N·m/rad", "B": "N·m·s/rad", "Ki": "N·m/(rad·s)"}
_BAD = (ScenarioError, ValueError, TypeError)
_FIELD_OF = re.compile(r"^\[(\w+)\] (\w+) = ")


def field_text(value: float) -> str:
    """``value`` as its field shows it: rounded to 4 significant digits, in the
    shortest text that reads back as that rounding (``3.5``, ``0.1235``, ``2.0``).
    :func:`parse_values` keeps the full value of a field that still shows this."""
    return repr(float(f"{value:.4g}"))


def joint_gains(s: Scenario) -> dict[str, float]:
    """K, B and Ki as the joint feels them: × ``device.actuator_gain`` (N·m/rad,
    N·m·s/rad, N·m/(rad·s))."""
    g = s.device.actuator_gain
    return {k: g * float(getattr(s.coupling, k)) for k in JOINT_UNITS}


def scenario_values(s: Scenario) -> dict[str, float]:
    """The page's values of ``s``, keyed by TOML key."""
    return {p.key: float(getattr(getattr(s, p.section), p.key)) for p in PARAMETERS}


def _number(text: object) -> object:
    """A field's text as a float where it reads as one; anything else is passed on
    unchanged, for the schema to refuse with its own message."""
    if isinstance(text, int | float) and not isinstance(text, bool):
        return float(text)
    if isinstance(text, str):
        try:
            return float(text.strip())
        except ValueError:
            return text
    return text


def parse_values(base: Scenario, values: Mapping[str, object]) -> Scenario:
    """``base`` with the page's ``values`` (text or numbers, by TOML key) and an
    adaptive (``fuzzy``) coupling, validated by :func:`parse_scenario`.

    Raises
    ------
    ScenarioError
        The schema's message for the first bad value (section, key, value, what is
        allowed).
    """
    data = scenario_table(base)
    coupling = dict(data.get("coupling", {}))
    spec = base.coupling
    for k in ("K", "B", "Ki", *_FUZZY_ONLY):
        coupling.setdefault(k, getattr(spec, k))
    coupling["type"] = "fuzzy"
    data["coupling"] = coupling
    by_key = {p.key: p for p in PARAMETERS}
    shown = {k: field_text(v) for k, v in scenario_values(base).items()}
    for key, text in values.items():
        p = by_key.get(key)
        if p is None:
            raise ScenarioError(f"unknown studio parameter {key!r}; allowed: "
                                f"{', '.join(by_key)}")
        if isinstance(text, str) and text.strip() == shown[key]:
            continue  # the loaded value as the field rounds it: keep its full precision
        data.setdefault(p.section, {})[key] = _number(text)
    return parse_scenario(data, name=base.name)


def field_errors(base: Scenario, values: Mapping[str, object]) -> dict[str, str]:
    """Every bad value's message, by TOML key: each field is checked alone on
    ``base``, then, if each is good alone, all together; a message of the joint check
    that names no field is under the key ``""``.  Empty: the values are good."""
    errors: dict[str, str] = {}
    for key, text in values.items():
        try:
            parse_values(base, {key: text})
        except _BAD as exc:
            errors[key] = str(exc)
    if not errors:
        try:
            parse_values(base, values)
        except _BAD as exc:
            hit = _FIELD_OF.match(str(exc))
            errors[hit.group(2) if hit and hit.group(2) in values else ""] = str(exc)
    return errors


def adaptive_and_constant(s: Scenario) -> tuple[Scenario, Scenario]:
    """The scenario with the fuzzy coupling (eq. 4) and with the constant PID coupling
    (eq. 3) of the same K, B, Ki: the pair the page compares."""
    c = s.coupling
    adaptive = s.replace(coupling=CouplingSpec(
        type="fuzzy", K=c.K, B=c.B, Ki=c.Ki, dead_zone=c.dead_zone,
        error_scale=c.error_scale, rate_scale=c.rate_scale, weight_gain=c.weight_gain))
    constant = s.replace(coupling=CouplingSpec(type="pid", K=c.K, B=c.B, Ki=c.Ki))
    return adaptive, constant


@dataclass(frozen=True, eq=False)
class StudioRun:
    """Both runs of one set of values: scenarios, traces and metrics."""

    adaptive: Scenario
    constant: Scenario
    adaptive_trace: Trace
    constant_trace: Trace
    adaptive_metrics: Metrics
    constant_metrics: Metrics


def run_pair(s: Scenario) -> StudioRun:
    """Simulate the adaptive and the constant coupling of ``s`` as ``run`` would."""
    adaptive, constant = adaptive_and_constant(s)
    ta, tc = simulate(adaptive), simulate(constant)
    return StudioRun(adaptive, constant, ta, tc, compute_metrics(ta), compute_metrics(tc))


# --------------------------------------------------------------------------- fuzzy
def engine_in_use(s: Scenario) -> Engine:
    """The rule table in use: Fig. 3's upper table for a positive reference, else the
    lower one (the reference's sign picks it, as in :class:`FuzzyCoupling`)."""
    upper, lower = paper_engines(s.coupling.dead_zone)
    amplitude = getattr(s.environment, "amplitude", getattr(s.environment, "position", 1.0))
    return upper if amplitude >= 0.0 else lower


@lru_cache(maxsize=64)
def _surface(dead_zone: float, upper: bool, n: int) -> tuple[Array, Array]:
    pos, neg = paper_engines(dead_zone)
    u = np.linspace(-1.0, 1.0, n)
    E, DE = np.meshgrid(u, u, indexing="xy")
    F = np.asarray((pos if upper else neg).evaluate(E, DE), dtype=float)
    F.setflags(write=False)
    return u, F


def fuzzy_surface(s: Scenario, n: int = 61) -> tuple[Array, Array]:
    """``(u, F)``: the normalized input grid u on [-1, 1] and ``F[j, i] =
    f(u[i], u[j])`` (rows: Δẋ/rate_scale, columns: Δx/error_scale)."""
    upper, _ = paper_engines(s.coupling.dead_zone)
    return _surface(s.coupling.dead_zone, engine_in_use(s) is upper, n)


def trajectory(trace: Trace) -> tuple[Array, Array]:
    """The run's path over the surface: Δx/error_scale and Δẋ/rate_scale as the
    coupling sees them (the encoder angle, backward difference), clipped to the
    engine's input range as the engine clamps them."""
    c = trace.scenario.coupling
    e = trace.x_r - trace.x_i_measured
    de = np.diff(e, prepend=e[0]) / trace.period
    return (np.clip(e / c.error_scale, -1.0, 1.0), np.clip(de / c.rate_scale, -1.0, 1.0))


def fired_rules(s: Scenario, e: float, de: float) -> list[tuple[str, float]]:
    """The rules of the table in use that fire at normalized inputs (e, de), with
    their firing strengths (AND = min), strongest first."""
    eng = engine_in_use(s)
    a, b = eng.inputs
    out = eng.outputs[0]
    e = float(np.clip(e, *a.range))
    de = float(np.clip(de, *b.range))
    fired = []
    for rule in eng.rules:
        i, j = rule.antecedent
        o = rule.consequent[0]
        mu = min(float(a.terms[i - 1](e)), float(b.terms[j - 1](de))) * rule.weight
        if mu > 0.0:
            names = (a.terms[i - 1].name, b.terms[j - 1].name, out.terms[o - 1].name)
            fired.append(("Δx {} ∧ Δẋ {} → f {}".format(*names), mu))
    return sorted(fired, key=lambda r: -r[1])


# --------------------------------------------------------------------------- stability
@dataclass(frozen=True)
class Stability:
    """Colgate's passivity margin (N·m·s/rad) of the sampled coupling on the device and
    Llewellyn's verdict of the device-plus-coupling two-port (impedance causality)."""

    passive: bool
    passivity_margin: float
    max_passive_K: float
    absolutely_stable: bool
    llewellyn_margin: float
    omega_worst: float


def stability(s: Scenario) -> Stability:
    """Both verdicts for the linear part of ``s``'s coupling (δ = 1), gains times the
    actuator gain as :func:`~fuzzycoupling.sim.build_coupling` applies them; the
    device damping includes the operator's."""
    c, g, T = s.coupling, s.device.actuator_gain, s.sim.period
    w = wall_passivity(c.K, c.B, T, device_damping_of(s), actuator_gain=g)
    op = s.operator
    plant = s.device.plant(extra_inertia=op.mass * op.radius ** 2,
                           extra_damping=getattr(op, "damping", 0.0) * op.radius ** 2)
    net = haptic_two_port(plant, PIDCoupling(c.K * g, c.B * g, c.Ki * g, T),
                          causality="impedance", omega=nyquist_grid(T, 400))
    r = llewellyn(net)
    return Stability(passive=w.passive, passivity_margin=w.margin,
                     max_passive_K=w.max_stiffness, absolutely_stable=r.absolutely_stable,
                     llewellyn_margin=r.margin, omega_worst=r.omega_worst)


def _left_out(s: Scenario) -> str:
    """What the linear tests leave out of ``s``, as a sentence (or "")."""
    parts = []
    if s.delay.feedback or s.delay.computation:
        parts.append(f"the delays ({s.delay.feedback:g} s feedback, "
                     f"{s.delay.computation:g} s computation)")
    if s.device.coulomb_friction:
        parts.append(f"the Coulomb friction ({s.device.coulomb_friction:.4g} N·m, which "
                     "only dissipates)")
    return f" It leaves out {' and '.join(parts)}." if parts else ""


def stability_notes(s: Scenario, st: Stability) -> tuple[str, str]:
    """What Colgate's and Llewellyn's verdicts of :func:`stability` mean for ``s``, a
    sentence or three each: what the test asks, why it fails where it does, and that
    a test for every passive operator says little about one operator's step."""
    c, g, T = s.coupling, s.device.actuator_gain, s.sim.period
    b = device_damping_of(s)
    colgate = (f"Colgate & Schenkel ask whether the device, of damping b = {b:.4g} "
               f"N·m·s/rad, feels the coupling as a passive sampled wall (stiffness g·K "
               f"= {g * c.K:.4g} N·m/rad, damping g·B = {g * c.B:.4g} N·m·s/rad, held "
               f"for T = {T * 1e3:.4g} ms), one that can never give energy back to any "
               f"operator: b must exceed g·K·T/2 + g·|B| = "
               f"{g * c.K * T / 2 + g * abs(c.B):.4g}.")
    if not st.passive and st.max_passive_K <= 0.0:
        colgate += (f" Here g·|B| = {g * abs(c.B):.4g} alone is at least b: in this "
                    "bound the sampled damping counts against passivity, so no stiffness "
                    "is passive at this B.")
    elif not st.passive:
        colgate += f" Here K is above {st.max_passive_K:.4g}, the largest passive K."
    colgate += _left_out(s) + (" Passivity is sufficient for stability, not necessary: "
                               "a well-behaved step response with this scenario's "
                               "operator does not contradict it." if not st.passive else "")
    llew = ("Llewellyn's test asks whether the device-plus-coupling two-port (the linear "
            "device with the operator's inertia, the sampled coupling, δ = 1) stays "
            "stable with every passive operator and every passive virtual environment "
            "at once.")
    if st.absolutely_stable:
        llew += " It does, at every frequency up to Nyquist."
    else:
        llew += (f" It does not: at ω = {st.omega_worst:.4g} rad/s some passive operator "
                 "and environment could make the loop unstable.  This scenario's operator "
                 "and wall are one pair among all of them; the step response above is how "
                 "that pair behaves.")
    return colgate, llew + _left_out(s)


@dataclass(frozen=True, eq=False)
class ZWidth:
    """A small z-width map in the scenario's (K, B): ``stable[i, j]`` for ``K[i]``,
    ``B[j]``; the analytic boundary ``(boundary_B, boundary_K)`` and its label."""

    K: Array
    B: Array
    stable: NDArray[np.bool_]
    boundary_K: Array
    boundary_B: Array
    label: str


def zwidth(s: Scenario, n: int = 10) -> ZWidth:
    """Renderability of a direct sampled wall (:func:`zwidth_scenario`: the linear
    part of the current device, its delays, 0.1 rad inside) over an n × n grid of
    (K, B) that covers the current point and the device's edge, by the simulation
    stability criterion; with Colgate's analytic boundary."""
    c, g, T = s.coupling, s.device.actuator_gain, s.sim.period
    dev = dataclasses.replace(s.device, coulomb_friction=0.0, torque_limit=float("inf"))
    base = zwidth_scenario(period=T, duration=1.0, device=dev,
                           feedback_delay=s.delay.feedback,
                           computation_delay=s.delay.computation)
    b = dev.viscous_friction
    b_max = max(2.0 * c.B, 4.0 * b / g, 1e-3)
    k_max = max(2.0 * c.K, 2.4 * (b + 0.5 * g * b_max) / (g * T))
    Ks = np.linspace(k_max / n, k_max, n)
    Bs = np.linspace(0.0, b_max, n)
    zm = zwidth_map(base, Ks, Bs, workers=1)  # in the server process: no fork-ed pool
    spec = SweepSpec(scenario=base, method="grid", keys=("coupling.K", "coupling.B"),
                     points=tuple((float(k), float(bb)) for k in Ks for bb in Bs))
    edge = analytic_boundary(spec)
    if edge is None:  # (coupling.K, coupling.B) always has one
        raise ScenarioError("z-width: no analytic boundary for (coupling.K, coupling.B)")
    return ZWidth(K=Ks, B=Bs, stable=zm.stable, boundary_K=np.asarray(edge.x),
                  boundary_B=np.asarray(edge.y), label=edge.label)

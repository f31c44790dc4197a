"""Initial-parameter design (the paper's future work): choose the coupling's gains to
minimise the IAE of a scenario subject to the simulation stability criterion.

Objective: ``iae(simulate(scenario with θ))`` over the scenario's run (the paper
selects its gains "using IAE principle").  Constraint: the run must be judged
``stable`` by :class:`~fuzzycoupling.analysis.criterion.StabilityCriterion`; a run
that is not scores ``UNSTABLE_PENALTY + growth`` so the search is pushed back.
θ is the coupling's parameters (pid: K, B, Ki; fuzzy: also dead_zone, error_scale,
rate_scale, weight_gain; spring_damper, adams_hannaford: K, B; passivity: its wrapped
coupling's) within :data:`BOUNDS`, searched in a
unit cube (log scale for the scale-like ones).  Search: a seeded Sobol screen of
``screen`` points on the batch simulator, then bounded Nelder–Mead (scipy) from the
``starts`` best stable points, the scenario's own gains and the Ziegler–Nichols
point; the best stable result wins.

Ziegler–Nichols: the ultimate cycle is found on the analytic sampled loop, not by
simulation (a 0.1 s feedback delay puts the cycle at a period of seconds, which a
short run cannot resolve).  Under proportional-only coupling, with the device
linearised (no Coulomb friction, no torque limit, no quantisation) and the VE output
x_r held (exact for a ``Step`` VE), the loop is ``L(z) = g·K·z⁻ⁿ·G(z)``: G the exact
zero-order-hold discretisation of ``1/(M s² + b s + k)`` (operator included, as the
simulator builds it), n the feedback plus computational delay in samples (z⁻ⁿ is
exact for a sampled loop), g the actuator gain.  Ku = 1/|g G z⁻ⁿ| at the phase
crossover (∠ = −180° mod 360°) of largest gain, Tu = 2π/ω there; the classic rule
then gives K, Ki, B (:func:`fuzzycoupling.coupling.ziegler_nichols`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from fuzzycoupling.analysis._evaluate import apply_values, evaluate_points
from fuzzycoupling.analysis.criterion import StabilityCriterion, StabilityVerdict
from fuzzycoupling.analysis.parallel import WorkerPool, check_workers
from fuzzycoupling.coupling import PIDGains, ziegler_nichols
from fuzzycoupling.models import discretize
from fuzzycoupling.sim import (
    CouplingSpec,
    Scenario,
    coupling_keys,
    iae,
    load_simulator,
    simulate,
)
from fuzzycoupling.validate import check_int, invalid

__all__ = ["BOUNDS", "UNSTABLE_PENALTY", "TuningResult", "UltimateCycle", "loop_response",
           "tune", "ultimate_cycle"]

#: key -> (low, high, log scale): every tuned value lies in [low, high].
#: ``weight_gain`` in [0, 1] keeps δ = 1 + g·f in [0, 2], never a reversed set point
#: (the calibration's bound too)
BOUNDS: dict[str, tuple[float, float, bool]] = {
    "K": (0.01, 100.0, True),
    "B": (0.0, 2.0, False),
    "Ki": (0.0, 20.0, False),
    "dead_zone": (0.0, 0.9, False),
    "error_scale": (0.1, 20.0, True),
    "rate_scale": (0.5, 100.0, True),
    "weight_gain": (0.0, 1.0, False),
}
UNSTABLE_PENALTY = 1e3


def _tunable(spec: CouplingSpec) -> tuple[str, ...]:
    """The coupling's parameters ``tune`` searches: its gains (a passivity coupling's
    are its wrapped coupling's; an Adams-Hannaford coupling's K and B, whether the
    rule chose them or not) that :data:`BOUNDS` bounds."""
    kind = spec.wraps if spec.type == "passivity" else spec.type
    keys = coupling_keys(dataclasses.replace(spec, type=kind, design=""))
    return tuple(k for k in keys if k in BOUNDS)


@dataclass(frozen=True)
class UltimateCycle:
    """Ku (N·m/rad) and Tu (s) of the proportional-only loop, and the ZN gains."""

    ultimate_gain: float
    ultimate_period: float
    gains: PIDGains


@dataclass(frozen=True)
class TuningResult:
    """The tuned scenario and how it compares with its start and with ZN.

    ``parameters`` are the tuned coupling values; ``iae`` (rad·s) and ``verdict`` of
    the tuned run; ``initial_iae`` of the scenario as given; ``zn`` the ZN point and
    ``zn_iae``/``zn_stable`` its run (nan/False if no ultimate gain was found).
    """

    scenario: Scenario
    parameters: dict[str, float]
    iae: float
    verdict: StabilityVerdict
    initial_iae: float
    initial_stable: bool
    zn: UltimateCycle | None
    zn_iae: float
    zn_stable: bool
    evaluations: int = 0
    starts: tuple[dict[str, float], ...] = field(default_factory=tuple)


def _to_unit(key: str, value: float) -> float:
    lo, hi, log = BOUNDS[key]
    v = min(max(value, lo), hi)
    if log:
        return (math.log(v) - math.log(lo)) / (math.log(hi) - math.log(lo))
    return (v - lo) / (hi - lo)


def _from_unit(key: str, u: float) -> float:
    lo, hi, log = BOUNDS[key]
    u = min(max(float(u), 0.0), 1.0)
    if log:
        v = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))
    else:
        v = lo + u * (hi - lo)
    # clipped again: exp(log(hi)) rounds to just above hi
    return float(min(max(v, lo), hi))


def loop_response(scenario: Scenario, omega: np.ndarray) -> np.ndarray:
    """``g·z⁻ⁿ·G(e^{jωT})`` at ``omega`` (rad/s): the proportional-only loop of
    ``scenario`` per unit of K (see the module docstring)."""
    import control

    s = scenario
    T = s.sim.period
    op = s.operator
    r2 = op.radius**2
    plant = s.device.plant(extra_inertia=op.mass * r2, extra_damping=op.damping * r2,
                           stiffness=op.stiffness * r2)
    Phi, Gam = discretize(plant, T)
    G = control.ss(Phi, Gam, [[1.0, 0.0]], [[0.0]], dt=T)
    n = sum(s.delay.samples(T))
    resp = control.frequency_response(G, omega)
    g = np.asarray(resp.complex, dtype=np.complex128).reshape(-1)
    out: np.ndarray = s.device.actuator_gain * g * np.exp(-1j * n * omega * T)
    return out


def ultimate_cycle(scenario: Scenario, *, n_grid: int = 4000) -> UltimateCycle | None:
    """Ku (coupling units, N·m/rad for ``actuator_gain = 1``), Tu of ``scenario``'s
    loop under proportional-only coupling, from the analytic sampled loop (module
    docstring); None if its phase never reaches −180° below Nyquist."""
    from scipy.optimize import brentq

    T = scenario.sim.period
    wn = math.pi / T
    w = np.geomspace(1e-7 * wn, wn * (1.0 - 1e-9), n_grid)
    L = loop_response(scenario, w)
    phase = np.unwrap(np.angle(L))
    # crossings of −180° − m·360°: (phase + π) / 2π passes an integer downward
    turns = (phase + math.pi) / (2.0 * math.pi)
    best: tuple[float, float] | None = None  # (|L|, ω)
    for i in (int(j) for j in np.flatnonzero(np.floor(turns[1:]) < np.floor(turns[:-1]))):
        target = 2.0 * math.pi * math.floor(turns[i]) - math.pi
        base = float(np.angle(L[i]))

        def excess(lw: float, i: int = i, base: float = base, target: float = target) -> float:
            # phase on the grid's unwrapped branch (the grid steps are far below π)
            ph = float(np.angle(loop_response(scenario, np.array([math.exp(lw)]))[0]))
            d = (ph - base + math.pi) % (2.0 * math.pi) - math.pi
            return float(phase[i]) + d - target

        wc = math.exp(brentq(excess, math.log(w[i]), math.log(w[i + 1]), xtol=1e-15,
                             rtol=1e-14))
        mag = float(np.abs(loop_response(scenario, np.array([wc]))[0]))
        if best is None or mag > best[0]:
            best = (mag, wc)
    if best is None:
        return None
    Ku, Tu = 1.0 / best[0], 2.0 * math.pi / best[1]
    return UltimateCycle(ultimate_gain=Ku, ultimate_period=Tu, gains=ziegler_nichols(Ku, Tu))


@dataclass(frozen=True)
class _Problem:
    """The search of :func:`tune` (module level, so a worker process can run it)."""

    scenario: Scenario
    keys: tuple[str, ...]
    criterion: StabilityCriterion

    def values(self, u: np.ndarray) -> dict[str, float]:
        return {f"coupling.{k}": _from_unit(k, x) for k, x in zip(self.keys, u, strict=True)}

    def run(self, vals: dict[str, float]) -> tuple[float, StabilityVerdict]:
        tr = simulate(apply_values(self.scenario, vals))
        return iae(tr), self.criterion.assess(tr)

    def objective(self, u: np.ndarray) -> float:
        J, verdict = self.run(self.values(u))
        if not verdict.stable or not math.isfinite(J):
            g = verdict.growth if math.isfinite(verdict.growth) else 1e3
            return UNSTABLE_PENALTY + min(g, 1e3)
        return J


def _local_search(problem: _Problem, u0: np.ndarray,
                  max_evaluations: int) -> tuple[np.ndarray, float, int]:
    """Bounded Nelder–Mead from ``u0``: (x, f(x), number of runs)."""
    count = [0]

    def f(u: np.ndarray) -> float:
        count[0] += 1
        return problem.objective(u)

    res = minimize(f, u0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(problem.keys),
                   options={"maxfev": max_evaluations, "xatol": 1e-3, "fatol": 1e-5,
                            "initial_simplex": _simplex(u0)})
    return np.asarray(res.x), float(res.fun), count[0]


def tune(scenario: Scenario, *, criterion: StabilityCriterion | None = None,
         starts: int = 3, screen: int = 64, seed: int = 0,
         max_evaluations: int = 150, workers: int | None = None) -> TuningResult:
    """Minimise the IAE of ``scenario`` over its coupling's parameters subject to the
    stability criterion (see the module docstring).  Deterministic for ``seed``.

    The screen's batch and the local searches are shared among ``workers`` local
    processes (default every core; ``1`` runs in this process); the result is the same
    whatever ``workers`` is.
    """
    crit = criterion or StabilityCriterion()
    ctype = scenario.coupling.type
    keys = _tunable(scenario.coupling)
    if not keys:
        raise invalid("coupling.type", ctype, "a coupling with gains to tune (pid, fuzzy, "
                      "spring_damper, adams_hannaford, passivity)")
    check_workers(workers)
    # starts = 0: local searches from the scenario's own gains and Ziegler-Nichols only
    starts = check_int("tune starts", starts, nonnegative=True)
    for name, v in (("screen", screen), ("max_evaluations", max_evaluations)):
        if check_int(f"tune {name}", v) < 1:
            raise invalid(f"tune {name}", v, ">= 1")
    problem = _Problem(scenario, keys, crit)
    with WorkerPool(workers, prepare=functools.partial(load_simulator, scenario)) as pool:
        return _tune(problem, pool, starts, screen, seed, max_evaluations)


def _tune(problem: _Problem, pool: WorkerPool, starts: int, screen: int, seed: int,
          max_evaluations: int) -> TuningResult:
    scenario, keys, crit = problem.scenario, problem.keys, problem.criterion
    values, run = problem.values, problem.run
    own = {f"coupling.{k}": float(getattr(scenario.coupling, k)) for k in keys}
    initial_iae, initial_verdict = run(own)
    n_eval = 1
    zn = ultimate_cycle(scenario)
    zn_iae, zn_stable = math.nan, False
    candidates: list[np.ndarray] = [np.array([_to_unit(k, own[f"coupling.{k}"])
                                              for k in keys])]
    if zn is not None:
        zn_vals = dict(own)
        zn_vals.update({"coupling.K": zn.gains.K, "coupling.B": zn.gains.B})
        if "Ki" in keys:
            zn_vals["coupling.Ki"] = zn.gains.Ki
        zn_iae, zn_verdict = run(zn_vals)
        n_eval += 1
        zn_stable = zn_verdict.stable
        candidates.append(np.array([_to_unit(k, zn_vals[f"coupling.{k}"]) for k in keys]))
    sobol = qmc.Sobol(d=len(keys), scramble=True, seed=seed).random(screen)
    points = [values(u) for u in sobol]
    rows = [r for part in pool.map(evaluate_points, [(scenario, points[a:b], crit, True, a)
                                                     for a, b in pool.split(len(points))])
            for r in part]
    n_eval += screen
    ranked = sorted((r["iae"], i) for i, r in enumerate(rows) if r["stable"])
    candidates.extend(sobol[i] for _, i in ranked[:starts])
    best_u, best_J = candidates[0], problem.objective(candidates[0])
    n_eval += 1
    searches = pool.map(_local_search, [(problem, u0, max_evaluations) for u0 in candidates])
    for x, fun, count in searches:
        n_eval += count
        if fun < best_J:
            best_u, best_J = x, fun
    best = values(best_u)
    tuned = apply_values(scenario, best)
    J, verdict = run(best)
    n_eval += 1
    params = {k.partition(".")[2]: v for k, v in best.items()}
    return TuningResult(scenario=tuned, parameters=params, iae=J, verdict=verdict,
                        initial_iae=initial_iae, initial_stable=initial_verdict.stable,
                        zn=zn, zn_iae=zn_iae, zn_stable=zn_stable, evaluations=n_eval,
                        starts=tuple(values(u) for u in candidates))


def _simplex(u0: np.ndarray, step: float = 0.1) -> np.ndarray:
    n = u0.size
    pts = np.tile(u0, (n + 1, 1))
    for i in range(n):
        pts[i + 1, i] = u0[i] + step if u0[i] + step <= 1.0 else u0[i] - step
    out: np.ndarray = pts
    return out

"""The calibration protocol: what the paper leaves out, chosen so that Table 2 is a test.

1. **Plant** (:func:`identify_plant`).  Two unknowns, identified only from the two
   constant-coupling rows of Table 2 (1.213, 1.308 rad·s), by solving the two IAE
   equations with bounded ``scipy.optimize.least_squares`` started from the best
   point of a fixed grid:

   * ``actuator_gain`` (N·m of joint torque per unit of coupling output = DAC ×
     amplifier × torque constant × 80): the paper's K = 3.5 is a controller number
     whose unit it never gives; this gain sets the loop gain of every run.
   * ``coulomb_friction`` (N·m at the joint): a 1:80 gearmotor's friction is mostly
     Coulomb (the motor's no-load current times its torque constant, times 80); it is
     what separates the low-gain experiment 2 from experiment 1, so the two rows
     condition the two unknowns well (experiment 1 mostly fixes the gain, 2 the
     friction).

   Everything else is fixed by :data:`~fuzzycoupling.experiments.protocol.FIXED`.
2. **Ki** (:func:`ziegler_nichols_check`).  Rule: Ki = 0 (PD), because the paper gives
   only K and B as the couplings' parameters.  The Ziegler–Nichols reading (classic
   Td = Ti/4, so Ki = K²/(4B)) is evaluated on the identified plant and reported.
3. **Fuzzy scalings** (:func:`tune_fuzzy`).  ``error_scale``, ``rate_scale`` and
   ``weight_gain`` minimise experiment 1's adaptive IAE (the "IAE principle" of
   Section 4.2) by seeded ``scipy.optimize.differential_evolution`` within physical
   bounds; ``dead_zone`` is fixed at 0.1.  Experiment 2's adaptive IAE is then a
   prediction, experiment 3 an extrapolation.

:func:`calibrate` runs all three and returns the JSON record committed as
``calibration.json``.
"""

from __future__ import annotations

import datetime as _dt
import math
import platform
import subprocess
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling import __version__
from fuzzycoupling.analysis import WorkerPool, check_workers
from fuzzycoupling.experiments.protocol import (
    EXPERIMENTS,
    FIXED,
    PAPER_TABLE2,
    PROTOCOL_VERSION,
    build_scenario,
    experiment,
)
from fuzzycoupling.sim import Scenario, load_simulator, simulate_signals

__all__ = [
    "FUZZY_BOUNDS",
    "FUZZY_SEARCH",
    "PLANT_BOUNDS",
    "PLANT_GRID",
    "calibrate",
    "constant_iae",
    "identify_plant",
    "run_iae",
    "tune_fuzzy",
    "ziegler_nichols_check",
]

Progress = Callable[[str], None]

#: (low, high) of the plant unknowns.  actuator_gain: 0.05-10 N·m per unit spans an
#: amplifier of 0.03-5 A/V behind 80 × 23.4 mN·m/A; coulomb_friction: 0-0.5 N·m is
#: up to 18 % of the torque limit.
PLANT_BOUNDS: dict[str, tuple[float, float]] = {
    "actuator_gain": (0.05, 10.0),
    "coulomb_friction": (0.0, 0.5),
}
#: points of the start grid over PLANT_BOUNDS (actuator_gain, coulomb_friction)
PLANT_GRID = (25, 26)

#: the wall step (rad): the paper's θ (Section 4.2,
#: :data:`~fuzzycoupling.models.PAPER_WALL_ANGLE`) as the protocol fixes it
_STEP = float(FIXED["environment.amplitude"].value)
#: (low, high) of the fuzzy parameters.  error_scale: the Δx that saturates the
#: input, from a tenth of the wall step to twice it; rate_scale: from 1/25 to 4 times
#: the ~12 rad/s the torque limit can reach over the stroke; weight_gain in [0, 1]
#: keeps δ = 1 + g·f in [0, 2] (never a reversed set point).
FUZZY_BOUNDS: dict[str, tuple[float, float]] = {
    "error_scale": (_STEP / 10.0, 2.0 * _STEP),
    "rate_scale": (0.5, 50.0),
    "weight_gain": (0.0, 1.0),
}
#: differential-evolution settings (scipy); the scales are searched in log10.
#: Nelder-Mead tolerance on the search coordinates (log10 scales, weight_gain)
POLISH_XATOL = 1e-4
FUZZY_SEARCH: dict[str, Any] = {"seed": 0, "popsize": 15, "maxiter": 400, "tol": 1e-7,
                                "mutation": [0.5, 1.0], "recombination": 0.7,
                                "init": "latinhypercube", "updating": "deferred",
                                "polish": False}


def run_iae(scenarios: Sequence[Scenario],
            pool: WorkerPool | None = None) -> NDArray[np.float64]:
    """IAE (rad·s) of each scenario over its whole run, one compiled batch (the same
    sum as :func:`fuzzycoupling.sim.iae`); with an open ``pool``, one batch per
    worker (each run's IAE is the same either way)."""
    if pool is not None and pool.workers > 1 and len(scenarios) > 1:
        parts = pool.map(run_iae, [(scenarios[a:b],) for a, b in pool.split(len(scenarios))])
        out_all: NDArray[np.float64] = np.concatenate(parts)
        return out_all
    sb = simulate_signals(scenarios, ("x_r", "x_i"))
    e = np.abs(sb["x_r"] - sb["x_i"])[:, :-1]
    periods = np.array([s.sim.period for s in scenarios])
    out: NDArray[np.float64] = np.sum(e, axis=1) * periods
    return out


def constant_iae(actuator_gain: float, coulomb_friction: float,
                 Ki: float = 0.0) -> NDArray[np.float64]:
    """Constant-coupling IAE of experiments 1 and 2 for the given plant."""
    runs = [build_scenario(experiment(k), "constant", actuator_gain=actuator_gain,
                           coulomb_friction=coulomb_friction, Ki=Ki)
            for k in ("no_delay", "feedback_delay_0.1s")]
    return run_iae(runs)


def identify_plant(progress: Progress | None = None, *,
                   workers: int | None = None) -> dict[str, Any]:
    """Solve constant IAE(exp 1, exp 2) = (1.213, 1.308) for (actuator_gain,
    coulomb_friction); returns the record's ``plant`` entry.  The start grid's batch
    is shared among ``workers`` local processes (default every core; ``1`` runs in
    this process); the result is the same whatever ``workers`` is."""
    with WorkerPool(workers, prepare=load_simulator) as pool:
        return _identify_plant(progress, pool)


def _identify_plant(progress: Progress | None, pool: WorkerPool) -> dict[str, Any]:
    from scipy.optimize import least_squares

    target = np.array([PAPER_TABLE2["no_delay"]["constant"],
                       PAPER_TABLE2["feedback_delay_0.1s"]["constant"]])
    names = tuple(PLANT_BOUNDS)

    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        r: NDArray[np.float64] = (constant_iae(float(x[0]), float(x[1])) - target) / target
        return r

    if progress:
        progress("identifying actuator gain and Coulomb friction from the constant rows")
    lo = [PLANT_BOUNDS[n][0] for n in names]
    hi = [PLANT_BOUNDS[n][1] for n in names]
    # stiction makes the IAE piecewise smooth with shallow local minima, so the solve
    # starts from the best point of a fixed grid over the bounds (one compiled batch)
    grid_g = np.geomspace(lo[0], hi[0], PLANT_GRID[0])
    grid_f = np.linspace(lo[1], hi[1], PLANT_GRID[1])
    pts = [(float(g), float(f)) for g in grid_g for f in grid_f]
    runs = [build_scenario(experiment(k), "constant", actuator_gain=g, coulomb_friction=f,
                           Ki=0.0)
            for g, f in pts for k in ("no_delay", "feedback_delay_0.1s")]
    grid_iae = run_iae(runs, pool).reshape(len(pts), 2)
    cost = np.sum(((grid_iae - target) / target) ** 2, axis=1)
    x0 = list(pts[int(np.argmin(cost))])
    sol = least_squares(residual, x0, bounds=(lo, hi), method="trf", diff_step=1e-3,
                        xtol=1e-12, ftol=1e-12, gtol=1e-12)
    x = {n: float(v) for n, v in zip(names, sol.x, strict=True)}
    achieved = constant_iae(x["actuator_gain"], x["coulomb_friction"])
    kt = float(FIXED["device.torque_constant"].value)
    ratio = float(FIXED["device.gear_ratio"].value)
    limit = float(FIXED["device.torque_limit"].value)
    k2 = experiment("feedback_delay_0.1s").K
    return {
        "unknowns": list(names),
        "method": "scipy.optimize.least_squares(method='trf', diff_step=1e-3, "
                  "xtol=ftol=gtol=1e-12) on relative residuals",
        "bounds": {n: list(PLANT_BOUNDS[n]) for n in names},
        "start": {"rule": f"best point of a {PLANT_GRID[0]} x {PLANT_GRID[1]} grid "
                          "(actuator_gain log-spaced, coulomb_friction linear over the "
                          "bounds)", "point": dict(zip(names, x0, strict=True))},
        "targets": {"no_delay": float(target[0]), "feedback_delay_0.1s": float(target[1])},
        "achieved": {"no_delay": float(achieved[0]),
                     "feedback_delay_0.1s": float(achieved[1])},
        "solution": x,
        "nfev": int(sol.nfev),
        "plausibility": {
            "implied_amplifier_gain_A_per_V": x["actuator_gain"] / (ratio * kt),
            "torque_at_10V_N_m": 10.0 * x["actuator_gain"],
            "torque_limit_N_m": limit,
            "friction_at_motor_mN_m": 1e3 * x["coulomb_friction"] / ratio,
            "implied_no_load_current_mA": 1e3 * x["coulomb_friction"] / (ratio * kt),
            "friction_over_torque_limit": x["coulomb_friction"] / limit,
            "exp2_stiction_band_rad": x["coulomb_friction"] / (k2 * x["actuator_gain"]),
        },
    }


def _loop_inertia() -> float:
    f = FIXED
    return (float(f["device.inertia"].value)
            + float(f["device.gear_ratio"].value) ** 2 * float(f["device.rotor_inertia"].value)
            + float(f["operator.mass"].value) * float(f["operator.radius"].value) ** 2)


def ziegler_nichols_check(actuator_gain: float, coulomb_friction: float) -> dict[str, Any]:
    """The Ki rule and the evaluation of the ZN-derived Ki = K²/(4B) (classic ZN has
    Td = Ti/4, and B = K·Td, Ki = K/Ti) on the identified plant.

    Experiment 1 (no delay) is checked by Routh–Hurwitz on the linearised loop
    M s³ + (b + G B) s² + G K s + G Ki (stable iff (b + G B)·K > M·Ki); both
    experiments are also simulated with that Ki."""
    M = _loop_inertia()
    b = float(FIXED["device.viscous_friction"].value)
    G = actuator_gain
    per: dict[str, Any] = {}
    runs = []
    for key in ("no_delay", "feedback_delay_0.1s"):
        e = experiment(key)
        ki = e.K**2 / (4.0 * e.B)
        entry: dict[str, Any] = {"Ki_zn": ki, "Ti_zn_s": 4.0 * e.B / e.K}
        if e.feedback_delay == 0.0 and e.computation_delay == 0.0:
            entry["routh_stable"] = bool((b + G * e.B) * e.K > M * ki)
            entry["routh_min_actuator_gain"] = (M * ki / e.K - b) / e.B
        per[key] = entry
        runs.append(build_scenario(e, "constant", actuator_gain=G,
                                   coulomb_friction=coulomb_friction, Ki=ki))
    for key, val in zip(per, run_iae(runs), strict=True):
        per[key]["constant_iae_with_zn_ki"] = float(val) if math.isfinite(val) else None
    return {
        "value": 0.0,
        "rule": "Ki = 0 (PD): the paper states only K and B as the coupling's parameters",
        "ziegler_nichols": per,
        "verdict": ("ZN-derived Ki rejected: the experiment 1 loop is unstable with it "
                    "(Routh)" if not per["no_delay"]["routh_stable"] else
                    "ZN-derived Ki would be stable in experiment 1; Ki = 0 kept by rule"),
    }


def _fuzzy_objective(actuator_gain: float, coulomb_friction: float, Ki: float,
                     pool: WorkerPool | None = None
                     ) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    exp1 = experiment("no_delay")

    def f(X: NDArray[np.float64]) -> NDArray[np.float64]:
        X2 = X.reshape(3, -1)
        runs = [build_scenario(exp1, "adaptive", actuator_gain=actuator_gain,
                               coulomb_friction=coulomb_friction, Ki=Ki,
                               error_scale=float(10.0 ** X2[0, j]),
                               rate_scale=float(10.0 ** X2[1, j]),
                               weight_gain=float(X2[2, j]))
                for j in range(X2.shape[1])]
        return run_iae(runs, pool)

    return f


def tune_fuzzy(actuator_gain: float, coulomb_friction: float, Ki: float,
               progress: Progress | None = None,
               search: dict[str, Any] | None = None, *,
               workers: int | None = None) -> dict[str, Any]:
    """Minimise experiment 1's adaptive IAE over (error_scale, rate_scale,
    weight_gain); returns the record's ``fuzzy`` entry.  Each generation's batch is
    shared among ``workers`` local processes (default every core; ``1`` runs in this
    process); the result is the same whatever ``workers`` is."""
    with WorkerPool(workers, prepare=load_simulator) as pool:
        return _tune_fuzzy(actuator_gain, coulomb_friction, Ki, progress, search, pool)


def _tune_fuzzy(actuator_gain: float, coulomb_friction: float, Ki: float,
                progress: Progress | None, search: dict[str, Any] | None,
                pool: WorkerPool) -> dict[str, Any]:
    from scipy.optimize import differential_evolution, minimize

    opts = dict(FUZZY_SEARCH if search is None else search)
    b = FUZZY_BOUNDS
    bounds = [(math.log10(b["error_scale"][0]), math.log10(b["error_scale"][1])),
              (math.log10(b["rate_scale"][0]), math.log10(b["rate_scale"][1])),
              b["weight_gain"]]
    f = _fuzzy_objective(actuator_gain, coulomb_friction, Ki, pool)
    gen = [0]

    def callback(*_: Any, **__: Any) -> None:
        gen[0] += 1
        if progress and gen[0] % 20 == 0:
            progress(f"tuning the fuzzy scalings on experiment 1: generation {gen[0]}")

    if progress:
        progress("tuning the fuzzy scalings on experiment 1 (differential evolution)")
    res = differential_evolution(f, bounds, vectorized=True, callback=callback,
                                 seed=opts["seed"], popsize=opts["popsize"],
                                 maxiter=opts["maxiter"], tol=opts["tol"],
                                 mutation=tuple(opts["mutation"]),
                                 recombination=opts["recombination"], init=opts["init"],
                                 updating=opts["updating"], polish=opts["polish"])
    # polish: bounded Nelder-Mead from the DE optimum, so the result is a local
    # minimum in the search coordinates (scipy's own polish needs gradients, which the
    # stiction-rough IAE does not have)
    if progress:
        progress("polishing the optimum (Nelder-Mead)")
    loc = minimize(lambda z: float(f(np.asarray(z, dtype=float))[0]), res.x,
                   method="Nelder-Mead", bounds=bounds,
                   options={"xatol": POLISH_XATOL, "fatol": 1e-12, "maxiter": 2000})
    x = loc.x if loc.fun <= res.fun else res.x
    fun = float(min(loc.fun, res.fun))
    sol = {"error_scale": float(10.0 ** x[0]), "rate_scale": float(10.0 ** x[1]),
           "weight_gain": float(x[2])}
    at_bound = [k for k, v in sol.items()
                if math.isclose(v, b[k][0], rel_tol=1e-3, abs_tol=1e-3)
                or math.isclose(v, b[k][1], rel_tol=1e-3, abs_tol=1e-3)]
    return {
        "parameters": ["error_scale", "rate_scale", "weight_gain"],
        "objective": "experiment 1 adaptive IAE over [0, 5) s (rad·s)",
        "optimiser": "scipy.optimize.differential_evolution, vectorized over one "
                     "compiled batch per generation; error_scale and rate_scale in log10",
        "settings": opts,
        "bounds": {k: list(v) for k, v in b.items()},
        "dead_zone": float(FIXED["coupling.dead_zone"].value),
        "solution": sol,
        "objective_value": fun,
        "search_point": [float(v) for v in x],
        "differential_evolution": {"objective_value": float(res.fun),
                                   "x": [float(v) for v in res.x], "nit": int(res.nit),
                                   "nfev": int(res.nfev), "message": str(res.message)},
        "polish": {"method": "Nelder-Mead (bounded)", "xatol": POLISH_XATOL,
                   "objective_value": float(loc.fun), "nfev": int(loc.nfev)},
        "at_bound": at_bound,
    }


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def calibrate(progress: Progress | None = None, *,
              workers: int | None = None) -> dict[str, Any]:
    """Run the whole protocol; returns the record written as ``calibration.json``.
    The batches are shared among ``workers`` local processes (default every core;
    ``1`` runs in this process); the record is the same whatever ``workers`` is."""
    import numba
    import scipy

    check_workers(workers)
    plant = identify_plant(progress, workers=workers)
    G = plant["solution"]["actuator_gain"]
    fc = plant["solution"]["coulomb_friction"]
    if progress:
        progress("evaluating the Ziegler–Nichols integral gain")
    ki = ziegler_nichols_check(G, fc)
    fuzzy = tune_fuzzy(G, fc, ki["value"], progress, workers=workers)
    return {
        "protocol_version": PROTOCOL_VERSION,
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "code_version": {"fuzzycoupling": __version__,
                         "git_commit": _git("rev-parse", "HEAD") or None,
                         "git_dirty": bool(_git("status", "--porcelain", "--", ".")),
                         "python": platform.python_version(), "numpy": np.__version__,
                         "scipy": scipy.__version__, "numba": numba.__version__},
        "experiments": [e.key for e in EXPERIMENTS],
        "fixed": {k: {"value": p.value, "unit": p.unit, "source": p.source,
                      "reason": p.reason} for k, p in FIXED.items()},
        "plant": plant,
        "ki": ki,
        "fuzzy": fuzzy,
        "reproduce_tolerance": {
            "plant_rel": 1e-6, "fuzzy_rel": 1e-6, "objective_rel": 1e-9,
            "why": "the protocol is deterministic (fixed start, fixed seed, one compiled "
                   "simulator); the tolerances allow for last-bit differences of "
                   "another numpy/scipy build",
        },
    }

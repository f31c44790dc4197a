"""Beyond the paper's comparison: the couplings the field uses, on the paper's
experiments, each with its parameters from its own published design rule or from
``tune`` (never from the result).

Baselines (all on the calibrated test bed of :mod:`.protocol`):

``constant``, ``adaptive``
    The paper's two couplings, eq. (3) and eq. (4), as calibrated.
``spring_damper``
    Colgate, Stanley and Brown's (1995) spring-damper virtual coupling, at the
    stiffest passive point of Colgate and Schenkel's (1997) condition
    b >= K·T/2 + B (:func:`~fuzzycoupling.coupling.colgate_design`, margin 0.9).
``adams_hannaford``
    Adams and Hannaford's (1999) coupling network, K_c and B_c from their
    absolute-stability method (:func:`~fuzzycoupling.coupling.adams_hannaford_design`).
``passivity``
    Hannaford and Ryu's (2002) passivity observer/controller around the calibrated
    adaptive coupling (no damping cap).
``tuned``
    The constant coupling (K, B, Ki) tuned by :func:`fuzzycoupling.analysis.tune` on
    the experiment itself (IAE under the stability criterion, seed 0): the best a
    user gets from a PID coupling with this project's tools.  Tuning takes tens of
    seconds, so ``fuzzycoupling calibrate`` runs it (:func:`tuned_scenario`) and
    writes the shipped ``reproduce_exp*_tuned.toml``, which ``reproduce`` reads; a
    test re-runs the tune and compares.

Figures per run: IAE, overshoot, settling time, peak force, and the net energy the
display absorbed at the device port over the run, the passivity observer's
(:func:`fuzzycoupling.analysis.port_energy`, ``display``): negative when the display
gave the device more energy than it took back.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from fuzzycoupling.analysis import port_energy, tune
from fuzzycoupling.experiments.protocol import (
    EXPERIMENTS,
    Calibration,
    Experiment,
    calibrated_scenario,
    generated_scenario_text,
    scenario_name,
)
from fuzzycoupling.sim import (
    CouplingSpec,
    Metrics,
    Scenario,
    Trace,
    compute_metrics,
    designed_gains,
    load_scenario,
    metric_notes,
    simulate_batch,
)

__all__ = ["BASELINES", "SOURCES", "BaselineRun", "baseline_files", "baseline_scenario",
           "run_baselines", "tuned_scenario"]

BASELINES = ("constant", "adaptive", "spring_damper", "adams_hannaford", "passivity",
             "tuned")

#: how each baseline's parameters are chosen (for the report)
SOURCES = {
    "constant": "the paper's gains, calibrated plant (calibration.json)",
    "adaptive": "the paper's gains, fuzzy scalings calibrated on experiment 1",
    "spring_damper": "Colgate & Schenkel 1997 passivity boundary b >= K·T/2 + B, "
                     "stiffest point at margin 0.9: K = 1.8·b/T, B = 0",
    "adams_hannaford": "Adams & Hannaford 1999 absolute stability (Llewellyn), "
                       "impedance display: K_c·T/2 = B_c = 0.45·b",
    "passivity": "Hannaford & Ryu 2002 PO/PC around the calibrated adaptive coupling, "
                 "alpha_max = inf",
    "tuned": "fuzzycoupling tune of the constant coupling on this experiment (seed 0)",
}


def baseline_scenario(exp: Experiment, kind: str, cal: Calibration, *,
                      duration: float | None = None) -> Scenario:
    """The scenario of baseline ``kind`` (one of :data:`BASELINES`) on ``exp``."""
    if kind not in BASELINES:
        raise ValueError(f"baseline = {kind!r}: must be one of {list(BASELINES)}")
    if kind == "constant":
        return calibrated_scenario(exp, "constant", cal, duration=duration)
    if kind == "adaptive":
        return calibrated_scenario(exp, "adaptive", cal, duration=duration)
    base = calibrated_scenario(exp, "constant", cal, duration=duration)
    name = scenario_name(exp, kind)
    what = f"Experiment {exp.number} ({exp.title}), {kind} baseline: {SOURCES[kind]}"
    if kind == "passivity":
        ad = calibrated_scenario(exp, "adaptive", cal, duration=duration).coupling
        spec = dataclasses.replace(ad, type="passivity", wraps="fuzzy")
    elif kind == "tuned":
        tuned = load_scenario(name)
        return tuned if duration is None else tuned.with_values(sim__duration=duration)
    else:
        rule = "colgate" if kind == "spring_damper" else "adams_hannaford"
        K, B = designed_gains(rule, base.device, base.operator, base.sim.period)
        spec = CouplingSpec(type=kind, K=K, B=B)
    return base.replace(name=name, description=what, coupling=spec)


def tuned_scenario(exp: Experiment, cal: Calibration, *,
                   workers: int | None = None) -> Scenario:
    """``tune`` of the calibrated constant coupling on ``exp`` (seed 0; on ``workers``
    processes, default every core): the scenario ``calibrate`` ships as
    ``reproduce_exp{n}_tuned``."""
    base = calibrated_scenario(exp, "constant", cal)
    spec = tune(base, workers=workers).scenario.coupling
    name = scenario_name(exp, "tuned")
    return base.replace(name=name, coupling=spec, description=(
        f"Experiment {exp.number} ({exp.title}), tuned baseline: {SOURCES['tuned']}"))


def baseline_files(cal: Calibration, *, workers: int | None = None) -> dict[str, str]:
    """``{file name: TOML text}`` of every shipped baseline scenario (experiments 1-3;
    runs ``tune`` on ``workers`` processes, default every core)."""
    out = {}
    for e in EXPERIMENTS:
        for k in BASELINES[2:]:
            s = (tuned_scenario(e, cal, workers=workers) if k == "tuned"
                 else baseline_scenario(e, k, cal))
            out[f"{s.name}.toml"] = generated_scenario_text(s, cal)
    return out


@dataclass(frozen=True)
class BaselineRun:
    """The baselines of one experiment: scenarios, traces, metrics, and the energy the
    display absorbed at the device port (J)."""

    experiment: Experiment
    scenarios: dict[str, Scenario]
    traces: dict[str, Trace]
    metrics: dict[str, Metrics]
    energy: dict[str, float]

    def entry(self) -> dict[str, Any]:
        """The ``table2.json`` ``baselines`` entry of this experiment."""
        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        out: dict[str, Any] = {}
        for k in BASELINES:
            m, c = self.metrics[k], self.scenarios[k].coupling
            params = {"K": c.K, "B": c.B}
            if c.type in ("pid", "fuzzy", "passivity"):
                params["Ki"] = c.Ki
            out[k] = {"iae": num(m.iae), "overshoot": num(m.overshoot),
                      "settling_time": num(m.settling_time), "peak_force": num(m.peak_force),
                      "display_energy_J": num(self.energy[k]), "coupling_type": c.type,
                      "parameters": params, "source": SOURCES[k],
                      **metric_notes({"settling_time": m.settling_time})}
        return out


def run_baselines(cal: Calibration, *, duration: float | None = None,
                  experiments: tuple[Experiment, ...] = EXPERIMENTS) -> tuple[BaselineRun, ...]:
    """Every baseline on every experiment (one compiled batch per experiment)."""
    runs = []
    for e in experiments:
        scen = {k: baseline_scenario(e, k, cal, duration=duration) for k in BASELINES}
        traces = dict(zip(BASELINES, simulate_batch([scen[k] for k in BASELINES]),
                          strict=True))
        runs.append(BaselineRun(e, scen, traces,
                                {k: compute_metrics(t) for k, t in traces.items()},
                                {k: float(port_energy(t).display[-1])
                                 for k, t in traces.items()}))
    return tuple(runs)

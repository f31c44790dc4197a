"""One experiment run: both couplings of an experiment simulated in one batch, with
their traces and metrics (what the figures, Table 2 and the report are made of)."""

from __future__ import annotations

from dataclasses import dataclass

from fuzzycoupling.experiments.protocol import (
    COUPLINGS,
    Calibration,
    CouplingKind,
    Experiment,
    calibrated_scenario,
)
from fuzzycoupling.sim import Metrics, Trace, compute_metrics, simulate_batch

__all__ = ["ExperimentRun", "run_experiment"]


@dataclass(frozen=True)
class ExperimentRun:
    """Both couplings of one experiment: traces and metrics."""

    experiment: Experiment
    traces: dict[CouplingKind, Trace]
    metrics: dict[CouplingKind, Metrics]

    @property
    def ratio(self) -> float:
        """IAE adaptive / constant."""
        return self.metrics["adaptive"].iae / self.metrics["constant"].iae


def run_experiment(exp: Experiment, cal: Calibration, *,
                   duration: float | None = None) -> ExperimentRun:
    """Simulate both couplings of ``exp`` (one compiled batch)."""
    scenarios = [calibrated_scenario(exp, c, cal, duration=duration) for c in COUPLINGS]
    traces = simulate_batch(scenarios)
    return ExperimentRun(exp, dict(zip(COUPLINGS, traces, strict=True)),
                         {c: compute_metrics(t) for c, t in zip(COUPLINGS, traces,
                                                                strict=True)})

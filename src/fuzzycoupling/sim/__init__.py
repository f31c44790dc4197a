"""The sampled-data simulator of the test bed: scenarios, ``simulate``, traces, metrics."""

from fuzzycoupling.sim.budget import memory_budget, run_bytes
from fuzzycoupling.sim.metrics import Metrics, compute_metrics, iae, ise, itae
from fuzzycoupling.sim.scenario import (
    COUPLING_TYPES,
    CouplingSpec,
    Scenario,
    ScenarioError,
    SimSettings,
    load_scenario,
    parse_scenario,
    scenario_names,
    scenario_text,
)
from fuzzycoupling.sim.simulate import SignalBatch, simulate, simulate_batch, simulate_signals
from fuzzycoupling.sim.trace import Trace

__all__ = [
    "COUPLING_TYPES",
    "CouplingSpec",
    "Metrics",
    "Scenario",
    "ScenarioError",
    "SignalBatch",
    "SimSettings",
    "Trace",
    "compute_metrics",
    "iae",
    "ise",
    "itae",
    "load_scenario",
    "memory_budget",
    "parse_scenario",
    "run_bytes",
    "scenario_names",
    "scenario_text",
    "simulate",
    "simulate_batch",
    "simulate_signals",
]

"""The sampled-data simulator of the test bed: scenarios, the one scenario-to-controller
path (``build_coupling``), ``simulate``, traces, metrics; scenario files read
(``load_scenario``) and written (``dumps_scenario``, ``write_scenario``)."""

from fuzzycoupling.sim.budget import memory_budget, run_bytes
from fuzzycoupling.sim.controller import build_coupling, build_safety, paper_engines
from fuzzycoupling.sim.metrics import (
    METRIC_LABELS,
    METRIC_UNITS,
    NOT_SETTLED,
    SUMMARY_METRICS,
    Metrics,
    compute_metrics,
    iae,
    ise,
    itae,
    metric_notes,
    metric_text,
)
from fuzzycoupling.sim.scenario import (
    COUPLING_TYPES,
    DESIGN_RULES,
    PASSIVITY_WRAPS,
    CouplingSpec,
    Scenario,
    ScenarioError,
    SimSettings,
    coupling_keys,
    designed_gains,
    load_scenario,
    parse_scenario,
    read_scenario_text,
    scenario_names,
    scenario_source,
    shipped_scenario_text,
)
from fuzzycoupling.sim.scenario_writer import dumps_scenario, scenario_table, write_scenario
from fuzzycoupling.sim.simulate import (
    SignalBatch,
    load_simulator,
    simulate,
    simulate_batch,
    simulate_signals,
)
from fuzzycoupling.sim.trace import Trace

__all__ = [
    "COUPLING_TYPES",
    "DESIGN_RULES",
    "METRIC_LABELS",
    "METRIC_UNITS",
    "NOT_SETTLED",
    "PASSIVITY_WRAPS",
    "SUMMARY_METRICS",
    "CouplingSpec",
    "Metrics",
    "Scenario",
    "ScenarioError",
    "SignalBatch",
    "SimSettings",
    "Trace",
    "build_coupling",
    "build_safety",
    "compute_metrics",
    "coupling_keys",
    "designed_gains",
    "dumps_scenario",
    "iae",
    "ise",
    "itae",
    "load_scenario",
    "load_simulator",
    "memory_budget",
    "metric_notes",
    "metric_text",
    "paper_engines",
    "parse_scenario",
    "read_scenario_text",
    "run_bytes",
    "scenario_names",
    "scenario_source",
    "scenario_table",
    "shipped_scenario_text",
    "simulate",
    "simulate_batch",
    "simulate_signals",
    "write_scenario",
]

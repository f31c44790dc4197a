"""The sampled-data simulator of the test bed: scenarios, the one scenario-to-controller
path (``build_coupling``), ``simulate``, traces, metrics; scenario files read
(``load_scenario``) and written (``dumps_scenario``, ``write_scenario``)."""

from fuzzycoupling.sim.budget import memory_budget, run_bytes
from fuzzycoupling.sim.controller import build_coupling, build_safety, paper_engines
from fuzzycoupling.sim.metrics import (
    SUMMARY_METRICS,
    Metrics,
    compute_metrics,
    iae,
    ise,
    itae,
)
from fuzzycoupling.sim.scenario import (
    COUPLING_TYPES,
    DESIGN_RULES,
    PASSIVITY_WRAPS,
    CouplingSpec,
    Scenario,
    ScenarioError,
    ShippedScenario,
    SimSettings,
    coupling_keys,
    designed_gains,
    load_scenario,
    parse_scenario,
    parse_scenario_text,
    read_scenario_text,
    scenario_names,
    scenario_source,
    shipped_scenario_text,
    shipped_scenarios,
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
    "PASSIVITY_WRAPS",
    "SUMMARY_METRICS",
    "CouplingSpec",
    "Metrics",
    "Scenario",
    "ScenarioError",
    "ShippedScenario",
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
    "paper_engines",
    "parse_scenario",
    "parse_scenario_text",
    "read_scenario_text",
    "run_bytes",
    "scenario_names",
    "scenario_source",
    "scenario_table",
    "shipped_scenario_text",
    "shipped_scenarios",
    "simulate",
    "simulate_batch",
    "simulate_signals",
    "write_scenario",
]

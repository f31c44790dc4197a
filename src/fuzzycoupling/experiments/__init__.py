"""The paper's experiments (Section 4.2, Table 2): the calibration protocol and
``reproduce``, which writes Fig. 6, Fig. 7, an experiment-3 figure, Table 2 and a
report."""

from fuzzycoupling.experiments.calibration import (
    FUZZY_BOUNDS,
    FUZZY_SEARCH,
    PLANT_BOUNDS,
    PLANT_GRID,
    calibrate,
    identify_plant,
    tune_fuzzy,
    ziegler_nichols_check,
)
from fuzzycoupling.experiments.protocol import (
    COUPLINGS,
    EXPERIMENTS,
    FIXED,
    PAPER_TABLE2,
    PROTOCOL_VERSION,
    Calibration,
    Experiment,
    FixedParameter,
    build_scenario,
    calibrated_scenario,
    calibrated_scenario_text,
    experiment,
    generated_scenario_text,
    load_calibration,
    scenario_name,
)
from fuzzycoupling.experiments.reproduce import Reproduction, reproduce
from fuzzycoupling.experiments.runs import ExperimentRun, run_experiment

__all__ = [
    "COUPLINGS",
    "EXPERIMENTS",
    "FIXED",
    "FUZZY_BOUNDS",
    "FUZZY_SEARCH",
    "PAPER_TABLE2",
    "PLANT_BOUNDS",
    "PLANT_GRID",
    "PROTOCOL_VERSION",
    "Calibration",
    "Experiment",
    "ExperimentRun",
    "FixedParameter",
    "Reproduction",
    "build_scenario",
    "calibrate",
    "calibrated_scenario",
    "calibrated_scenario_text",
    "experiment",
    "generated_scenario_text",
    "identify_plant",
    "load_calibration",
    "reproduce",
    "run_experiment",
    "scenario_name",
    "tune_fuzzy",
    "ziegler_nichols_check",
]

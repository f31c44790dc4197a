"""Stability analysis and design of virtual couplings: sampled-wall passivity,
Llewellyn's two-port criterion, passivity-observer energy, the simulation stability
criterion, z-width maps, dead-zone design, tuning and resumable sweeps, on every core
(local worker processes) or a Dask cluster."""

from fuzzycoupling.analysis.criterion import (
    STATUSES,
    StabilityCriterion,
    StabilityVerdict,
    assess,
)
from fuzzycoupling.analysis.dead_zone import (
    DeadZoneDesign,
    StabilityMap,
    dead_zone_design,
    stability_map,
)
from fuzzycoupling.analysis.energy import PortEnergy, port_energy
from fuzzycoupling.analysis.parallel import WorkerPool, check_workers, default_workers
from fuzzycoupling.analysis.sweep import (
    MAX_POINTS,
    AnalyticBoundary,
    SweepError,
    SweepResult,
    SweepSpec,
    analytic_boundary,
    load_sweep,
    parse_sweep,
    read_results,
    run_sweep,
)
from fuzzycoupling.analysis.tuning import (
    TuningResult,
    UltimateCycle,
    loop_response,
    tune,
    ultimate_cycle,
)
from fuzzycoupling.analysis.twoport import (
    ImmittanceMatrix,
    LlewellynResult,
    adams_hannaford_admittance,
    haptic_two_port,
    llewellyn,
    nyquist_grid,
    plot_llewellyn,
)
from fuzzycoupling.analysis.wall import (
    WallPassivity,
    device_damping_of,
    passivity_boundary_stiffness,
    wall_passivity,
)
from fuzzycoupling.analysis.zwidth import (
    ZWidthMap,
    plot_zwidth,
    zwidth_device,
    zwidth_map,
    zwidth_scenario,
)

__all__ = [
    "MAX_POINTS",
    "STATUSES",
    "AnalyticBoundary",
    "DeadZoneDesign",
    "ImmittanceMatrix",
    "LlewellynResult",
    "PortEnergy",
    "StabilityCriterion",
    "StabilityMap",
    "StabilityVerdict",
    "SweepError",
    "SweepResult",
    "SweepSpec",
    "TuningResult",
    "UltimateCycle",
    "WallPassivity",
    "WorkerPool",
    "ZWidthMap",
    "adams_hannaford_admittance",
    "analytic_boundary",
    "assess",
    "check_workers",
    "dead_zone_design",
    "default_workers",
    "device_damping_of",
    "haptic_two_port",
    "llewellyn",
    "load_sweep",
    "loop_response",
    "nyquist_grid",
    "parse_sweep",
    "passivity_boundary_stiffness",
    "plot_llewellyn",
    "plot_zwidth",
    "port_energy",
    "read_results",
    "run_sweep",
    "stability_map",
    "tune",
    "ultimate_cycle",
    "wall_passivity",
    "zwidth_device",
    "zwidth_map",
    "zwidth_scenario",
]

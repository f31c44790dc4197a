"""How robust is the claim "adaptive beats constant"?  Maps of the IAE ratio
adaptive / constant over the fuzzy scalings (error_scale, rate_scale), within the
calibration's bounds and at the committed weight gain, for experiments 1 and 2, at
the committed plant and at the plant equations' second exact solution.

The grid is log-spaced on both axes (the scalings are scale parameters), ``n × n``
points; each plant's constant runs do not depend on the scalings and are simulated
once.  Every adaptive run of a plant and experiment goes through one
``simulate_signals`` batch recording x_r and x_i only.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.experiments.calibration import FUZZY_BOUNDS
from fuzzycoupling.experiments.figures import save_figure
from fuzzycoupling.experiments.protocol import (
    PAPER_TABLE2,
    Calibration,
    Experiment,
    build_scenario,
    experiment,
)
from fuzzycoupling.sim import simulate_signals

__all__ = ["SECOND_SOLUTION", "RobustnessMap", "claim_robustness", "plant_solutions",
           "plot_robustness"]

#: (actuator_gain, coulomb_friction) of the plant equations' second exact solution,
#: found by the exploratory multi-start the report describes
SECOND_SOLUTION = (0.267, 0.0785)
#: the paper's IAE ratios, adaptive / constant (Table 2)
PAPER_RATIOS = {k: v["adaptive"] / v["constant"] for k, v in PAPER_TABLE2.items()}
_RATIO_TOL = 0.10
_EXPERIMENTS = ("no_delay", "feedback_delay_0.1s")


def plant_solutions(cal: Calibration) -> dict[str, tuple[float, float]]:
    """``{"committed": (g, τ_c), "second": (0.267, 0.0785)}``."""
    return {"committed": (cal.actuator_gain, cal.coulomb_friction),
            "second": SECOND_SOLUTION}


@dataclass(frozen=True, eq=False)
class RobustnessMap:
    """Ratios ``ratio[plant][experiment]`` (n_rate, n_error) over the grid."""

    error_scale: NDArray[np.float64]
    rate_scale: NDArray[np.float64]
    weight_gain: float
    plants: dict[str, tuple[float, float]]
    ratio: dict[str, dict[str, NDArray[np.float64]]]
    constant_iae: dict[str, dict[str, float]]

    def summary(self) -> dict[str, Any]:
        """The ``robustness.json`` document."""
        doc: dict[str, Any] = {
            "grid": {"error_scale_rad": self.error_scale.tolist(),
                     "rate_scale_rad_per_s": self.rate_scale.tolist(),
                     "spacing": "log", "shape": "ratio[rate_scale index][error_scale index]"},
            "weight_gain": self.weight_gain, "paper_ratios": PAPER_RATIOS,
            "fraction_adaptive_better": {}, "both_ratios_within_0.1": {}, "plants": {}}
        for p, (g, tc) in self.plants.items():
            r = self.ratio[p]
            doc["fraction_adaptive_better"][p] = {
                e: float(np.mean(r[e] < 1.0)) for e in _EXPERIMENTS}
            both = np.ones_like(r[_EXPERIMENTS[0]], dtype=bool)
            for e in _EXPERIMENTS:
                both &= np.abs(r[e] - PAPER_RATIOS[e]) <= _RATIO_TOL
            doc["both_ratios_within_0.1"][p] = int(both.sum())
            doc["plants"][p] = {
                "actuator_gain": g, "coulomb_friction": tc,
                "constant_iae": self.constant_iae[p],
                "ratio": {e: r[e].tolist() for e in _EXPERIMENTS},
                "ratio_range": {e: [float(r[e].min()), float(r[e].max())]
                                for e in _EXPERIMENTS}}
        return doc


def claim_robustness(cal: Calibration, *, n: int = 25, duration: float | None = None
                     ) -> RobustnessMap:
    """The maps on an ``n × n`` grid (see the module docstring)."""
    lo_e, hi_e = FUZZY_BOUNDS["error_scale"]
    lo_r, hi_r = FUZZY_BOUNDS["rate_scale"]
    es = np.geomspace(lo_e, hi_e, n)
    rs = np.geomspace(lo_r, hi_r, n)
    plants = plant_solutions(cal)
    ratio: dict[str, dict[str, NDArray[np.float64]]] = {}
    const: dict[str, dict[str, float]] = {}
    for p, (g, tc) in plants.items():
        ratio[p], const[p] = {}, {}
        for key in _EXPERIMENTS:
            exp = experiment(key)
            ratio[p][key], const[p][key] = _ratio_map(exp, g, tc, cal, es, rs, duration)
    return RobustnessMap(es, rs, cal.weight_gain, plants, ratio, const)


def _ratio_map(exp: Experiment, g: float, tc: float, cal: Calibration,
               es: NDArray[np.float64], rs: NDArray[np.float64], duration: float | None
               ) -> tuple[NDArray[np.float64], float]:
    common = {"actuator_gain": g, "coulomb_friction": tc, "Ki": cal.Ki, "duration": duration}
    scen = [build_scenario(exp, "constant", **common)]  # type: ignore[arg-type]
    scen += [build_scenario(exp, "adaptive", error_scale=float(e), rate_scale=float(r),
                            weight_gain=cal.weight_gain, **common)  # type: ignore[arg-type]
             for r in rs for e in es]
    batch = simulate_signals(scen, ("x_r", "x_i"))
    T = scen[0].sim.period
    # the IAE of compute_metrics: ∫|x_r − x_i| dt over [0, duration), left sums
    iae = np.sum(np.abs(batch["x_r"] - batch["x_i"])[:, :-1], axis=1) * T
    return (iae[1:] / iae[0]).reshape(rs.size, es.size), float(iae[0])


def plot_robustness(m: RobustnessMap, cal: Calibration, stem: Path) -> list[Path]:
    """``fig_robustness`` (.png, .svg): log₂ ratio maps, rows plants, columns
    experiments; the contour where both couplings tie, and the calibrated point."""
    import matplotlib as mpl
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 9}):
        fig = Figure(figsize=(9.5, 7.8), layout="constrained")
        axes = fig.subplots(len(m.plants), len(_EXPERIMENTS), sharex=True, sharey=True,
                            squeeze=False)
        im = None
        for i, (p, (g, tc)) in enumerate(m.plants.items()):
            for j, e in enumerate(_EXPERIMENTS):
                ax = axes[i, j]
                z = np.log2(m.ratio[p][e])
                im = ax.pcolormesh(m.error_scale, m.rate_scale, z, cmap="RdBu_r",
                                   vmin=-2.0, vmax=2.0, shading="nearest")
                if z.min() < 0.0 < z.max():
                    ax.contour(m.error_scale, m.rate_scale, z, levels=[0.0], colors="k",
                               linewidths=1.0)
                ax.plot(cal.error_scale, cal.rate_scale, "k*", ms=9, label="calibrated")
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.xaxis.set_minor_formatter(NullFormatter())
                better = float(np.mean(m.ratio[p][e] < 1.0))
                ax.set_title(f"{e}; plant {p} (g = {g:.3g}, τc = {tc:.3g} N·m)\n"
                             f"adaptive better at {better:.0%} of the grid", fontsize=9)
                if i == len(m.plants) - 1:
                    ax.set_xlabel("error_scale (rad)")
                if j == 0:
                    ax.set_ylabel("rate_scale (rad/s)")
        axes[0, 0].legend(loc="lower left", fontsize=8)
        label = "log₂(IAE adaptive / IAE constant); blue: adaptive better"
        fig.colorbar(im, ax=axes, label=label)  # type: ignore[arg-type]
        return save_figure(fig, stem, dpi=110)

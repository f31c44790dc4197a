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

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.experiments.calibration import FUZZY_BOUNDS
from fuzzycoupling.experiments.figures import plain_log_axes, save_figure
from fuzzycoupling.experiments.names import PLANT_NAMES, experiment_label
from fuzzycoupling.experiments.protocol import (
    PAPER_TABLE2,
    Calibration,
    Experiment,
    build_scenario,
    experiment,
)
from fuzzycoupling.sim import simulate_signals

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["RATIO_CMAP", "SECOND_SOLUTION", "RobustnessMap", "claim_robustness",
           "plant_solutions", "plot_robustness", "robustness_figure"]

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
    build = functools.partial(build_scenario, exp, actuator_gain=g, coulomb_friction=tc,
                              Ki=cal.Ki, duration=duration)
    scen = [build("constant")]
    scen += [build("adaptive", error_scale=float(e), rate_scale=float(r),
                   weight_gain=cal.weight_gain) for r in rs for e in es]
    batch = simulate_signals(scen, ("x_r", "x_i"))
    T = scen[0].sim.period
    # the IAE of compute_metrics: ∫|x_r − x_i| dt over [0, duration), left sums
    iae = np.sum(np.abs(batch["x_r"] - batch["x_i"])[:, :-1], axis=1) * T
    return (iae[1:] / iae[0]).reshape(rs.size, es.size), float(iae[0])


#: the maps' colours: blue where the adaptive coupling wins, red where it loses
#: (ColorBrewer's RdBu, a diverging map safe for the common colour-vision deficiencies)
RATIO_CMAP = "RdBu_r"


def _ratio_panel(ax: Any, m: RobustnessMap, plant: str, key: str, cal: Calibration) -> Any:
    """One map: log₂ ratio, the tie contour, the calibrated point; returns the mesh."""
    z = np.log2(m.ratio[plant][key])
    im = ax.pcolormesh(m.error_scale, m.rate_scale, z, cmap=RATIO_CMAP, vmin=-2.0,
                       vmax=2.0, shading="nearest")
    if z.min() < 0.0 < z.max():
        ax.contour(m.error_scale, m.rate_scale, z, levels=[0.0], colors="k",
                   linewidths=1.2)
    ax.plot(cal.error_scale, cal.rate_scale, "k*", ms=11, mec="w", mew=0.8)
    plain_log_axes(ax)
    better = float(np.mean(m.ratio[plant][key] < 1.0))
    ax.set_title(f"{experiment_label(experiment(key))}\n"
                 f"adaptive better on {better:.0%} of the grid", fontsize=9)
    return im


def robustness_figure(m: RobustnessMap, cal: Calibration) -> Figure:
    """``fig_robustness``: ratio maps on a log₂ colour scale, rows plants, columns
    experiments; the contour where both couplings tie and the calibrated point, both
    in the legend."""
    import matplotlib as mpl
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FuncFormatter

    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 9}):
        fig = Figure(figsize=(10.0, 8.4), layout="constrained")
        axes = fig.subplots(len(m.plants), len(_EXPERIMENTS), sharex=True, sharey=True,
                            squeeze=False)
        panels = []
        for i, (p, (g, tc)) in enumerate(m.plants.items()):
            for j, e in enumerate(_EXPERIMENTS):
                panels.append(_ratio_panel(axes[i, j], m, p, e, cal))
            axes[i, 0].set_ylabel(f"{PLANT_NAMES[p]}\ng = {g:.3g} N·m/unit, "
                                  f"τc = {tc:.3g} N·m\nrate scale (rad/s)")
        for ax in axes[-1]:
            ax.set_xlabel("error scale (rad)")
        fig.suptitle("IAE of the adaptive coupling over the constant one, across the "
                     f"fuzzy scalings (weight gain {m.weight_gain:.3g})", fontsize=10)
        fig.legend(handles=[
            Line2D([], [], color="k", lw=1.2,
                   label="ratio = 1: both couplings have the same IAE"),
            Line2D([], [], color="k", marker="*", ms=11, ls="none",
                   label=f"calibrated scalings ({cal.error_scale:.3g} rad, "
                         f"{cal.rate_scale:.3g} rad/s)")],
            loc="outside lower center", ncol=2, frameon=False)
        cb = fig.colorbar(panels[-1], ax=list(axes.flat), ticks=[-2.0, -1.0, 0.0, 1.0, 2.0],
                          format=FuncFormatter(lambda v, _: f"{2.0 ** v:g}"))
        cb.set_label("IAE adaptive / IAE constant (log scale)\n"
                     "blue: adaptive better · red: constant better")
    return fig


def plot_robustness(m: RobustnessMap, cal: Calibration, stem: Path) -> list[Path]:
    """Write :func:`robustness_figure` as ``stem.png`` and ``stem.svg``."""
    import matplotlib as mpl

    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 9}):
        return save_figure(robustness_figure(m, cal), stem, dpi=110)

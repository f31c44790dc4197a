"""Dead-zone design (Fig. 4): which fuzzy dead-zone widths d (and set-point weight
gains) keep the loop stable for a given feedback delay and VE bound, and a stability
map over (K, d, delay).  Every point is a run on the batch simulator judged by the
simulation stability criterion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.analysis._evaluate import apply_values, evaluate_points
from fuzzycoupling.analysis._execute import Scheduler, execute
from fuzzycoupling.analysis.criterion import StabilityCriterion
from fuzzycoupling.sim import Scenario

__all__ = ["DeadZoneDesign", "StabilityMap", "dead_zone_design", "stability_map"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class DeadZoneDesign:
    """``stable[i, j]`` and ``iae[i, j]`` for ``dead_zone[i]``, ``weight_gain[j]`` at
    ``delay`` (s) and VE bound ``ve_bound`` (rad, the step amplitude)."""

    dead_zone: Array
    weight_gain: Array
    stable: NDArray[np.bool_]
    iae: Array
    delay: float
    ve_bound: float


def _base(scenario: Scenario, delay: float | None, ve_bound: float | None) -> Scenario:
    vals: dict[str, float] = {}
    if delay is not None:
        vals["delay.feedback"] = delay
    if ve_bound is not None:
        vals["environment.amplitude"] = ve_bound
    s = apply_values(scenario, vals) if vals else scenario
    return s.with_values(coupling__type="fuzzy")


def _run(base: Scenario, points: list[dict[str, float]], crit: StabilityCriterion,
         scheduler: Scheduler) -> list[dict[str, object]]:
    rows: list[dict[str, object]] = [{}] * len(points)
    size = 256
    tasks = [(c, (base, points[c:c + size], crit, True, c))
             for c in range(0, len(points), size)]
    for _, chunk in execute(evaluate_points, tasks, scheduler, name="deadzone"):
        for r in chunk:
            rows[int(r["index"])] = r
    return rows


def dead_zone_design(scenario: Scenario, dead_zones: Array,
                     weight_gains: Array | None = None, *, delay: float | None = None,
                     ve_bound: float | None = None,
                     criterion: StabilityCriterion | None = None,
                     scheduler: Scheduler = "sync") -> DeadZoneDesign:
    """Stability and IAE of the fuzzy coupling over d × weight gain (default: the
    scenario's gain), with ``delay`` (s) and ``ve_bound`` (rad) overriding the
    scenario's feedback delay and step amplitude."""
    base = _base(scenario, delay, ve_bound)
    d = np.asarray(dead_zones, dtype=float)
    g = np.asarray([base.coupling.weight_gain] if weight_gains is None else weight_gains,
                   dtype=float)
    pts = [{"coupling.dead_zone": float(a), "coupling.weight_gain": float(b)}
           for a in d for b in g]
    rows = _run(base, pts, criterion or StabilityCriterion(), scheduler)
    stable = np.array([bool(r["stable"]) for r in rows]).reshape(d.size, g.size)
    J = np.array([r["iae"] for r in rows], dtype=float).reshape(d.size, g.size)
    amp = float(getattr(base.environment, "amplitude", np.nan))
    return DeadZoneDesign(dead_zone=d, weight_gain=g, stable=stable, iae=J,
                          delay=base.delay.feedback, ve_bound=amp)


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """``stable[i, j, k]`` for ``K[i]``, ``dead_zone[j]``, ``delay[k]``."""

    K: Array
    dead_zone: Array
    delay: Array
    stable: NDArray[np.bool_]

    def plot(self, path: str | None = None) -> object:
        """One (K, d) panel per delay (Agg); saves a PNG if ``path`` is given."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        n = self.delay.size
        fig, axes = plt.subplots(1, n, figsize=(3.0 * n, 3.0), squeeze=False,
                                 sharey=True)
        for k, ax in enumerate(axes[0]):
            ax.pcolormesh(self.dead_zone, self.K, self.stable[:, :, k].astype(float),
                          shading="nearest", cmap="RdYlGn", vmin=0, vmax=1)
            ax.set_title(f"delay {self.delay[k]:g} s", fontsize=9)
            ax.set_xlabel("dead zone d")
        axes[0][0].set_ylabel("K (N·m/rad)")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=100)
        return fig


def stability_map(scenario: Scenario, K: Array, dead_zones: Array, delays: Array, *,
                  criterion: StabilityCriterion | None = None,
                  scheduler: Scheduler = "sync") -> StabilityMap:
    """Stability of the fuzzy coupling over K × d × feedback delay (s)."""
    base = _base(scenario, None, None)
    Ks = np.asarray(K, dtype=float)
    d = np.asarray(dead_zones, dtype=float)
    dl = np.asarray(delays, dtype=float)
    pts = [{"coupling.K": float(a), "coupling.dead_zone": float(b),
            "delay.feedback": float(c)} for a in Ks for b in d for c in dl]
    rows = _run(base, pts, criterion or StabilityCriterion(), scheduler)
    stable = np.array([bool(r["stable"]) for r in rows]).reshape(Ks.size, d.size, dl.size)
    return StabilityMap(K=Ks, dead_zone=d, delay=dl, stable=stable)

"""Z-width: the region of (wall stiffness, wall damping) a device renders stably.

Definition used here: a point (K, B) is *renderable* iff the simulation stability
criterion (:mod:`fuzzycoupling.analysis.criterion`) judges the run of the base
scenario with those two values stable.  By default the wall is rendered directly by
the coupling (``coupling.K``, ``coupling.B`` with ``Ki = 0``: Colgate & Schenkel's
sampled spring-damper on the sampled angle), and the run starts with the device
``amplitude`` rad inside it (a ``Step`` environment), the energy the wall must
dissipate or amplify.  Any other pair of scenario keys can be mapped instead, e.g.
``environment.stiffness`` / ``environment.damping`` of a ``Wall`` VE behind a virtual
coupling, and delays, operators and couplings come from the base scenario.

The analytic overlay is Colgate & Schenkel's passivity boundary ``K = 2(b − |B|)/T``
with b the device's viscous damping plus the operator's, exact for the direct wall
without delay and a reference otherwise.  Passivity guarantees stability against any
passive operator; the device alone is stable further out, up to about
``K = 2(b + B)/T`` (the small-T limit of Gillespie & Cutkosky, 1996), drawn dashed.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.analysis._evaluate import evaluate_points
from fuzzycoupling.analysis._execute import Scheduler, check_scheduler, execute
from fuzzycoupling.analysis.criterion import STATUSES, StabilityCriterion
from fuzzycoupling.analysis.sweep import MAX_POINTS, STABILITY_COLORS
from fuzzycoupling.analysis.wall import device_damping_of, passivity_boundary_stiffness
from fuzzycoupling.files import atomic_write
from fuzzycoupling.models import Delays, Device, NoOperator, Sensors, Step
from fuzzycoupling.sim import CouplingSpec, Scenario, SimSettings
from fuzzycoupling.validate import invalid

__all__ = ["ZWidthMap", "plot_zwidth", "zwidth_device", "zwidth_map", "zwidth_scenario"]

Array = NDArray[np.float64]


def zwidth_scenario(*, period: float = 1e-3, duration: float = 2.0,
                    device_damping: float = 0.05, device: Device | None = None,
                    amplitude: float = 0.1, feedback_delay: float = 0.0,
                    computation_delay: float = 0.0) -> Scenario:
    """The base scenario of a direct-wall z-width map: an ideal linear device (no
    Coulomb friction, no torque limit, ideal sensors, no operator) of viscous damping
    ``device_damping`` (N·m·s/rad) starting ``amplitude`` rad inside the wall."""
    dev = device or Device(viscous_friction=device_damping, coulomb_friction=0.0,
                           torque_limit=float("inf"))
    return Scenario(name="zwidth", description="direct sampled wall, z-width map",
                    sim=SimSettings(period=period, duration=duration), device=dev,
                    sensors=Sensors(encoder_ppr=0, force_resolution=0.0),
                    operator=NoOperator(), environment=Step(amplitude=amplitude),
                    coupling=CouplingSpec(type="pid", K=0.0, B=0.0, Ki=0.0),
                    delay=Delays(feedback=feedback_delay, computation=computation_delay))


def zwidth_device(scenario: Scenario, device_damping: float | None = None) -> Device:
    """``scenario``'s device as a z-width map renders it (:func:`zwidth_scenario`
    has no operator): linear (no Coulomb friction, no torque limit), with the
    operator's mass and damping at the handle radius folded into its inertia and
    viscous friction (b as :func:`~fuzzycoupling.analysis.wall.device_damping_of`
    reads it), or with viscous friction ``device_damping`` (N·m·s/rad) when given;
    its actuator gain kept."""
    op = scenario.operator
    r2 = op.radius**2
    b = device_damping_of(scenario) if device_damping is None else device_damping
    dev = scenario.device
    return dataclasses.replace(dev, inertia=dev.inertia + getattr(op, "mass", 0.0) * r2,
                               viscous_friction=b, coulomb_friction=0.0,
                               torque_limit=math.inf)


@dataclass(frozen=True, eq=False)
class ZWidthMap:
    """Renderability over a grid: ``status[i, j]`` (index into :data:`STATUSES`) for
    ``stiffness[i]``, ``damping[j]``; ``boundary[j]`` the analytic largest passive
    stiffness at ``damping[j]`` (N·m/rad), ``isolated_boundary[j] = 2(b + B)/T``."""

    stiffness: Array
    damping: Array
    status: NDArray[np.int64]
    growth: Array
    boundary: Array
    isolated_boundary: Array
    stiffness_key: str
    damping_key: str
    scenario: Scenario

    @property
    def stable(self) -> NDArray[np.bool_]:
        """Renderable points."""
        out: NDArray[np.bool_] = self.status == 0
        return out

    def max_stiffness(self) -> Array:
        """Per damping value, the largest renderable stiffness on the grid (nan if
        none): the simulated counterpart of ``boundary``."""
        out = np.full(self.damping.size, np.nan)
        for j in range(self.damping.size):
            ok = np.flatnonzero(self.stable[:, j])
            if ok.size:
                out[j] = self.stiffness[ok[-1]]
        return out

    def to_csv(self, path: str | Path) -> None:
        """One row per grid point: stiffness, damping, status, stable, growth,
        analytic passive (K below the boundary)."""
        with atomic_write(path) as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow([self.stiffness_key, self.damping_key, "status", "stable", "growth",
                        "analytic_passive"])
            for i, K in enumerate(self.stiffness):
                for j, B in enumerate(self.damping):
                    w.writerow([repr(float(K)), repr(float(B)), STATUSES[self.status[i, j]],
                                bool(self.status[i, j] == 0), repr(float(self.growth[i, j])),
                                bool(K < self.boundary[j])])


def zwidth_map(base: Scenario, stiffness: Array, damping: Array, *,
               stiffness_key: str = "coupling.K", damping_key: str = "coupling.B",
               criterion: StabilityCriterion | None = None, scheduler: Scheduler = None,
               workers: int | None = None, chunk_size: int = 50) -> ZWidthMap:
    """Simulate every (stiffness, damping) of the grid on the batch simulator, in
    chunks of ``chunk_size`` points.

    The chunks are shared among ``workers`` local processes (default every core;
    ``1`` runs in this process); the map is the same whatever ``workers`` is.
    ``scheduler`` as in :func:`fuzzycoupling.analysis.sweep.run_sweep` (``"sync"``:
    this thread; a Dask address or client: that cluster, with ``workers`` None).  At
    most :data:`~fuzzycoupling.analysis.sweep.MAX_POINTS` grid points (``ValueError``).
    """
    check_scheduler(scheduler, workers)
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise invalid("zwidth_map chunk_size", chunk_size, "an integer >= 1")
    crit = criterion or StabilityCriterion()
    Ks = np.asarray(stiffness, dtype=float)
    Bs = np.asarray(damping, dtype=float)
    if Ks.size * Bs.size > MAX_POINTS:
        raise invalid("zwidth_map grid points", f"{Ks.size} × {Bs.size} = "
                      f"{Ks.size * Bs.size}", f"at most {MAX_POINTS}, what a map may have")
    points = [{stiffness_key: float(K), damping_key: float(B)} for K in Ks for B in Bs]
    chunks = [points[i:i + chunk_size] for i in range(0, len(points), chunk_size)]
    tasks = [(c, (base, chunk, crit, False, c * chunk_size))
             for c, chunk in enumerate(chunks)]
    status = np.empty(len(points), dtype=np.int64)
    growth = np.empty(len(points))
    if scheduler is None and len(tasks) <= 1:
        workers = 1  # one chunk: no pool to start
    for _, rows in execute(evaluate_points, tasks, scheduler, name="zwidth",
                           workers=workers):
        for r in rows:
            status[r["index"]] = STATUSES.index(r["status"])
            growth[r["index"]] = r["growth"]
    b, g, T = device_damping_of(base), base.device.actuator_gain, base.sim.period
    boundary = np.array([passivity_boundary_stiffness(B, T, b, g) for B in Bs])
    isolated = 2.0 * (b + g * np.abs(Bs)) / (g * T)
    shape = (Ks.size, Bs.size)
    return ZWidthMap(stiffness=Ks, damping=Bs, status=status.reshape(shape),
                     growth=growth.reshape(shape), boundary=boundary,
                     isolated_boundary=isolated, stiffness_key=stiffness_key,
                     damping_key=damping_key, scenario=base)


def plot_zwidth(zmap: ZWidthMap, path: str | Path | None = None) -> object:
    """The renderable region with the analytic boundaries (lines), in Okabe & Ito's
    colour-blind-safe sky blue (renderable) and orange (unstable), the legend below
    the map; saves a PNG if ``path`` is given; returns the figure (Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    unstable, renderable = STABILITY_COLORS
    fig, ax = plt.subplots(figsize=(8.0, 6.5), layout="constrained")
    ax.pcolormesh(zmap.damping, zmap.stiffness, zmap.stable.astype(float),
                  shading="nearest", cmap=ListedColormap(STABILITY_COLORS), vmin=0, vmax=1)
    (edge,) = ax.plot(zmap.damping, zmap.boundary, "k-", lw=1.8,
                      label="passivity boundary (Colgate–Schenkel): b = gKT/2 + g|B|")
    (alone,) = ax.plot(zmap.damping, zmap.isolated_boundary, "k--", lw=1.2,
                       label="device alone stable up to K = 2(b + gB)/(gT)")
    ax.set_ylim(zmap.stiffness[0], zmap.stiffness[-1])
    ax.set_xlabel(f"{zmap.damping_key} (N·m·s/rad)")
    ax.set_ylabel(f"{zmap.stiffness_key} (N·m/rad)")
    ax.set_title(f"Z-width of a sampled wall, T = {zmap.scenario.sim.period:g} s")
    fig.legend(handles=[Patch(color=renderable, label="renderable (simulated stable)"),
                        Patch(color=unstable, label="unstable"), edge, alone],
               loc="outside lower center", ncol=2, frameon=False)
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig

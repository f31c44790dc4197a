"""Figures 6 and 7 (and experiment 3's): displacement against time for both couplings,
adaptive dashed and constant dash-dotted as in the paper; and the baselines' figure."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzycoupling.files import write_text

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from fuzzycoupling.experiments.baselines import BaselineRun
    from fuzzycoupling.experiments.runs import ExperimentRun

__all__ = ["plot_baselines", "plot_experiment", "save_figure"]


def save_figure(fig: Figure, stem: Path, *, dpi: float) -> list[Path]:
    """Write ``fig`` as ``stem.png`` (``dpi`` dots per inch) and ``stem.svg`` (no
    date: the same figure gives the same bytes); returns the two paths.  Called inside
    the figure's ``rc_context`` (its ``svg.hashsalt``).  The SVG is written atomically
    (:func:`fuzzycoupling.files.write_text`); the PNG by matplotlib itself, as the
    atomic writer takes text only."""
    png, svg = stem.with_suffix(".png"), stem.with_suffix(".svg")
    fig.savefig(png, dpi=dpi)
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    write_text(svg, buf.getvalue())
    return [png, svg]


def plot_experiment(run: ExperimentRun, stem: Path) -> list[Path]:
    """Write ``stem.png`` and ``stem.svg``; returns the two paths."""
    import matplotlib as mpl
    from matplotlib.figure import Figure

    e = run.experiment
    ta, tc = run.traces["adaptive"], run.traces["constant"]
    ma, mc = run.metrics["adaptive"], run.metrics["constant"]
    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 11}):
        fig = Figure(figsize=(7.5, 4.3), layout="constrained")
        ax = fig.add_subplot()
        ax.plot(ta.t, ta.x_r, color="0.35", lw=1.2, ls="-",
                label="reference $x_r$ (virtual wall step)")
        ax.plot(ta.t, ta.x_i, color="tab:blue", lw=2.0, ls="--",
                label=f"adaptive virtual coupling (IAE {ma.iae:.3f} rad·s)")
        ax.plot(tc.t, tc.x_i, color="tab:red", lw=1.6, ls="-.",
                label=f"constant virtual coupling (IAE {mc.iae:.3f} rad·s)")
        ax.set_xlabel("time $t$ (s)")
        ax.set_ylabel("displacement $x_i$ (rad)")
        label = {"fig6": "Fig. 6", "fig7": "Fig. 7"}.get(e.figure, f"Experiment {e.number}")
        ax.set_title(f"{label}: {e.title.lower()} (K = {e.K:g}, B = {e.B:g}; simulated)",
                     fontsize=11)
        ax.set_xlim(float(ta.t[0]), float(ta.t[-1]))
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower right", fontsize=9, framealpha=0.9)
        return save_figure(fig, stem, dpi=150)


def plot_baselines(runs: tuple[BaselineRun, ...], stem: Path) -> list[Path]:
    """``fig_baselines``: x_i of every baseline on each experiment (the y axis is cut
    at twice the step; a baseline that leaves it is marked unstable in its label)."""
    import matplotlib as mpl
    from matplotlib.figure import Figure

    styles = {"constant": ("tab:red", "-."), "adaptive": ("tab:blue", "--"),
              "spring_damper": ("tab:green", "-"), "adams_hannaford": ("tab:olive", "-"),
              "passivity": ("tab:purple", ":"), "tuned": ("tab:orange", "-")}
    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 10}):
        fig = Figure(figsize=(7.5, 2.9 * len(runs)), layout="constrained")
        axes = fig.subplots(len(runs), 1, sharex=True, squeeze=False)[:, 0]
        for ax, run in zip(axes, runs, strict=True):
            ref = run.traces["constant"]
            ax.plot(ref.t, ref.x_r, color="0.35", lw=1.0, label="reference $x_r$")
            top = 2.0 * float(ref.x_r.max())
            for k, tr in run.traces.items():
                color, ls = styles[k]
                m = run.metrics[k]
                off = float(abs(tr.x_i).max()) > top
                ax.plot(tr.t, tr.x_i, color=color, ls=ls, lw=1.4,
                        label=f"{k}: IAE {m.iae:.3g}" + (" (leaves the axis)" if off else ""))
            ax.set_ylim(-0.2 * top / 2, top)
            ax.set_xlim(float(ref.t[0]), float(ref.t[-1]))
            ax.set_ylabel("$x_i$ (rad)")
            e = run.experiment
            ax.set_title(f"Experiment {e.number}: {e.title.lower()} (simulated)", fontsize=10)
            ax.grid(True, alpha=0.3)
            ax.legend(loc="lower right", fontsize=7, ncol=2, framealpha=0.9)
        axes[-1].set_xlabel("time $t$ (s)")
        return save_figure(fig, stem, dpi=130)

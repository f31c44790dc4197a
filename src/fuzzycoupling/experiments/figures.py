"""Figures 6 and 7 (and experiment 3's): displacement against time for both couplings,
adaptive dashed and constant dash-dotted as in the paper; the baselines' figure; and
what every figure of the reproduction shares (the coupling styles, the log-axis ticks,
the writer)."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fuzzycoupling.experiments.names import COUPLING_NAMES, experiment_label
from fuzzycoupling.files import write_text

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from fuzzycoupling.experiments.baselines import BaselineRun
    from fuzzycoupling.experiments.runs import ExperimentRun
    from fuzzycoupling.sim import Trace

__all__ = ["COUPLING_STYLES", "OKABE_ITO", "baseline_labels", "baselines_figure",
           "log_tick_label", "plain_log_axes", "plot_baselines", "plot_experiment",
           "same_curve", "save_figure"]

#: Okabe & Ito's colour-blind-safe palette for categories (Color Universal Design)
OKABE_ITO = {"orange": "#E69F00", "sky blue": "#56B4E9", "bluish green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00",
             "reddish purple": "#CC79A7", "black": "#000000"}
#: (colour, line style) of each coupling: no two share either, so a curve stays
#: tellable in grey print and for a colour-blind reader
COUPLING_STYLES: dict[str, tuple[str, object]] = {
    "adaptive": (OKABE_ITO["blue"], "--"),
    "constant": (OKABE_ITO["vermillion"], "-."),
    "spring_damper": (OKABE_ITO["bluish green"], "-"),
    "adams_hannaford": (OKABE_ITO["reddish purple"], ":"),
    "passivity": (OKABE_ITO["black"], (0, (1, 3))),
    "tuned": (OKABE_ITO["orange"], (0, (6, 2, 1, 2, 1, 2))),
}
#: two curves closer than this fraction of the step everywhere look like one
_SAME = 5e-3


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


def log_tick_label(value: float, _pos: object = None) -> str:
    """A log axis's tick as a plain number: ``0.05``, ``0.2``, ``1``, ``20``."""
    return f"{value:g}"


def plain_log_axes(ax: Axes) -> None:
    """Log-scale both axes of ``ax`` with ticks at 1, 2 and 5 of every decade, labelled
    as plain numbers (:func:`log_tick_label`), not only at the powers of ten."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for axis, scale in ((ax.xaxis, ax.set_xscale), (ax.yaxis, ax.set_yscale)):
        scale("log")
        axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(log_tick_label))
        axis.set_minor_formatter(NullFormatter())


def same_curve(a: Trace, b: Trace) -> bool:
    """Whether ``b``'s x_i lies on ``a``'s at every sample (within 0.5 % of the step):
    drawn over it, one would hide the other."""
    scale = float(np.max(np.abs(a.x_r))) or 1.0
    return a.t.shape == b.t.shape and bool(np.max(np.abs(a.x_i - b.x_i)) <= _SAME * scale)


def plot_experiment(run: ExperimentRun, stem: Path) -> list[Path]:
    """Write ``stem.png`` and ``stem.svg``; returns the two paths."""
    import matplotlib as mpl
    from matplotlib.figure import Figure

    e = run.experiment
    ta, tc = run.traces["adaptive"], run.traces["constant"]
    ma, mc = run.metrics["adaptive"], run.metrics["constant"]
    (ca, la), (cc, lc) = COUPLING_STYLES["adaptive"], COUPLING_STYLES["constant"]
    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 11}):
        fig = Figure(figsize=(7.5, 4.3), layout="constrained")
        ax = fig.add_subplot()
        ax.plot(ta.t, ta.x_r, color="0.35", lw=1.2, ls="-",
                label="reference $x_r$ (virtual wall step)")
        ax.plot(ta.t, ta.x_i, color=ca, lw=2.0, ls=la,
                label=f"adaptive virtual coupling (IAE {ma.iae:.3f} rad·s)")
        ax.plot(tc.t, tc.x_i, color=cc, lw=1.6, ls=lc,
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


def baseline_labels(run: BaselineRun) -> dict[str, str]:
    """The legend entry of each coupling of ``run``: its name, its IAE, whether it
    leaves the axis (cut at twice the step), and which earlier curve it lies on."""
    top = 2.0 * float(run.traces["constant"].x_r.max())
    out: dict[str, str] = {}
    for k, tr in run.traces.items():
        text = f"{COUPLING_NAMES[k]}: IAE {run.metrics[k].iae:.3g} rad·s"
        if float(np.max(np.abs(tr.x_i))) > top:
            text += " (leaves the axis)"
        under = [j for j in out if same_curve(run.traces[j], tr)]
        if under:
            text += f"\n  (drawn over {', '.join(COUPLING_NAMES[j] for j in under)}: " \
                    "the same curve)"
        out[k] = text
    return out


def baselines_figure(runs: tuple[BaselineRun, ...]) -> Figure:
    """``fig_baselines``: x_i of every baseline on each experiment (the y axis is cut
    at twice the step; a baseline that leaves it is marked so in its label), one
    colour and line style per coupling, the legends beside the axes."""
    import matplotlib as mpl
    from matplotlib.figure import Figure

    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 10}):
        fig = Figure(figsize=(10.5, 3.0 * len(runs)), layout="constrained")
        axes = fig.subplots(len(runs), 1, sharex=True, squeeze=False)[:, 0]
        for ax, run in zip(axes, runs, strict=True):
            ref = run.traces["constant"]
            ax.plot(ref.t, ref.x_r, color="0.55", lw=1.0, label="reference $x_r$")
            top = 2.0 * float(ref.x_r.max())
            labels = baseline_labels(run)
            for k, tr in run.traces.items():
                color, ls = COUPLING_STYLES[k]
                over = "drawn over" in labels[k]
                ax.plot(tr.t, tr.x_i, color=color, ls=ls, lw=2.2 if over else 1.5,
                        label=labels[k], marker="o" if over else None,
                        markevery=max(1, tr.t.size // 25), ms=4, mfc="white")
            ax.set_ylim(-0.1 * top, top)
            ax.set_xlim(float(ref.t[0]), float(ref.t[-1]))
            ax.set_ylabel("displacement $x_i$ (rad)")
            ax.set_title(f"{experiment_label(run.experiment)} (simulated)", fontsize=10)
            ax.grid(True, alpha=0.3)
            ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8,
                      frameon=False)
        axes[-1].set_xlabel("time $t$ (s)")
    return fig


def plot_baselines(runs: tuple[BaselineRun, ...], stem: Path) -> list[Path]:
    """Write :func:`baselines_figure` as ``stem.png`` and ``stem.svg``."""
    import matplotlib as mpl

    with mpl.rc_context({"svg.hashsalt": "fuzzycoupling", "font.size": 10}):
        return save_figure(baselines_figure(runs), stem, dpi=130)

"""``reproduce``: run the three experiments with the committed calibration and write
the figures, Table 2 (JSON and Markdown) and the report."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fuzzycoupling.experiments.baselines import BaselineRun, run_baselines
from fuzzycoupling.experiments.figures import plot_baselines, plot_experiment
from fuzzycoupling.experiments.protocol import (
    EXPERIMENTS,
    FIXED,
    PAPER_TABLE2,
    Calibration,
    load_calibration,
)
from fuzzycoupling.experiments.report import report_markdown, table2_markdown
from fuzzycoupling.experiments.robustness import claim_robustness, plot_robustness
from fuzzycoupling.experiments.runs import ExperimentRun, run_experiment
from fuzzycoupling.files import write_json, write_text
from fuzzycoupling.sim import Metrics, metric_notes

__all__ = ["Reproduction", "reproduce", "targets"]

#: name -> (what is compared, threshold)
_RATIO_TOL = 0.10
_CONSTANT_TOL = 0.25
#: "clearly below": the adaptive overshoot at most half the constant one
_OVERSHOOT_FACTOR = 0.5


@dataclass(frozen=True)
class Reproduction:
    """What :func:`reproduce` computed and wrote."""

    runs: tuple[ExperimentRun, ...]
    calibration: Calibration
    table2: dict[str, Any]
    files: tuple[Path, ...]
    baselines: tuple[BaselineRun, ...] = ()
    robustness: dict[str, Any] | None = None


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def _metrics_entry(m: Metrics) -> dict[str, float | str | None]:
    d: dict[str, float | str | None] = {
        "iae": _num(m.iae), "overshoot": _num(m.overshoot),
        "settling_time": _num(m.settling_time), "rise_time": _num(m.rise_time),
        "steady_state_error": _num(m.steady_state_error),
        "peak_force": _num(m.peak_force), "ise": _num(m.ise), "itae": _num(m.itae)}
    d.update(metric_notes(m.as_dict()))
    return d


def targets(runs: tuple[ExperimentRun, ...]) -> dict[str, dict[str, Any]]:
    """The issue's targets, each with the numbers it was judged on and ``met``."""
    by = {r.experiment.key: r for r in runs}
    out: dict[str, dict[str, Any]] = {}
    out["adaptive_below_constant_all"] = {
        "ratios": {k: r.ratio for k, r in by.items()},
        "met": all(r.ratio < 1.0 for r in runs)}
    for key, paper in PAPER_TABLE2.items():
        if key not in by:
            continue
        pr = paper["adaptive"] / paper["constant"]
        ours = by[key].ratio
        out[f"ratio_within_{_RATIO_TOL:g}_{key}"] = {
            "paper": pr, "ours": ours, "difference": ours - pr,
            "met": abs(ours - pr) <= _RATIO_TOL}
        c = by[key].metrics["constant"].iae
        out[f"constant_iae_within_{_CONSTANT_TOL:.0%}_{key}"] = {
            "paper": paper["constant"], "ours": c,
            "relative_difference": c / paper["constant"] - 1.0,
            "met": abs(c / paper["constant"] - 1.0) <= _CONSTANT_TOL,
            "note": "identification targets: met by construction of the protocol"}
    if "no_delay" in by:
        m = by["no_delay"].metrics
        out["exp1_overshoot_clearly_below"] = {
            "adaptive": m["adaptive"].overshoot, "constant": m["constant"].overshoot,
            "rule": f"adaptive <= {_OVERSHOOT_FACTOR:g} x constant",
            "met": m["adaptive"].overshoot <= _OVERSHOOT_FACTOR * m["constant"].overshoot}
    return out


def table2(runs: tuple[ExperimentRun, ...], cal: Calibration) -> dict[str, Any]:
    """The ``table2.json`` document."""
    doc: dict[str, Any] = {}
    for r in runs:
        e = r.experiment
        doc[e.key] = {
            "adaptive": _metrics_entry(r.metrics["adaptive"]),
            "constant": _metrics_entry(r.metrics["constant"]),
            "ratio_adaptive_over_constant": r.ratio,
            "K": e.K, "B": e.B, "feedback_delay_s": e.feedback_delay,
            "computation_delay_s": e.computation_delay,
            "status": ("calibration (fuzzy scalings tuned on this adaptive run)"
                       if e.key == "no_delay" else "prediction"),
        }
    doc["paper"] = {k: dict(v) for k, v in PAPER_TABLE2.items()}
    t = runs[0].traces["adaptive"]
    doc["iae_window_s"] = [0.0, float(t.t[-1])]
    doc["units"] = {"iae": "rad·s", "overshoot": "fraction of the "
                    f"{FIXED['environment.amplitude'].value} rad step",
                    "settling_time": "s, last entry into the ±2 % band (null: never, "
                                     "with settling_time_note)",
                    "rise_time": "s, 10-90 %", "peak_force": "N·m"}
    doc["targets"] = targets(runs)
    doc["calibration"] = {"protocol_version": cal.record.get("protocol_version"),
                          "date": cal.record.get("date")}
    return doc


#: the robustness grid is ROBUSTNESS_GRID × ROBUSTNESS_GRID points
ROBUSTNESS_GRID = 25


def reproduce(out: str | Path, *, duration: float | None = None,
              calibration: Calibration | None = None,
              progress: Callable[[str, float], None] | None = None,
              robustness_grid: int = ROBUSTNESS_GRID) -> Reproduction:
    """Run experiments 1-3 and write ``fig6``, ``fig7``, ``fig_exp3``,
    ``fig_baselines``, ``fig_robustness`` (.png, .svg), ``table2.json``, ``table2.md``,
    ``robustness.json`` and ``report.md`` into ``out``.

    ``duration`` (s) shortens the runs (and the IAE window) for quick checks;
    ``progress(message, fraction_done)`` is called as the work advances;
    ``robustness_grid`` is the side of the robustness maps' grid.
    """
    def say(msg: str, frac: float) -> None:
        if progress:
            progress(msg, frac)

    cal = load_calibration() if calibration is None else calibration
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    runs = []
    n = len(EXPERIMENTS) + 2
    for i, e in enumerate(EXPERIMENTS):
        say(f"simulating experiment {e.number}: {e.title.lower()}"
            + (" (the first run compiles the simulator)" if i == 0 else ""), i / (n + 1))
        runs.append(run_experiment(e, cal, duration=duration))
    say("simulating the baselines on each experiment", (n - 2) / (n + 1))
    base = run_baselines(cal, duration=duration)
    say(f"robustness maps ({robustness_grid}×{robustness_grid} scalings, 2 plants, "
        "2 experiments)", (n - 1) / (n + 1))
    rob_map = claim_robustness(cal, n=robustness_grid, duration=duration)
    say("writing figures and tables", n / (n + 1))
    files: list[Path] = []
    rt = tuple(runs)
    for r in rt:
        files.extend(plot_experiment(r, outdir / r.experiment.figure))
    files.extend(plot_baselines(base, outdir / "fig_baselines"))
    files.extend(plot_robustness(rob_map, cal, outdir / "fig_robustness"))
    rob = rob_map.summary()
    p = outdir / "robustness.json"
    write_json(p, rob)
    files.append(p)
    doc = table2(rt, cal)
    doc["baselines"] = {b.experiment.key: b.entry() for b in base}
    p = outdir / "table2.json"
    write_json(p, doc)
    files.append(p)
    p = outdir / "table2.md"
    write_text(p, table2_markdown(rt, doc))
    files.append(p)
    p = outdir / "report.md"
    write_text(p, report_markdown(rt, doc, cal, duration=duration, robustness=rob))
    files.append(p)
    say("done", 1.0)
    return Reproduction(rt, cal, doc, tuple(files), base, rob)

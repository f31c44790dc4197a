"""The reproduction's figures read as the report does: plain names in titles and
legends, one colour and line style per coupling, legends off the traces, a note where
one curve lies on another, readable log ticks, the contour explained."""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from fuzzycoupling.experiments import EXPERIMENTS, load_calibration
from fuzzycoupling.experiments.baselines import BASELINES, run_baselines
from fuzzycoupling.experiments.figures import (
    COUPLING_STYLES,
    OKABE_ITO,
    baselines_figure,
    log_tick_label,
)
from fuzzycoupling.experiments.names import COUPLING_NAMES, EXPERIMENT_NAMES, PLANT_NAMES
from fuzzycoupling.experiments.report import report_markdown
from fuzzycoupling.experiments.robustness import (
    RATIO_CMAP,
    RobustnessMap,
    plant_solutions,
    robustness_figure,
)

#: a name of the code, not of the report: lower_case_with_underscores
IDENTIFIER = re.compile(r"\b[a-z]+_[a-z0-9_.]+\b")


def _renderer(fig: object) -> object:
    return FigureCanvasAgg(fig).get_renderer()  # type: ignore[arg-type]


def _overlap(a: object, b: object) -> bool:
    return bool(a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1)  # type: ignore[attr-defined]


@pytest.fixture(scope="module")
def baselines() -> tuple[object, ...]:
    return run_baselines(load_calibration(), duration=0.6)


def test_every_coupling_has_a_name_and_its_own_colour_and_line_style() -> None:
    assert set(COUPLING_NAMES) == set(BASELINES) == set(COUPLING_STYLES)
    colours = [c for c, _ in COUPLING_STYLES.values()]
    styles = [repr(ls) for _, ls in COUPLING_STYLES.values()]
    assert len(set(colours)) == len(colours) and len(set(styles)) == len(styles)
    assert set(colours) <= set(OKABE_ITO.values())
    for name in COUPLING_NAMES.values():
        assert not IDENTIFIER.search(name), name


def test_baseline_legends_use_the_report_names_and_sit_beside_the_traces(
        baselines: tuple[object, ...]) -> None:
    fig = baselines_figure(baselines)  # type: ignore[arg-type]
    r = _renderer(fig)
    for ax, run in zip(fig.axes, baselines, strict=True):
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        for k in BASELINES:
            assert any(t.startswith(f"{COUPLING_NAMES[k]}: IAE") for t in texts), k
        assert not any(IDENTIFIER.search(re.sub(r"\$[^$]*\$", "", t)) for t in texts), texts
        assert EXPERIMENT_NAMES[run.experiment.key] in ax.get_title()  # type: ignore[attr-defined]
        assert not _overlap(ax.get_legend().get_window_extent(r), ax.get_window_extent(r))
        # spring-damper and Adams-Hannaford: neither colour nor style shared
        lines = {ln.get_label().split(":")[0]: ln for ln in ax.get_lines()}
        sd, ah = lines[COUPLING_NAMES["spring_damper"]], lines[COUPLING_NAMES["adams_hannaford"]]
        assert sd.get_color() != ah.get_color() and sd.get_linestyle() != ah.get_linestyle()


def test_a_curve_drawn_over_another_says_so(baselines: tuple[object, ...]) -> None:
    """The PO/PC never acts on the step (report.md): its curve is the adaptive one."""
    fig = baselines_figure(baselines)  # type: ignore[arg-type]
    for ax, run in zip(fig.axes, baselines, strict=True):
        assert np.array_equal(run.traces["passivity"].x_i, run.traces["adaptive"].x_i)  # type: ignore[attr-defined]
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        po = next(t for t in texts if t.startswith(COUPLING_NAMES["passivity"]))
        assert "drawn over adaptive" in po
        assert not any("drawn over" in t for t in texts if t != po)


def _synthetic_map(n: int = 9) -> RobustnessMap:
    es, rs = np.geomspace(0.175, 3.5, n), np.geomspace(0.5, 50.0, n)
    E, R = np.meshgrid(es, rs)
    cal = load_calibration()
    ratio = {p: {"no_delay": 0.5 + 0.0 * E, "feedback_delay_0.1s": E / R}
             for p in plant_solutions(cal)}
    const = {p: {"no_delay": 1.0, "feedback_delay_0.1s": 1.0} for p in ratio}
    return RobustnessMap(es, rs, cal.weight_gain, plant_solutions(cal), ratio, const)


def test_robustness_titles_are_plain_and_do_not_collide() -> None:
    fig = robustness_figure(_synthetic_map(), load_calibration())
    r = _renderer(fig)
    maps = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(maps) == 4
    for ax in maps:
        assert not IDENTIFIER.search(ax.get_title()), ax.get_title()
        assert "plant committed" not in ax.get_title()
    for row in (maps[:2], maps[2:]):
        a, b = (ax.title.get_window_extent(r) for ax in row)
        assert not _overlap(a, b)
        label = row[0].get_ylabel()
        assert "N·m/unit" in label and any(n in label for n in PLANT_NAMES.values())


def test_robustness_legend_explains_the_contour_and_the_star() -> None:
    fig = robustness_figure(_synthetic_map(), load_calibration())
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("ratio = 1" in t and "same IAE" in t for t in texts)
    assert any(t.startswith("calibrated scalings") for t in texts)
    assert RATIO_CMAP in ("RdBu_r", "RdBu", "cividis", "viridis")


def test_log_axes_label_more_than_the_decades() -> None:
    assert [log_tick_label(v) for v in (0.05, 0.2, 1.0, 20.0)] == ["0.05", "0.2", "1", "20"]
    fig = robustness_figure(_synthetic_map(), load_calibration())
    FigureCanvasAgg(fig).draw()
    ax = fig.axes[2]
    lo, hi = ax.get_ylim()
    shown = [t.get_text() for t in ax.get_yticklabels()
             if lo <= t.get_position()[1] <= hi and t.get_text()]
    assert {"0.5", "1", "2", "5", "10", "20", "50"} <= set(shown), shown


def test_the_report_writes_the_same_names(baselines: tuple[object, ...]) -> None:
    from fuzzycoupling.experiments.reproduce import table2
    from fuzzycoupling.experiments.runs import run_experiment

    cal = load_calibration()
    runs = tuple(run_experiment(e, cal, duration=0.3) for e in EXPERIMENTS)
    doc = table2(runs, cal)
    doc["baselines"] = {b.experiment.key: b.entry() for b in baselines}  # type: ignore[attr-defined]
    md = report_markdown(runs, doc, cal, duration=0.3, robustness=_synthetic_map(3).summary())
    assert f"| {COUPLING_NAMES['spring_damper']} |" in md and "| spring_damper |" not in md
    assert f"| {PLANT_NAMES['committed']} | {EXPERIMENT_NAMES['feedback_delay_0.1s']} |" in md
    assert "### Experiment 2: 0.1 s feedback delay" in md

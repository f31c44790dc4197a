"""The analysis maps: colour-blind-safe colours, legends off the map, a readable size,
and the sweep's IAE map beside its stability map."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pytest

from fuzzycoupling.analysis import parse_sweep, plot_zwidth, run_sweep, zwidth_map, zwidth_scenario
from fuzzycoupling.analysis.sweep import (
    FRACTION_CMAP,
    IAE_CMAP,
    STABILITY_COLORS,
    _cell_grid,
    read_results,
)

#: perceptually uniform maps that stay readable for every common colour-vision deficiency
CVD_SAFE_MAPS = {"viridis", "cividis", "RdBu", "RdBu_r"}
#: Okabe & Ito's colours
OKABE_ITO = {"#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7",
             "#000000"}


def test_every_map_palette_is_colour_blind_safe() -> None:
    assert {FRACTION_CMAP, IAE_CMAP} <= CVD_SAFE_MAPS
    assert set(STABILITY_COLORS) <= OKABE_ITO


@pytest.fixture(scope="module")
def zfig() -> object:
    base = zwidth_scenario(duration=0.3)
    z = zwidth_map(base, np.linspace(20.0, 300.0, 4), np.array([0.0, 0.05, 0.1]), workers=1)
    return plot_zwidth(z)


def test_zwidth_is_large_and_its_legend_leaves_the_map_clear(zfig: object) -> None:
    fig = zfig
    w, h = fig.get_size_inches()  # type: ignore[attr-defined]
    assert w >= 8.0 and h >= 6.0
    r = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    fig.canvas.draw()  # type: ignore[attr-defined]
    box = fig.axes[0].get_window_extent(r)  # type: ignore[attr-defined]
    leg = fig.legends[0].get_window_extent(r)  # type: ignore[attr-defined]
    assert leg.y1 <= box.y0  # below the map
    mesh = fig.axes[0].collections[0]  # type: ignore[attr-defined]
    colours = {matplotlib.colors.to_hex(c).upper() for c in mesh.get_cmap()([0.0, 1.0])}
    assert colours == {c.upper() for c in STABILITY_COLORS}
    import matplotlib.pyplot as plt

    plt.close(fig)  # type: ignore[arg-type]


def test_cell_grid_mean_and_median_over_the_other_parameters() -> None:
    x = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 0.0])
    y = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 2.0])
    v = np.array([1.0, 5.0, np.nan, 2.0, 4.0, np.nan])
    xs, ys, mean = _cell_grid(x, y, np.isfinite(v).astype(float), median=False)
    np.testing.assert_allclose(mean, [[2 / 3, 1.0], [0.0, np.nan]])
    _, _, med = _cell_grid(x, y, v, median=True)
    np.testing.assert_allclose(med, [[3.0, 3.0], [np.nan, np.nan]])
    assert list(xs) == [0.0, 1.0] and list(ys) == [0.0, 2.0]


def test_a_sweep_writes_an_iae_map_too(tmp_path: Path) -> None:
    spec = parse_sweep({"scenario": "paper_exp1_pid", "method": "grid", "chunk_size": 8,
                        "parameters": {"coupling.K": [1.0, 3.5], "coupling.B": [0.05, 0.12],
                                       "sim.duration": [0.3]}})
    res = run_sweep(spec, tmp_path, scheduler="sync", progress=False)
    names = [p.name for p in res.maps]
    assert names == ["map_coupling.K__coupling.B.png", "map_iae_coupling.K__coupling.B.png"]
    assert all(p.stat().st_size > 1000 for p in res.maps)
    assert len(read_results(res.results)) == 4

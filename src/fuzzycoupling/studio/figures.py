"""Plotly figures of the studio: step responses, the fuzzy surface with the run's
trajectory, the z-width map.  Pure functions of :mod:`.model` results.

Figures are plain plotly.js dicts with arrays as base64 typed arrays: building and
validating ``plotly.graph_objects`` figures costs more than the two simulations, and
the page redraws on every change.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.sim import Scenario, paper_engines
from fuzzycoupling.studio.model import (
    StudioRun,
    ZWidth,
    engine_in_use,
    fuzzy_surface,
    trajectory,
)

__all__ = ["step_figure", "surface_figure", "surface_key", "trajectory_data", "trajectory_patch",
           "zwidth_figure"]

Figure = dict[str, Any]

ADAPTIVE = "#1f6fb4"
CONSTANT = "#d9731c"
DELTA = "#2a9d5c"
REFERENCE = "#444444"
#: the z-width map's two classes in Okabe & Ito's colour-blind-safe sky blue and
#: vermillion (and two marker shapes), not red against green
RENDERABLE, UNSTABLE = "#56B4E9", "#D55E00"
#: where, in paper coordinates, the z-width hint sits: below the star at mid-height
NOTE_Y = 0.12
_MAX_POINTS = 700  # per trace: enough for the eye, small enough for a fast redraw
_GRID = "#e6e9ef"
#: f < 0 blue (δ < 1, a softer set point), f > 0 red, white at f = 0 (the dead zone)
_DIVERGING = [[0.0, "#2166ac"], [0.25, "#92c5de"], [0.5, "#f7f7f7"], [0.75, "#f4a582"],
              [1.0, "#b2182b"]]
_FONT = {"family": "system-ui, sans-serif", "size": 12, "color": "#1d2430"}


def _array(a: NDArray[np.float64], stride: int = 1) -> dict[str, str]:
    """A plotly.js typed array (float32: plotting needs no more); 2-D keeps its shape."""
    data = np.ascontiguousarray(np.asarray(a)[::stride], dtype="<f4")
    out = {"dtype": "f4", "bdata": base64.b64encode(data.tobytes()).decode("ascii")}
    if data.ndim == 2:
        out["shape"] = f"{data.shape[0]}, {data.shape[1]}"
    return out


def _stride(n: int) -> int:
    return max(1, -(-n // _MAX_POINTS))


def _axis(title: str, **kw: Any) -> dict[str, Any]:
    return {"title": {"text": title}, "gridcolor": _GRID, "zerolinecolor": "#c9ced8",
            "linecolor": "#9aa3b2", "ticks": "outside", **kw}


def _layout(height: int, **kw: Any) -> dict[str, Any]:
    return {"height": height, "margin": {"l": 60, "r": 60, "t": 30, "b": 40},
            "paper_bgcolor": "white", "plot_bgcolor": "white", "font": _FONT,
            "uirevision": "keep", "hovermode": "closest", **kw}


def _line(x: Any, y: Any, name: str, color: str, *, xaxis: str = "x", yaxis: str = "y",
          dash: str = "solid", width: float = 1.6, **kw: Any) -> dict[str, Any]:
    return {"type": "scatter", "mode": "lines", "x": x, "y": y, "name": name,
            "xaxis": xaxis, "yaxis": yaxis,
            "line": {"color": color, "dash": dash, "width": width}, **kw}


def step_figure(run: StudioRun) -> Figure:
    """x_r and x_i of both couplings on top; f_i (N·m) and δ below, one time axis."""
    ta, tc = run.adaptive_trace, run.constant_trace
    k = _stride(ta.t.size)
    t = _array(ta.t, k)
    data = [
        _line(t, _array(ta.x_r, k), "x_r (reference)", REFERENCE, dash="dot", width=1.2,
              xaxis="x2"),
        _line(t, _array(ta.x_i, k), "x_i adaptive (fuzzy)", ADAPTIVE, xaxis="x2"),
        _line(t, _array(tc.x_i, k), "x_i constant (PID)", CONSTANT, xaxis="x2"),
        _line(t, _array(ta.f_i, k), "f_i adaptive", ADAPTIVE, yaxis="y2", showlegend=False),
        _line(t, _array(tc.f_i, k), "f_i constant", CONSTANT, yaxis="y2", showlegend=False),
        _line(t, _array(ta.set_point_weight, k), "δ adaptive (right axis)", DELTA,
              yaxis="y3", width=1.2),
    ]
    layout = _layout(
        470,
        legend={"orientation": "h", "y": 1.08, "x": 0.0},
        xaxis=_axis("t (s)", anchor="y2", domain=[0.0, 1.0]),
        xaxis2=_axis("", anchor="y", matches="x", showticklabels=False, domain=[0.0, 1.0]),
        yaxis=_axis("angle (rad)", anchor="x2", domain=[0.45, 1.0]),
        yaxis2=_axis("f_i (N·m)", anchor="x", domain=[0.0, 0.37]),
        yaxis3=_axis("δ = 1 + g·f", anchor="x", overlaying="y2", side="right",
                     showgrid=False, color=DELTA),
    )
    return {"data": data, "layout": layout}


def surface_key(s: Scenario) -> str:
    """What decides the surface itself (not the trajectory): dead zone and rule table."""
    upper, _ = paper_engines(s.coupling.dead_zone)
    return f"{s.coupling.dead_zone!r}/{engine_in_use(s) is upper}"


def trajectory_data(run: StudioRun) -> dict[str, Any]:
    """The adaptive run's path over the surface as the page stores it (JSON): typed
    arrays ``x``, ``y`` (decimated) and the start point ``x0``, ``y0``."""
    e, de = trajectory(run.adaptive_trace)
    k = _stride(e.size)
    return {"x": _array(e, k), "y": _array(de, k), "x0": float(e[0]), "y0": float(de[0])}


def _trajectory_traces(traj: dict[str, Any]) -> list[dict[str, Any]]:
    path = _line(traj["x"], traj["y"], "trajectory", "black", width=1.5, hoverinfo="skip")
    start = {"type": "scatter", "mode": "markers", "x": [traj["x0"]], "y": [traj["y0"]],
             "hoverinfo": "skip", "name": "start",
             "marker": {"color": "black", "size": 8, "symbol": "circle-open"}}
    return [path, start]


def trajectory_patch(traj: dict[str, Any]) -> Any:
    """A :class:`dash.Patch` of :func:`surface_figure` that moves only the trajectory:
    the browser keeps the heat map it has."""
    import dash

    patch = dash.Patch()
    for i, trace in enumerate(_trajectory_traces(traj), start=1):
        patch["data"][i]["x"] = trace["x"]
        patch["data"][i]["y"] = trace["y"]
    return patch


def surface_figure(s: Scenario, traj: dict[str, Any]) -> Figure:
    """f(Δx/error_scale, Δẋ/rate_scale) as a heat map, the dead zone |u| <= d/2 on
    both inputs outlined, and the trajectory (:func:`trajectory_data`) over it."""
    u, F = fuzzy_surface(s)
    h = 0.5 * s.coupling.dead_zone
    heat = {"type": "heatmap", "x": _array(u), "y": _array(u),
            "z": _array(F), "zmin": -1.0, "zmax": 1.0,
            "colorscale": _DIVERGING, "name": "f",
            "colorbar": {"title": {"text": "f"}, "thickness": 12},
            "hovertemplate": "Δx/error_scale %{x:.3f}<br>Δẋ/rate_scale %{y:.3f}"
                             "<br>f %{z:.4f}<extra></extra>"}
    layout = _layout(
        420, showlegend=False,
        xaxis=_axis("Δx / error_scale", range=[-1.02, 1.02]),
        yaxis=_axis("Δẋ / rate_scale", range=[-1.02, 1.02]),
        shapes=[{"type": "rect", "x0": -h, "x1": h, "y0": -h, "y1": h,
                 "line": {"color": "#111", "width": 2, "dash": "dash"}}],
        annotations=[{"x": h, "y": h, "text": f"dead zone d = {s.coupling.dead_zone:g}",
                      "showarrow": False, "xanchor": "left", "yanchor": "bottom"}],
    )
    return {"data": [heat, *_trajectory_traces(traj)], "layout": layout}


def zwidth_figure(z: ZWidth | None, K: float, B: float,
                  note: str = "press “Compute z-width map”") -> Figure:
    """Renderable (sky blue squares) and unstable (vermillion crosses) grid points,
    Colgate's boundary, and the current (K, B); without a map, ``note`` instead (a
    hint, or why it failed)."""
    # first trace: the callback that follows the fields moves it by index
    data: list[dict[str, Any]] = [{
        "type": "scatter", "mode": "markers", "x": [B], "y": [K], "name": "current (K, B)",
        "marker": {"color": "black", "size": 15, "symbol": "star",
                   "line": {"color": "white", "width": 1}}}]
    notes: list[dict[str, Any]] = []
    yaxis = _axis("K (coupling output per rad)")
    xaxis = _axis("B (coupling output per rad/s)")
    if z is not None:
        KK, BB = np.meshgrid(z.K, z.B, indexing="ij")
        ok = z.stable
        for mask, name, color, symbol in ((ok, "renderable", RENDERABLE, "square"),
                                          (~ok, "unstable", UNSTABLE, "x")):
            data.append({"type": "scatter", "mode": "markers", "x": BB[mask].tolist(),
                         "y": KK[mask].tolist(), "name": name,
                         "marker": {"color": color, "size": 9, "symbol": symbol}})
        data.append(_line(z.boundary_B.tolist(), z.boundary_K.tolist(), z.label, "black"))
        yaxis["range"] = [0.0, float(z.K[-1]) * 1.05]
    else:
        # alone, the star sits mid-plot (autorange centres one point): the hint goes
        # in the bottom band, clear of it
        notes.append({"text": note, "showarrow": False, "x": 0.5, "y": NOTE_Y,
                      "xref": "paper", "yref": "paper", "bgcolor": "white"})
    layout = _layout(340, xaxis=xaxis, yaxis=yaxis, annotations=notes,
                     legend={"orientation": "h", "y": -0.3, "font": {"size": 10}})
    return {"data": data, "layout": layout}

"""Plotly figures of the studio: step responses, the fuzzy surface with the run's
trajectory, the z-width map.  Pure functions of :mod:`.model` results."""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray
from plotly.subplots import make_subplots

from fuzzycoupling.sim import Scenario
from fuzzycoupling.studio.model import StudioRun, ZWidth, fuzzy_surface, trajectory

__all__ = ["step_figure", "surface_figure", "zwidth_figure"]

ADAPTIVE = "#1f6fb4"
CONSTANT = "#d9731c"
REFERENCE = "#444444"
_MAX_POINTS = 1200  # per trace: enough for the eye, small enough for a fast redraw


def _stride(n: int) -> int:
    return max(1, -(-n // _MAX_POINTS))


def _every(a: NDArray[np.float64], k: int) -> NDArray[np.float64]:
    return np.ascontiguousarray(a[::k])


def _layout(fig: go.Figure, height: int) -> None:
    fig.update_layout(height=height, margin={"l": 60, "r": 20, "t": 30, "b": 40},
                      template="plotly_white", uirevision="keep",
                      legend={"orientation": "h", "y": 1.06, "x": 0.0})


def step_figure(run: StudioRun) -> go.Figure:
    """x_r and x_i of both couplings on top; f_i (N·m) and δ below."""
    ta, tc = run.adaptive_trace, run.constant_trace
    k = _stride(ta.t.size)
    t = _every(ta.t, k)
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08,
                        row_heights=[0.58, 0.42], specs=[[{}], [{"secondary_y": True}]])
    line = {"width": 1.6}
    fig.add_scatter(x=t, y=_every(ta.x_r, k), name="x_r (reference)", row=1, col=1,
                    line={"color": REFERENCE, "dash": "dot", "width": 1.2})
    fig.add_scatter(x=t, y=_every(ta.x_i, k), name="x_i adaptive (fuzzy)", row=1, col=1,
                    line={**line, "color": ADAPTIVE})
    fig.add_scatter(x=t, y=_every(tc.x_i, k), name="x_i constant (PID)", row=1, col=1,
                    line={**line, "color": CONSTANT})
    fig.add_scatter(x=t, y=_every(ta.f_i, k), name="f_i adaptive", row=2, col=1,
                    line={**line, "color": ADAPTIVE}, showlegend=False)
    fig.add_scatter(x=t, y=_every(tc.f_i, k), name="f_i constant", row=2, col=1,
                    line={**line, "color": CONSTANT}, showlegend=False)
    fig.add_scatter(x=t, y=_every(ta.set_point_weight, k), name="δ adaptive", row=2, col=1,
                    secondary_y=True, line={"color": "#2a9d5c", "width": 1.2})
    fig.update_yaxes(title_text="angle (rad)", row=1, col=1)
    fig.update_yaxes(title_text="f_i (N·m)", row=2, col=1, secondary_y=False)
    fig.update_yaxes(title_text="δ = 1 + g·f", row=2, col=1, secondary_y=True,
                     showgrid=False, color="#2a9d5c")
    fig.update_xaxes(title_text="t (s)", row=2, col=1)
    _layout(fig, 470)
    return fig


def surface_figure(s: Scenario, run: StudioRun) -> go.Figure:
    """f(Δx/error_scale, Δẋ/rate_scale) as a heat map, the dead zone |u| <= d/2 on
    both inputs outlined, and the adaptive run's trajectory over it."""
    u, F = fuzzy_surface(s)
    e, de = trajectory(run.adaptive_trace)
    k = _stride(e.size)
    fig = go.Figure()
    fig.add_heatmap(x=u, y=u, z=F, zmin=-1.0, zmax=1.0, colorscale="RdBu_r",
                    colorbar={"title": {"text": "f"}, "thickness": 12},
                    hovertemplate="Δx/e_s %{x:.3f}<br>Δẋ/r_s %{y:.3f}<br>f %{z:.4f}"
                                  "<extra></extra>", name="f")
    fig.add_scatter(x=_every(e, k), y=_every(de, k), mode="lines", name="trajectory",
                    line={"color": "black", "width": 1.5}, hoverinfo="skip")
    fig.add_scatter(x=e[:1], y=de[:1], mode="markers", name="start", hoverinfo="skip",
                    marker={"color": "black", "size": 7, "symbol": "circle-open"})
    h = 0.5 * s.coupling.dead_zone
    fig.add_shape(type="rect", x0=-h, x1=h, y0=-h, y1=h, line={"color": "#111", "width": 2,
                                                               "dash": "dash"})
    fig.add_annotation(x=h, y=h, text=f"dead zone d = {s.coupling.dead_zone:g}",
                       showarrow=False, xanchor="left", yanchor="bottom",
                       font={"size": 11})
    fig.update_xaxes(title_text="Δx / error_scale", range=[-1.02, 1.02])
    fig.update_yaxes(title_text="Δẋ / rate_scale", range=[-1.02, 1.02])
    _layout(fig, 420)
    fig.update_layout(showlegend=False)
    return fig


def zwidth_figure(z: ZWidth | None, K: float, B: float) -> go.Figure:
    """Renderable (green) and unstable (red) grid points, Colgate's boundary, and the
    current (K, B); an empty frame with a hint before the first computation."""
    fig = go.Figure()
    # first trace: the callback that follows the fields moves it by index
    fig.add_scatter(x=[B], y=[K], mode="markers", name="current (K, B)",
                    marker={"color": ADAPTIVE, "size": 14, "symbol": "star"})
    if z is not None:
        KK, BB = np.meshgrid(z.K, z.B, indexing="ij")
        ok = z.stable
        fig.add_scatter(x=BB[ok], y=KK[ok], mode="markers", name="renderable",
                        marker={"color": "#2a9d5c", "size": 9, "symbol": "square"})
        fig.add_scatter(x=BB[~ok], y=KK[~ok], mode="markers", name="unstable",
                        marker={"color": "#c0392b", "size": 9, "symbol": "x"})
        fig.add_scatter(x=z.boundary_B, y=z.boundary_K, mode="lines", name=z.label,
                        line={"color": "black"})
        fig.update_yaxes(range=[0.0, float(z.K[-1]) * 1.05])
    else:
        fig.add_annotation(text="press “Compute z-width map”", showarrow=False,
                           x=0.5, y=0.5, xref="paper", yref="paper")
    fig.update_xaxes(title_text="B (N·m·s/rad)")
    fig.update_yaxes(title_text="K (N·m/rad)")
    _layout(fig, 340)
    fig.update_layout(legend={"orientation": "h", "y": -0.25, "font": {"size": 10}})
    return fig

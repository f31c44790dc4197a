"""Performance measures of a trace.

Error is the displacement error Δx = x_r − x_i of the *true* joint angle against the
VE reference (the paper's "interaction displacement").  Integrals are left Riemann
sums over the samples, Σ |e_k| T, as a DSP accumulating at the sampling rate would
compute them.  The window is the whole run, [0, duration), unless ``window=(t0, t1)``
is given; for the paper's experiments the step is at t = 0, so the IAE of Table 2
is ``iae(trace)`` over the scenario's duration (the paper does not state its window;
the shipped scenarios use 5 s).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.sim.trace import Trace
from fuzzycoupling.validate import invalid

__all__ = ["METRIC_LABELS", "METRIC_UNITS", "NOT_SETTLED", "SUMMARY_METRICS", "Metrics",
           "compute_metrics", "iae", "ise", "itae", "metric_notes", "metric_text"]

Array = NDArray[np.float64]

#: the summary figures of a run, in order: what ``run`` and ``replay`` print, the
#: studio's table and a sweep's metric columns (names of :class:`Metrics` fields)
SUMMARY_METRICS = ("iae", "ise", "itae", "overshoot", "rise_time", "settling_time",
                   "steady_state_error", "peak_force")
#: the unit of every :class:`Metrics` field, as printed beside it
METRIC_UNITS = {"iae": "rad·s", "ise": "rad²·s", "itae": "rad·s²", "overshoot": "fraction",
                "rise_time": "s", "settling_time": "s", "steady_state_error": "rad",
                "peak_force": "N·m", "energy_operator": "J", "energy_actuator": "J",
                "energy_environment": "J"}
#: how a person reads the name of every :class:`Metrics` field
METRIC_LABELS = {"iae": "IAE", "ise": "ISE", "itae": "ITAE", "overshoot": "overshoot",
                 "rise_time": "rise time", "settling_time": "settling time",
                 "steady_state_error": "steady-state error", "peak_force": "peak force",
                 "energy_operator": "operator energy", "energy_actuator": "actuator energy",
                 "energy_environment": "environment energy"}
#: what a settling time that does not exist (nan: the run never stays in the band)
#: reads as, wherever a person reads it: console, studio, report.md, and the
#: ``settling_time_note`` beside a JSON ``null``
NOT_SETTLED = "not settled"
#: metric -> what its nan means (the others print ``nan``)
_MISSING = {"settling_time": NOT_SETTLED}


def metric_text(key: str, value: float | None, spec: str = ".6g") -> str:
    """``value`` of metric ``key`` as a person reads it: ``format(value, spec)``, or
    for one that does not exist (nan or None) what that means (:data:`NOT_SETTLED`
    for ``settling_time``; ``nan`` for the others)."""
    if value is None or math.isnan(value):
        return _MISSING.get(key, "nan")
    return format(value, spec)


def metric_notes(values: Mapping[str, float | None]) -> dict[str, str]:
    """``{"settling_time_note": "not settled"}`` and the like: one ``KEY_note`` for
    each metric of ``values`` that does not exist (nan or None) and has a meaning,
    to stand beside its JSON ``null``."""
    return {f"{k}_note": _MISSING[k] for k, v in values.items()
            if k in _MISSING and (v is None or math.isnan(v))}


def _window(trace: Trace, window: tuple[float, float] | None) -> tuple[Array, Array]:
    t = trace.t[:-1]
    e = trace.displacement_error[:-1]
    if window is None:
        return t, e
    t0, t1 = window
    if not t0 < t1:
        raise invalid("window", window, "a pair (t0, t1) with t0 < t1 (s)")
    m = (t >= t0 - 1e-9 * trace.period) & (t < t1 - 1e-9 * trace.period)
    return t[m], e[m]


def iae(trace: Trace, window: tuple[float, float] | None = None) -> float:
    """Integral of absolute error ∫|x_r − x_i| dt (rad·s)."""
    _, e = _window(trace, window)
    return float(np.sum(np.abs(e)) * trace.period)


def ise(trace: Trace, window: tuple[float, float] | None = None) -> float:
    """Integral of squared error ∫(x_r − x_i)² dt (rad²·s)."""
    _, e = _window(trace, window)
    return float(np.sum(e * e) * trace.period)


def itae(trace: Trace, window: tuple[float, float] | None = None) -> float:
    """Integral of time-weighted absolute error ∫ t |x_r − x_i| dt (rad·s²), t from
    the window start."""
    t, e = _window(trace, window)
    t0 = t[0] if t.size else 0.0
    return float(np.sum((t - t0) * np.abs(e)) * trace.period)


@dataclass(frozen=True)
class Metrics:
    """Step-response and energy figures of a trace (rad, s, N·m, J).

    ``overshoot`` is relative to the final reference change (0.1 = 10 %);
    ``rise_time`` 10-90 %; ``settling_time`` the last entry into the ±``band``
    band around the final reference (nan if never settled); ``steady_state_error``
    the mean Δx over the last 5 % of the run; ``peak_force`` max |f_i|;
    ``energy_*`` the final port energies.
    """

    iae: float
    ise: float
    itae: float
    overshoot: float
    rise_time: float
    settling_time: float
    steady_state_error: float
    peak_force: float
    energy_operator: float
    energy_actuator: float
    energy_environment: float

    def as_dict(self) -> dict[str, float]:
        """A plain dict; NaN stays NaN here, and :func:`fuzzycoupling.files.json_text`
        writes it as ``null``."""
        return asdict(self)

    def as_json(self) -> dict[str, float | str]:
        """:meth:`as_dict` and, beside a metric that does not exist, why
        (:func:`metric_notes`: ``"settling_time_note": "not settled"``): what
        ``metrics.json`` holds."""
        d: dict[str, float | str] = dict(self.as_dict())
        d.update(metric_notes(self.as_dict()))
        return d


def compute_metrics(trace: Trace, *, band: float = 0.02,
                    window: tuple[float, float] | None = None) -> Metrics:
    """All figures of :class:`Metrics` for ``trace``."""
    t, x, xr = trace.t, trace.x_i, trace.x_r
    x0 = x[0]
    final = xr[-1]
    span = final - x0
    nan = float("nan")
    if span != 0.0:
        y = (x - x0) / span  # normalized response, 0 -> 1
        overshoot = max(0.0, float(np.max(y)) - 1.0)
        i10 = np.flatnonzero(y >= 0.1)
        i90 = np.flatnonzero(y >= 0.9)
        rise = float(t[i90[0]] - t[i10[0]]) if i10.size and i90.size else nan
        outside = np.flatnonzero(np.abs(y - 1.0) > band)
        if outside.size == 0:
            settling = 0.0
        elif outside[-1] == t.size - 1:
            settling = nan
        else:
            settling = float(t[outside[-1] + 1])
    else:
        overshoot, rise, settling = 0.0, nan, nan
    n_tail = max(1, t.size // 20)
    sse = float(np.mean((xr - x)[-n_tail:]))
    return Metrics(
        iae=iae(trace, window), ise=ise(trace, window), itae=itae(trace, window),
        overshoot=overshoot, rise_time=rise, settling_time=settling,
        steady_state_error=sse, peak_force=float(np.max(np.abs(trace.f_i))),
        energy_operator=float(trace.energy_operator[-1]),
        energy_actuator=float(trace.energy_actuator[-1]),
        energy_environment=float(trace.energy_environment[-1]),
    )

"""Evaluate many parameter points of one base scenario on the batch simulator: the one
implementation behind sweeps, z-width maps, dead-zone design and tuning."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from fuzzycoupling.analysis.criterion import STATUSES, StabilityCriterion
from fuzzycoupling.coupling import SafetyLimits
from fuzzycoupling.sim import (
    SUMMARY_METRICS,
    Scenario,
    ScenarioError,
    compute_metrics,
    simulate_batch,
)
from fuzzycoupling.validate import invalid

__all__ = ["Row", "apply_values", "evaluate_points"]

Row = dict[str, Any]

#: Performance columns of a results row (see :class:`fuzzycoupling.sim.Metrics`).


def apply_values(base: Scenario, values: Mapping[str, float]) -> Scenario:
    """``base`` with dotted keys (``"coupling.K"``, ``"delay.feedback"``) set; an int
    field keeps its type.  Raises :class:`ScenarioError` naming a bad key or value."""
    dotted: dict[str, Any] = {}
    for key, value in values.items():
        sec, dot, name = key.partition(".")
        section = getattr(base, sec, None) if dot else None
        if dot and sec == "safety" and section is None:
            section = SafetyLimits()  # a sweep over a safety value adds the table
        if section is None or not dataclasses.is_dataclass(section) or not any(
                f.name == name and f.init for f in dataclasses.fields(section)):
            raise invalid("sweep key", key, "a scenario value 'section.key', e.g. "
                          "'coupling.K' or 'delay.feedback'", ScenarioError)
        current = getattr(section, name)
        v: Any = value
        if current is None:
            v = float(value)
        elif isinstance(current, int) and not isinstance(current, bool):
            v = round(float(value))
        elif isinstance(current, float):
            v = float(value)
        dotted[f"{sec}__{name}"] = v
    try:
        return base.with_values(**dotted)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{dict(values)}: {exc}") from None


def evaluate_points(base: Scenario, points: Sequence[Mapping[str, float]],
                    criterion: StabilityCriterion, metrics: bool = True,
                    offset: int = 0) -> list[Row]:
    """Simulate ``base`` at every point (one compiled batch per run length) and return
    one row per point: ``index`` (``offset`` + position), the point's values,
    ``status``, ``stable``, ``growth``, ``late_amplitude`` and, if ``metrics``,
    :data:`~fuzzycoupling.sim.SUMMARY_METRICS`."""
    scenarios = [apply_values(base, p) for p in points]
    rows: list[Row] = [{"index": offset + i, **{k: float(v) for k, v in p.items()}}
                       for i, p in enumerate(points)]
    groups: dict[int, list[int]] = {}
    for i, s in enumerate(scenarios):
        groups.setdefault(s.sim.n_steps, []).append(i)
    for idx in groups.values():
        traces = simulate_batch([scenarios[i] for i in idx])
        x = np.stack([tr.x_i for tr in traces])
        v = np.stack([tr.v_i for tr in traces])
        status, growth, late = criterion.assess_arrays(x, v)
        for j, (i, tr) in enumerate(zip(idx, traces, strict=True)):
            row = rows[i]
            row["status"] = STATUSES[int(status[j])]
            row["stable"] = bool(status[j] == 0)
            row["growth"] = float(growth[j])
            row["late_amplitude"] = float(late[j])
            if metrics:
                m = compute_metrics(tr)
                for c in SUMMARY_METRICS:
                    row[c] = float(getattr(m, c))
        del traces
    return rows

"""The metrics table that ``run`` and ``replay`` print: every summary metric with its
unit (:data:`~fuzzycoupling.sim.SUMMARY_METRICS`, :data:`~fuzzycoupling.sim.METRIC_UNITS`),
a metric that does not exist as what it means (``not settled``)."""

from __future__ import annotations

from typing import Any

__all__ = ["metrics_table"]


def metrics_table(metrics: Any, title: str, caption: str | None = None) -> Any:
    """A rich table of ``metrics`` (a :class:`~fuzzycoupling.sim.Metrics`) under a
    short ``title`` (a title wider than the table would wrap), ``caption`` below."""
    from rich.table import Table

    from fuzzycoupling.sim import METRIC_UNITS, SUMMARY_METRICS, metric_text

    table = Table(title=title, caption=caption)
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key in SUMMARY_METRICS:
        table.add_row(key, metric_text(key, getattr(metrics, key)), METRIC_UNITS[key])
    return table

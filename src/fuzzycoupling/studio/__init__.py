"""The tuning studio: a local web page to design a fuzzy virtual coupling by looking
at it (``fuzzycoupling studio``).

:mod:`.model` holds what the page computes and needs no web framework; :mod:`.app`
builds the Dash page on it (the ``studio`` extra), :func:`create_app` imports it on
first use so that this package imports without Dash.
"""

from typing import Any as _Any

from fuzzycoupling.studio.model import (
    JOINT_UNITS,
    PARAMETERS,
    EditableParameter,
    Stability,
    StudioRun,
    ZWidth,
    adaptive_and_constant,
    engine_in_use,
    field_errors,
    field_text,
    fired_rules,
    fuzzy_surface,
    joint_gains,
    parse_values,
    run_pair,
    scenario_values,
    stability,
    stability_notes,
    trajectory,
    zwidth,
)
from fuzzycoupling.studio.server import check_host, serve

__all__ = [
    "JOINT_UNITS",
    "PARAMETERS",
    "EditableParameter",
    "Stability",
    "StudioRun",
    "ZWidth",
    "adaptive_and_constant",
    "check_host",
    "create_app",
    "engine_in_use",
    "field_errors",
    "field_text",
    "fired_rules",
    "fuzzy_surface",
    "joint_gains",
    "parse_values",
    "run_pair",
    "scenario_values",
    "serve",
    "stability",
    "stability_notes",
    "trajectory",
    "zwidth",
]


def __getattr__(name: str) -> _Any:
    if name == "create_app":
        from fuzzycoupling.studio.app import create_app

        return create_app
    raise AttributeError(f"module 'fuzzycoupling.studio' has no attribute {name!r}")

"""Writing a scenario as TOML: the one writer (on ``tomli-w``) of every scenario file
the package writes (``tune``, ``calibrate``, the studio's downloads).

:func:`scenario_table` is the inverse of :func:`~fuzzycoupling.sim.parse_scenario`:
every section with every key the schema reads (an Adams-Hannaford coupling whose
gains the rule chose without them, :func:`~fuzzycoupling.sim.coupling_keys`), so
``parse_scenario(scenario_table(s)) == s``.  :func:`dumps_scenario` writes such a
table as TOML, floats in full precision (``repr``, ``inf`` as ``inf``) and strings
escaped as TOML requires; :func:`write_scenario` writes it to a file atomically.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import tomli_w

from fuzzycoupling.files import write_text
from fuzzycoupling.sim.scenario import Scenario, coupling_keys

__all__ = ["dumps_scenario", "scenario_table", "write_scenario"]


def _plain(v: Any) -> Any:
    """``v`` as the Python type TOML writes (a numpy number as int or float)."""
    if isinstance(v, bool | str):
        return v
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        return float(v)
    return v


def _section(obj: Any, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """A model's table: its ``type`` first (where it has one), its init fields, and a
    nested model (a hand's ``force``) as a sub-table."""
    table: dict[str, Any] = {}
    if hasattr(obj, "type"):
        table["type"] = obj.type
    for f in dataclasses.fields(obj):
        if f.init and f.name not in skip:
            v = getattr(obj, f.name)
            table[f.name] = _section(v) if dataclasses.is_dataclass(v) else _plain(v)
    return table


def scenario_table(s: Scenario) -> dict[str, Any]:
    """The table (as ``tomllib`` returns it) that
    :func:`~fuzzycoupling.sim.parse_scenario` reads back to ``s``; a new dict each
    call, free to change."""
    c = s.coupling
    table: dict[str, Any] = {
        "name": s.name,
        "description": s.description,
        "sim": _section(s.sim),
        "device": _section(s.device),
        "sensors": _section(s.sensors, skip=("gear_ratio",)),  # the device's, always
        "operator": _section(s.operator),
        "environment": _section(s.environment),
        "coupling": {"type": c.type, **{k: _plain(getattr(c, k)) for k in coupling_keys(c)}},
        "delay": _section(s.delay),
    }
    if s.safety is not None:
        table["safety"] = {k: _plain(v) for k, v in s.safety.as_dict().items()
                           if v is not None}
    return table


def dumps_scenario(scenario: Scenario | Mapping[str, Any], *, header: str = "") -> str:
    """The TOML text of a scenario, or of a scenario table (a subset of
    :func:`scenario_table`'s keys, in its order); ``header`` (one line) is written
    first as a ``#`` comment."""
    if any((ch < " " and ch != "\t") or ch == "\x7f" for ch in header):
        raise ValueError(f"header = {header!r}: must be one line without control "
                         "characters (a TOML comment)")
    table = scenario_table(scenario) if isinstance(scenario, Scenario) else scenario
    text = tomli_w.dumps(table)
    return f"# {header}\n{text}" if header else text


def write_scenario(path: str | Path, scenario: Scenario | Mapping[str, Any], *,
                   header: str = "") -> None:
    """Write :func:`dumps_scenario` to ``path`` atomically
    (:func:`fuzzycoupling.files.write_text`)."""
    write_text(path, dumps_scenario(scenario, header=header))

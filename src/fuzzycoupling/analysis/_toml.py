"""Write a scenario back as TOML that :func:`fuzzycoupling.sim.load_scenario` reads to
an equal scenario (full-precision floats)."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

from fuzzycoupling.sim import Scenario, coupling_keys

__all__ = ["scenario_to_toml"]



def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    return json.dumps(str(v), ensure_ascii=False)


def _section(name: str, obj: Any, skip: tuple[str, ...] = ()) -> list[str]:
    lines = [f"[{name}]"]
    subs: list[str] = []
    if hasattr(obj, "type"):
        lines.append(f"type = {_value(obj.type)}")
    for f in dataclasses.fields(obj):
        if not f.init or f.name in skip:
            continue
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            subs += ["", *_section(f"{name}.{f.name}", v)]
        else:
            lines.append(f"{f.name} = {_value(v)}")
    return lines + subs


def scenario_to_toml(s: Scenario) -> str:
    """The TOML text of ``s``."""
    out = [f"name = {_value(s.name)}", f"description = {_value(s.description)}", ""]
    out += [*_section("sim", s.sim), ""]
    out += [*_section("device", s.device), ""]
    out += [*_section("sensors", s.sensors, skip=("gear_ratio",)), ""]
    out += [*_section("operator", s.operator), ""]
    out += [*_section("environment", s.environment), ""]
    c = s.coupling
    out += ["[coupling]", f"type = {_value(c.type)}"]
    out += [f"{k} = {_value(getattr(c, k))}" for k in coupling_keys(c)] + [""]
    out += _section("delay", s.delay)
    if s.safety is not None:
        lim = s.safety
        out += ["", "[safety]"]
        out += [f"{k} = {_value(v)}" for k, v in lim.as_dict().items() if v is not None]
    return "\n".join(out) + "\n"

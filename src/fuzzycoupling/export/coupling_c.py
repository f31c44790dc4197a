"""C99 source of a scenario's coupling and safety layer, from the objects
:func:`fuzzycoupling.sim.build_coupling` and :func:`fuzzycoupling.sim.build_safety`
return: their parameter arrays (slot layouts of
:mod:`fuzzycoupling.coupling.kernels` and :mod:`fuzzycoupling.coupling.safety`) are
printed as named constants, and the step functions are the kernels' statements in
the kernels' order (``pid_step``, ``fuzzy_step``, ``spring_damper_step``,
``safety_check``/``safety_output``/``safety_hold``), so the C step returns the same
doubles as the Python one.
"""

from __future__ import annotations

import math

from fuzzycoupling.coupling import (
    Coupling,
    SafetyLimits,
)
from fuzzycoupling.coupling import kernels as ck
from fuzzycoupling.coupling.base import KernelCoupling
from fuzzycoupling.coupling.safety import SafetyParam
from fuzzycoupling.export.ctemplate import fill, sections, template
from fuzzycoupling.export.ctext import c_double
from fuzzycoupling.export.fis_c import ExportError
from fuzzycoupling.validate import invalid

__all__ = ["coupling_kind", "coupling_params_c", "coupling_step_c", "header_defines_c",
           "safety_c", "safety_fields_c", "safety_params_c", "state_fields_c"]


def coupling_kind(coupling: Coupling) -> str:
    """``"pid"``, ``"fuzzy"``, ``"spring_damper"`` (also for Adams-Hannaford on
    positions) or ``"none"``."""
    kind = getattr(coupling, "kernel_name", None)
    if kind in ("fuzzy", "pid", "spring_damper", "none"):
        return str(kind)
    raise invalid("coupling", coupling, "of a type exported; allowed types: pid, fuzzy, "
                  "spring_damper, adams_hannaford, none (passivity: not yet)", ExportError)


def _limit(x: float) -> str:
    """An output limit: a literal, or ``HUGE_VAL`` for none (an infinite slot)."""
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "(-HUGE_VAL)"
    return c_double(x)


def coupling_params_c(prefix: str, coupling: Coupling) -> str:
    """``#define`` lines of the coupling's parameters, one per kernel slot."""
    P = prefix.upper()
    kind = coupling_kind(coupling)
    lines: list[str] = []
    p = coupling.params if isinstance(coupling, KernelCoupling) else None
    if p is not None and kind in ("pid", "fuzzy"):
        lines += [
            f"#define {P}_K {c_double(p[ck.PIDParam.K])}  /* K*g (N*m/rad), eq. (3)-(4) */",
            f"#define {P}_B {c_double(p[ck.PIDParam.B])}  /* B*g (N*m*s/rad) */",
            f"#define {P}_KI {c_double(p[ck.PIDParam.KI])}  /* Ki*g (N*m/(rad*s)) */",
            f"#define {P}_OUT_MIN {_limit(p[ck.PIDParam.OUT_MIN])}  /* output limits (N*m) */",
            f"#define {P}_OUT_MAX {_limit(p[ck.PIDParam.OUT_MAX])}",
            f"#define {P}_BUMPLESS {int(p[ck.PIDParam.BUMPLESS] != 0.0)}  "
            "/* 0: e(-T) = 0, the zero initial state of eq. (3) */",
        ]
    if p is not None and kind == "fuzzy":
        lines += [
            f"#define {P}_ERROR_SCALE {c_double(p[ck.FuzzyParam.ERROR_SCALE])}  "
            "/* engine input 1 = e / error_scale (rad) */",
            f"#define {P}_RATE_SCALE {c_double(p[ck.FuzzyParam.RATE_SCALE])}  "
            "/* engine input 2 = de / rate_scale (rad/s) */",
            f"#define {P}_WEIGHT_GAIN {c_double(p[ck.FuzzyParam.WEIGHT_GAIN])}  "
            "/* delta = 1 + weight_gain * f, eq. (4) */",
            f"#define {P}_NEG_MIRROR {int(p[ck.FuzzyParam.NEG_MIRROR] != 0.0)}  "
            "/* 1: x_r < 0 uses f(-e, -de) */",
        ]
    if p is not None and kind == "spring_damper":
        lines += [
            f"#define {P}_K {c_double(p[ck.SpringDamperParam.K])}  /* spring K*g (N*m/rad) */",
            f"#define {P}_B {c_double(p[ck.SpringDamperParam.B])}  /* damper B*g (N*m*s/rad) */",
            f"#define {P}_BUMPLESS {int(p[ck.SpringDamperParam.BUMPLESS] != 0.0)}",
        ]
    return "\n".join(lines) + "\n"


def header_defines_c(prefix: str, coupling: Coupling) -> str:
    """What a caller needs beside the API: the period, the coupling type, whether the
    state has the PID terms ``p``, ``i``, ``d``, ``delta``."""
    P = prefix.upper()
    kind = coupling_kind(coupling)
    return (f"#define {P}_T {c_double(coupling.T)}  /* sampling period T the coupling was "
            "tuned for (s): call NAME_step every T */\n".replace("NAME", prefix)
            + f'#define {P}_COUPLING "{kind}"\n'
            + f"#define {P}_HAS_PID_TERMS {int(kind in ('pid', 'fuzzy'))}  "
            "/* state has p, i, d, delta */\n")


def state_fields_c(kind: str) -> str:
    """Members of the state struct for the coupling part (template text of
    ``state_fields.h``)."""
    return sections("state_fields.h")["pid" if kind in ("pid", "fuzzy") else kind]


def safety_fields_c() -> str:
    """Members of the state struct for the safety layer (template text)."""
    return sections("state_fields.h")["safety"]


#: the templates of each coupling type's ``NAME_step``, in order
_STEP_TEMPLATES = {"pid": ("pid_tail.c", "pid_step.c"), "fuzzy": ("pid_tail.c", "fuzzy_step.c"),
                   "spring_damper": ("spring_damper_step.c",), "none": ("none_step.c",)}


def coupling_step_c(prefix: str, kind: str, mirror_only: bool) -> str:
    """The coupling's ``{prefix}_step`` (and the PID helpers it uses); with
    ``mirror_only`` both signs of x_r evaluate the upper table."""
    text = "".join(template(name) for name in _STEP_TEMPLATES[kind])
    blocks = {"latch_fault": sections("coupling_fault.c")["latch_fault"]} if kind != "none" else {}
    renames = {"tpl_lo_infer": "tpl_up_infer"} if mirror_only else {}
    return fill(text, prefix, blocks=blocks, renames=renames)


# --------------------------------------------------------------------------- safety
def safety_params_c(prefix: str, limits: SafetyLimits, source: str) -> str:
    """``#define`` lines of the safety layer's parameters (``SafetyParam`` slots)."""
    P = prefix.upper()
    p = limits.kernel_params()
    vlim = p[SafetyParam.VELOCITY_LIMIT]
    return "\n".join([
        f"/* safety limits: {source} */",
        f"#define {P}_TORQUE_LIMIT {c_double(p[SafetyParam.TORQUE_LIMIT])}  "
        "/* clamp (N*m) */",
        f"#define {P}_RAMP_TIME {c_double(p[SafetyParam.RAMP_TIME])}  "
        "/* start ramp (s), 0: none */",
        f"#define {P}_VELOCITY_LIMIT {_limit(vlim)}  /* rad/s */",
        f"#define {P}_BRAKE_DAMPING {c_double(p[SafetyParam.BRAKE_DAMPING])}  "
        "/* N*m*s/rad while over-speed is latched */",
        f"#define {P}_WATCHDOG_PERIODS {int(p[SafetyParam.WATCHDOG_PERIODS])}  "
        "/* ticks without a fresh sample that latch WATCHDOG */",
    ]) + "\n"


def safety_c(prefix: str) -> str:
    """``{prefix}_fault``, the safety layer's functions and ``{prefix}_guarded_step``."""
    return fill(template("safety.c"), prefix)

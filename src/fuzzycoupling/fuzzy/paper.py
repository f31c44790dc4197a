"""The paper's fuzzy system (Section 3, Fig. 3, Fig. 4, Table 1).

The paper gives the structure (two inputs Δx and Δẋ with terms NB, NS, Z, PS,
PB of triangular and trapezoidal shape, nine triangular output terms NVB..PVB,
the two rule tables of Fig. 3 and a dead zone of width ``d`` on Z) but not the
breakpoints.  The breakpoints chosen here, on normalized ranges [-1, 1]:

Inputs (both; each forms a Ruspini partition, memberships sum to 1 everywhere)

====  ==========  =============================  ==========================================
term  shape       breakpoints                     why
====  ==========  =============================  ==========================================
NB    trapezoid   (-1, -1, -0.75, -0.5)           saturates: the outer quarter reads "big"
NS    triangle    (-0.75, -0.5, -d/2)             peak mid-way; meets Z's flat top at -d/2
Z     dead zone   (-0.5, -d/2, d/2, 0.5)          flat top of width d (Fig. 4)
PS    triangle    (d/2, 0.5, 0.75)                mirror of NS
PB    trapezoid   (0.5, 0.75, 1, 1)               mirror of NB
====  ==========  =============================  ==========================================

Because NS and PS end exactly where Z's flat top begins, an input inside the dead
zone ``|u| <= d/2`` has membership 1 in Z and 0 in every other term.  With both
inputs there, only the rule (Z, Z) -> Z fires, and the output is exactly 0 (the
centroid of the symmetric Z output set), so δ = 1 + f = 1 exactly and the
coupling reduces to the constant PID coupling of eq. (3).

Output (f in [-1, 1]): nine triangles of half-width 0.25 with peaks evenly
spaced at -1, -0.75, ..., 1 (NVB, NB, NM, NS, Z, PS, PM, PB, PVB).  The end
triangles NVB and PVB reach 0.25 past the range; as in MATLAB, only the part
inside the range counts, so a fully fired NVB alone gives its clipped centroid.

Operators: AND = min, implication = min, aggregation = max, exact centroid; no
rule firing (impossible with these complete partitions, but defined) gives 0.
"""

from __future__ import annotations

import math

from fuzzycoupling.fuzzy.engine import Compat, Engine
from fuzzycoupling.fuzzy.membership import DeadZone, Trapezoid, Triangle
from fuzzycoupling.fuzzy.rule import rule_table
from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable
from fuzzycoupling.validate import invalid

__all__ = [
    "INPUT_TERMS",
    "OUTPUT_TERMS",
    "RULES_NEGATIVE_REFERENCE",
    "RULES_POSITIVE_REFERENCE",
    "paper_engine",
]

INPUT_TERMS = ("NB", "NS", "Z", "PS", "PB")
OUTPUT_TERMS = ("NVB", "NB", "NM", "NS", "Z", "PS", "PM", "PB", "PVB")

#: Fig. 3, upper table (x_r > 0): rows Δx = NB..PB, columns Δẋ = NB..PB.
RULES_POSITIVE_REFERENCE: tuple[tuple[str, ...], ...] = (
    ("NVB", "NB", "NM", "NS", "Z"),
    ("NB", "NM", "NS", "Z", "PS"),
    ("NM", "NS", "Z", "PS", "PM"),
    ("NS", "Z", "PS", "PM", "PB"),
    ("Z", "PS", "PM", "PB", "PVB"),
)

#: Fig. 3, lower table (x_r < 0).
RULES_NEGATIVE_REFERENCE: tuple[tuple[str, ...], ...] = (
    ("PVB", "PB", "PM", "PS", "Z"),
    ("PB", "PM", "PS", "Z", "NS"),
    ("PM", "PS", "Z", "NS", "NM"),
    ("PS", "Z", "NS", "NM", "NB"),
    ("Z", "NS", "NM", "NB", "NVB"),
)


def _input(name: str, dead_zone: float) -> InputVariable:
    h = 0.5 * dead_zone
    return InputVariable(
        name,
        (-1.0, 1.0),
        (
            Trapezoid("NB", -1.0, -1.0, -0.75, -0.5),
            Triangle("NS", -0.75, -0.5, -h),
            DeadZone("Z", dead_zone, half_support=0.5),
            Triangle("PS", h, 0.5, 0.75),
            Trapezoid("PB", 0.5, 0.75, 1.0, 1.0),
        ),
    )


def _dead_zones(dead_zone: float | tuple[float, float]) -> tuple[float, float]:
    pair = dead_zone if isinstance(dead_zone, tuple) else (dead_zone, dead_zone)
    if len(pair) != 2:
        raise invalid("dead_zone", dead_zone, "a number or a pair (error, rate)")
    out = []
    for label, d in zip(("error", "rate"), pair, strict=True):
        try:
            v = float(d)
        except (TypeError, ValueError):
            raise invalid(f"dead_zone ({label})", d, "a number", TypeError) from None
        if not (math.isfinite(v) and 0.0 <= v < 1.0):
            raise invalid(f"dead_zone ({label})", d,
                          "in [0, 1) (a width on the normalized range [-1, 1])")
        out.append(v)
    return out[0], out[1]


def paper_engine(dead_zone: float | tuple[float, float] = 0.1, *, reference_sign: int = 1,
                 compat: Compat = "exact") -> Engine:
    """The fuzzy system f(Δx, Δẋ) of Section 3 (eq. 4): δ = 1 + f.

    Parameters
    ----------
    dead_zone
        Width d of Z's flat top on the normalized inputs (Fig. 4), 0 <= d < 1; a
        pair sets the error and rate dead zones separately ("in general, the dead
        zone width can be different").
    reference_sign
        +1 for Fig. 3's upper table (x_r > 0), -1 for the lower table (x_r < 0).
    compat
        The evaluation mode (:class:`~fuzzycoupling.fuzzy.engine.Engine`): ``"exact"``,
        or ``"matlab"`` as MATLAB's ``evalfis`` would (101-point centroid).
    """
    if reference_sign not in (1, -1):
        raise invalid("reference_sign", reference_sign, "+1 or -1")
    d_e, d_de = _dead_zones(dead_zone)
    e = _input("displacement_error", d_e)
    de = _input("displacement_error_rate", d_de)
    peaks = [-1.0 + 0.25 * i for i in range(9)]
    out = OutputVariable(
        "set_point_weight",
        (-1.0, 1.0),
        tuple(Triangle(n, p - 0.25, p, p + 0.25) for n, p in zip(OUTPUT_TERMS, peaks,
                                                                    strict=True)),
        default=0.0,
    )
    table = RULES_POSITIVE_REFERENCE if reference_sign > 0 else RULES_NEGATIVE_REFERENCE
    return Engine(
        inputs=(e, de),
        outputs=(out,),
        rules=rule_table(table, (e, de), out),
        name="fuzzy_virtual_coupling" + ("" if reference_sign > 0 else "_negative_reference"),
        type="mamdani",
        and_method="min",
        or_method="max",
        implication="min",
        aggregation="max",
        defuzzifier="centroid",
        compat=compat,
    )

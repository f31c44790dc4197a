"""Accuracy of exact Mamdani inference against independent references.

Two references, both written here and sharing no code with the kernel:

* **exact** — the aggregated output membership is evaluated pointwise from its
  definition (plain numpy formulas for the terms, operators and aggregation) and
  integrated by Gauss-Legendre quadrature on segments cut at *every* kink: term
  vertices, clip points of min implication and, for max aggregation, every
  crossing of two implied sets.  On each segment the aggregated set is a
  polynomial of known degree (1 for max/sum, at most the number of implied sets
  for probor), and an n-point Gauss-Legendre rule is exact up to degree 2n - 1,
  so the reference is exact up to rounding (~1e-14).  The test asserts 1e-9.
  The reference checks itself: for max/sum it verifies linearity at every
  segment midpoint (proof that no kink was missed), and a few points are
  re-integrated by ``scipy.integrate.quad``.
* **scikit-fuzzy** — the aggregated set sampled on a 2,001-point output universe
  (``skfuzzy.defuzz``), and the paper system through
  ``skfuzzy.control.ControlSystemSimulation``.  skfuzzy integrates the
  piecewise-linear interpolant of its samples exactly, so its only error is the
  interpolant missing kinks between samples; for each point that error is
  bounded below (:func:`skfuzzy_centroid_bound`), typically ~1e-7 and never near
  1e-5.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
import skfuzzy
from numpy.typing import NDArray
from scipy import integrate

from fuzzycoupling.fuzzy import (
    DeadZone,
    Engine,
    InputVariable,
    OutputVariable,
    Rule,
    Term,
    Trapezoid,
    Triangle,
    paper_engine,
)

Array = NDArray[np.float64]

EXACT_TOL = 1e-9
SKFUZZY_TOL = 1e-5
SKFUZZY_SAMPLES = 2001


# --------------------------------------------------------------------------- reference terms
def ref_membership(term: Term, x: Array) -> Array:
    """MATLAB ``trimf``/``trapmf`` written from their definitions (not the kernel's code)."""
    x = np.asarray(x, dtype=np.float64)
    if isinstance(term, Triangle):
        a, b, c = term.a, term.b, term.c
        with np.errstate(divide="ignore", invalid="ignore"):
            up = np.where((a < x) & (x < b), (x - a) / (b - a), 0.0)
            down = np.where((b < x) & (x < c), (c - x) / (c - b), 0.0)
        return np.where(x == b, 1.0, up + down)
    if isinstance(term, Trapezoid):  # DeadZone is a Trapezoid
        a, b, c, d = term.a, term.b, term.c, term.d
        with np.errstate(divide="ignore", invalid="ignore"):
            left = np.where(x >= b, 1.0, (x - a) / (b - a))
            right = np.where(x <= c, 1.0, (d - x) / (d - c))
        return np.where((x < a) | (x > d), 0.0, np.minimum(left, right))
    raise TypeError(f"reference has no formula for {type(term).__name__}")


def firing_strengths(engine: Engine, X: Array) -> Array:
    """(N, R) rule firing strengths, inputs clamped to their ranges (exact mode)."""
    mus = []
    for i, var in enumerate(engine.inputs):
        xi = np.clip(X[:, i], *var.range)
        mus.append(np.stack([ref_membership(t, xi) for t in var.terms], axis=1))
    cols = []
    for rule in engine.rules:
        parts = []
        for i, idx in enumerate(rule.antecedent):
            if idx == 0:
                continue
            m = mus[i][:, abs(idx) - 1]
            parts.append(1.0 - m if idx < 0 else m)
        acc = parts[0]
        for m in parts[1:]:
            if rule.connective == "and":
                acc = np.minimum(acc, m) if engine.and_method == "min" else acc * m
            else:
                acc = np.maximum(acc, m) if engine.or_method == "max" else acc + m - acc * m
        cols.append(acc * rule.weight)
    return np.stack(cols, axis=1)


@dataclass(frozen=True)
class ImpliedSets:
    """The implied output sets of one output for a batch: set ``j`` is
    ``imp(alpha[:, j], mf_j)`` with ``mf_j = terms[j]`` (or ``1 - terms[j]``)."""

    terms: tuple[Term, ...]
    negated: tuple[bool, ...]
    alpha: Array  # (N, J)
    implication: str
    aggregation: str

    def values(self, y: Array) -> Array:
        """Aggregated membership at ``y`` of shape (N, ...)."""
        out = np.zeros_like(y)
        for j in range(len(self.terms)):
            s = self.set_value(j, y)
            if self.aggregation == "max":
                out = np.maximum(out, s)
            elif self.aggregation == "sum":
                out = out + s
            else:
                out = out + s - out * s
        return out

    def set_value(self, j: int, y: Array) -> Array:
        mf = ref_membership(self.terms[j], y)
        if self.negated[j]:
            mf = 1.0 - mf
        a = self.alpha[:, j].reshape((-1,) + (1,) * (y.ndim - 1))
        return np.minimum(a, mf) if self.implication == "min" else a * mf


def implied_sets(engine: Engine, X: Array, output: int = 0) -> ImpliedSets:
    """Implied sets of ``engine.outputs[output]`` at the rows of ``X``.

    Under max aggregation (and sum of product-implied sets) the rules driving the
    same term merge into one set (max resp. sum of their strengths): an identity of
    the operators, which keeps the crossing search small.
    """
    alpha = firing_strengths(engine, X)
    out = engine.outputs[output]
    cons = [r.consequent[output] for r in engine.rules]
    mergeable = engine.aggregation == "max" or (
        engine.aggregation == "sum" and engine.implication == "prod")
    terms: list[Term] = []
    neg: list[bool] = []
    cols: list[Array] = []
    if mergeable:
        for key in sorted({c for c in cons if c != 0}):
            rs = [r for r, c in enumerate(cons) if c == key]
            a = alpha[:, rs]
            cols.append(a.max(axis=1) if engine.aggregation == "max" else a.sum(axis=1))
            terms.append(out.terms[abs(key) - 1])
            neg.append(key < 0)
    else:
        for r, c in enumerate(cons):
            if c != 0:
                cols.append(alpha[:, r])
                terms.append(out.terms[abs(c) - 1])
                neg.append(c < 0)
    return ImpliedSets(tuple(terms), tuple(neg), np.stack(cols, axis=1),
                       engine.implication, engine.aggregation)


# --------------------------------------------------------------------------- reference segments
def _compact_sort(nodes: Array, valid: NDArray[np.bool_], fill: float) -> Array:
    """Sort each row's valid entries, drop columns that are invalid in every row."""
    keyed = np.where(valid, nodes, np.inf)
    keyed.sort(axis=1)
    keep = int(np.isfinite(keyed).sum(axis=1).max())
    return np.where(np.isfinite(keyed[:, :keep]), keyed[:, :keep], fill)


@dataclass(frozen=True)
class Segments:
    """Per row, sorted cut points ``nodes`` (N, M) of ``[lo, hi]``; on each segment
    the aggregated set is a polynomial of degree <= ``degree``."""

    sets: ImpliedSets
    nodes: Array
    degree: int
    lo: float
    hi: float

    @property
    def gl_order(self) -> int:
        # y * mu has degree degree + 1; n points are exact to degree 2n - 1
        return self.degree // 2 + 2

    def integrals(self, u: Array, v: Array) -> tuple[Array, Array]:
        """Integrals of mu and y*mu over [u, v] (each inside one segment), any shape."""
        x, w = np.polynomial.legendre.leggauss(self.gl_order)
        mid = 0.5 * (u + v)
        half = 0.5 * (v - u)
        y = mid[..., None] + half[..., None] * x
        g = self.sets.values(y.reshape(y.shape[0], -1)).reshape(y.shape)
        return half * (g @ w), half * ((g * y) @ w)

    def one_sided(self) -> tuple[Array, Array]:
        """Values at u+ and v- of each (linear) segment, by extrapolating interior
        points: the right limits at a vertical edge, never the value on it."""
        u, v = self.nodes[:, :-1], self.nodes[:, 1:]
        q1 = self.sets.values(u + 0.25 * (v - u))
        q3 = self.sets.values(u + 0.75 * (v - u))
        return 1.5 * q1 - 0.5 * q3, 1.5 * q3 - 0.5 * q1


def segments(engine: Engine, sets: ImpliedSets) -> Segments:
    lo, hi = engine.outputs[0].range
    n = sets.alpha.shape[0]
    fixed = {lo, hi} | ({0.0} if lo < 0.0 < hi else set())
    cuts: list[Array] = []
    for j, t in enumerate(sets.terms):
        fixed.update(t.vertices())
        if sets.implication == "min":
            level = 1.0 - sets.alpha[:, j] if sets.negated[j] else sets.alpha[:, j]
            p = t.vertices()
            if isinstance(t, Triangle):
                p = (t.a, t.b, t.b, t.c)
            cuts.append(p[0] + level * (p[1] - p[0]))  # rising flank
            cuts.append(p[3] - level * (p[3] - p[2]))  # falling flank
    base = np.array(sorted(x for x in fixed if lo <= x <= hi))
    nodes = np.concatenate([np.broadcast_to(base, (n, base.size))]
                           + [c[:, None] for c in cuts], axis=1)
    nodes = _compact_sort(nodes, (nodes >= lo) & (nodes <= hi), hi)
    if sets.aggregation == "max":
        nodes = _with_crossings(sets, nodes, hi)
    degree = len(sets.terms) if sets.aggregation == "probor" else 1
    return Segments(sets, nodes, degree, lo, hi)


def _with_crossings(sets: ImpliedSets, nodes: Array, hi: float) -> Array:
    """Add every crossing of two implied sets (each linear between the nodes)."""
    u, v = nodes[:, :-1], nodes[:, 1:]
    q1 = u + 0.25 * (v - u)
    q3 = u + 0.75 * (v - u)
    s1 = [sets.set_value(j, q1) for j in range(len(sets.terms))]
    s3 = [sets.set_value(j, q3) for j in range(len(sets.terms))]
    extra = []
    for j in range(len(sets.terms)):
        for k in range(j + 1, len(sets.terms)):
            d1 = s1[j] - s1[k]
            d3 = s3[j] - s3[k]
            with np.errstate(divide="ignore", invalid="ignore"):
                x = q1 + d1 / (d1 - d3) * (q3 - q1)
            extra.append(np.where((d1 != d3) & (x > u) & (x < v), x, np.nan))
    allx = np.concatenate([nodes, *extra], axis=1)
    return _compact_sort(allx, np.isfinite(allx), hi)


# --------------------------------------------------------------------------- reference defuzzifiers
@dataclass(frozen=True)
class Reference:
    seg: Segments
    area: Array  # (N, M-1) per segment
    moment: Array

    @property
    def total(self) -> Array:
        return np.asarray(self.area.sum(axis=1), dtype=np.float64)

    def centroid(self, default: float) -> Array:
        a = self.total
        with np.errstate(invalid="ignore", divide="ignore"):
            c = self.moment.sum(axis=1) / a
        return np.where(a > 0.0, c, default)

    def bisector(self, default: float) -> Array:
        """Leftmost y with integral_lo^y mu = area / 2 (bisection inside its segment)."""
        a = self.total
        cum = np.cumsum(self.area, axis=1)
        need_total = 0.5 * a
        k = np.argmax(cum >= need_total[:, None], axis=1)
        rows = np.arange(a.size)
        before = np.where(k > 0, cum[rows, np.maximum(k - 1, 0)], 0.0)
        need = need_total - before
        left = self.seg.nodes[rows, k]
        right = self.seg.nodes[rows, k + 1]
        a_lo, b_hi = left.copy(), right.copy()
        for _ in range(64):
            c = 0.5 * (a_lo + b_hi)
            part, _ = self.seg.integrals(left[:, None], c[:, None])
            below = part[:, 0] < need
            a_lo = np.where(below, c, a_lo)
            b_hi = np.where(below, b_hi, c)
        return np.where(a > 0.0, 0.5 * (a_lo + b_hi), default)

    def maxima(self, method: str, default: float) -> Array:
        """MOM (centroid of the plateaus, else mean of isolated maxima), SOM, LOM.
        Linear segments only (max/sum aggregation)."""
        assert self.seg.degree == 1
        gu, gv = self.seg.one_sided()
        u, v = self.seg.nodes[:, :-1], self.seg.nodes[:, 1:]
        width = v - u
        gu = np.where(width > 0, gu, -1.0)
        gv = np.where(width > 0, gv, -1.0)
        best = np.maximum(gu.max(axis=1), gv.max(axis=1))
        tol = 1e-12 * best[:, None]
        atu = gu >= best[:, None] - tol
        atv = gv >= best[:, None] - tol
        plate = atu & atv
        if method == "som":
            pts = np.where(atu, u, np.where(atv, v, np.inf))
            res = pts.min(axis=1)
        elif method == "lom":
            pts = np.where(atv, v, np.where(atu, u, -np.inf))
            res = pts.max(axis=1)
        else:
            plen = np.where(plate, width, 0.0).sum(axis=1)
            pmom = np.where(plate, 0.5 * (u + v) * width, 0.0).sum(axis=1)
            res = np.empty(best.size)
            for n in range(best.size):
                if plen[n] > 0.0:
                    res[n] = pmom[n] / plen[n]
                else:
                    pts = np.unique(np.concatenate([u[n][atu[n]], v[n][atv[n]]]))
                    res[n] = pts.mean()
        return np.where(best > 0.0, res, default)

    def defuzzify(self, method: str, default: float) -> Array:
        if method == "centroid":
            return self.centroid(default)
        if method == "bisector":
            return self.bisector(default)
        return self.maxima(method, default)


def reference(engine: Engine, X: Array, chunk: int = 2000) -> list[Reference]:
    out = []
    for s in range(0, X.shape[0], chunk):
        sets = implied_sets(engine, X[s: s + chunk])
        seg = segments(engine, sets)
        area, moment = seg.integrals(seg.nodes[:, :-1], seg.nodes[:, 1:])
        out.append(Reference(seg, area, moment))
    return out


def reference_output(engine: Engine, X: Array, method: str) -> Array:
    default = engine.outputs[0].default_value
    return np.concatenate([r.defuzzify(method, default) for r in reference(engine, X)])


# --------------------------------------------------------------------------- test systems
def _partition(rng: np.random.Generator, name: str, lo: float, hi: float, n_terms: int,
               dead_zone: float) -> InputVariable:
    """Overlapping terms with random breakpoints: shoulders with vertical outer edges
    beyond the range, triangles, and a dead-zone Z in the middle."""
    width = hi - lo
    knots = np.sort(lo + width * (np.arange(n_terms) + rng.uniform(0.2, 0.8, n_terms)) / n_terms)
    spread = width / n_terms
    mid = n_terms // 2
    terms: list[Term] = []
    for i, k in enumerate(knots):
        left = k - spread * rng.uniform(0.8, 1.6)
        right = k + spread * rng.uniform(0.8, 1.6)
        if i == 0:
            terms.append(Trapezoid(f"T{i}", lo - 1.0, lo - 1.0, k, right))
        elif i == n_terms - 1:
            terms.append(Trapezoid(f"T{i}", left, k, hi + 1.0, hi + 1.0))
        elif i == mid:
            half = spread * rng.uniform(0.9, 1.5)
            terms.append(DeadZone(f"T{i}", dead_zone * half, half_support=half, center=k))
        else:
            terms.append(Triangle(f"T{i}", left, k, right))
    return InputVariable(name, (lo, hi), tuple(terms))


def _output(rng: np.random.Generator, lo: float, hi: float, n_terms: int,
            vertical_edges: bool = False) -> OutputVariable:
    """Overlapping output triangles/trapezoids; the outer ones reach past the range."""
    width = hi - lo
    peaks = lo + width * np.sort(rng.uniform(0.0, 1.0, n_terms))
    peaks[0], peaks[-1] = lo + 0.02 * width, hi - 0.03 * width
    terms: list[Term] = []
    for i, p in enumerate(peaks):
        left = p - width * rng.uniform(0.1, 0.35)
        right = p + width * rng.uniform(0.1, 0.35)
        if vertical_edges and i == 1:
            terms.append(Trapezoid(f"O{i}", p, p, p + 0.05 * width, right))
        elif vertical_edges and i == 2:
            terms.append(Triangle(f"O{i}", left, p, p))
        elif i % 3 == 1:
            terms.append(Trapezoid(f"O{i}", left, p, p + 0.1 * width, right + 0.1 * width))
        else:
            terms.append(Triangle(f"O{i}", left, p, right))
    return OutputVariable("y", (lo, hi), tuple(terms), default=lo + 0.37 * width)


def _table_rules(rng: np.random.Generator, n1: int, n2: int, n_out: int) -> list[Rule]:
    return [Rule((i + 1, j + 1), (int(rng.integers(1, n_out + 1)),))
            for i in range(n1) for j in range(n2)]


def system_a() -> Engine:
    """5x5 table, min/max, asymmetric ranges, 7 output terms."""
    rng = np.random.default_rng(11)
    e = _partition(rng, "e", -2.0, 1.5, 5, 0.3)
    de = _partition(rng, "de", -1.0, 3.0, 5, 0.5)
    out = _output(rng, -1.5, 2.5, 7)
    return Engine((e, de), (out,), tuple(_table_rules(rng, 5, 5, 7)), name="system_a")


def system_b() -> Engine:
    """7x5 table with weights, prod AND, prod implication, output range excludes 0."""
    rng = np.random.default_rng(22)
    e = _partition(rng, "e", -1.0, 1.0, 7, 0.2)
    de = _partition(rng, "de", 0.0, 4.0, 5, 0.4)
    out = _output(rng, 0.5, 4.0, 6)
    rules = [Rule(r.antecedent, r.consequent, weight=float(rng.uniform(0.3, 1.0)))
             for r in _table_rules(rng, 7, 5, 6)]
    return Engine((e, de), (out,), tuple(rules), name="system_b", and_method="prod",
                  implication="prod")


def system_c() -> Engine:
    """3 inputs: AND/OR rules (probor OR), NOT, don't-care, a NOT consequent."""
    rng = np.random.default_rng(33)
    e = _partition(rng, "e", -1.0, 1.0, 5, 0.25)
    de = _partition(rng, "de", -2.0, 2.0, 3, 0.3)
    u = _partition(rng, "u", 0.0, 1.0, 3, 0.0)
    out = _output(rng, -3.0, 3.0, 5)
    rules = []
    for _ in range(14):
        ante = tuple(int(rng.integers(-n, n + 1)) for n in (5, 3, 3))
        if not any(ante):
            ante = (3, 0, 0)
        rules.append(Rule(ante, (int(rng.integers(1, 6)),), weight=float(rng.uniform(0.5, 1)),
                          connective="or" if rng.uniform() < 0.4 else "and"))
    rules.append(Rule((3, 2, 0), (-3,), weight=0.4))
    rules += [Rule((i, 0, 0), (i,)) for i in range(1, 6)]  # every e fires something
    return Engine((e, de, u), (out,), tuple(rules), name="system_c", or_method="probor")


def system_d() -> Engine:
    """5x3 table, vertical edges inside the output range (a jump of the aggregated set)."""
    rng = np.random.default_rng(44)
    e = _partition(rng, "e", -1.0, 1.0, 5, 0.4)
    de = _partition(rng, "de", -1.0, 1.0, 3, 0.2)
    out = _output(rng, -1.0, 1.0, 6, vertical_edges=True)
    return Engine((e, de), (out,), tuple(_table_rules(rng, 5, 3, 6)), name="system_d")


SYSTEMS: dict[str, Callable[[], Engine]] = {
    "paper": lambda: paper_engine(0.1),
    "paper_neg": lambda: paper_engine((0.2, 0.05), reference_sign=-1),
    "a": system_a,
    "b": system_b,
    "c": system_c,
    "d": system_d,
}

# (system, implication, aggregation, defuzzifiers)
CASES = [
    ("paper", "min", "max", ("centroid", "bisector", "mom", "som", "lom")),
    ("paper_neg", "min", "max", ("centroid",)),
    ("paper", "prod", "sum", ("centroid", "bisector")),
    ("a", "min", "max", ("centroid", "bisector", "mom", "som", "lom")),
    ("a", "min", "sum", ("centroid", "bisector", "mom")),
    ("a", "prod", "probor", ("centroid", "bisector")),
    ("b", "prod", "sum", ("centroid", "bisector", "mom")),
    ("b", "prod", "max", ("centroid", "mom", "som", "lom")),
    ("c", "min", "probor", ("centroid", "bisector")),
    ("c", "min", "max", ("centroid", "mom")),
    ("d", "min", "max", ("centroid", "bisector", "som", "lom")),
    ("d", "prod", "sum", ("centroid",)),
]


def engine_for(system: str, implication: str, aggregation: str) -> Engine:
    return SYSTEMS[system]().with_options(implication=implication, aggregation=aggregation)


def evaluation_points(engine: Engine, seed: int = 2024) -> Array:
    """A 101 x 101 grid over the first two ranges, then 10,000 random points drawn
    10 % beyond every range (so clamping is exercised)."""
    rng = np.random.default_rng(seed)
    (lo0, hi0), (lo1, hi1) = engine.inputs[0].range, engine.inputs[1].range
    g0, g1 = np.meshgrid(np.linspace(lo0, hi0, 101), np.linspace(lo1, hi1, 101))
    rest = [np.full(g0.size, 0.5 * sum(v.range)) for v in engine.inputs[2:]]
    grid = np.column_stack([g0.ravel(), g1.ravel(), *rest])
    rand = np.column_stack([
        rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), 10_000)
        for lo, hi in (v.range for v in engine.inputs)])
    return np.vstack([grid, rand])


# --------------------------------------------------------------------------- exact reference
@pytest.mark.parametrize(("system", "implication", "aggregation", "methods"), CASES,
                         ids=[f"{c[0]}-{c[1]}-{c[2]}" for c in CASES])
def test_matches_exact_reference(system: str, implication: str, aggregation: str,
                                 methods: tuple[str, ...]) -> None:
    engine = engine_for(system, implication, aggregation)
    X = evaluation_points(engine)
    refs = reference(engine, X)
    default = engine.outputs[0].default_value
    for method in methods:
        ours = engine.with_options(defuzzifier=method).evaluate_rows(X)[:, 0]
        ref = np.concatenate([r.defuzzify(method, default) for r in refs])
        err = np.abs(ours - ref)
        worst = int(np.argmax(err))
        assert err[worst] <= EXACT_TOL, (
            f"{method}: |ours - reference| = {err[worst]:.3e} at x = {X[worst].tolist()} "
            f"(ours {ours[worst]!r}, reference {ref[worst]!r})")


@pytest.mark.parametrize("system", ["paper", "a", "b", "c", "d"])
def test_reference_has_every_kink(system: str) -> None:
    """Self-check of the reference: with max/sum aggregation it is linear on every
    segment (the midpoint value is the mean of the quarter-point extrapolations)."""
    for aggregation in ("max", "sum"):
        engine = engine_for(system, "min", aggregation)
        seg = reference(engine, evaluation_points(engine)[::7])[0].seg
        u, v = seg.nodes[:, :-1], seg.nodes[:, 1:]
        gu, gv = seg.one_sided()
        mid = seg.sets.values(0.5 * (u + v))
        assert np.max(np.abs(mid - 0.5 * (gu + gv))) <= 1e-13


@pytest.mark.parametrize(("system", "implication", "aggregation"),
                         [("a", "min", "max"), ("a", "prod", "probor"), ("c", "min", "probor"),
                          ("d", "min", "max")])
def test_reference_agrees_with_quad(system: str, implication: str, aggregation: str) -> None:
    """Self-check of the reference against scipy's adaptive quadrature (breakpoints given)."""
    engine = engine_for(system, implication, aggregation)
    X = evaluation_points(engine)[::2003]
    ref = reference(engine, X)[0]
    lo, hi = engine.outputs[0].range
    for n in range(X.shape[0]):
        sets = implied_sets(engine, X[n: n + 1])

        def mu(y: float, s: ImpliedSets = sets) -> float:
            return float(s.values(np.array([[y]]))[0, 0])

        pts = [p for p in ref.seg.nodes[n] if lo < p < hi]
        area = integrate.quad(mu, lo, hi, points=pts, limit=500, epsabs=1e-13)[0]
        moment = integrate.quad(lambda y: y * mu(y), lo, hi, points=pts, limit=500,
                                epsabs=1e-13)[0]
        assert abs(ref.total[n] - area) <= 1e-11
        assert abs(ref.moment[n].sum() - moment) <= 1e-11


# --------------------------------------------------------------------------- scikit-fuzzy
def skfuzzy_aggregate(engine: Engine, X: Array) -> tuple[Array, Array]:
    """skfuzzy's view: memberships of the inputs from ``trimf``/``trapmf`` at the
    (clamped) input, the output sets sampled on the 2,001-point universe."""
    lo, hi = engine.outputs[0].range
    universe = np.linspace(lo, hi, SKFUZZY_SAMPLES)
    mus = []
    for i, var in enumerate(engine.inputs):
        xi = np.clip(X[:, i], *var.range)
        mus.append(np.stack([_skfuzzy_mf(t, xi) for t in var.terms], axis=1))
    agg = np.zeros((X.shape[0], universe.size))
    term_mf = [_skfuzzy_mf(t, universe) for t in engine.outputs[0].terms]
    for rule in engine.rules:
        parts = [1.0 - mus[i][:, -idx - 1] if idx < 0 else mus[i][:, idx - 1]
                 for i, idx in enumerate(rule.antecedent) if idx != 0]
        alpha = parts[0]
        for m in parts[1:]:
            if rule.connective == "and":
                alpha = np.fmin(alpha, m) if engine.and_method == "min" else alpha * m
            else:
                alpha = np.fmax(alpha, m) if engine.or_method == "max" else alpha + m - alpha * m
        alpha = alpha[:, None] * rule.weight
        c = rule.consequent[0]
        mf = 1.0 - term_mf[-c - 1] if c < 0 else term_mf[c - 1]
        s = np.fmin(alpha, mf) if engine.implication == "min" else alpha * mf
        if engine.aggregation == "max":
            agg = np.fmax(agg, s)
        elif engine.aggregation == "sum":
            agg = agg + s
        else:
            agg = agg + s - agg * s
    return universe, agg


def _skfuzzy_mf(term: Term, x: Array) -> Array:
    if isinstance(term, Triangle):
        return np.asarray(skfuzzy.trimf(x, [term.a, term.b, term.c]), dtype=np.float64)
    if isinstance(term, Trapezoid):
        return np.asarray(skfuzzy.trapmf(x, [term.a, term.b, term.c, term.d]),
                          dtype=np.float64)
    raise TypeError(type(term).__name__)


def skfuzzy_centroid_bound(ref: Reference, centroid: Array, h: float) -> Array:
    """Bound on skfuzzy's centroid error at each point.

    skfuzzy integrates the piecewise-linear interpolant of its samples exactly.  A
    kink at y_k with slope jump ds_k inside a sample cell of width h makes the
    interpolant differ from the set by a triangle of area da_k <= |ds_k| h^2 / 8
    whose moment is within h of y_k da_k; the centroid then moves by at most
    sum_k (|y_k - c| + h) da_k / (A - sum_k da_k).
    """
    gu, gv = ref.seg.one_sided()
    nodes = ref.seg.nodes
    out = np.empty(nodes.shape[0])
    for n in range(nodes.shape[0]):
        u, v = nodes[n, :-1], nodes[n, 1:]
        real = v - u > 1e-12
        slope = (gv[n][real] - gu[n][real]) / (v[real] - u[real])
        yk = u[real][1:]  # the node between consecutive real segments
        da = np.abs(np.diff(slope)) * h * h / 8.0
        dm = (np.abs(yk - centroid[n]) + h) * da
        out[n] = dm.sum() / (ref.total[n] - da.sum())
    return out + 1e-12


SKFUZZY_CASES = [
    ("paper", "min", "max"), ("paper", "prod", "sum"), ("a", "min", "max"),
    ("a", "min", "sum"), ("a", "prod", "probor"), ("b", "prod", "sum"), ("b", "prod", "max"),
    ("c", "min", "max"), ("c", "min", "probor"),
]


@pytest.mark.parametrize(("system", "implication", "aggregation"), SKFUZZY_CASES,
                         ids=[f"{c[0]}-{c[1]}-{c[2]}" for c in SKFUZZY_CASES])
def test_matches_skfuzzy_defuzz(system: str, implication: str, aggregation: str) -> None:
    """Centroid within the per-point discretization bound of skfuzzy and within 1e-5;
    Under min implication and max aggregation, SOM/LOM within one sample spacing h
    (the maximal set is a union of plateaus at a firing strength, sampled exactly).
    Under prod implication the maxima are isolated peaks that samples miss by up to
    slope * h in height, so two peaks of nearly equal height can swap: not compared.

    skfuzzy's MOM is the mean of the samples on the maximal set: with several
    plateaus each one's sample count is off by up to one, so its error is not
    bounded by h; MOM is checked against the exact reference instead.
    """
    engine = engine_for(system, implication, aggregation)
    X = evaluation_points(engine)[::20]  # 1,011 points: skfuzzy.defuzz is a Python loop
    universe, agg = skfuzzy_aggregate(engine, X)
    h = float(universe[1] - universe[0])
    ours = engine.evaluate_rows(X)[:, 0]
    sk = np.array([skfuzzy.defuzz(universe, agg[n], "centroid") for n in range(X.shape[0])])
    ref = reference(engine, X, chunk=X.shape[0])[0]
    bound = skfuzzy_centroid_bound(ref, ours, h) if ref.seg.degree == 1 else None
    diff = np.abs(ours - sk)
    assert diff.max() <= SKFUZZY_TOL
    if bound is not None:
        assert np.all(diff <= bound), float(np.max(diff - bound))
    if aggregation == "max" and implication == "min":
        for method in ("som", "lom"):
            ours_m = engine.with_options(defuzzifier=method).evaluate_rows(X)[:, 0]
            sk_m = np.array([skfuzzy.defuzz(universe, agg[n], method)
                             for n in range(X.shape[0])])
            assert np.max(np.abs(ours_m - sk_m)) <= h * (1 + 1e-9), method


class _NumpyOutByKeyword:
    """numpy as ``skfuzzy.control`` sees it, except that ``maximum``/``minimum`` take
    ``out`` as a third positional argument and pass it on by keyword.

    scikit-fuzzy 0.5 calls ``np.maximum(a, b, out)``; numpy 2.4 deprecates ``out`` given
    positionally (a ``DeprecationWarning`` at every aggregation) and a later numpy drops
    it.  The oracle's arithmetic is unchanged: the same ufunc, the same ``out``.
    """

    def __getattr__(self, name: str) -> Any:
        return getattr(np, name)

    @staticmethod
    def maximum(a: Any, b: Any, out: Any = None, **kwargs: Any) -> Any:
        return np.maximum(a, b, out=out, **kwargs)

    @staticmethod
    def minimum(a: Any, b: Any, out: Any = None, **kwargs: Any) -> Any:
        return np.minimum(a, b, out=out, **kwargs)


def skfuzzy_paper_simulation(engine: Engine, monkeypatch: pytest.MonkeyPatch) -> Any:
    """The paper's 5x5 system as a ``skfuzzy.control.ControlSystemSimulation`` with
    2,001-point universes (every input breakpoint is a sample, so skfuzzy's input
    interpolation is exact; it inserts the clip points into the output universe)."""
    skctrl = pytest.importorskip("skfuzzy.control")  # needs networkx
    from skfuzzy.control import controlsystem

    monkeypatch.setattr(controlsystem, "np", _NumpyOutByKeyword())
    (e, de), out = engine.inputs, engine.outputs[0]

    def variable(cls: type, var: InputVariable) -> Any:
        u = np.linspace(*var.range, SKFUZZY_SAMPLES)
        fv = cls(u, var.name)
        for t in var.terms:
            fv[t.name] = _skfuzzy_mf(t, u)
        return fv

    ant_e = variable(skctrl.Antecedent, e)
    ant_de = variable(skctrl.Antecedent, de)
    cons = variable(skctrl.Consequent, out)
    rules = [skctrl.Rule(ant_e[e.terms[r.antecedent[0] - 1].name]
                         & ant_de[de.terms[r.antecedent[1] - 1].name],
                         cons[out.terms[r.consequent[0] - 1].name]) for r in engine.rules]
    return skctrl.ControlSystemSimulation(skctrl.ControlSystem(rules))


@pytest.mark.parametrize("reference_sign", [1, -1])
def test_paper_matches_skfuzzy_control(reference_sign: int,
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """ControlSystemSimulation is ~ms a call: an 11 x 11 grid and 150 random points."""
    engine = paper_engine(0.1, reference_sign=reference_sign)
    sim = skfuzzy_paper_simulation(engine, monkeypatch)
    rng = np.random.default_rng(7)
    g = np.linspace(-1.0, 1.0, 11)
    X = np.vstack([np.column_stack([a.ravel() for a in np.meshgrid(g, g)]),
                   rng.uniform(-1.0, 1.0, (150, 2))])
    sk = np.empty(X.shape[0])
    for n, (x0, x1) in enumerate(X):
        sim.input[engine.inputs[0].name] = x0
        sim.input[engine.inputs[1].name] = x1
        sim.compute()
        sk[n] = sim.output[engine.outputs[0].name]
    ours = engine.evaluate_rows(X)[:, 0]
    assert np.max(np.abs(ours - sk)) <= SKFUZZY_TOL

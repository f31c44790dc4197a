"""The kernel's two Mamdani paths, and value oracles for them.

* The one-pass centroid (piecewise-linear sets, max aggregation) against the general
  path (stored pieces) of the same kernel: the same doubles, on random systems.
* Both against exact rational arithmetic (``fractions.Fraction``) where the
  aggregate is a polygon known in closed form; ``test_accuracy.py`` holds the
  reference with every crossing and the scikit-fuzzy comparison.
* The paper's system: mirror symmetry bit for bit and the exact 0 of the dead zone.
* Smooth output sets (Gaussian, bell, sigmoid; adaptive Gauss-Kronrod in the
  kernel) against ``scipy.integrate.quad`` of the aggregate written from the
  definitions; on random systems with crossings, quad integrates between the
  aggregate's kinks located by ``scipy.optimize.brentq`` (centroid and bisector).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from fractions import Fraction

import numpy as np
import pytest
from scipy import integrate, optimize

from fuzzycoupling.fuzzy import Engine, InputVariable, OutputVariable, Rule, paper_engine
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.fuzzy.membership import (
    Bell,
    DiffSigmoid,
    Gaussian,
    ProdSigmoid,
    Sigmoid,
    Term,
    Trapezoid,
    Triangle,
)


def _run(spec: tuple[np.ndarray, np.ndarray], X: np.ndarray) -> np.ndarray:
    Y = np.empty((X.shape[0], 1))
    k.evaluate_into(X, Y, spec[0], spec[1])
    return Y[:, 0]


def _paths(engine: Engine) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    # the one-pass path itself: the Ruspini path (test_ruspini.py), which the paper's
    # output takes by default, is switched off here
    one = k.path_spec(engine.spec.fspec, engine.spec.ispec, one_pass=True, ruspini=False)
    general = k.general_path_spec(*one)
    assert one[1][k.H_ONEPASS] == 1 and general[1][k.H_ONEPASS] == 0
    return one, general


def _random_pl(rng: np.random.Generator, i: int) -> Engine:
    def term(name: str, lo: float, hi: float) -> Triangle | Trapezoid:
        xs = np.sort(rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), 4))
        if rng.random() < 0.2:
            xs[1] = xs[0]  # a vertical edge
        if rng.random() < 0.5:
            return Triangle(name, float(xs[0]), float(xs[1]), float(xs[3]))
        return Trapezoid(name, *(float(v) for v in xs))

    def variable(cls: type[InputVariable], name: str) -> InputVariable:
        lo = float(rng.uniform(-2, 1))
        hi = lo + float(rng.uniform(0.5, 3))
        return cls(name, (lo, hi), tuple(term(f"{name}{j}", lo, hi)
                                         for j in range(int(rng.integers(1, 7)))))

    inputs = tuple(variable(InputVariable, f"x{j}") for j in range(int(rng.integers(1, 4))))
    out = variable(OutputVariable, "y")
    rules = tuple(
        Rule(tuple(int(rng.integers(1, len(v.terms) + 1)) * (1 if rng.random() < 0.85 else -1)
                   for v in inputs),
             (int(rng.integers(1, len(out.terms) + 1)) * (1 if rng.random() < 0.9 else -1),),
             float(rng.choice([1.0, rng.uniform(0.05, 1)])),
             "or" if rng.random() < 0.2 else "and")
        for _ in range(int(rng.integers(1, 15))))
    return Engine(inputs, (out,), rules, name=f"pl{i}",
                  and_method=str(rng.choice(["min", "prod"])),
                  or_method=str(rng.choice(["max", "probor"])),
                  implication=str(rng.choice(["min", "prod"])))


def _rows(engine: Engine, rng: np.random.Generator, n: int) -> np.ndarray:
    cols = []
    for v in engine.inputs:
        lo, hi = v.range
        x = rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), n)
        pick = rng.random(n) < 0.15
        x[pick] = rng.choice([p for t in v.terms for p in t.params], int(pick.sum()))
        cols.append(x)
    return np.stack(cols, axis=1)


def test_one_pass_equals_general_path_bit_for_bit() -> None:
    """80 random systems x 250 rows (vertices, NOT, weights, OR, saturation), and the
    paper's system on a 101 x 101 grid: the one-pass centroid computes the same
    breakpoints, pieces and sums as the general path, so the doubles are equal."""
    rng = np.random.default_rng(31)
    engines = [_random_pl(rng, i) for i in range(80)]
    for engine in [*engines, paper_engine(0.1), paper_engine((0.3, 0.05), reference_sign=-1)]:
        X = _rows(engine, rng, 250)
        if engine.name.startswith("fuzzy"):
            g = np.linspace(-1.1, 1.1, 101)
            X = np.column_stack([a.ravel() for a in np.meshgrid(g, g)])
        one, general = _paths(engine)
        a, b = _run(one, X), _run(general, X)
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), engine.name


def _clipped_polygon(a: Fraction, b: Fraction, c: Fraction, h: Fraction
                     ) -> list[tuple[Fraction, Fraction]]:
    """The triangle (a, b, c) clipped at height h (min implication), as a polygon."""
    return [(a, Fraction(0)), (a + h * (b - a), h), (c - h * (c - b), h), (c, Fraction(0))]


def _polygon_area_moment(pts: list[tuple[Fraction, Fraction]]) -> tuple[Fraction, Fraction]:
    """Exact area and first moment about y = 0 of the region under a polyline."""
    area = Fraction(0)
    moment = Fraction(0)
    for (u, gu), (v, gv) in itertools.pairwise(pts):
        h = v - u
        area += h * (gu + gv) / 2
        moment += h * (gu * (2 * u + v) + gv * (u + 2 * v)) / 6
    return area, moment


@pytest.mark.parametrize("seed", range(6))
def test_disjoint_clipped_sets_match_exact_rational_centroid(seed: int) -> None:
    """Two or three clipped triangles with disjoint supports on dyadic parameters: the
    centroid of the aggregate is a ratio of exact rationals.  The kernel sums ~10
    correctly rounded terms of size <= 1 over a range of width 4, so its error is a
    few units of 2^-52 times 4: bounded here by 1e-14."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 4))
    edges = np.sort(rng.choice(np.arange(-64, 65), 3 * n, replace=False)) / 32.0
    out_terms = tuple(Triangle(f"t{j}", *(float(v) for v in edges[3 * j:3 * j + 3]))
                      for j in range(n))
    levels = [float(v) for v in rng.integers(1, 32, n) / 32.0]
    x = InputVariable("x", (0.0, 1.0), (Trapezoid("all", -1.0, -1.0, 2.0, 2.0),))
    y = OutputVariable("y", (-2.5, 2.5), out_terms)
    rules = tuple(Rule((1,), (j + 1,), w) for j, w in enumerate(levels))
    engine = Engine((x,), (y,), rules)
    area = Fraction(0)
    moment = Fraction(0)
    for t, h in zip(out_terms, levels, strict=True):
        da, dm = _polygon_area_moment(_clipped_polygon(Fraction(t.a), Fraction(t.b),
                                                       Fraction(t.c), Fraction(h)))
        area += da
        moment += dm
    exact = float(moment / area)
    one, general = _paths(engine)
    X = np.array([[0.5]])
    assert abs(_run(one, X)[0] - exact) <= 1e-14
    assert _run(one, X)[0] == _run(general, X)[0]


def test_paper_mirror_symmetry_and_dead_zone_bit_for_bit() -> None:
    """On a 201 x 201 grid (every breakpoint of the inputs is a grid point or between
    two) and for several dead zones: f(-e, -de) == -f(e, de) exactly, the lower rule
    table at (-e, -de) equals the upper at (e, de), and the dead zone gives +0.0."""
    g = np.linspace(-1.0, 1.0, 201)
    X = np.column_stack([a.ravel() for a in np.meshgrid(g, g)])
    for d in (0.0, 0.1, (0.37, 0.05), 0.9):
        upper = paper_engine(d)
        lower = paper_engine(d, reference_sign=-1)
        f = upper.evaluate_rows(X)[:, 0]
        assert np.array_equal(upper.evaluate_rows(-X)[:, 0], -f)
        assert np.array_equal(lower.evaluate_rows(-X)[:, 0], f)
        d_e, d_de = d if isinstance(d, tuple) else (d, d)
        inside = (np.abs(X[:, 0]) <= 0.5 * d_e) & (np.abs(X[:, 1]) <= 0.5 * d_de)
        assert np.all(f[inside].view(np.uint64) == 0)  # +0.0, not -0.0
        assert inside.any()  # at least the origin


# --------------------------------------------------------------------------- smooth sets
def _ref_mf(term: Term, y: np.ndarray) -> np.ndarray:
    """The shapes from their definitions (MATLAB gaussmf, gbellmf, sigmf, trimf)."""
    if isinstance(term, Gaussian):
        return np.exp(-((y - term.mean) ** 2) / (2.0 * term.sigma ** 2))
    if isinstance(term, Bell):
        return 1.0 / (1.0 + np.abs((y - term.c) / term.a) ** (2.0 * term.b))
    if isinstance(term, Sigmoid):
        return 1.0 / (1.0 + np.exp(-term.slope * (y - term.center)))
    if isinstance(term, DiffSigmoid):  # ProdSigmoid (a subclass) first
        s1 = 1.0 / (1.0 + np.exp(-term.slope1 * (y - term.center1)))
        s2 = 1.0 / (1.0 + np.exp(-term.slope2 * (y - term.center2)))
        return s1 * s2 if isinstance(term, ProdSigmoid) else np.abs(s1 - s2)
    if isinstance(term, Triangle):
        return np.clip(np.minimum((y - term.a) / (term.b - term.a),
                                  (term.c - y) / (term.c - term.b)), 0.0, 1.0)
    raise TypeError(type(term).__name__)


# ("min", "max") was a known defect until the kernel split smooth pieces at the
# aggregate's kinks: the crossing of two clipped sets was no breakpoint, and the
# adaptive Gauss-Kronrod accepted a cell whose |K15 - G7| was accidentally small
# (centroid off by 6.5e-9 at x = 0.263).
SMOOTH_CASES = [("min", "max"), ("prod", "max"), ("min", "sum"), ("prod", "probor")]


@pytest.mark.parametrize(("implication", "aggregation"), SMOOTH_CASES)
def test_smooth_output_sets_match_quad(implication: str, aggregation: str) -> None:
    """Gaussian, bell and sigmoid output sets: centroid = quad(y mu) / quad(mu) of the
    aggregate written from the definitions (inputs: a triangle partition, strengths
    from trimf).  The kernel integrates each piece by adaptive Gauss-Kronrod to
    1e-14 (hi - lo) absolute on the area (1e-14 (hi - lo) max(|lo|, |hi|, 1) on the
    moment), "a relative accuracy well below 1e-10"; quad is asked for 1e-13.  So
    the centroids agree to 1e-10 (hi - lo) with a margin of orders of magnitude."""
    lo, hi = -3.0, 4.0
    out_terms: tuple[Term, ...] = (Gaussian("g", 0.6, -1.7), Bell("b", 0.9, 2.5, 0.4),
                                   Sigmoid("s", 3.0, 2.2), Gaussian("w", 1.4, 1.0))
    x_terms = tuple(Triangle(f"x{j}", c - 0.5, c, c + 0.5)
                    for j, c in enumerate((0.0, 0.5, 1.0, 1.5)))
    x = InputVariable("x", (0.0, 1.5), x_terms)
    y = OutputVariable("y", (lo, hi), out_terms)
    rules = (Rule((1,), (1,)), Rule((2,), (2,), 0.8), Rule((3,), (3,)), Rule((4,), (4,), 0.6),
             Rule((2,), (-4,), 0.3))
    engine = Engine((x,), (y,), rules, implication=implication, aggregation=aggregation)
    xs = np.linspace(0.0, 1.5, 13) + 0.013
    xs[-1] = 1.5
    ours = engine.evaluate_rows(xs[:, None])[:, 0]
    for n, xv in enumerate(xs):
        alpha = [float(_ref_mf(x_terms[r.antecedent[0] - 1], np.array(xv))) * r.weight
                 for r in rules]

        def mu(yv: float, alpha: list[float] = alpha) -> float:
            acc = 0.0
            for r, a in zip(rules, alpha, strict=True):
                c = r.consequent[0]
                s = float(_ref_mf(out_terms[abs(c) - 1], np.array(yv)))
                s = 1.0 - s if c < 0 else s
                v = min(a, s) if implication == "min" else a * s
                acc = max(acc, v) if aggregation == "max" else (
                    acc + v if aggregation == "sum" else acc + v - acc * v)
            return acc

        kinks = [-1.7, 0.4, 2.2, 1.0]
        area = integrate.quad(mu, lo, hi, points=kinks, limit=400, epsabs=1e-13,
                              epsrel=1e-13)[0]
        moment = integrate.quad(lambda yv: yv * mu(yv), lo, hi, points=kinks, limit=400,
                                epsabs=1e-13, epsrel=1e-13)[0]
        assert area > 0.05  # the oracle is well conditioned
        ref = moment / area
        assert math.isfinite(ours[n])
        assert abs(ours[n] - ref) <= 1e-10 * (hi - lo), (xv, ours[n], ref)


# --------------------------------------------------------------------------- smooth, random
def _random_smooth(rng: np.random.Generator) -> tuple[list[Term], list[float], list[bool],
                                                       float, float]:
    """2-4 Gaussian/bell/sigmoid terms over a random range, firing levels, negations."""
    lo = float(rng.uniform(-4.0, -2.0))
    hi = float(rng.uniform(2.0, 5.0))
    terms: list[Term] = []
    for j in range(int(rng.integers(2, 5))):
        kind = rng.integers(3)
        c = float(rng.uniform(lo, hi))
        if kind == 0:
            terms.append(Gaussian(f"t{j}", float(rng.uniform(0.3, 1.5)), c))
        elif kind == 1:
            terms.append(Bell(f"t{j}", float(rng.uniform(0.3, 1.5)), float(rng.uniform(1, 4)),
                              c))
        else:
            slope = float(rng.uniform(1.0, 6.0)) * (1 if rng.random() < 0.5 else -1)
            terms.append(Sigmoid(f"t{j}", slope, c))
    alphas = [float(v) for v in rng.uniform(0.2, 1.0, len(terms))]
    negs = [bool(rng.random() < 0.15) for _ in terms]
    return terms, alphas, negs, lo, hi


def _ref_aggregate(terms: list[Term], alphas: list[float], negs: list[bool],
                   implication: str) -> tuple[Callable[[int, np.ndarray], np.ndarray],
                                              Callable[[int, np.ndarray], np.ndarray],
                                              Callable[[float], float]]:
    """The implied sets and their max, written from the definitions (vectorised)."""
    def raw(j: int, y: np.ndarray) -> np.ndarray:
        s = _ref_mf(terms[j], y)
        return 1.0 - s if negs[j] else s

    def implied(j: int, y: np.ndarray) -> np.ndarray:
        s = raw(j, y)
        return np.minimum(alphas[j], s) if implication == "min" else alphas[j] * s

    def mu(y: float) -> float:
        return max(float(implied(j, np.array(y))) for j in range(len(terms)))

    return raw, implied, mu


def _ref_kinks(terms: list[Term], alphas: list[float], negs: list[bool], implication: str,
               lo: float, hi: float) -> list[float]:
    """Where the max of the implied sets changes formula (top set, or the top set's
    clipping), found on a 40001-point grid and refined by brentq on the difference."""
    raw, implied, _ = _ref_aggregate(terms, alphas, negs, implication)
    y = np.linspace(lo, hi, 40001)
    vals = np.array([implied(j, y) for j in range(len(terms))])
    top = np.argmax(vals, axis=0)
    clipped = np.array([raw(j, y) > alphas[j] for j in range(len(terms))])[top, np.arange(y.size)]
    code = 2 * top + (clipped if implication == "min" else 0)
    kinks = []
    for i in np.nonzero(np.diff(code))[0]:
        j, q = int(top[i]), int(top[i + 1])
        if j != q:
            def f(t: float, j: int = j, q: int = q) -> float:
                return float(implied(j, np.array(t)) - implied(q, np.array(t)))
        else:
            def f(t: float, j: int = j) -> float:
                return float(raw(j, np.array(t))) - alphas[j]
        if f(y[i]) * f(y[i + 1]) <= 0.0:
            kinks.append(optimize.brentq(f, y[i], y[i + 1], xtol=1e-15, rtol=1e-15))
    return kinks


def _quad_pieces(mu: Callable[[float], float], cuts: list[float], weight: bool) -> list[float]:
    return [integrate.quad(lambda t: (t if weight else 1.0) * mu(t), a, b, limit=200,
                           epsabs=1e-15, epsrel=1e-13)[0] for a, b in itertools.pairwise(cuts)]


@pytest.mark.parametrize("implication", ["min", "prod"])
@pytest.mark.parametrize("defuzzifier", ["centroid", "bisector"])
def test_random_smooth_systems_with_crossings_match_quad(implication: str,
                                                         defuzzifier: str) -> None:
    """Random Gaussian/bell/sigmoid mixes (some negated), firing levels set by rule
    weights, max aggregation.  Reference: quad between the aggregate's kinks (brentq on
    the definitions); the bisector by brentq on the cumulative integral.

    Tolerance from the kernel's stated accuracy: each smooth piece is integrated to an
    estimated 1e-14 (hi - lo) on the area and 1e-14 (hi - lo) max(|lo|, |hi|, 1) on the
    moment; these systems have fewer than 50 pieces, |lo|, |hi|, |centroid| <= 5 and
    area >= 0.05, so the centroid is within 50e-14 (hi - lo) (5 + 5) / 0.05 =
    1e-10 (hi - lo); the bisector within that area error over mu there (>= 0.05) as well.
    Before the kinks were breakpoints, the worst case here was off by 3.5e-8."""
    rng = np.random.default_rng(20261216 + 7 * (implication == "min") + (defuzzifier == "centroid"))
    checked = 0
    with_kinks = 0
    for _ in range(12):
        terms, alphas, negs, lo, hi = _random_smooth(rng)
        x = InputVariable("x", (0.0, 1.0), (Trapezoid("all", -1.0, -1.0, 2.0, 2.0),))
        y = OutputVariable("y", (lo, hi), tuple(terms))
        rules = tuple(Rule((1,), (-(j + 1) if negs[j] else j + 1,), alphas[j])
                      for j in range(len(terms)))
        engine = Engine((x,), (y,), rules, implication=implication, aggregation="max",
                        defuzzifier=defuzzifier)
        ours = float(engine.evaluate_rows(np.array([[0.5]]))[0, 0])
        _, _, mu = _ref_aggregate(terms, alphas, negs, implication)
        kinks = _ref_kinks(terms, alphas, negs, implication, lo, hi)
        cuts = [lo, *sorted(kinks), hi]
        areas = _quad_pieces(mu, cuts, weight=False)
        area = math.fsum(areas)
        if area < 0.05:
            continue
        if defuzzifier == "centroid":
            ref = math.fsum(_quad_pieces(mu, cuts, weight=True)) / area
        else:
            cum = np.cumsum(areas)
            i = int(np.searchsorted(cum, 0.5 * area))
            before = float(cum[i - 1]) if i > 0 else 0.0

            def rest(t: float, a: float = cuts[i], off: float = before - 0.5 * area,
                     mu: Callable[[float], float] = mu) -> float:
                return off + integrate.quad(mu, a, t, epsabs=1e-15, epsrel=1e-13)[0]

            ref = optimize.brentq(rest, cuts[i], cuts[i + 1], xtol=1e-14, rtol=1e-15)
            if mu(ref) < 0.05:
                continue
        checked += 1
        with_kinks += len(kinks) > 0
        assert abs(ours - ref) <= 1e-10 * (hi - lo), (terms, alphas, negs, ours, ref)
    assert checked >= 8 and with_kinks >= 6


def _ref_clip_points(raw: Callable[[int, np.ndarray], np.ndarray], alphas: list[float],
                     lo: float, hi: float) -> list[float]:
    """Where each set meets its firing level: sign changes of mu_j - alpha_j on a
    40001-point grid, refined by brentq."""
    grid = np.linspace(lo, hi, 40001)
    out = []
    for j, a in enumerate(alphas):
        def f(t: float, j: int = j, a: float = a) -> float:
            return float(raw(j, np.array(t))) - a

        d = raw(j, grid) - a
        for i in np.nonzero(np.diff(np.sign(d)))[0]:
            out.append(optimize.brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15))
    return out


@pytest.mark.parametrize("aggregation", ["sum", "probor", "max"])
def test_clip_points_without_closed_form_match_quad(aggregation: str) -> None:
    """dsigmf and psigmf sets under min implication: their clip points have no closed
    form, so the kernel locates them (with the crossings under max).  Reference: quad
    between the clip points and crossings, found by brentq on the definitions; the
    tolerance as in the test above (fewer than 50 pieces, |y| <= 5, area >= 0.05)."""
    lo, hi = -4.0, 5.0
    terms: list[Term] = [DiffSigmoid("d", 4.0, -2.5, 2.5, 0.5),
                         ProdSigmoid("p", 3.0, 0.0, -1.5, 3.5),
                         DiffSigmoid("n", 1.5, 1.0, 6.0, 4.0), Gaussian("g", 0.8, -1.0)]
    x = InputVariable("x", (0.0, 1.0), (Trapezoid("all", -1.0, -1.0, 2.0, 2.0),))
    y = OutputVariable("y", (lo, hi), tuple(terms))
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(8):
        alphas = [float(v) for v in rng.uniform(0.15, 0.95, len(terms))]
        rules = tuple(Rule((1,), (j + 1,), a) for j, a in enumerate(alphas))
        engine = Engine((x,), (y,), rules, implication="min", aggregation=aggregation)
        ours = float(engine.evaluate_rows(np.array([[0.5]]))[0, 0])
        negs = [False] * len(terms)
        raw, implied, _ = _ref_aggregate(terms, alphas, negs, "min")

        def mu(t: float, implied: Callable[[int, np.ndarray], np.ndarray] = implied) -> float:
            vals = [float(implied(j, np.array(t))) for j in range(len(terms))]
            if aggregation == "max":
                return max(vals)
            acc = 0.0
            for v in vals:
                acc = acc + v if aggregation == "sum" else acc + v - acc * v
            return acc

        cuts = [lo, hi, *_ref_clip_points(raw, alphas, lo, hi)]
        if aggregation == "max":
            cuts += _ref_kinks(terms, alphas, negs, "min", lo, hi)
        cuts = sorted(cuts)
        area = math.fsum(_quad_pieces(mu, cuts, weight=False))
        assert area > 0.05
        ref = math.fsum(_quad_pieces(mu, cuts, weight=True)) / area
        assert abs(ours - ref) <= 1e-10 * (hi - lo), (alphas, ours, ref)
        checked += 1
    assert checked == 8

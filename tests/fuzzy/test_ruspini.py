"""The kernel's Ruspini path (:func:`fuzzycoupling.fuzzy.kernel.ruspini_centroid`).

Output sets forming a Ruspini partition of triangles, ``max`` aggregation, the
centroid: closed-form integrals of the (at most four) linear pieces of each interval
between two peaks.  Checked against

* the one-pass path of the same kernel (exact up to rounding, independent formulas:
  global breakpoints and envelope walking), on random Ruspini systems built on the
  paper's inputs and rule tables (random peak spacings, dead zones, both tables, min
  and prod implication) and on random rule bases;
* exact rational arithmetic (``fractions.Fraction``) with levels set by rule weights;
* the paper's system: mirror symmetry bit for bit and +0.0 in the dead zone.

Tolerances (R = max(|lo|, |hi|) of the output range, eps = 2^-52).  Both paths are
exact up to rounding.  The Ruspini path sums at most four closed-form piece integrals
per interval in the interval's own coordinate s in [0, 1], whose ends (0, a, 1 - a,
b, 1 - b, 1/2, 1) are exact or one rounding off, then scales by the width and shifts
by the inner end: a few roundings per interval, so its centroid is within a few
eps R of the exact value (4 eps R asserted; measured below 1).  The one-pass path's
clip points are rounded in global coordinates (absolute error ~eps R), which is
harmless unless a tiny level clips a narrow interval (see the random-rule test).
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest

from fuzzycoupling.fuzzy import Engine, InputVariable, OutputVariable, Rule, paper_engine
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.fuzzy.kernel._firing import _fire_rules, _read_inputs
from fuzzycoupling.fuzzy.kernel._implied import _implied_sets
from fuzzycoupling.fuzzy.membership import Trapezoid, Triangle

EPS = float(np.finfo(float).eps)


def _run(spec: tuple[np.ndarray, np.ndarray], X: np.ndarray) -> np.ndarray:
    Y = np.empty((X.shape[0], 1))
    k.evaluate_into(X, Y, spec[0], spec[1])
    return Y[:, 0]


def _paths(engine: Engine) -> tuple[tuple[np.ndarray, np.ndarray],
                                    tuple[np.ndarray, np.ndarray]]:
    """(the engine's spec: the Ruspini path, the same spec on the one-pass path)."""
    rusp = (engine.spec.fspec, engine.spec.ispec)
    one = k.path_spec(*rusp, one_pass=True, ruspini=False)
    assert rusp[1][k.H_RUSPINI] == 1 and one[1][k.H_RUSPINI] == 0
    return rusp, one


def _peaks(rng: np.random.Generator, n: int, lo: float, hi: float, zero: int | None
           ) -> list[float]:
    """n sorted peaks from lo to hi with random spacings (peak ``zero`` at 0)."""
    if zero is None:
        inner = np.sort(rng.uniform(lo, hi, n - 2))
        return [lo, *(float(v) for v in inner), hi]
    left = np.sort(rng.uniform(lo, 0.0, zero - 1))
    right = np.sort(rng.uniform(0.0, hi, n - zero - 2))
    return [lo, *(float(v) for v in left), 0.0, *(float(v) for v in right), hi]


def _ruspini_terms(p: list[float], rng: np.random.Generator) -> tuple[Triangle, ...]:
    n = len(p)
    outer_l = p[0] - float(rng.uniform(0.0, 1.0)) * (p[1] - p[0])
    outer_r = p[-1] + float(rng.uniform(0.0, 1.0)) * (p[-1] - p[-2])
    return tuple(Triangle(f"o{j}", p[j - 1] if j else outer_l, p[j],
                          p[j + 1] if j < n - 1 else outer_r) for j in range(n))


def _paper_like(rng: np.random.Generator, imp: str) -> Engine:
    """The paper's inputs and rules (random dead zones, either table) with a random
    Ruspini output partition of nine triangles."""
    d = (float(rng.uniform(0, 0.9)), float(rng.uniform(0, 0.9)))
    base = paper_engine(d, reference_sign=int(rng.choice([1, -1])))
    p = _peaks(rng, 9, -1.0, 1.0, 4)
    out = OutputVariable("f", (-1.0, 1.0), _ruspini_terms(p, rng))
    return Engine(base.inputs, (out,), base.rules, name="paper_like", implication=imp)


def _random_rules(rng: np.random.Generator, imp: str) -> Engine:
    """Random Ruspini output (2..11 terms, range containing 0 at a peak, or not
    containing 0), random triangle/trapezoid inputs and rules (weights, OR, NOT
    antecedents)."""
    n = int(rng.integers(2, 12))
    case = int(rng.integers(0, 3))
    if case == 0 and n >= 3:
        lo, hi = -float(rng.uniform(0.2, 3)), float(rng.uniform(0.2, 3))
        p = _peaks(rng, n, lo, hi, int(rng.integers(1, n - 1)))
    elif case == 1:
        lo = float(rng.uniform(0.0, 2))
        p = _peaks(rng, n, lo, lo + float(rng.uniform(0.5, 3)), None)
    else:
        hi = -float(rng.uniform(0.0, 2))
        p = _peaks(rng, n, hi - float(rng.uniform(0.5, 3)), hi, None)
    out = OutputVariable("y", (p[0], p[-1]), _ruspini_terms(p, rng))
    ins = []
    for i in range(2):
        xs = [np.sort(rng.uniform(-1.3, 1.3, 3)) for _ in range(int(rng.integers(2, 5)))]
        ins.append(InputVariable(f"x{i}", (-1.0, 1.0), tuple(
            Triangle(f"t{j}", *(float(v) for v in x)) for j, x in enumerate(xs))))
    rules = tuple(Rule(tuple(int(rng.integers(1, len(v.terms) + 1))
                             * (1 if rng.random() < 0.9 else -1) for v in ins),
                       (int(rng.integers(1, n + 1)),),
                       float(rng.choice([1.0, rng.uniform(0.05, 1)])),
                       "or" if rng.random() < 0.2 else "and")
                  for _ in range(int(rng.integers(1, 20))))
    return Engine(tuple(ins), (out,), rules, name="random_ruspini", implication=imp)


def test_detection() -> None:
    """The paper's output is marked; a gap, an overlap, a NOT consequent, an interval
    straddling 0, sum aggregation or MATLAB mode are not."""
    assert paper_engine(0.1).spec.ispec[k.H_RUSPINI] == 1
    base = paper_engine(0.1)
    p = [-1.0 + 0.25 * i for i in range(9)]
    tri = [Triangle(f"o{j}", p[j] - 0.25, p[j], p[j] + 0.25) for j in range(9)]

    def marked(terms: list[Triangle], rng_: tuple[float, float] = (-1.0, 1.0),
               rules: tuple[Rule, ...] = base.rules, **kw: str) -> bool:
        e = Engine(base.inputs, (OutputVariable("f", rng_, tuple(terms)),), rules, **kw)
        return bool(e.spec.ispec[k.H_RUSPINI] == 1)

    assert marked(tri)
    assert marked(tri, implication="prod")
    assert marked(list(reversed(tri)), rules=base.rules)  # any term order
    assert not marked([*tri[:3], Triangle("g", -0.5, -0.25, -0.01), *tri[4:]])
    assert not marked(tri, (-1.0, 1.25))
    assert not marked(tri, aggregation="sum")
    assert not marked(tri, defuzzifier="bisector")
    neg = (Rule(base.rules[0].antecedent, (-1,)), *base.rules[1:])
    assert not marked(tri, rules=neg)
    shifted = [Triangle(t.name, t.a + 0.125, t.b + 0.125, t.c + 0.125) for t in tri]
    assert not marked(shifted, (-0.875, 1.125))  # 0 inside (-0.125, 0.125)
    assert paper_engine(0.1, compat="matlab").spec.ispec[k.H_RUSPINI] == 0


@pytest.mark.parametrize("imp", ["min", "prod"])
def test_paper_like_systems_equal_the_one_pass_path_within_ulps(imp: str) -> None:
    """1.2e5 random points (per implication) over random Ruspini outputs on the paper's
    inputs and rule tables: within 16 eps R of the one-pass path (measured: 3 eps R
    with min, 2.5 with prod)."""
    rng = np.random.default_rng(7 if imp == "min" else 8)
    worst = 0.0
    total = 0
    for _ in range(30):
        engine = _paper_like(rng, imp)
        rusp, one = _paths(engine)
        X = rng.uniform(-1.1, 1.1, (4000, 2))
        a, b = _run(rusp, X), _run(one, X)
        assert np.all((a >= -1.0) & (a <= 1.0))
        d = float(np.abs(a - b).max())
        assert d <= 16 * EPS, (engine.name, d / EPS)
        worst = max(worst, d / EPS)
        total += X.shape[0]
    assert total >= 100_000
    print(f"Ruspini vs one-pass, paper-like ({imp}): max |diff| = {worst:.2f} eps over "
          f"{total} points")


def _levels(engine: Engine, x: np.ndarray) -> list[float]:
    """Each output term's level at input row ``x``, by the kernel's own membership,
    rule and implied-set stages (run as Python), in peak order."""
    f, i = engine.spec.fspec, engine.spec.ispec
    fw, iw = k.make_work(i)
    X = np.array([x])
    _read_inputs.py_func(X, 0, f, i, fw)
    nfired = _fire_rules.py_func(f, i, fw, iw)
    nset = _implied_sets.py_func(i[k.H_NIN], nfired, f, i, fw, iw)
    kmax = int(i[k.H_KMAX])
    lv = {int(iw[2 * kmax + j]): float(fw[j]) for j in range(nset)}
    terms = engine.outputs[0].terms
    return [lv.get(t, 0.0) for t in sorted(range(len(terms)), key=lambda t: terms[t].b)]


def _exact_centroid(p: list[float], levels: list[float], imp: str) -> float | None:
    area = Fraction(0)
    moment = Fraction(0)
    for j in range(len(p) - 1):
        u, v = Fraction(p[j]), Fraction(p[j + 1])
        a0, m0 = _exact_interval(Fraction(levels[j]), Fraction(levels[j + 1]), imp)
        w = v - u
        area += w * a0
        moment += w * (u * a0 + w * m0)
    return float(moment / area) if area > 0 else None


@pytest.mark.parametrize("imp", ["min", "prod"])
def test_random_rule_bases_against_exact_rationals(imp: str) -> None:
    """Random Ruspini outputs (2..11 terms, random spacings, 0 at a peak or outside the
    range) with random rule bases: the Ruspini path is within 4 eps R of the exact
    rational centroid of the kernel's own levels (measured < 1), and never further
    from it than the one-pass path is, plus 2 eps R.

    The one-pass path places the clip points a + h (b - a) in global coordinates, each
    with an absolute error up to eps R; where a tiny level clips a narrow interval the
    piece it bounds is short, so its relative error, and the centroid's, grows to
    ~100 eps R here (printed).  The Ruspini path works in each interval's own [0, 1]."""
    rng = np.random.default_rng(17 if imp == "min" else 18)
    worst_new = worst_old = 0.0
    n_pts = 0
    for _ in range(40):
        engine = _random_rules(rng, imp)
        rusp, one = _paths(engine)
        terms = engine.outputs[0].terms
        p = sorted(t.b for t in terms)
        R = max(abs(p[0]), abs(p[-1]))
        X = rng.uniform(-1.1, 1.1, (120, 2))
        a, b = _run(rusp, X), _run(one, X)
        for x, ya, yb in zip(X, a, b, strict=True):
            exact = _exact_centroid(p, _levels(engine, x), imp)
            if exact is None:
                continue
            en, eo = abs(ya - exact) / (EPS * R), abs(yb - exact) / (EPS * R)
            assert en <= 4.0, (engine.name, x, ya, exact)
            assert en <= eo + 2.0, (engine.name, x, ya, yb, exact)
            worst_new, worst_old = max(worst_new, en), max(worst_old, eo)
            n_pts += 1
    assert n_pts >= 2000
    print(f"exact rational ({imp}), {n_pts} points: Ruspini path {worst_new:.2f} eps R, "
          f"one-pass path {worst_old:.2f} eps R")


def _exact_interval(a: Fraction, b: Fraction, imp: str) -> tuple[Fraction, Fraction]:
    """Area and first moment in t of max(A, B) on [0, 1] from the definitions: the
    kinks and the crossing are among the candidate points, so the function is linear
    between consecutive ones."""
    def g(t: Fraction) -> Fraction:
        if imp == "min":
            return max(min(a, 1 - t), min(b, t))
        return max(a * (1 - t), b * t)
    cand = {Fraction(0), Fraction(1), 1 - a, b, a, 1 - b, Fraction(1, 2)}
    if a + b > 0:
        cand.add(a / (a + b))
    pts = sorted(t for t in cand if 0 <= t <= 1)
    area = Fraction(0)
    mom = Fraction(0)
    for u, v in itertools.pairwise(pts):
        gu, gv = g(u), g(v)
        area += (v - u) * (gu + gv) / 2
        mom += (v - u) * (gu * (2 * u + v) + gv * (u + 2 * v)) / 6
    return area, mom


@pytest.mark.parametrize("seed", range(8))
def test_exact_rational_centroid(seed: int) -> None:
    """Levels set by rule weights (one input, fully true): the centroid of the
    aggregate in exact rationals against the kernel, within 4 eps R."""
    rng = np.random.default_rng(100 + seed)
    imp = "min" if seed % 2 == 0 else "prod"
    n = int(rng.integers(2, 12))
    zero = int(rng.integers(1, n - 1)) if n >= 3 and seed % 4 < 2 else None
    p = _peaks(rng, n, -float(rng.uniform(0.3, 2)), float(rng.uniform(0.3, 2)), zero) \
        if zero is not None else _peaks(rng, n, 0.0, float(rng.uniform(0.5, 3)), None)
    terms = _ruspini_terms(p, rng)
    levels = [0.0 if rng.random() < 0.3 else float(rng.uniform(0.001, 1.0)) for _ in range(n)]
    if not any(levels):
        levels[0] = 1.0
    x = InputVariable("x", (0.0, 1.0), (Trapezoid("all", -1.0, -1.0, 2.0, 2.0),))
    y = OutputVariable("y", (p[0], p[-1]), terms)
    rules = tuple(Rule((1,), (j + 1,), w) for j, w in enumerate(levels) if w > 0.0)
    engine = Engine((x,), (y,), rules, implication=imp)
    area = Fraction(0)
    moment = Fraction(0)
    for j in range(n - 1):
        u, v = Fraction(p[j]), Fraction(p[j + 1])
        a0, m0 = _exact_interval(Fraction(levels[j]), Fraction(levels[j + 1]), imp)
        w = v - u
        area += w * a0
        moment += w * (u * a0 + w * m0)
    exact = float(moment / area)
    rusp, _ = _paths(engine)
    got = _run(rusp, np.array([[0.5]]))[0]
    assert abs(got - exact) <= 4 * EPS * max(abs(p[0]), abs(p[-1])), (got, exact)


def test_interval_formula_exact_on_dyadic_levels() -> None:
    """ruspini_interval against the rational definition on a grid of dyadic levels
    (every case of the crossing, the kinks at 1 - a and b): the pieces' ends are then
    exact, so only the few roundings of the sums remain (<= 8 eps relative)."""
    for imp, code in (("min", k.IMP_MIN), ("prod", k.IMP_PROD)):
        for ia, ib in itertools.product(range(17), repeat=2):
            a, b = ia / 16.0, ib / 16.0
            got = k.ruspini_interval(a, b, code)
            ea, em = _exact_interval(Fraction(a), Fraction(b), imp)
            assert abs(got[0] - float(ea)) <= 8 * EPS * float(ea), (imp, a, b)
            assert abs(got[1] - float(em)) <= 8 * EPS * float(em), (imp, a, b)


def test_paper_mirror_symmetry_and_dead_zone_bit_for_bit() -> None:
    """The paper's system on the Ruspini path: f(-e, -de) == -f(e, de) on a 201 x 201
    grid and on 1e5 random points (bit for bit, except that a 0 stays +0.0), the lower
    table at (-e, -de) equals the upper at (e, de), and the dead zone gives +0.0."""
    rng = np.random.default_rng(5)
    g = np.linspace(-1.0, 1.0, 201)
    grid = np.column_stack([a.ravel() for a in np.meshgrid(g, g)])
    for d in (0.0, 0.1, (0.37, 0.05), 0.9):
        upper = paper_engine(d)
        lower = paper_engine(d, reference_sign=-1)
        assert upper.spec.ispec[k.H_RUSPINI] == 1 and lower.spec.ispec[k.H_RUSPINI] == 1
        for X in (grid, rng.uniform(-1.05, 1.05, (100_000, 2))):
            f = upper.evaluate_rows(X)[:, 0]
            fm = upper.evaluate_rows(-X)[:, 0]
            nz = f != 0.0
            assert np.array_equal(fm[nz].view(np.uint64), (-f[nz]).view(np.uint64))
            assert np.all(fm[~nz].view(np.uint64) == 0) and np.all(f[~nz].view(np.uint64) == 0)
            assert np.array_equal(lower.evaluate_rows(-X)[:, 0].view(np.uint64),
                                  f.view(np.uint64))
        f = upper.evaluate_rows(grid)[:, 0]
        d_e, d_de = d if isinstance(d, tuple) else (d, d)
        inside = (np.abs(grid[:, 0]) <= 0.5 * d_e) & (np.abs(grid[:, 1]) <= 0.5 * d_de)
        assert inside.any() and np.all(f[inside].view(np.uint64) == 0)  # +0.0

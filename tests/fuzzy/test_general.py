"""The numpy path (fuzzylite vocabulary): norms and hedges by their axioms, the exact
centroid against scipy's quadrature, and agreement with the compiled kernel."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from fuzzycoupling.fuzzy import Engine, read_fis, read_fll
from fuzzycoupling.fuzzy import _general as g
from fuzzycoupling.fuzzy.engine import SNORMS, TNORMS
from fuzzycoupling.fuzzy.membership import term_membership
from fuzzycoupling.fuzzy.rule import HEDGES

UNIT = st.floats(0.0, 1.0)


@settings(max_examples=200, deadline=None)
@given(UNIT, UNIT, UNIT, st.sampled_from(TNORMS), st.sampled_from(SNORMS))
def test_norm_axioms(a: float, b: float, c: float, t: str, s: str) -> None:
    A, B = np.array([a]), np.array([b])
    # boundary: T(a, 1) = a and S(a, 0) = a; commutativity; values in [0, 1]
    assert g.tnorm(t, A, np.ones(1))[0] == pytest.approx(a, abs=1e-15)
    assert g.snorm(s, A, np.zeros(1))[0] == pytest.approx(a, abs=1e-15)
    assert g.tnorm(t, A, B)[0] == pytest.approx(g.tnorm(t, B, A)[0], abs=1e-15)
    assert g.snorm(s, A, B)[0] == pytest.approx(g.snorm(s, B, A)[0], abs=1e-15)
    assert 0.0 <= g.tnorm(t, A, B)[0] <= min(a, b) + 1e-15  # min is the largest T-norm
    if s != "sum":  # the unbounded sum is no S-norm proper
        assert max(a, b) - 1e-15 <= g.snorm(s, A, B)[0] <= 1.0 + 1e-15


@settings(max_examples=200, deadline=None)
@given(UNIT, st.sampled_from(HEDGES))
def test_hedges_map_degrees_to_degrees(x: float, h: str) -> None:
    y = g.hedge(h, np.array([x]))[0]
    assert 0.0 <= y <= 1.0
    if h == "very":
        assert y <= x + 1e-15  # a concentration
    if h == "somewhat":
        assert y >= x - 1e-15  # a dilation
    if h in ("extremely", "seldom"):  # contrast intensification and its inverse
        # 1 - x is rounded by up to u = 2**-53; seldom is 1 - sqrt((1 - v) / 2) near v = 1,
        # so that rounding moves it by up to sqrt(u / 2) ~ 7.5e-9 (extremely: by 4u)
        u = 2.0**-53
        tol = np.sqrt(u / 2) + 8 * u
        assert g.hedge(h, np.array([1.0 - x]))[0] == pytest.approx(1.0 - y, abs=tol)


def _centroid_by_quad(engine: Engine, x: np.ndarray) -> float:
    """The exact centroid of one row by scipy's adaptive quadrature, from the terms."""
    sets = g._rule_sets(engine, x[None, :])[0]
    out = engine.outputs[0]

    def mu(y: float) -> float:
        return float(g._aggregate(engine, 0, sets, slice(0, 1), np.array([y]))[0, 0])

    pts = sorted({v for t in out.terms for v in t.vertices() if out.range[0] < v < out.range[1]})
    lo, hi = out.range
    area = integrate.quad(mu, lo, hi, points=pts or None, limit=500, epsabs=0, epsrel=1e-12)[0]
    moment = integrate.quad(lambda y: y * mu(y), lo, hi, points=pts or None, limit=500,
                            epsabs=0, epsrel=1e-12)[0]
    return moment / area


@pytest.mark.parametrize("system", ["mamdani/AllTerms", "mamdani/octave/investment_portfolio",
                                    "mamdani/ObstacleAvoidance"])
def test_exact_centroid_matches_scipy_quad(fuzzylite_dir: Path, system: str) -> None:
    engine = read_fll((fuzzylite_dir / system).with_suffix(".fll"))
    assert not engine.compiled
    rng = np.random.default_rng(15)
    for _ in range(6):
        x = np.array([rng.uniform(*v.range) for v in engine.inputs])
        y = engine.evaluate_rows(x[None, :])[0, 0]
        if np.isnan(y):
            continue
        # both integrate to ~1e-12 relative; kinks of max/min limit scipy's accuracy
        assert y == pytest.approx(_centroid_by_quad(engine, x), rel=1e-9, abs=1e-9)


CORPUS = ["01_tipper_mathworks_old.fis", "13_rl_prod_probor_agg.fis",
          "14_mpc_sum_mom_gauss2mf.fis", "15_activity_gbellmf_bisector.fis",
          "21_fsmc_one_input_lom.fis", "23_sugeno_linear_const.fis"]


@pytest.mark.parametrize("name", CORPUS)
def test_numpy_path_agrees_with_the_kernel(fis_dir: Path, name: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        engine = read_fis(fis_dir / name)
    assert engine.compiled
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(*v.range, 40) for v in engine.inputs])
    kernel = engine.evaluate_rows(X)
    numpy_path = g.evaluate(engine, X)
    # the kernel integrates piecewise-linear sets in closed form, the numpy path by
    # adaptive quadrature to 1e-14 of the area.  Maxima: both accept a degree within
    # ~1e-12 of the largest, which near a quadratic (spline) top moves a plateau's end
    # by up to sqrt(1e-12) of the spline's width, hence 1e-6 of the range there
    width = max(v.range[1] - v.range[0] for v in engine.outputs)
    maxima = engine.defuzzifier in ("mom", "som", "lom")
    np.testing.assert_allclose(numpy_path, kernel, rtol=1e-9,
                               atol=(1e-6 if maxima else 1e-9) * width)


def test_term_membership_matches_the_term(fuzzylite_dir: Path) -> None:
    engine = read_fll(fuzzylite_dir / "mamdani" / "AllTerms.fll")
    x = np.linspace(*engine.inputs[0].range, 97)
    for t in engine.inputs[0].terms:
        np.testing.assert_array_equal(term_membership(t, x), t(x))
        assert np.all((t(x) >= 0.0) & (t(x) <= 1.0))


def test_hamacher_sum_stays_a_degree_next_to_one() -> None:
    # found by test_norm_axioms: (a + b - 2ab) / (1 - ab) rounds to 2.0 at a = 1,
    # b = 1 - 2**-53; the Hamacher sum of 1 with anything is exactly 1
    b = np.array([1.0 - 2.0**-53, 0.5, 0.0])
    assert (g.snorm("hamacher_sum", np.ones(3), b) == 1.0).all()

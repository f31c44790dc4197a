"""Membership functions against their formulas and scikit-fuzzy."""

from __future__ import annotations

import numpy as np
import pytest
import skfuzzy

from fuzzycoupling.fuzzy import (
    Bell,
    DeadZone,
    DiffSigmoid,
    Gaussian,
    Gaussian2,
    PiShape,
    ProdSigmoid,
    Sigmoid,
    SShape,
    Term,
    Trapezoid,
    Triangle,
    ZShape,
)

X = np.linspace(-3.0, 3.0, 1201)  # includes every breakpoint below exactly


def _sig(a: float, c: float, x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-a * (x - c)))


FORMULAS = [
    (Gaussian("g", 0.7, 0.3), lambda x: np.exp(-((x - 0.3) ** 2) / (2 * 0.7**2))),
    (Gaussian2("g2", 0.5, -0.5, 0.8, 1.0),
     lambda x: np.where(x <= -0.5, np.exp(-((x + 0.5) ** 2) / 0.5), 1.0)
     * np.where(x >= 1.0, np.exp(-((x - 1.0) ** 2) / 1.28), 1.0)),
    (Bell("b", 1.5, 2.0, 0.5), lambda x: 1.0 / (1.0 + np.abs((x - 0.5) / 1.5) ** 4.0)),
    (Sigmoid("s", 3.0, 0.5), lambda x: _sig(3.0, 0.5, x)),
    (DiffSigmoid("d", 5.0, -1.0, 5.0, 1.0), lambda x: np.abs(_sig(5, -1, x) - _sig(5, 1, x))),
    (ProdSigmoid("p", 4.0, -1.0, -4.0, 1.0), lambda x: _sig(4, -1, x) * _sig(-4, 1, x)),
    (Triangle("t", -1.0, 0.5, 2.0),
     lambda x: np.clip(np.minimum((x + 1.0) / 1.5, (2.0 - x) / 1.5), 0.0, 1.0)),
    (Trapezoid("tr", -2.0, -1.0, 0.5, 2.5),
     lambda x: np.clip(np.minimum.reduce([(x + 2.0), np.ones_like(x), (2.5 - x) / 2.0]),
                       0.0, 1.0)),
]


@pytest.mark.parametrize(("term", "formula"), FORMULAS, ids=[t.mf_type for t, _ in FORMULAS])
def test_matches_formula(term: Term, formula: object) -> None:
    assert callable(formula)
    np.testing.assert_allclose(term(X), formula(X), rtol=1e-14, atol=1e-15)


def test_splines_match_formula() -> None:
    a, b = -1.0, 2.0
    m = 0.5 * (a + b)
    s_ref = np.select([X <= a, X <= m, X <= b],
                      [0.0, 2 * ((X - a) / (b - a)) ** 2, 1 - 2 * ((X - b) / (b - a)) ** 2], 1.0)
    np.testing.assert_allclose(SShape("s", a, b)(X), s_ref, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(ZShape("z", a, b)(X), 1.0 - s_ref, rtol=1e-14, atol=1e-15)
    pi = PiShape("p", -2.0, -1.0, 1.0, 2.5)
    np.testing.assert_allclose(pi(X), SShape("s", -2, -1)(X) * ZShape("z", 1, 2.5)(X),
                               rtol=1e-14, atol=1e-15)


SKFUZZY = [
    (Triangle("t", -1.0, 0.5, 2.0), lambda x: skfuzzy.trimf(x, [-1.0, 0.5, 2.0])),
    (Triangle("l", -1.0, -1.0, 2.0), lambda x: skfuzzy.trimf(x, [-1.0, -1.0, 2.0])),
    (Trapezoid("tr", -2.0, -1.0, 0.5, 2.5), lambda x: skfuzzy.trapmf(x, [-2.0, -1.0, 0.5, 2.5])),
    (Trapezoid("sh", -3.5, -3.5, -1.0, 0.0), lambda x: skfuzzy.trapmf(x, [-3.5, -3.5, -1, 0])),
    (DeadZone("z", 0.4, 0.8), lambda x: skfuzzy.trapmf(x, [-0.8, -0.2, 0.2, 0.8])),
    (Gaussian("g", 0.7, 0.3), lambda x: skfuzzy.gaussmf(x, 0.3, 0.7)),
    (Bell("b", 1.5, 2.0, 0.5), lambda x: skfuzzy.gbellmf(x, 1.5, 2.0, 0.5)),
    # skfuzzy's sigmf(x, b, c) has the center b first and the slope c second
    (Sigmoid("s", 3.0, 0.5), lambda x: skfuzzy.sigmf(x, 0.5, 3.0)),
    (SShape("sm", -1.0, 2.0), lambda x: skfuzzy.smf(x, -1.0, 2.0)),
    (ZShape("zm", -1.0, 2.0), lambda x: skfuzzy.zmf(x, -1.0, 2.0)),
    (PiShape("pi", -2.0, -1.0, 1.0, 2.5), lambda x: skfuzzy.pimf(x, -2.0, -1.0, 1.0, 2.5)),
]


@pytest.mark.parametrize(("term", "oracle"), SKFUZZY, ids=[t.name for t, _ in SKFUZZY])
def test_matches_skfuzzy(term: Term, oracle: object) -> None:
    """Where the conventions agree (skfuzzy has no gauss2mf; its dsigmf is signed)."""
    assert callable(oracle)
    np.testing.assert_allclose(term(X), oracle(X), rtol=1e-13, atol=1e-15)


def test_dead_zone_breakpoints() -> None:
    z = DeadZone("Z", 0.1, half_support=0.5)
    assert (z.a, z.b, z.c, z.d) == (-0.5, -0.05, 0.05, 0.5)
    assert np.asarray(z(np.array([-0.05, 0.0, 0.05]))).tolist() == [1.0, 1.0, 1.0]
    assert z(0.5) == 0.0 and z(-0.5) == 0.0
    assert z.mf_type == "trapmf"


def test_degenerate_shapes_follow_matlab() -> None:
    point = Triangle("p", 1.0, 1.0, 1.0)
    assert np.asarray(point(np.array([0.999, 1.0, 1.001]))).tolist() == [0.0, 1.0, 0.0]
    left = Triangle("l", 0.0, 0.0, 1.0)  # vertical left edge: 1 at the peak
    assert np.asarray(left(np.array([-1e-12, 0.0, 0.5]))).tolist() == [0.0, 1.0, 0.5]
    shoulder = Trapezoid("s", -1.0, -1.0, 0.0, 1.0)
    assert np.asarray(shoulder(np.array([-1.0 - 1e-12, -1.0, 0.5]))).tolist() == [0.0, 1.0, 0.5]
    crisp = Trapezoid("c", 0.0, 0.0, 1.0, 1.0)
    assert np.asarray(crisp(np.array([-0.1, 0.0, 1.0, 1.1]))).tolist() == [0.0, 1.0, 1.0, 0.0]
    assert DeadZone("Z", 0.0, 0.5)(0.0) == 1.0  # no dead zone: a triangle
    assert np.asarray(ZShape("z", 1.0, 1.0)(np.array([0.5, 1.0, 1.5]))).tolist() == [1.0, 0.0, 0.0]
    assert np.asarray(SShape("s", 1.0, 1.0)(np.array([0.5, 1.0, 1.5]))).tolist() == [0.0, 1.0, 1.0]


def test_scalar_in_float_out_and_shapes() -> None:
    t = Triangle("t", -1.0, 0.0, 1.0)
    assert isinstance(t(0.25), float) and t(0.25) == 0.75
    assert np.asarray(t(np.zeros((2, 3)))).shape == (2, 3)
    assert np.asarray(t([0.0, 0.5])).tolist() == [1.0, 0.5]


@pytest.mark.parametrize(("make", "field"), [
    (lambda: Triangle("t", 0.0, 2.0, 1.0), "c"),
    (lambda: Triangle("t", 1.0, 0.0, 2.0), "b"),
    (lambda: Trapezoid("t", 0.0, 1.0, 3.0, 2.0), "d"),
    (lambda: Triangle("t", 0.0, float("nan"), 1.0), "b"),
    (lambda: Trapezoid("t", 0.0, 1.0, float("inf"), 2.0), "c"),
    (lambda: Gaussian("g", 0.0, 1.0), "sigma"),
    (lambda: Gaussian("g", -1.0, 1.0), "sigma"),
    (lambda: Gaussian2("g", 1.0, 0.0, -2.0, 1.0), "sigma2"),
    (lambda: Bell("b", 0.0, 1.0, 0.0), "a"),
    (lambda: DeadZone("z", 0.1, half_support=0.0), "half_support"),
    (lambda: DeadZone("z", 1.0, half_support=0.5), "dead_zone"),
    (lambda: DeadZone("z", -0.1, half_support=0.5), "dead_zone"),
    (lambda: Sigmoid("s", float("nan"), 0.0), "slope"),
    (lambda: Triangle("", 0.0, 0.5, 1.0), "name"),
])
def test_invalid_parameters_are_named(make: object, field: str) -> None:
    assert callable(make)
    with pytest.raises(ValueError, match=rf"^[A-Za-z0-9]+\.{field} = \S.*: must be \S"):
        make()


def test_non_numeric_parameter_is_a_type_error() -> None:
    with pytest.raises(TypeError, match=r"^Triangle\.b = 'x': must be a real number$"):
        Triangle("t", 0.0, "x", 1.0)  # type: ignore[arg-type]


def test_vertices() -> None:
    assert Triangle("t", -1.0, 0.0, 1.0).vertices() == (-1.0, 0.0, 1.0)
    assert DeadZone("z", 0.2, 0.5).vertices() == (-0.5, -0.1, 0.1, 0.5)
    assert Gaussian("g", 1.0, 0.0).vertices() == ()

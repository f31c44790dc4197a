"""Properties of memberships and inference that hold for every input (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzycoupling.fuzzy import Engine, Term, paper_engine
from strategies import (
    membership_terms,
    paper_dead_zones,
    paper_inputs,
    piecewise_linear_mamdani_engines,
)

FAST = settings(max_examples=200, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])
_X = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False)


@FAST
@given(membership_terms(), st.lists(_X, min_size=1, max_size=20))
def test_membership_lies_in_unit_interval(term: Term, xs: list[float]) -> None:
    mu = np.asarray(term(np.array(xs)))
    assert np.all((mu >= 0.0) & (mu <= 1.0)), (term, xs, mu)


@FAST
@given(membership_terms(), st.lists(_X, min_size=1, max_size=20))
def test_membership_scalar_equals_batch(term: Term, xs: list[float]) -> None:
    batch = np.asarray(term(np.array(xs)))
    for x, b in zip(xs, batch, strict=True):
        s = term(x)
        assert isinstance(s, float)
        assert s == b or (math.isnan(s) and math.isnan(b))


@FAST
@given(piecewise_linear_mamdani_engines(),
       st.lists(st.tuples(st.floats(-1.5, 1.5), st.floats(-0.5, 2.5)), min_size=1,
                max_size=8))
def test_engine_scalar_equals_batch_and_stays_in_range(
        engine: Engine, points: list[tuple[float, float]]) -> None:
    X = np.array(points)
    batch = engine.evaluate(X[:, 0], X[:, 1])
    assert isinstance(batch, np.ndarray)
    lo, hi = engine.outputs[0].range
    default = engine.outputs[0].default_value
    for (x, y), b in zip(points, batch, strict=True):
        s = engine.evaluate(x, y)
        assert isinstance(s, float)
        assert s == b  # bit for bit (never NaN: no rule fired gives the default)
        assert lo <= s <= hi or s == default


@FAST
@given(paper_dead_zones(), paper_inputs(), paper_inputs())
def test_paper_output_in_range_and_scalar_equals_batch(d: float, e: float, de: float) -> None:
    engine = _paper(d, 1)
    s = engine.evaluate(e, de)
    assert isinstance(s, float)
    assert -1.0 <= s <= 1.0
    batch = np.asarray(engine.evaluate(np.array([e, 0.3, e]), np.array([de, de, -0.7])))
    assert batch[0] == s


@FAST
@given(paper_dead_zones(), paper_dead_zones(), paper_inputs(), paper_inputs(),
       st.sampled_from([1, -1]))
def test_paper_mirror_symmetry(d_e: float, d_de: float, e: float, de: float,
                               sign: int) -> None:
    """f(-e, -de) == -f(e, de) exactly, and the lower table at (-e, -de) equals the
    upper table at (e, de) exactly."""
    engine = _paper((d_e, d_de), sign)
    f = engine.evaluate(e, de)
    assert isinstance(f, float)
    assert engine.evaluate(-e, -de) == -f
    upper = _paper((d_e, d_de), 1)
    lower = _paper((d_e, d_de), -1)
    assert lower.evaluate(-e, -de) == upper.evaluate(e, de)


@FAST
@given(paper_dead_zones(), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.sampled_from([1, -1]))
def test_paper_dead_zone_gives_exact_zero(d: float, ue: float, ude: float, sign: int) -> None:
    """Both inputs inside the dead zone |u| <= d/2: f == 0.0 exactly (delta = 1)."""
    e, de = ue * 0.5 * d, ude * 0.5 * d
    assert _paper(d, sign).evaluate(e, de) == 0.0


_PAPER_CACHE: dict[tuple[object, int], Engine] = {}


def _paper(d: float | tuple[float, float], sign: int) -> Engine:
    key = (d, sign)
    if key not in _PAPER_CACHE:
        _PAPER_CACHE[key] = paper_engine(d, reference_sign=sign)
    return _PAPER_CACHE[key]


def test_z_and_s_shapes_with_a_subnormal_width_stay_in_the_unit_interval() -> None:
    """Found by the property test above: with b − a = 5e-324 the midpoint 0.5·(a + b)
    rounds to b, and 1 − 2t² came out −1 at x = b."""
    from fuzzycoupling.fuzzy import SShape, ZShape

    assert float(ZShape("t", -5e-324, 0.0)(0.0)) == 0.0
    assert float(SShape("t", -5e-324, 0.0)(0.0)) == 1.0

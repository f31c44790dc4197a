"""Engine semantics: validation, exact-mode edge cases, call conventions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzycoupling.fuzzy import (
    Engine,
    InputVariable,
    OutputVariable,
    Rule,
    Trapezoid,
    Triangle,
    paper_engine,
    rule_table,
)

X1 = InputVariable("x1", (0.0, 1.0), (Triangle("lo", -1.0, 0.0, 1.0),
                                      Triangle("hi", 0.0, 1.0, 2.0)))
X2 = InputVariable("x2", (0.0, 1.0), (Trapezoid("small", -1.0, -1.0, 0.2, 0.4),
                                      Trapezoid("big", 0.6, 0.8, 2.0, 2.0)))
Y = OutputVariable("y", (-1.0, 1.0), (Triangle("neg", -2.0, -1.0, 0.0),
                                      Triangle("pos", 0.0, 1.0, 2.0)), default=0.25)


def small_engine(**options: object) -> Engine:
    rules = (Rule((1, 0), (1,)), Rule((2, 2), (2,)))
    return Engine((X1, X2), (Y,), rules, **options)  # type: ignore[arg-type]


@pytest.mark.parametrize("field", ["and_method", "or_method", "implication", "aggregation",
                                   "defuzzifier", "type", "on_out_of_range"])
def test_bad_method_names(field: str) -> None:
    with pytest.raises(ValueError, match=rf"^Engine\.{field} = 'median': must be (one of "
                                         rf"\[|'clamp' or 'error'$)"):
        small_engine(**{field: "median"})


def test_bad_rule_length_and_term_index() -> None:
    lengths = r"^Engine\.rules\[0\] \(antecedent, consequent\) lengths = "
    with pytest.raises(ValueError, match=lengths + r"\(1, 1\): must be \(2, 1\)"):
        Engine((X1, X2), (Y,), (Rule((1,), (1,)),))
    with pytest.raises(ValueError, match=lengths + r"\(2, 2\): must be \(2, 1\)"):
        Engine((X1, X2), (Y,), (Rule((1, 1), (1, 1)),))
    with pytest.raises(ValueError, match=r"^Engine\.rules\[1\] term index of 'x2' = 3: "
                       r"must be in -2\.\.2 "):
        Engine((X1, X2), (Y,), (Rule((1, 1), (1,)), Rule((1, 3), (1,))))
    with pytest.raises(ValueError, match=r"^Engine\.rules\[0\] term index of 'y' = -3: "
                       r"must be in -2\.\.2 "):
        Engine((X1, X2), (Y,), (Rule((1, 1), (-3,)),))


def test_other_validation() -> None:
    with pytest.raises(ValueError, match=r"^Rule\.weight = 1\.5: must be in \[0, 1\]$"):
        Rule((1, 1), (1,), weight=1.5)
    with pytest.raises(ValueError, match=r"^Rule\.connective = 'xor': must be 'and' or 'or'$"):
        Rule((1, 1), (1,), connective="xor")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^InputVariable 'x'\.range = \(1\.0, 0\.0\): must be "
                       r"finite, with lo < hi$"):
        InputVariable("x", (1.0, 0.0))
    with pytest.raises(ValueError, match=r"^Engine variable names = \['x1'\]: must be unique"):
        Engine((X1, X1), (Y,), ())
    with pytest.raises(ValueError, match=r"^Engine\.defuzzifier = 'wtaver': must be centroid, "
                       r"bisector, mom, som or lom for a mamdani system"):
        small_engine(defuzzifier="wtaver")
    with pytest.raises(ValueError, match=r"^Engine\.num_samples = 1: must be an integer >= 2$"):
        small_engine(num_samples=1)


def test_nan_and_inf_inputs_name_the_input() -> None:
    eng = small_engine()
    with pytest.raises(ValueError, match=r"^input 'x2' = nan: must be finite$"):
        eng.evaluate(0.5, math.nan)
    with pytest.raises(ValueError, match=r"^input 'x1' = inf: must be finite$"):
        eng.evaluate(np.array([0.1, math.inf]), 0.5)
    with pytest.raises(ValueError, match=r"^input 'x2' = -inf: must be finite$"):
        eng.evaluate_rows(np.array([[0.1, 0.2], [0.3, -math.inf]]))


def test_out_of_range_clamp_or_error() -> None:
    eng = small_engine()
    assert eng.evaluate(1.7, -3.0) == eng.evaluate(1.0, 0.0)
    assert eng.evaluate(-0.5, 9.0) == eng.evaluate(0.0, 1.0)
    strict = eng.with_options(on_out_of_range="error")
    assert strict.evaluate(1.0, 0.0) == eng.evaluate(1.0, 0.0)  # the ends are inside
    with pytest.raises(ValueError, match=r"^input 'x1' = 1\.7: must be in its range "
                       r"\[0\.0, 1\.0\]$"):
        strict.evaluate(1.7, 0.5)
    with pytest.raises(ValueError, match=r"^input 'x2' = -0\.1: must be in its range "
                       r"\[0\.0, 1\.0\]$"):
        strict.evaluate(np.array([0.5, 0.5]), np.array([0.5, -0.1]))


def test_no_rule_fired_gives_default_never_nan() -> None:
    # x1 = 1 -> "lo" is 0; x2 = 0.5 -> "big" is 0: neither rule fires
    eng = small_engine()
    for method in ("centroid", "bisector", "mom", "som", "lom"):
        e = eng.with_options(defuzzifier=method)
        assert e.evaluate(1.0, 0.5) == 0.25
        assert np.asarray(e.evaluate(np.array([1.0]), np.array([0.5]))).tolist() == [0.25]
    empty = Engine((X1, X2), (Y,), ())
    assert empty.evaluate(0.3, 0.3) == 0.25
    mid = OutputVariable("m", (2.0, 4.0), (Triangle("t", 2.0, 3.0, 4.0),))
    assert Engine((X1,), (mid,), (Rule((1,), (1,)),)).evaluate(1.0) == 3.0  # mid-range
    assert paper_engine().outputs[0].default == 0.0


def test_single_rule_centroid_is_analytic() -> None:
    # x1 = 0.25: lo = 0.75 fires "neg" (x2 don't-care); x2 = 0.5: "big" = 0
    eng = small_engine()
    a = 0.75
    # inside the range "neg" is -y on [-1, 0]; clipped at a: flat on [-1, -a], then -y
    area = a * (1 - a) + 0.5 * a * a
    moment = a * (a * a - 1.0) / 2.0 - a**3 / 3.0
    assert eng.evaluate(0.25, 0.5) == pytest.approx(moment / area, abs=1e-15)


def test_rule_parse() -> None:
    rule = Rule.parse("if x1 is hi and x2 is not small then y is neg with 0.5",
                      (X1, X2), (Y,))
    assert rule == Rule((2, -1), (1,), weight=0.5, connective="and")
    rule = Rule.parse("IF x2 is big OR x1 is lo THEN y is pos", (X1, X2), (Y,))
    assert rule == Rule((1, 2), (2,), connective="or")
    for bad, msg in [("if x1 is hi and x2 is big or x1 is lo then y is pos",
                      r"^rule = '.*': must be written with one connective"),
                     ("x1 is hi then y is pos",
                      r"^rule = 'x1 is hi then y is pos': must be 'if <conditions> then"),
                     ("if x3 is hi then y is pos",
                      r"^rule '.*': variable = 'x3': must be an input, one of \['x1', 'x2'\]$"),
                     ("if x1 is mid then y is pos",
                      r"^.variable 'x1' term = 'mid': must be one of \['lo', 'hi'\].$")]:
        with pytest.raises((ValueError, KeyError), match=msg):
            Rule.parse(bad, (X1, X2), (Y,))


def test_rule_table() -> None:
    rules = rule_table([["neg", "pos"], ["pos", "neg"]], (X1, X2), Y)
    assert [r.antecedent for r in rules] == [(1, 1), (1, 2), (2, 1), (2, 2)]
    assert [r.consequent for r in rules] == [(1,), (2,), (2,), (1,)]
    with pytest.raises(ValueError, match=r"^rule table shape = '1x\[2\]': must be 2x2 "
                       r"\(x1 rows x x2 columns\)$"):
        rule_table([["neg", "pos"]], (X1, X2), Y)


def test_scalar_returns_float_and_arrays_broadcast() -> None:
    eng = paper_engine()
    s = eng.evaluate(0.3, -0.2)
    assert type(s) is float
    assert type(eng.evaluate(1, 0)) is float
    e = np.linspace(-1.0, 1.0, 4)[:, None]
    de = np.linspace(-1.0, 1.0, 3)[None, :]
    out = eng.evaluate(e, de)
    assert isinstance(out, np.ndarray) and out.shape == (4, 3)
    assert eng.evaluate(np.float64(0.3), np.float64(-0.2)) == s
    assert eng.evaluate(np.array(0.3), -0.2) == s
    assert np.shape(eng.evaluate(np.array([0.3]), -0.2)) == (1,)
    assert eng.evaluate_rows([[0.3, -0.2]]).shape == (1, 1)
    assert eng(0.3, -0.2) == s
    with pytest.raises(TypeError, match=r"^evaluate\(\) number of inputs = 1: must be "
                       r"2 \['displacement_error', 'displacement_error_rate'\]$"):
        eng.evaluate(0.3)
    with pytest.raises(ValueError, match=r"^rows shape = \(3, 3\): must be \(N, 2\)$"):
        eng.evaluate_rows(np.zeros((3, 3)))


def test_several_outputs_return_a_tuple() -> None:
    y2 = OutputVariable("y2", (0.0, 2.0), (Triangle("a", 0.0, 0.5, 1.0),
                                           Triangle("b", 1.0, 1.5, 2.0)))
    eng = Engine((X1, X2), (Y, y2), (Rule((1, 0), (1, 2)), Rule((2, 0), (2, 0))))
    s = eng.evaluate(0.3, 0.5)
    assert isinstance(s, tuple) and len(s) == 2 and all(type(v) is float for v in s)
    assert isinstance(s[1], float)
    assert s[0] == Engine((X1, X2), (Y,), (Rule((1, 0), (1,)), Rule((2, 0), (2,))))(0.3, 0.5)
    assert s[1] == pytest.approx(1.5, abs=1e-15)
    arr = eng.evaluate(np.array([0.3, 0.9]), 0.5)
    assert isinstance(arr, tuple) and [np.shape(a) for a in arr] == [(2,), (2,)]
    assert tuple(float(np.asarray(a)[0]) for a in arr) == s


def test_with_options_matlab() -> None:
    eng = paper_engine()
    ml = eng.with_options(compat="matlab")
    assert ml.compat == "matlab" and eng.compat == "exact"
    with pytest.raises(TypeError, match="matlab"):  # compat is the one spelling
        eng.with_options(matlab=True)
    assert ml.rules == eng.rules and ml.inputs == eng.inputs
    # evalfis: 101-point centroid; close to the exact one, but not equal in general
    g = np.linspace(-1.0, 1.0, 41)
    E, D = np.meshgrid(g, g)
    exact, sampled = np.asarray(eng.evaluate(E, D)), np.asarray(ml.evaluate(E, D))
    assert np.max(np.abs(exact - sampled)) < 0.02
    assert np.any(exact != sampled)
    # MATLAB mode: NaN input gives the middle of the output range, inputs not clamped
    assert ml.evaluate(math.nan, 0.2) == 0.0
    assert paper_engine(compat="matlab").evaluate(0.3, 0.1) == ml.evaluate(0.3, 0.1)


def test_engine_is_frozen_value() -> None:
    eng = paper_engine()
    assert eng == paper_engine()
    with pytest.raises(AttributeError):
        eng.name = "x"  # type: ignore[misc]


def test_mom_of_a_tiny_plateau_stays_in_range() -> None:
    """Known src bug (found by test_properties): MOM sums midpoint * length of each
    plateau; for a plateau [2.6e-290, 1.05e-186] that product underflows to 0 and
    MOM returns 0.0, outside the output range (expected ~5.27e-187)."""
    x = InputVariable("x", (-1.0, 1.0), (Triangle("a", -1.0, 0.0, 1.0),))
    lo, c = 2.5983969112477443e-290, 1.0537280804890284e-186
    out = OutputVariable("z", (lo, 1.0), (Trapezoid("p", 0.0, 0.0, c, 1.0),))
    eng = Engine((x,), (out,), (Rule((0,), (1,)),), defuzzifier="mom")
    assert eng.evaluate(0.0) == pytest.approx(0.5 * (lo + c), rel=1e-12, abs=0.0)

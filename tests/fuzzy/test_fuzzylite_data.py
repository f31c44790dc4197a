"""fuzzylite's 39 example systems (``../shared/testdata/fuzzylite``), each in three
formats with fuzzylite 6's own outputs (``.fld``), read in place.

* Every system loads from its ``.fis``, ``.fll`` and ``.fcl``, or is refused with an
  error naming the feature (one system: ``Function`` terms).
* The three files give the same engine (what a format cannot hold set aside), so
  their exact-mode outputs on the ``.fld`` grid agree to 1e-12 (they are equal).
* In ``compat="fuzzylite"`` mode each ``.fll`` reproduces its ``.fld``.  The
  tolerance is argued from the dataset's print precision: outputs are printed with
  9 decimals (error <= 5e-10), and so are the inputs, so fuzzylite evaluated at a
  point up to 5e-10 away from the printed one; the output then moves by up to
  ``|dy/dx| * 5e-10`` per input.  Per row: ``tol = 2 (5e-10 (1 + sum |dy/dx_i|))``,
  with the slope by central differences of our own engine, and 1e-12 relative for
  the summation order.  The files' parameters are rounded to 3 decimals, but the
  datasets were computed from these same rounded files, so rounding adds nothing.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzycoupling.fuzzy import (
    Engine,
    FisFormatError,
    dumps_fcl,
    dumps_fll,
    loads_fcl,
    loads_fis,
    loads_fll,
    read_fcl,
    read_fis,
    read_fll,
)
from strategies import fuzzylite_engines
from testdata_paths import fuzzylite_testdata_dir

SYSTEMS = sorted(str(p.relative_to(fuzzylite_testdata_dir()).with_suffix(""))
                 for p in fuzzylite_testdata_dir().glob("**/*.fll"))
REFUSED = {"takagi-sugeno/approximation": "Function terms (expressions) are not supported"}
# fuzzylite's .fis export drops an output variable from an antecedent (chained rules):
# it writes index 0, so the .fis holds rules without those conditions
CHAINED = {"mamdani/Laundry", "mamdani/SimpleDimmerChained", "mamdani/SimpleDimmerInverse"}
READERS = {".fis": read_fis, ".fll": read_fll, ".fcl": read_fcl}


def load(base: Path, ext: str) -> Engine:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Version=6.0 dialect notes
        return READERS[ext](base.with_suffix(ext))


def dataset(base: Path, n_in: int) -> tuple[np.ndarray, np.ndarray]:
    data = np.loadtxt(base.with_suffix(".fld"), skiprows=1, ndmin=2)
    return data[:, :n_in], data[:, n_in:]


def held_by_fis(e: Engine) -> Engine:
    """``e`` without what a .fis file cannot hold (defaults, locks, resolution, name)."""
    outs = tuple(replace(o, default=None, lock_range=False, lock_previous=False,
                         resolution=None) for o in e.outputs)
    ins = tuple(replace(i, lock_range=False) for i in e.inputs)
    return e.with_options(inputs=ins, outputs=outs, name="system")


def comparable(e: Engine) -> Engine:
    """``e`` with NaN defaults (which compare unequal) replaced by a marker value."""
    marker = 0.123456789
    outs = tuple(replace(o, default=marker) if o.default is not None and math.isnan(o.default)
                 else o for o in e.outputs)
    return e.with_options(outputs=outs)


def test_the_examples_are_all_here(fuzzylite_dir: Path) -> None:
    assert len(SYSTEMS) == 39
    for s in SYSTEMS:
        for ext in (".fis", ".fcl", ".fld"):
            assert (fuzzylite_dir / s).with_suffix(ext).is_file()


@pytest.mark.parametrize("ext", [".fis", ".fll", ".fcl"])
@pytest.mark.parametrize("system", SYSTEMS)
def test_every_system_loads_or_is_refused_clearly(fuzzylite_dir: Path, system: str,
                                                  ext: str) -> None:
    if system in REFUSED:
        with pytest.raises(FisFormatError, match=re.escape(REFUSED[system])) as info:
            load(fuzzylite_dir / system, ext)
        assert info.value.line is not None
        return
    engine = load(fuzzylite_dir / system, ext)
    _, Y = dataset(fuzzylite_dir / system, len(engine.inputs))
    assert Y.shape[1] == len(engine.outputs)


@pytest.mark.parametrize("system", sorted(set(SYSTEMS) - set(REFUSED)))
def test_three_formats_give_the_same_engine(fuzzylite_dir: Path, system: str) -> None:
    base = fuzzylite_dir / system
    fis, fll, fcl = (load(base, ext) for ext in (".fis", ".fll", ".fcl"))
    # fuzzylite's FCL export writes neither the resolution nor an input's lock-range
    no_res = tuple(replace(o, resolution=None) for o in fll.outputs)
    unlocked = tuple(replace(i, lock_range=False) for i in fll.inputs)
    assert comparable(fcl) == comparable(fll.with_options(outputs=no_res, inputs=unlocked))
    if system in CHAINED:
        chained = [r for r in fll.rules if r.chained]
        assert chained and len(fis.rules) == len(fll.rules)
        for a, b in zip(fis.rules, fll.rules, strict=True):
            assert a == replace(b, chained=()) if b.chained else a == b
        return
    assert held_by_fis(fis) == held_by_fis(fll)
    X, _ = dataset(base, len(fll.inputs))
    if not fll.compiled:
        X = X[::16]  # the numpy path's adaptive quadrature is slower; equal engines anyway
    ya, yb = held_by_fis(fis).evaluate_rows(X), held_by_fis(fll).evaluate_rows(X)
    np.testing.assert_allclose(ya, yb, rtol=0.0, atol=1e-12)


def _slope(engine: Engine, X: np.ndarray) -> np.ndarray:
    slope = np.zeros((X.shape[0], len(engine.outputs)))
    for i, var in enumerate(engine.inputs):
        h = 1e-6 * (var.range[1] - var.range[0])
        Xp, Xm = X.copy(), X.copy()
        Xp[:, i] += h
        Xm[:, i] -= h
        with np.errstate(invalid="ignore"):
            d = np.abs(engine.evaluate_rows(Xp) - engine.evaluate_rows(Xm)) / (2 * h)
        slope += np.nan_to_num(d, nan=0.0, posinf=0.0)
    return slope


@pytest.mark.parametrize("system", sorted(set(SYSTEMS) - set(REFUSED)))
def test_fuzzylite_mode_reproduces_the_datasets(fuzzylite_dir: Path, system: str) -> None:
    base = fuzzylite_dir / system
    engine = load(base, ".fll").with_options(compat="fuzzylite")
    X, ref = dataset(base, len(engine.inputs))
    Y = engine.evaluate_rows(X)
    same = (Y == ref) | (np.isnan(Y) & np.isnan(ref))  # nan: no rule fired; inf: Tsukamoto
    tol = 2 * 5e-10 * (1.0 + _slope(engine, X)) + 1e-12 * np.abs(np.nan_to_num(ref))
    with np.errstate(invalid="ignore"):  # inf - inf where both are inf: `same` covers it
        err = np.where(same, 0.0, np.abs(Y - ref))
    assert np.all(err <= tol), (float(err.max()), np.unravel_index(np.argmax(err / tol),
                                                                   err.shape))


def test_lock_previous_repeats_the_last_value() -> None:
    text = """Engine: t
InputVariable: x
  range: 0 1
  term: a Triangle 0 0.25 0.5
OutputVariable: y
  range: 0 1
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: true
  term: c Constant 0.7
RuleBlock: r
  rule: if x is a then y is c
"""
    engine = loads_fll(text).with_options(compat="fuzzylite")
    y = engine.evaluate_rows(np.array([[0.9], [0.25], [0.9]]))[:, 0]
    assert math.isnan(y[0]) and y[1] == y[2] == 0.7
    assert math.isnan(engine.with_options(compat="exact").evaluate(0.9))  # default nan


def _as_read(e: Engine) -> Engine:
    outs = tuple(replace(o, default=o.default_value) for o in e.outputs)
    return e.with_options(outputs=outs)


def _same(a: Engine, b: Engine) -> None:
    # nan defaults compare unequal as floats; compare their text instead
    assert dumps_fll(a) == dumps_fll(b)
    assert [o.default_value for o in a.outputs] == pytest.approx(
        [o.default_value for o in b.outputs], nan_ok=True, abs=0.0, rel=0.0)


@settings(max_examples=120, deadline=None)
@given(fuzzylite_engines())
def test_random_engines_round_trip_through_fll(engine: Engine) -> None:
    back = loads_fll(dumps_fll(engine))
    _same(back, _as_read(engine))
    assert back.rules == engine.rules


@settings(max_examples=120, deadline=None)
@given(fuzzylite_engines(resolution=False))
def test_random_engines_round_trip_through_fcl(engine: Engine) -> None:
    back = loads_fcl(dumps_fcl(engine))
    _same(back, _as_read(engine))
    assert back.rules == engine.rules


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_mangled_files_give_format_errors_only(fuzzylite_dir: Path, data: st.DataObject) -> None:
    # hostile input: any edit of a real file either reads or raises FisFormatError
    ext = data.draw(st.sampled_from([".fis", ".fll", ".fcl"]))
    base = fuzzylite_dir / data.draw(st.sampled_from(["hybrid/tipper", "mamdani/AllTerms",
                                                      "tsukamoto/tsukamoto"]))
    text = base.with_suffix(ext).read_text()
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 12)))
        text = text[:i] + data.draw(st.text("x1.-:=;()[], \n'#%", max_size=6)) + text[j:]
    loads = {".fis": loads_fis, ".fll": loads_fll, ".fcl": loads_fcl}[ext]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loads(text)
    except FisFormatError:
        pass

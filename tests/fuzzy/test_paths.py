"""The grid-and-Ruspini-only compilation of the kernel (``infer_row(..., all_paths=None)``).

A scenario whose fuzzy systems run on the fused grid front end and the Ruspini path
alone (:func:`fuzzycoupling.fuzzy.kernel.ruspini_grid`) is compiled without the
one-pass and general paths, which are most of the kernel's compile time.  That
variant must give the same doubles as the full compilation (the same statements run),
and a system that needs another path must get NaN, never a silently wrong value.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.fuzzy import paper_engine
from testdata_paths import fis_testdata_dir


def _rows(fspec: np.ndarray, ispec: np.ndarray, X: np.ndarray, all_paths: bool | None
          ) -> np.ndarray:
    fw, iw = k.make_work(ispec)
    Y = np.empty((X.shape[0], int(ispec[k.H_NOUT])))
    for n in range(X.shape[0]):
        k.infer_row(X, Y, n, fspec, ispec, fw, iw, all_paths)
    return Y


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("dead_zone", [0.0, 0.1, 0.35])
def test_paper_system_same_doubles(sign: int, dead_zone: float) -> None:
    spec = paper_engine(dead_zone, reference_sign=sign).spec
    assert k.ruspini_grid(spec.ispec)
    rng = np.random.default_rng(7)
    X = np.vstack([rng.uniform(-1.5, 1.5, (400, 2)),          # across and beyond the range
                   rng.uniform(-dead_zone, dead_zone, (50, 2)),  # inside the dead zone
                   [[0.0, 0.0], [1.0, -1.0], [-1.0, 1.0], [np.nan, 0.2]]])
    full = _rows(spec.fspec, spec.ispec, X, True)
    fast = _rows(spec.fspec, spec.ispec, X, None)
    np.testing.assert_array_equal(fast.view(np.int64), full.view(np.int64))


def test_other_paths_give_nan_not_a_value() -> None:
    """A system off the grid or the Ruspini path is refused by the small compilation."""
    spec = paper_engine(0.1).spec
    off_grid = k.path_spec(spec.fspec, spec.ispec, one_pass=True, ruspini=True, grid=False)
    one_pass = k.path_spec(spec.fspec, spec.ispec, ruspini=False, one_pass=True)
    X = np.array([[0.4, -0.2], [0.9, 0.3]])
    for fspec, ispec in (off_grid, one_pass):
        assert not k.ruspini_grid(ispec)
        assert np.isfinite(_rows(fspec, ispec, X, True)).all()
        assert np.isnan(_rows(fspec, ispec, X, None)).all()


def test_shipped_fis_files_classified() -> None:
    """``ruspini_grid`` accepts only specs whose every output has the Ruspini path on."""
    d = fis_testdata_dir()
    if not d.is_dir():
        pytest.skip("the MATLAB .fis test data (../shared/testdata/fis) is absent")
    from fuzzycoupling.fuzzy import read_fis

    seen = 0
    for path in sorted(d.glob("*.fis")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the data's own oddities, tested elsewhere
            try:
                ispec = read_fis(path).spec.ispec
            except (ValueError, OSError):
                continue
        stride = int(ispec[k.H_TMAX]) + 1
        every = all(ispec[ispec[k.H_RUSP] + o * stride] != 0
                    for o in range(int(ispec[k.H_NOUT])))
        expect = bool(ispec[k.H_GRID] and not ispec[k.H_MATLAB] and ispec[k.H_RUSPINI]
                      and ispec[k.H_TYPE] == k.TYPE_MAMDANI and every)
        assert k.ruspini_grid(ispec) == expect, path.name
        seen += 1
    assert seen > 0


@pytest.mark.parametrize("agg", [k.AGG_MAX, k.AGG_SUM])
@pytest.mark.parametrize("imp", [k.IMP_MIN, k.IMP_PROD])
def test_linear_full_set_centroid_same_doubles(imp: int, agg: int) -> None:
    """The full-set centroid table of a triangle or trapezoid, which ``pack`` computes
    by the interpreter on the linear-only branch, equals the compiled general path's
    to the last bit."""
    from fuzzycoupling.fuzzy.kernel._pack import _full_set_centroid, _linear_centroid

    rng = np.random.default_rng(11)
    shapes = [(k.TRI, np.sort(rng.uniform(-2.0, 2.0, 3))) for _ in range(150)]
    shapes += [(k.TRAP, np.sort(rng.uniform(-2.0, 2.0, 4))) for _ in range(150)]
    shapes += [(k.TRI, np.array([-1.0, -1.0, 0.5])), (k.TRI, np.array([0.0, 1.0, 1.0])),
               (k.TRAP, np.array([-3.0, -3.0, -1.0, 0.0])), (k.TRI, np.array([-0.5, 0.0, 0.5]))]
    for kind, q in shapes:
        p = np.zeros(4)
        p[:q.size] = q
        lo, hi = sorted(rng.uniform(-2.5, 2.5, 2))
        compiled = _full_set_centroid(lo, hi, kind, p, imp, agg, True)
        with np.errstate(all="ignore"):
            interp = _linear_centroid()(lo, hi, kind, p, imp, agg, None)
        assert np.float64(interp).view(np.int64) == np.float64(compiled).view(np.int64), \
            (kind, p, lo, hi)


def test_pack_centroid_table_of_the_paper_system() -> None:
    """The paper system's table (``H_TCENT``) holds the compiled general path's values."""
    from fuzzycoupling.fuzzy.kernel._pack import _full_set_centroid

    for sign in (1, -1):
        engine = paper_engine(0.1, reference_sign=sign)
        ispec, fspec = engine.spec.ispec, engine.spec.fspec
        out = engine.outputs[0]
        lo, hi = out.range
        for t, term in enumerate(out.terms):
            p = np.zeros(4)
            p[:len(term.params)] = term.params
            want = _full_set_centroid(lo, hi, term.kind, p, k.IMP_MIN, k.AGG_MAX, True)
            got = fspec[ispec[k.H_TCENT] + t]
            assert np.float64(got).view(np.int64) == np.float64(want).view(np.int64)

"""The kernel's fused grid front end (:func:`fuzzycoupling.fuzzy.kernel._grid._fire_grid`).

Two inputs whose terms overlap only with their neighbours and a complete AND grid
rule base: only the <= 2 terms per input that can be nonzero are evaluated, by the
same membership code, and only the <= 4 rules they fire.  Every skipped rule has
strength exactly 0, so the results must be the same doubles as the unfused path
(``_read_inputs`` and ``_fire_rules`` of :mod:`fuzzycoupling.fuzzy.kernel._firing`),
compared bit for bit here on points chosen to hit every branch: range ends, every term
breakpoint exactly (and one ulp either side), out-of-range (clamped) inputs, +0.0
and -0.0 (the dead zone), and uniform random points.
"""

from __future__ import annotations

import numpy as np
import pytest

from fuzzycoupling.fuzzy import Engine, InputVariable, OutputVariable, Rule, paper_engine
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.fuzzy.membership import Trapezoid, Triangle


def _run(spec: tuple[np.ndarray, np.ndarray], X: np.ndarray, n_out: int) -> np.ndarray:
    Y = np.empty((X.shape[0], n_out))
    k.evaluate_into(X, Y, spec[0], spec[1])
    return Y


def _points(engine: Engine, rng: np.random.Generator, n: int) -> np.ndarray:
    """Random rows plus every pair of special values per input."""
    special = []
    for v in engine.inputs:
        lo, hi = v.range
        vals = [lo, hi, 0.0, -0.0, lo - 0.5, hi + 0.5, 2 * lo - 1, 2 * hi + 1]
        for t in v.terms:
            for p in (getattr(t, q) for q in "abcd" if hasattr(t, q)):
                vals += [p, np.nextafter(p, -np.inf), np.nextafter(p, np.inf)]
        special.append(np.array(vals))
    grid = np.array(np.meshgrid(*special)).reshape(2, -1).T
    lo = np.array([v.range[0] for v in engine.inputs])
    hi = np.array([v.range[1] for v in engine.inputs])
    span = hi - lo
    rand = rng.uniform(lo - 0.1 * span, hi + 0.1 * span, (n, 2))
    return np.ascontiguousarray(np.vstack([grid, rand]))


def _same(engine: Engine, X: np.ndarray) -> None:
    spec = (engine.spec.fspec, engine.spec.ispec)
    assert spec[1][k.H_GRID] == 1
    n_out = len(engine.outputs)
    for one_pass, rusp in ((True, True), (True, False), (False, False)):
        on = k.path_spec(*spec, one_pass=one_pass, ruspini=rusp, grid=True)
        off = k.path_spec(*spec, one_pass=one_pass, ruspini=rusp, grid=False)
        assert on[1][k.H_GRID] == 1 and off[1][k.H_GRID] == 0
        y_on = _run(on, X, n_out)
        y_off = _run(off, X, n_out)
        assert np.array_equal(y_on.view(np.int64), y_off.view(np.int64))
        if not one_pass:
            break


@pytest.mark.parametrize("sign", [1, -1])
def test_paper_engine_bit_identical(sign: int) -> None:
    rng = np.random.default_rng(12 + sign)
    for d in [(0.0, 0.0), (0.1, 0.1), (0.3, 0.05), (0.9, 0.6)]:
        e = paper_engine(d, reference_sign=sign)
        _same(e, _points(e, rng, 30_000))


def _partition(rng: np.random.Generator, name: str, lo: float, hi: float
               ) -> InputVariable:
    """A random partition: terms overlapping only their neighbours (a trapezoid
    or a triangle each, in random order)."""
    n = int(rng.integers(1, 7))
    cuts = np.sort(rng.uniform(lo, hi, 2 * n))
    terms = []
    for j in range(n):
        a = float(cuts[2 * j - 1]) if j else lo - float(rng.uniform(0, 1))
        d = float(cuts[2 * j + 2]) if j < n - 1 else hi + float(rng.uniform(0, 1))
        b, c = float(cuts[2 * j]), float(cuts[2 * j + 1]) if j < n - 1 else hi
        b = max(a, b)
        if rng.random() < 0.5:
            terms.append(Trapezoid(f"t{j}", a, b, max(b, c), max(b, c, d)))
        else:
            terms.append(Triangle(f"t{j}", a, b, max(b, d)))
    order = rng.permutation(n)
    return InputVariable(name, (lo, hi), tuple(terms[q] for q in order))


def test_random_grid_systems_bit_identical() -> None:
    rng = np.random.default_rng(2026)
    total = 0
    for s in range(40):
        ins = [_partition(rng, f"x{i}", -1.0, 1.0) for i in range(2)]
        p = np.sort(rng.uniform(-1, 1, 5))
        out = OutputVariable("y", (-1.0, 1.0), tuple(
            Triangle(f"o{j}", float(p[j]) - 0.4, float(p[j]), float(p[j]) + 0.4)
            for j in range(5)))
        pairs = [(a, b) for a in range(len(ins[0].terms)) for b in range(len(ins[1].terms))]
        order = rng.permutation(len(pairs))
        rules = tuple(Rule((pairs[q][0] + 1, pairs[q][1] + 1), (int(rng.integers(1, 6)),))
                      for q in order)
        e = Engine(tuple(ins), (out,), rules, name=f"grid{s}",
                   implication=str(rng.choice(["min", "prod"])))
        X = _points(e, rng, 2_000)
        total += X.shape[0]
        _same(e, X)
    assert total >= 100_000


def test_detection() -> None:
    """A missing or repeated cell, an OR rule, a NOT antecedent, prod AND, or terms
    overlapping beyond their neighbours switch the fused path off."""
    base = paper_engine(0.1)
    assert base.spec.ispec[k.H_GRID] == 1

    def grid(rules: tuple[Rule, ...] = base.rules, inputs: tuple[InputVariable, ...]
             = base.inputs, **kw: str) -> bool:
        e = Engine(inputs, base.outputs, rules, **kw)
        return bool(e.spec.ispec[k.H_GRID] == 1)

    r = base.rules
    assert grid()
    assert not grid(r[1:])
    assert not grid((r[0], *r[:-1]))
    assert not grid((Rule(r[0].antecedent, r[0].consequent, 1.0, "or"), *r[1:]))
    assert not grid((Rule((-r[0].antecedent[0], r[0].antecedent[1]), r[0].consequent),
                     *r[1:]))
    assert not grid(and_method="prod")
    v = base.inputs[0]
    wide = (*v.terms[:2], Triangle("w", -1.0, 0.0, 1.0), *v.terms[3:])
    assert not grid(inputs=(InputVariable(v.name, v.range, wide), base.inputs[1]))
    assert k.path_spec(base.spec.fspec, base.spec.ispec, one_pass=True, ruspini=True,
                       grid=False)[1][k.H_GRID] == 0

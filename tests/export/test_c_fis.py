"""Exported ``.fis`` evaluators against the Python engine: every file of the MATLAB
corpus the exporter accepts, random piecewise-linear Mamdani and Sugeno systems, and
the refusals.

Tolerance 1e-12 absolute (the issue's).  The C code is the kernel's statements in the
kernel's order on the same doubles, so piecewise-linear systems come out identical:
their evaluation is +, -, *, / only, each correctly rounded.  Smooth *input* sets
call ``exp``/``pow``: glibc's, in C and (through LLVM) in numba, so those agree too
unless the two libm calls differ in the last bit, which the bound covers.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from c_build import CEvaluator, compile_lib

from fuzzycoupling.export import ExportError, export_fis
from fuzzycoupling.fuzzy import Engine, InputVariable, OutputVariable, Rule, paper_engine, read_fis
from fuzzycoupling.fuzzy import kernel as kern
from fuzzycoupling.fuzzy.membership import Constant, Gaussian, Linear, Trapezoid, Triangle


def _points(engine: Engine, rng: np.random.Generator, n: int) -> np.ndarray:
    """Random rows: mostly inside the ranges, some 20 % beyond them, term vertices."""
    cols = []
    for v in engine.inputs:
        lo, hi = v.range
        w = hi - lo
        x = rng.uniform(lo - 0.2 * w, hi + 0.2 * w, n)
        verts = [p for t in v.terms for p in t.params]
        if verts:
            pick = rng.random(n) < 0.15
            x[pick] = rng.choice(verts, int(pick.sum()))
        cols.append(x)
    return np.stack(cols, axis=1)


def _compare(engine: Engine, ev: CEvaluator, X: np.ndarray) -> tuple[float, int]:
    """max |C − Python| over the rows of X, and how many rows were bit-identical."""
    Y = engine.evaluate_rows(X)
    worst = 0.0
    same = 0
    for x, y in zip(X, Y, strict=True):
        out, status = ev(x)
        inside = all(v.range[0] <= a <= v.range[1] for a, v in zip(x, engine.inputs,
                                                                    strict=True))
        assert status == (0 if inside else 2)
        d = max(abs(a - b) for a, b in zip(out, y, strict=True))
        worst = max(worst, d)
        same += out == list(y)
    return worst, same


def _corpus(fis_dir: Path) -> list[tuple[str, Engine]]:
    out = []
    for path in sorted(fis_dir.glob("*.fis")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                out.append((path.name, read_fis(path)))
            except ValueError:
                continue  # not type 1 (test_fis.py covers the reader's refusals)
    return out


def _pl(engine: Engine) -> bool:
    return all(t.piecewise_linear or isinstance(t, Constant | Linear)
               for v in engine.inputs + engine.outputs for t in v.terms)


def test_corpus_files_match_the_python_engine(fis_dir: Path, tmp_path: Path) -> None:
    """Every type-1 file: exported and equal to 1e-12, or refused for a reason that
    names a smooth output set or the probor aggregation."""
    accepted = []
    for i, (name, engine) in enumerate(_corpus(fis_dir)):
        try:
            accepted.append((name, engine, export_fis(engine, prefix=f"f{i}", source=name)))
        except ExportError as exc:
            msg = str(exc)
            smooth = [t.name for v in engine.outputs for t in v.terms if not t.piecewise_linear]
            assert (engine.aggregation == "probor" and "'probor' with" in msg) or any(
                repr(s) in msg for s in smooth), msg
    names = [a[0] for a in accepted]
    # the piecewise-linear type-1 files (all sets triangles/trapezoids/constants/linear)
    pl = [n for n, e in _corpus(fis_dir) if _pl(e)]
    assert set(pl) <= set(names) and len(pl) >= 8, (pl, names)
    lib = compile_lib([e for _, _, e in accepted], tmp_path)
    rng = np.random.default_rng(12)
    report = []
    for name, engine, e in accepted:
        ev = CEvaluator(lib, e.prefix, len(engine.inputs), len(engine.outputs))
        worst, same = _compare(engine, ev, _points(engine, rng, 400))
        assert worst <= 1e-12, (name, worst)
        if _pl(engine) and engine.aggregation != "probor":
            assert same == 400, (name, same)
        report.append(f"{name}: max {worst:.3g}, identical {same}/400")
    print("\n".join(report))


def _random_pl_engine(rng: np.random.Generator, i: int) -> Engine:
    """A random Mamdani system of triangles/trapezoids (2-3 inputs, 1-2 outputs, NOT
    and don't-care entries, weights, every operator; no mom/som/lom with probor)."""

    def term(name: str, lo: float, hi: float) -> Triangle | Trapezoid:
        xs = np.sort(rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo), 4))
        if rng.random() < 0.5:
            return Triangle(name, float(xs[0]), float(xs[1]), float(xs[3]))
        return Trapezoid(name, *(float(v) for v in xs))

    def variable(cls: type[InputVariable], name: str) -> InputVariable:
        lo = float(rng.uniform(-2, 1))
        hi = lo + float(rng.uniform(0.5, 3))
        terms = tuple(term(f"{name}{j}", lo, hi) for j in range(int(rng.integers(1, 6))))
        return cls(name, (lo, hi), terms)

    inputs = tuple(variable(InputVariable, f"x{j}") for j in range(int(rng.integers(2, 4))))
    outputs = tuple(OutputVariable(v.name, v.range, v.terms, default=float(rng.uniform(*v.range)))
                    for v in (variable(OutputVariable, f"y{j}")
                              for j in range(int(rng.integers(1, 3)))))
    agg = str(rng.choice(["max", "sum", "probor"]))
    defuzz = ["centroid", "bisector"] + ([] if agg == "probor" else ["mom", "som", "lom"])
    rules = []
    for _ in range(int(rng.integers(1, 15))):
        ante = tuple(int(rng.integers(-len(v.terms), len(v.terms) + 1)) for v in inputs)
        cons = tuple(int(rng.integers(-len(v.terms), len(v.terms) + 1)) for v in outputs)
        rules.append(Rule(ante, cons, float(rng.choice([1.0, rng.uniform(0, 1)])),
                          "or" if rng.random() < 0.3 else "and"))
    return Engine(inputs, outputs, tuple(rules), name=f"random{i}",
                  and_method=rng.choice(["min", "prod"]), or_method=rng.choice(["max", "probor"]),
                  implication=rng.choice(["min", "prod"]), aggregation=agg,
                  defuzzifier=rng.choice(defuzz),
                  on_out_of_range="clamp")


def _random_sugeno(rng: np.random.Generator, i: int) -> Engine:
    n_in = int(rng.integers(1, 4))
    inputs = tuple(InputVariable(f"x{j}", (-1.0, 1.0), tuple(
        Gaussian(f"g{t}", float(rng.uniform(0.1, 0.6)), float(rng.uniform(-1, 1)))
        if rng.random() < 0.3 else Triangle(f"t{t}", *sorted(float(v) for v in
                                                             rng.uniform(-1.5, 1.5, 3)))
        for t in range(int(rng.integers(1, 4))))) for j in range(n_in))
    terms = tuple(Constant(f"c{t}", float(rng.normal())) if rng.random() < 0.5 else
                  Linear(f"l{t}", tuple(float(v) for v in rng.normal(size=n_in + 1)))
                  for t in range(3))
    out = OutputVariable("y", (-5.0, 5.0), terms, default=0.5)
    rules = tuple(Rule(tuple(int(rng.integers(-len(v.terms), len(v.terms) + 1)) for v in inputs),
                       (int(rng.integers(0, 4)),), float(rng.uniform(0.2, 1)))
                  for _ in range(int(rng.integers(1, 8))))
    return Engine(inputs, (out,), rules, name=f"sugeno{i}", type="sugeno",
                  and_method=rng.choice(["min", "prod"]), defuzzifier=rng.choice(["wtaver",
                                                                                  "wtsum"]))


def test_random_systems_match_the_python_engine(tmp_path: Path) -> None:
    rng = np.random.default_rng(13)
    engines = [_random_pl_engine(rng, i) for i in range(40)] + \
        [_random_sugeno(rng, i) for i in range(15)]
    exports = [export_fis(e, prefix=f"r{i}", source="random") for i, e in enumerate(engines)]
    lib = compile_lib(exports, tmp_path)
    worst_all = 0.0
    for e, x in zip(engines, exports, strict=True):
        ev = CEvaluator(lib, x.prefix, len(e.inputs), len(e.outputs))
        worst, same = _compare(e, ev, _points(e, rng, 300))
        assert worst <= 1e-12, (e.name, e.defuzzifier, worst)
        if _pl(e):
            assert same == 300, (e.name, e.aggregation, same)
        worst_all = max(worst_all, worst)
    print(f"random systems: max |C - Python| = {worst_all:.3g}")


def test_nan_inf_and_error_policy(tmp_path: Path) -> None:
    """NaN/inf: every output its default, status NOT_FINITE (Python raises); with
    ``on_out_of_range="error"`` an out-of-range input does the same with OUT_OF_RANGE."""
    rng = np.random.default_rng(14)
    e = _random_pl_engine(rng, 0)
    strict = e.with_options(on_out_of_range="error", name="strict")
    lib = compile_lib([export_fis(e, prefix="a"), export_fis(strict, prefix="b")], tmp_path)
    defaults = [v.default_value for v in e.outputs]
    n_in = len(e.inputs)
    for prefix in ("a", "b"):
        ev = CEvaluator(lib, prefix, n_in, len(e.outputs))
        for bad in (math.nan, math.inf, -math.inf):
            out, status = ev([bad] + [0.0] * (n_in - 1))
            assert status & 1 and out == defaults
    ev = CEvaluator(lib, "b", n_in, len(e.outputs))
    hi = e.inputs[0].range[1]
    out, status = ev([hi + 1.0] + [e.inputs[j].range[0] for j in range(1, n_in)])
    assert status == 2 and out == defaults
    with pytest.raises(ValueError, match=r"^input '\w+' = [-+.e\d]+: must be in its range "
                                         r"\[[-+.e\d]+, [-+.e\d]+\]$"):
        strict.evaluate(*([hi + 1.0] + [v.range[0] for v in e.inputs[1:]]))


def test_smooth_output_set_is_refused_by_name() -> None:
    x = InputVariable("x", (0.0, 1.0), (Triangle("a", 0.0, 0.5, 1.0),))
    y = OutputVariable("y", (0.0, 1.0), (Gaussian("bump", 0.2, 0.5),))
    e = Engine((x,), (y,), (Rule((1,), (1,)),))
    with pytest.raises(ExportError, match=r"output 'y' set 'bump' is gaussmf"):
        export_fis(e)
    with pytest.raises(ExportError, match="matlab = True"):
        export_fis(e.with_options(compat="matlab"))


def _ruspini_engine(rng: np.random.Generator, i: int) -> Engine:
    """The paper's inputs and rules (random dead zones, either table) with a random
    Ruspini output (nine triangles, random peak spacings, peak 0), or a random rule
    base over a Ruspini output on a range that does not contain 0."""
    base = paper_engine((float(rng.uniform(0, 0.9)), float(rng.uniform(0, 0.9))),
                        reference_sign=int(rng.choice([1, -1])))
    imp = str(rng.choice(["min", "prod"]))
    if i % 2 == 0:
        p = [-1.0, *np.sort(rng.uniform(-1, 0, 3)).tolist(), 0.0,
             *np.sort(rng.uniform(0, 1, 3)).tolist(), 1.0]
        rules = base.rules
    else:
        lo = float(rng.uniform(0.0, 2.0))
        p = [lo, *np.sort(rng.uniform(lo, lo + 2.0, 4)).tolist(), lo + 2.0]
        rules = tuple(Rule((int(rng.integers(1, 6)), int(rng.integers(1, 6))),
                           (int(rng.integers(1, len(p) + 1)),), float(rng.uniform(0.1, 1)))
                      for _ in range(12))
    n = len(p)
    terms = tuple(Triangle(f"o{j}", p[j - 1] if j else p[0] - 0.3, p[j],
                           p[j + 1] if j < n - 1 else p[-1] + 0.3) for j in range(n))
    out = OutputVariable("f", (p[0], p[-1]), terms)
    return Engine(base.inputs, (out,), rules, name=f"ruspini{i}", implication=imp)


def test_ruspini_systems_match_the_python_engine_bit_for_bit(tmp_path: Path) -> None:
    """Systems on the kernel's Ruspini path (closed-form centroid per interval between
    two peaks): the C mirror computes the same doubles."""
    rng = np.random.default_rng(15)
    engines = [_ruspini_engine(rng, i) for i in range(12)]
    assert all(e.spec.ispec[kern.H_RUSPINI] == 1 for e in engines)
    exports = [export_fis(e, prefix=f"q{i}", source="ruspini") for i, e in enumerate(engines)]
    lib = compile_lib(exports, tmp_path)
    for e, x in zip(engines, exports, strict=True):
        ev = CEvaluator(lib, x.prefix, len(e.inputs), len(e.outputs))
        worst, same = _compare(e, ev, _points(e, rng, 400))
        assert worst == 0.0 and same == 400, (e.name, e.implication, worst, same)

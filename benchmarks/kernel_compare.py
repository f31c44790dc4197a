"""The fuzzy kernel against the kernel of an earlier commit, bit for bit.

``python -m benchmarks.kernel_compare [COMMIT] [--systems N] [--points M]``
(default 54082dc, the kernel before the one-pass centroid).  The old kernel
(``fuzzy/kernel.py``, or the package ``fuzzy/kernel/`` of later commits) is read with
``git show COMMIT:...`` into a temporary package (nothing is copied into the source
tree); each system is compiled by both kernels' ``pack`` and evaluated by both
kernels' ``evaluate_into``.

Systems: the paper's (random dead zones, both rule tables) and random Mamdani
systems of triangles and trapezoids (1-3 inputs, NOT and don't-care entries,
weights, AND/OR min/prod/max/probor, min or prod implication, max aggregation,
centroid: the one-pass case), half of them mirror-symmetric by construction.
Inputs: uniform over 1.2x each range (so some saturate), the dead zone, term
vertices.  Reports the points compared, how many differ and by how many ulps, and
for the symmetric systems how many points obey f(-x) == -f(x) exactly in the new
kernel and in the old (the random ones by construction only: ties between equal
implied sets are broken by set order, which mirroring does not keep), and how
many dead-zone points give exactly 0.  Systems on the Ruspini path (the paper's) are
compared bit for bit through the one-pass path (``kernel.path_spec``); the Ruspini
path's own distance to the old kernel is reported in ulps of the output range.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path
from types import ModuleType

import numpy as np

from fuzzycoupling.fuzzy import Engine, InputVariable, OutputVariable, Rule, paper_engine
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.fuzzy.membership import Trapezoid, Triangle

ROOT = Path(__file__).resolve().parents[1]
KERNEL = "src/fuzzycoupling/fuzzy/kernel"


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True,
                          text=True).stdout


def old_kernel(commit: str, where: Path) -> ModuleType:
    """The kernel of ``commit`` as a package ``kernel_COMMIT`` under ``where``, its
    imports of itself renamed, compiled without numba's on-disk cache."""
    name = f"kernel_{commit}"
    pkg = where / name
    pkg.mkdir()
    files = [f for f in _git("ls-tree", "-r", "--name-only", commit, "--", f"{KERNEL}/")
             .split() if f.endswith(".py")]
    sources = {Path(f).name: f for f in files} or {"__init__.py": f"{KERNEL}.py"}
    for fname, path in sources.items():
        text = _git("show", f"{commit}:{path}")
        text = text.replace("cache=True", "cache=False")
        (pkg / fname).write_text(text.replace("fuzzycoupling.fuzzy.kernel", name))
    spec = importlib.util.spec_from_file_location(name, pkg / "__init__.py",
                                                  submodule_search_locations=[str(pkg)])
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # the package's modules import each other by name
    spec.loader.exec_module(mod)
    return mod


def old_spec(engine: Engine, old: ModuleType) -> tuple[np.ndarray, np.ndarray]:
    """``engine`` compiled by the old kernel's ``pack`` (same tables, old layout)."""
    new_pack = k.pack
    k.pack = old.pack
    try:
        e2 = dataclasses.replace(engine)
    finally:
        k.pack = new_pack
    return e2.spec.fspec, e2.spec.ispec


def _term(rng: np.random.Generator, name: str, lo: float, hi: float) -> Triangle | Trapezoid:
    w = hi - lo
    xs = np.sort(rng.uniform(lo - 0.3 * w, hi + 0.3 * w, 4))
    if rng.random() < 0.2:  # shared vertices, shoulders, vertical edges
        xs[1] = xs[0] if rng.random() < 0.5 else xs[1]
        xs[2] = xs[3] if rng.random() < 0.5 else xs[2]
    if rng.random() < 0.5:
        return Triangle(name, float(xs[0]), float(xs[1]), float(xs[3]))
    return Trapezoid(name, *(float(v) for v in xs))


def _mirror(t: Triangle | Trapezoid, name: str) -> Triangle | Trapezoid:
    p = [-v for v in reversed(t.params)]
    return Triangle(name, *p) if isinstance(t, Triangle) else Trapezoid(name, *p)


def random_system(rng: np.random.Generator, i: int, symmetric: bool) -> Engine:
    """A random one-pass system; ``symmetric``: mirrored terms and rules, ranges
    symmetric about 0, so that f(-x) = -f(x) exactly in exact arithmetic."""
    n_in = int(rng.integers(1, 4))

    def variable(cls: type[InputVariable], name: str) -> InputVariable:
        if symmetric:
            half = float(rng.uniform(0.5, 2.0))
            lo, hi = -half, half
            base = [_term(rng, f"{name}a{j}", lo, hi) for j in range(int(rng.integers(1, 4)))]
            terms = base + [_mirror(t, f"{name}m{j}") for j, t in enumerate(base)]
            if rng.random() < 0.5:
                c = float(rng.uniform(0.1, 0.8)) * half
                terms.append(Triangle(f"{name}z", -c, 0.0, c))
        else:
            lo = float(rng.uniform(-2, 1))
            hi = lo + float(rng.uniform(0.5, 3))
            terms = [_term(rng, f"{name}{j}", lo, hi) for j in range(int(rng.integers(1, 7)))]
        return cls(name, (lo, hi), tuple(terms))

    inputs = tuple(variable(InputVariable, f"x{j}") for j in range(n_in))
    out = variable(OutputVariable, "y")
    out = OutputVariable(out.name, out.range, out.terms,
                         default=0.0 if symmetric else float(rng.uniform(*out.range)))

    def mirror_index(var: InputVariable, idx: int) -> int:
        """The index of the mirrored term (same sign: NOT stays NOT)."""
        if idx == 0:
            return 0
        n = len(var.terms)
        nb = (n - 1) // 2 if n % 2 else n // 2
        t = abs(idx) - 1
        m = t + nb if t < nb else (t - nb if t < 2 * nb else t)
        return (m + 1) * (1 if idx > 0 else -1)

    rules = []
    for _ in range(int(rng.integers(1, 15))):
        ante = tuple(int(rng.integers(-len(v.terms), len(v.terms) + 1)) if rng.random() < 0.8
                     else int(rng.integers(1, len(v.terms) + 1)) for v in inputs)
        if all(a == 0 for a in ante):
            ante = (1, *ante[1:])
        cons = (int(rng.integers(1, len(out.terms) + 1)) * (1 if rng.random() < 0.9 else -1),)
        w = float(rng.choice([1.0, rng.uniform(0.05, 1)]))
        conn = "or" if rng.random() < 0.25 else "and"
        rules.append(Rule(ante, cons, w, conn))
        if symmetric:
            rules.append(Rule(tuple(mirror_index(v, a) for v, a in zip(inputs, ante,
                                                                         strict=True)),
                              (mirror_index(out, cons[0]),), w, conn))
    return Engine(inputs, (out,), tuple(rules), name=f"random{i}",
                  and_method=str(rng.choice(["min", "prod"])),
                  or_method=str(rng.choice(["max", "probor"])),
                  implication=str(rng.choice(["min", "prod"])), aggregation="max",
                  defuzzifier="centroid")


def points(engine: Engine, rng: np.random.Generator, n: int) -> np.ndarray:
    """Random rows: 1.2x each range, some at term vertices."""
    cols = []
    for v in engine.inputs:
        lo, hi = v.range
        w = hi - lo
        x = rng.uniform(lo - 0.1 * w, hi + 0.1 * w, n)
        verts = [p for t in v.terms for p in t.params]
        pick = rng.random(n) < 0.1
        x[pick] = rng.choice(verts, int(pick.sum()))
        cols.append(x)
    return np.stack(cols, axis=1)


def ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance in units in the last place (ordered-integer difference)."""
    def key(x: np.ndarray) -> np.ndarray:
        i = x.view(np.int64)
        return np.where(i < 0, np.int64(-0x8000000000000000) - i, i)
    return np.abs(key(a) - key(b))


def _eval(mod: ModuleType, spec: tuple[np.ndarray, np.ndarray], X: np.ndarray) -> np.ndarray:
    Y = np.empty((X.shape[0], 1))
    mod.evaluate_into(X, Y, spec[0], spec[1])
    return Y[:, 0]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commit", nargs="?", default="54082dc")
    ap.add_argument("--systems", type=int, default=400)
    ap.add_argument("--points", type=int, default=500)
    ap.add_argument("--paper", type=int, default=40, help="paper systems (random dead zones)")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(20261216)
    with tempfile.TemporaryDirectory() as tmp:
        old = old_kernel(args.commit, Path(tmp))
        n_pts = n_diff = n_sys = 0
        worst = 0
        mirror = {"paper": [0, 0, 0], "random": [0, 0, 0]}  # points, new, old
        zero_n = zero_ok = 0
        r_n = 0
        r_worst = 0.0
        cases: list[tuple[Engine, bool]] = []
        for i in range(args.paper):
            d = (float(rng.uniform(0, 0.9)), float(rng.uniform(0, 0.9)))
            cases.append((paper_engine(d, reference_sign=1 if i % 2 == 0 else -1), True))
        for i in range(args.systems):
            sym = i % 2 == 1
            cases.append((random_system(rng, i, sym), sym))
        for engine, sym in cases:
            X = points(engine, rng, args.points * (4 if engine.name.startswith("fuzzy") else 1))
            if engine.name.startswith("fuzzy"):  # the dead zone: |u| <= d/2 on both inputs
                h = [0.5 * (t.params[2] - t.params[1]) for t in
                     (v.terms[2] for v in engine.inputs)]
                Z = np.column_stack([rng.uniform(-hh, hh, 200) for hh in h])
                X = np.vstack([X, Z])
                zf = _eval(k, (engine.spec.fspec, engine.spec.ispec), Z)
                zero_n += Z.shape[0]
                zero_ok += int(np.sum(zf.view(np.uint64) == 0))
            new_y = _eval(k, (engine.spec.fspec, engine.spec.ispec), X)
            old_y = _eval(old, old_spec(engine, old), X)
            ours = new_y  # the engine's own path, for the mirror tally
            if engine.spec.ispec[k.H_RUSPINI] != 0:
                # the Ruspini path: exact up to rounding, not the old doubles; the
                # one-pass path must still give them
                lo, hi = engine.outputs[0].range
                r_n += X.shape[0]
                r_worst = max(r_worst, float(np.abs(new_y - old_y).max())
                              / (np.finfo(float).eps * max(abs(lo), abs(hi))))
                new_y = _eval(k, k.path_spec(engine.spec.fspec, engine.spec.ispec,
                                             one_pass=True, ruspini=False), X)
            du = ulps(new_y, old_y)
            n_sys += 1
            n_pts += X.shape[0]
            n_diff += int(np.count_nonzero(du))
            worst = max(worst, int(du.max()))
            if sym:
                nm = _eval(k, (engine.spec.fspec, engine.spec.ispec), -X)
                om = _eval(old, old_spec(engine, old), -X)
                tally = mirror["paper" if engine.name.startswith("fuzzy") else "random"]
                tally[0] += X.shape[0]
                tally[1] += int(np.sum(nm == -ours))  # == : an exact 0 mirrors to -0.0
                tally[2] += int(np.sum(om == -old_y))
    print(f"kernel vs {args.commit}: {n_sys} systems, {n_pts:,} points; "
          f"{n_diff:,} differ; max difference {worst} ulp")
    for name, (n, a, b) in mirror.items():
        print(f"mirror f(-x) == -f(x) exactly, {name} symmetric systems: {n:,} points; "
              f"holds for {a:,} (new kernel), {b:,} (old kernel)")
    print(f"dead zone: {zero_ok:,} of {zero_n:,} points give exactly +0.0")
    print(f"Ruspini path (compared with the one-pass path above): {r_n:,} points, max "
          f"|new - old| = {r_worst:.2f} eps x max(|lo|, |hi|) of the output range")
    same_mirror = all(a == b for _, a, b in mirror.values())
    return 0 if n_diff == 0 and same_mirror else 1


if __name__ == "__main__":
    sys.exit(main())

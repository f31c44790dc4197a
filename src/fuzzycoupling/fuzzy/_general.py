"""The numpy evaluation path: what the compiled kernel does not implement.

:class:`~fuzzycoupling.fuzzy.engine.Engine` evaluates a system here when it uses
fuzzylite's vocabulary (terms such as ``Ramp`` or ``Discrete``, the T-/S-norms
beyond min/prod/max/probor/sum, hedges, Tsukamoto or hybrid systems) or runs in
``compat="fuzzylite"`` mode.  Rows are evaluated as a batch: memberships, rule
activations and implied sets are numpy arrays over the rows.

Defuzzification by mode:

* ``exact``: the centroid and bisector integrate the aggregated set by adaptive
  Gauss-Kronrod (7-15) quadrature between the terms' vertices; the maxima
  (mom/som/lom) are found among the vertices, clip points and crossings of
  piecewise-linear sets, where a piecewise-linear envelope attains them, or, for
  smooth sets, on a 2**14-point grid refined by golden-section search around each
  best sample.
* ``fuzzylite``: fuzzylite 6's integral defuzzifiers: ``resolution`` samples at the
  midpoints ``lo + (i + 1/2) dx`` of ``[lo, hi]``; rules fire when their degree is
  at least fuzzylite's ``macheps`` (1e-6); an output with no fired rule takes its
  default (NaN allowed) or, with ``lock_previous``, the previous row's value.
* ``matlab``: 101 (``num_samples``) points ``linspace(lo, hi)``, as ``evalfis``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.fuzzy.membership import (
    Concave,
    Constant,
    Linear,
    Ramp,
    Sigmoid,
    SShape,
    Term,
    ZShape,
    term_membership,
)
from fuzzycoupling.fuzzy.quadrature import GK_WG, GK_WK, GK_X
from fuzzycoupling.fuzzy.rule import Rule
from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable

Array = NDArray[np.float64]


class System(Protocol):
    """What this path reads of an :class:`~fuzzycoupling.fuzzy.engine.Engine` (the
    engine imports this module, so this module does not import the engine)."""

    @property
    def inputs(self) -> tuple[InputVariable, ...]: ...
    @property
    def outputs(self) -> tuple[OutputVariable, ...]: ...
    @property
    def rules(self) -> tuple[Rule, ...]: ...
    @property
    def and_method(self) -> str: ...
    @property
    def or_method(self) -> str: ...
    @property
    def implication(self) -> str: ...
    @property
    def aggregation(self) -> str: ...
    @property
    def defuzzifier(self) -> str: ...
    @property
    def compat(self) -> str: ...
    @property
    def num_samples(self) -> int: ...
    def output_kind(self, o: int) -> str:
        """``"mamdani"``, ``"sugeno"`` or ``"tsukamoto"``: how output ``o`` is inferred."""
        ...


FUZZYLITE_MACHEPS = 1e-6
"""fuzzylite's tolerance for equality (``fuzzylite::macheps``)."""
FUZZYLITE_RESOLUTION = 1000
"""fuzzylite's default resolution of integral defuzzifiers."""


# --------------------------------------------------------------------------- operators
def tnorm(name: str, a: Array, b: Array) -> Array:
    """A T-norm of two arrays of degrees."""
    if name == "min":
        return np.minimum(a, b)
    if name == "prod":
        return a * b
    if name == "bounded_difference":
        return np.maximum(0.0, a + b - 1.0)
    if name == "drastic_product":
        return np.where(np.maximum(a, b) == 1.0, np.minimum(a, b), 0.0)
    if name == "einstein_product":
        return a * b / (2.0 - (a + b - a * b))
    if name == "hamacher_product":
        s = a + b - a * b
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(s == 0.0, 0.0, a * b / np.where(s == 0.0, 1.0, s))
    if name == "nilpotent_minimum":
        return np.where(a + b > 1.0, np.minimum(a, b), 0.0)
    raise ValueError(f"unknown T-norm {name!r}")


def snorm(name: str, a: Array, b: Array) -> Array:
    """An S-norm of two arrays of degrees (``sum`` is the unbounded sum)."""
    if name == "max":
        return np.maximum(a, b)
    if name == "probor":
        return a + b - a * b
    if name == "sum":
        return a + b
    if name == "bounded_sum":
        return np.minimum(1.0, a + b)
    if name == "normalized_sum":
        return (a + b) / np.maximum(1.0, a + b)
    if name == "drastic_sum":
        return np.where(np.minimum(a, b) == 0.0, np.maximum(a, b), 1.0)
    if name == "einstein_sum":
        return (a + b) / (1.0 + a * b)
    if name == "hamacher_sum":
        # (a + b - 2ab) / (1 - ab) written as 1 - (1 - a)(1 - b) / (1 - ab): the same
        # value, but it stays in [0, 1] near a = b = 1, where the first form rounds to 2
        p = a * b
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(p == 1.0, 1.0,
                            1.0 - (1.0 - a) * (1.0 - b) / np.where(p == 1.0, 2.0, 1.0 - p))
    if name == "nilpotent_maximum":
        return np.where(a + b < 1.0, np.maximum(a, b), 1.0)
    raise ValueError(f"unknown S-norm {name!r}")


def hedge(name: str, x: Array) -> Array:
    """A hedge applied to an array of degrees."""
    if name == "not":
        return 1.0 - x
    if name == "very":
        return x * x
    if name == "somewhat":
        return np.sqrt(x)
    if name == "extremely":
        return np.where(x <= 0.5, 2.0 * x * x, 1.0 - 2.0 * (1.0 - x) ** 2)
    if name == "seldom":
        return np.where(x <= 0.5, np.sqrt(0.5 * x), 1.0 - np.sqrt(0.5 * (1.0 - x)))
    if name == "any":
        return np.ones_like(x)
    raise ValueError(f"unknown hedge {name!r}")


def _hedged(hs: tuple[str, ...], x: Array) -> Array:
    for h in reversed(hs):  # the hedge nearest the term applies first
        x = hedge(h, x)
    return x


# --------------------------------------------------------------------------- rules
Sets = list[list[tuple[int, bool, Array]]]


def _rule_sets(engine: System, X: Array) -> Sets:
    """Per output: ``(term index, negated, degree per row)`` of every rule driving it.

    Rules are taken in order, so a chained clause (an output in an antecedent) sees
    what the earlier rules gave its output term.  Consequent hedges modify the
    degree; in fuzzylite mode each hedge carries over to the later outputs of the
    same rule, as fuzzylite 6 does.  A degree is 0 on rows where the rule did not
    fire (fuzzylite mode: degree below ``macheps``).
    """
    N = X.shape[0]
    cache: dict[tuple[int, int], Array] = {}
    fl = engine.compat == "fuzzylite"
    n_in = len(engine.inputs)
    sets: Sets = [[] for _ in engine.outputs]

    def mu(i: int, t: int) -> Array:
        if (i, t) not in cache:
            cache[i, t] = term_membership(engine.inputs[i].terms[t], X[:, i])
        return cache[i, t]

    def activation(o: int, t: int) -> Array:
        acc = np.zeros(N)
        agg = engine.aggregation if engine.output_kind(o) == "mamdani" else "sum"
        for tt, neg, d in sets[o]:
            if tt == t and not neg:
                acc = snorm(agg, acc, d)
        return acc

    for rule in engine.rules:
        is_or = rule.connective == "or"
        clauses: list[Array] = []
        for i, idx in enumerate(rule.antecedent):
            hs = rule.hedges_of(i)
            if idx == 0 and not hs:
                continue
            if hs and hs[-1] == "any":
                m = _hedged(hs, np.zeros(N))
            else:
                m = _hedged(hs, mu(i, abs(idx) - 1))
            clauses.append(1.0 - m if idx < 0 else m)
        for o, t, hs in rule.chained:
            m = _hedged(hs, activation(o, abs(t) - 1))
            clauses.append(1.0 - m if t < 0 else m)
        acc = clauses[0] if clauses else (np.zeros(N) if is_or else np.ones(N))
        for m in clauses[1:]:
            acc = snorm(engine.or_method, acc, m) if is_or else tnorm(engine.and_method, acc, m)
        act = acc * rule.weight
        fired = act >= FUZZYLITE_MACHEPS if fl else act > 0.0
        d = np.where(fired, act, 0.0)
        for o, idx in enumerate(rule.consequent):
            if idx == 0:
                continue
            hs = rule.hedges_of(n_in + o)
            if fl:
                d = np.where(fired, _hedged(hs, d), 0.0)
                do = d
            else:
                do = np.where(fired, _hedged(hs, d), 0.0)
            sets[o].append((abs(idx) - 1, idx < 0, do))
    return sets


# --------------------------------------------------------------------------- Tsukamoto
def tsukamoto(term: Term, w: Array, lo: float, hi: float, fuzzylite: bool) -> Array:
    """The output value at which monotonic ``term`` reaches degree ``w``.

    ``fuzzylite=True`` reproduces fuzzylite's sigmoid at degrees 0 and 1 (its
    datasets show infinite outputs there); exact mode takes the range's end.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        if isinstance(term, Ramp):
            return term.tsukamoto(w)
        if isinstance(term, Sigmoid):
            inner = term.center - np.log(1.0 / w - 1.0) / term.slope
            up = term.slope >= 0.0
            one, zero = (hi, lo) if up else (lo, hi)
            if fuzzylite:
                # fuzzylite's datasets come from the plain formula: a degree of exactly
                # 1 gives an infinite output
                return inner
            return np.where(w >= 1.0, one, np.where(w <= 0.0, zero, inner))
        if isinstance(term, Concave):
            return term.tsukamoto(w)
        if isinstance(term, SShape | ZShape):
            return _spline_inverse(term, w)
    raise ValueError(f"term {term.name!r} ({term.mf_type}) has no Tsukamoto inverse")


def _spline_inverse(term: SShape | ZShape, w: Array) -> Array:
    a, b = term.a, term.b
    d = b - a
    v = w if isinstance(term, SShape) else 1.0 - w  # the smf level
    left = a + d * np.sqrt(np.clip(0.5 * v, 0.0, None))
    right = b - d * np.sqrt(np.clip(0.5 * (1.0 - v), 0.0, None))
    return np.where(v <= 0.5, left, right)


# --------------------------------------------------------------------------- Mamdani
def _aggregate(engine: System, o: int, sets: list[tuple[int, bool, Array]],
               rows: slice, y: Array, mus: dict[int, Array] | None = None) -> Array:
    """Aggregated membership of the rows ``rows``, shape (rows, len(y)), at the points ``y``."""
    terms = engine.outputs[o].terms
    G: Array | None = None
    for t, neg, d in sets:
        m = mus[t] if mus is not None else term_membership(terms[t], y)
        if neg:
            m = 1.0 - m
        s = tnorm(engine.implication, d[rows][:, None], m[None, :])
        G = s if G is None else snorm(engine.aggregation, G, s)
    if G is None:
        raise ValueError("no implied sets")
    return G


def _sampled(engine: System, o: int, sets: list[tuple[int, bool, Array]], N: int) -> Array:
    """fuzzylite's or MATLAB's sampled defuzzification of every row."""
    lo, hi = engine.outputs[o].range
    if engine.compat == "fuzzylite":
        res = engine.outputs[o].resolution or FUZZYLITE_RESOLUTION
        y: Array = np.asarray(lo + (np.arange(res) + 0.5) * ((hi - lo) / res), dtype=np.float64)
    else:
        n1 = engine.num_samples - 1
        y = np.asarray(lo + (np.arange(engine.num_samples) * (hi - lo)) / n1, dtype=np.float64)
        y[-1] = hi
    mus = {t: term_membership(engine.outputs[o].terms[t], y) for t, _, _ in sets}
    out = np.empty(N)
    chunk = max(1, 2_000_000 // y.size)
    for s0 in range(0, N, chunk):
        rows = slice(s0, min(N, s0 + chunk))
        G = _aggregate(engine, o, sets, rows, y, mus)
        for j, g in enumerate(G):
            out[s0 + j] = _defuzz_samples(engine, y, g, lo, hi)
    return out


def _defuzz_samples(engine: System, y: Array, g: Array, lo: float, hi: float) -> float:
    method = engine.defuzzifier
    fl = engine.compat == "fuzzylite"
    total = float(g.sum())
    if method == "centroid":
        with np.errstate(invalid="ignore", divide="ignore"):
            return float(np.dot(y, g) / total) if (fl or total > 0.0) else 0.5 * (lo + hi)
    if not fl and total == 0.0:
        return 0.5 * (lo + hi)
    if method == "bisector":
        if fl:
            return _fl_bisector(y, g, lo, hi)
        c = np.cumsum(g)
        return float(y[int(np.argmax(c >= 0.5 * total))])
    if fl:
        return _fl_maxima(method, y, g)
    best = g.max()
    at = y[g == best]
    if method == "mom":
        return float(at.mean())
    pick = np.argmin(np.abs(at)) if method == "som" else np.argmax(np.abs(at))
    return float(at[pick])


def _fl_bisector(y: Array, g: Array, lo: float, hi: float) -> float:
    """fuzzylite 6's bisector: areas grown from both ends until they meet."""
    n = y.size
    left = right = 0
    la = ra = 0.0
    xl, xr = lo, hi
    for _ in range(n):
        if la <= ra or abs(la - ra) < FUZZYLITE_MACHEPS:
            xl = float(y[left])
            la += float(g[left])
            left += 1
        else:
            xr = float(y[n - 1 - right])
            ra += float(g[n - 1 - right])
            right += 1
    return (la * xr + ra * xl) / (la + ra) if la + ra > 0.0 else math.nan


def _fl_maxima(method: str, y: Array, g: Array) -> float:
    """fuzzylite 6's maxima: the first plateau of the largest sampled degree."""
    eps = FUZZYLITE_MACHEPS
    if method == "mom":
        ymax = -1.0
        xs = xl = float(y[0])
        same = False
        for x, v in zip(y.tolist(), g.tolist(), strict=True):
            if v > ymax and abs(v - ymax) >= eps:
                ymax, xs, xl, same = v, x, x, True
            elif same and abs(v - ymax) < eps:
                xl = x
            elif v < ymax and abs(v - ymax) >= eps:
                same = False
        return 0.5 * (xs + xl)
    best = g.max()
    near = np.flatnonzero(np.abs(g - best) < eps)
    return float(y[near[0]] if method == "som" else y[near[-1]])


# exact integration ---------------------------------------------------------------
_GK_NODES = np.concatenate([-GK_X[:-1], GK_X[::-1]])
_GK_WK = np.concatenate([GK_WK[:-1], GK_WK[::-1]])
_GK_WG = np.zeros(15)
_GK_WG[1:15:2] = np.concatenate([GK_WG[:-1], GK_WG[::-1]])
_MAX_INTERVALS = 4000


def _breakpoints(engine: System, o: int, sets: list[tuple[int, bool, Array]], row: int
                 ) -> Array:
    out = engine.outputs[o]
    lo, hi = out.range
    pts = [lo, hi, 0.0]
    for t, _, d in sets:
        term = out.terms[t]
        pts += list(term.vertices()) or list(term.params)
        if term.piecewise_linear and 0.0 < d[row] < 1.0:
            pts += _clip_points(term, float(d[row]), lo, hi)
    a = np.unique(np.clip(np.array(pts, dtype=float), lo, hi))
    return _with_crossings(engine, o, sets, row, a)


def _with_crossings(engine: System, o: int, sets: list[tuple[int, bool, Array]], row: int,
                    breaks: Array) -> Array:
    """``breaks`` plus where two implied sets cross (a kink of a max/min envelope),
    located by linear interpolation between breaks: exact for linear pieces."""
    live = [s for s in sets if s[2][row] > 0.0]
    if len(live) < 2 or breaks.size < 2:
        return breaks
    V = np.stack([_aggregate(engine, o, [s], slice(row, row + 1), breaks)[0] for s in live])
    d = V[:, None, :] - V[None, :, :]  # pairwise differences at the breaks
    d0, d1 = d[..., :-1], d[..., 1:]
    cross = (d0 * d1) < 0.0
    if not cross.any():
        return breaks
    u, v = breaks[:-1], breaks[1:]
    with np.errstate(invalid="ignore", divide="ignore"):
        x = u + (v - u) * d0 / (d0 - d1)
    return np.unique(np.concatenate([breaks, x[cross]]))


def _clip_points(term: Term, level: float, lo: float, hi: float) -> list[float]:
    """Where a piecewise-linear term crosses ``level`` (its kinks under min implication)."""
    xs = np.unique(np.clip(np.array([lo, hi, *term.vertices()], dtype=float), lo, hi))
    ys = term_membership(term, xs)
    out = []
    for x0, x1, y0, y1 in zip(xs[:-1], xs[1:], ys[:-1], ys[1:], strict=True):
        if (y0 - level) * (y1 - level) < 0.0:
            out.append(float(x0 + (level - y0) * (x1 - x0) / (y1 - y0)))
    return out


def _integrate(f: Callable[[Array], Array], breaks: Array, moment: bool
               ) -> tuple[Array, Array, Array, float]:
    """Adaptive Gauss-Kronrod of ``f`` (and of ``y f`` if ``moment``) over ``breaks``.

    An interval is accepted when the Kronrod and Gauss estimates of both integrals
    agree to 1e-14 of the total.  Returns the accepted intervals' left and right
    ends, their integrals of ``f``, and the total integral of ``y f`` (0 if not
    ``moment``).
    """
    a, b = breaks[:-1], breaks[1:]
    done: list[tuple[Array, Array, Array]] = []
    total_m = 0.0
    scale = scale_m = 0.0
    count = 0
    while a.size:
        c, h = 0.5 * (a + b), 0.5 * (b - a)
        x = c[:, None] + h[:, None] * _GK_NODES[None, :]
        fx = f(x.ravel()).reshape(x.shape)
        ik, ig = h * (fx @ _GK_WK), h * (fx @ _GK_WG)
        yf = fx * x
        mk, mg = (h * (yf @ _GK_WK), h * (yf @ _GK_WG)) if moment else (ik, ig)
        if not count:
            scale = max(float(np.abs(ik).sum()), 1e-300)
            scale_m = max(float(np.abs(mk).sum()), 1e-300)
        ok = (np.abs(ik - ig) <= 1e-14 * scale) & (np.abs(mk - mg) <= 1e-14 * scale_m)
        count += a.size
        if count > _MAX_INTERVALS:
            ok[:] = True
        done.append((a[ok], b[ok], ik[ok]))
        if moment:
            total_m += float(mk[ok].sum())
        a, b = a[~ok], b[~ok]
        m = 0.5 * (a + b)
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
    return (np.concatenate([d[0] for d in done]), np.concatenate([d[1] for d in done]),
            np.concatenate([d[2] for d in done]), total_m)


def _exact_row(engine: System, o: int, sets: list[tuple[int, bool, Array]], row: int
               ) -> float:
    lo, hi = engine.outputs[o].range
    method = engine.defuzzifier
    rows = slice(row, row + 1)

    def g(y: Array) -> Array:
        return np.asarray(_aggregate(engine, o, sets, rows, y)[0], dtype=np.float64)

    breaks = _breakpoints(engine, o, sets, row)
    if method in ("centroid", "bisector"):
        a, b, i0, m1 = _integrate(g, breaks, method == "centroid")
        area = float(i0.sum())
        if not area > 0.0:
            return math.nan
        if method == "centroid":
            return min(max(m1 / area, lo), hi)
        return _bisect(g, a, b, i0, area)
    return _exact_maxima(engine, o, sets, row, g, breaks)


def _bisect(g: Callable[[Array], Array], a: Array, b: Array, i0: Array, area: float) -> float:
    order = np.argsort(a)
    a, b, i0 = a[order], b[order], i0[order]
    c = np.cumsum(i0)
    j = int(np.searchsorted(c, 0.5 * area))
    j = min(j, a.size - 1)
    need = 0.5 * area - (c[j - 1] if j > 0 else 0.0)
    u, v = float(a[j]), float(b[j])
    x0, x1 = u, v
    for _ in range(80):  # bisection on the within-interval integral
        m = 0.5 * (x0 + x1)
        h = 0.5 * (m - u)
        val = h * float(g(0.5 * (u + m) + h * _GK_NODES) @ _GK_WK)
        if val < need:
            x0 = m
        else:
            x1 = m
    return 0.5 * (x0 + x1)


def _exact_maxima(engine: System, o: int, sets: list[tuple[int, bool, Array]], row: int,
                  g: Callable[[Array], Array], breaks: Array) -> float:
    lo, hi = engine.outputs[o].range
    pl = all(engine.outputs[o].terms[t].piecewise_linear for t, _, _ in sets)
    cand = breaks if pl else np.union1d(breaks, np.linspace(lo, hi, 2**14 + 1))
    gv = g(cand)
    best = float(gv.max())
    if not best > 0.0:
        return math.nan
    tol = 1e-12 * best
    top = np.abs(gv - best) <= tol
    # plateaus: consecutive candidates at the maximum with the maximum between them
    mids = 0.5 * (cand[:-1] + cand[1:])
    flat = top[:-1] & top[1:] & (np.abs(g(mids) - best) <= tol)
    if not pl and not flat.any():  # isolated maxima of smooth sets: refine each one
        last = cand.size - 1
        at = np.array([_refine_max(g, float(cand[max(i - 1, 0)]), float(cand[min(i + 1, last)]))
                       for i in np.flatnonzero(top).tolist()])
    else:
        at = cand[top]
    method = engine.defuzzifier
    if method == "som":
        return float(at.min())
    if method == "lom":
        return float(at.max())
    if flat.any():
        u, v = cand[:-1][flat], cand[1:][flat]
        w = v - u
        return float(np.sum(w * 0.5 * (u + v)) / np.sum(w))
    return float(at.mean())


def _refine_max(g: Callable[[Array], Array], a: float, b: float) -> float:
    """Golden-section search for the maximum of ``g`` on ``[a, b]`` (unimodal there)."""
    r = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    gc, gd = g(np.array([c, d]))
    for _ in range(200):
        if not b - a > 4e-16 * max(1.0, abs(a), abs(b)):
            break
        if gc >= gd:
            b, d, gd = d, c, gc
            c = b - r * (b - a)
            gc = g(np.array([c]))[0]
        else:
            a, c, gc = c, d, gd
            d = a + r * (b - a)
            gd = g(np.array([d]))[0]
    return 0.5 * (a + b)


# --------------------------------------------------------------------------- outputs
def _weighted(engine: System, o: int, sets: list[tuple[int, bool, Array]], X: Array
              ) -> tuple[Array, Array]:
    out = engine.outputs[o]
    num = np.zeros(X.shape[0])
    den = np.zeros(X.shape[0])
    kind = engine.output_kind(o)
    fl = engine.compat == "fuzzylite"
    for t, _, d in sets:
        term = out.terms[t]
        if isinstance(term, Constant):
            z = np.full(X.shape[0], term.value)
        elif isinstance(term, Linear):
            z = X @ np.asarray(term.coefficients[:-1]) + term.coefficients[-1]
        elif kind == "tsukamoto":
            z = tsukamoto(term, d, out.range[0], out.range[1], fl)
        else:
            raise ValueError(f"output {out.name!r}: term {term.name!r} cannot be averaged")
        on = d > 0.0
        num += np.where(on, d * z, 0.0)
        den += d
    return num, den


def _no_rule_value(engine: System, o: int) -> float:
    out = engine.outputs[o]
    if engine.compat == "matlab":
        return 0.5 * (out.range[0] + out.range[1])
    return out.default_value


def evaluate(engine: System, X: Array) -> Array:
    """Evaluate (N, n_in) rows into an (N, n_out) array."""
    X = np.array(X, dtype=np.float64)
    N = X.shape[0]
    for i, var in enumerate(engine.inputs):
        if engine.compat == "exact" or (engine.compat == "fuzzylite" and var.lock_range):
            np.clip(X[:, i], var.range[0], var.range[1], out=X[:, i])
    nan_rows = np.isnan(X).any(axis=1)
    sets = _rule_sets(engine, X)
    Y = np.empty((N, len(engine.outputs)))
    for o in range(len(engine.outputs)):
        s = sets[o]
        empty = np.ones(N, dtype=bool)
        for _, _, d in s:
            empty &= ~(d > 0.0)
        y = np.full(N, math.nan)
        if engine.output_kind(o) == "mamdani":
            live = np.flatnonzero(~empty)
            if live.size and engine.compat != "exact":
                y = _sampled(engine, o, s, N)
            else:
                for row in live:
                    y[row] = _exact_row(engine, o, s, int(row))
                bad = ~empty & np.isnan(y)
                y[bad] = engine.outputs[o].default_value
        else:
            num, den = _weighted(engine, o, s, X)
            with np.errstate(invalid="ignore", divide="ignore"):
                y = num if engine.defuzzifier == "wtsum" else num / den
        y[empty] = _no_rule_value(engine, o)
        if engine.compat == "matlab":
            y[nan_rows] = 0.5 * sum(engine.outputs[o].range)
        if engine.compat == "fuzzylite" and engine.outputs[o].lock_previous:
            y = _lock_previous(y, empty)
        Y[:, o] = y
    return Y


def _lock_previous(y: Array, empty: NDArray[np.bool_]) -> Array:
    """fuzzylite's lock-previous: an output with no fired rule keeps the last finite value."""
    prev = math.nan
    out = y.copy()
    for n in range(y.size):
        if empty[n] and prev == prev:
            out[n] = prev
        if math.isfinite(out[n]):
            prev = float(out[n])
    return out

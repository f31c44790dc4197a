"""Implied sets and their aggregation.

The active implied sets of one output live in the work arrays: set ``j`` has
``iw[j]`` kind, ``iw[K + j]`` negated (0/1), ``iw[2K + j]`` term index, ``fw[j]``
firing level alpha and ``fw[sp + 4j : sp + 4j + 4]`` shape parameters (``K`` the
header's ``H_KMAX``, ``sp`` its ``H_WSPAR``).
"""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._membership import mf_value, pl_piece_value


@jit
def _imply(s: float, neg: bool, alpha: float, imp: int) -> float:
    """A term's degree ``s`` (complemented for a negated consequent) implied by firing
    strength ``alpha`` (min or product)."""
    if neg:
        s = 1.0 - s
    if imp == L.IMP_MIN:
        return alpha if s > alpha else s
    return alpha * s


@jit
def _set_value_pl(kind: int, p0: float, p1: float, p2: float, p3: float, neg: bool,
                  alpha: float, imp: int, x: float, m: float) -> float:
    return _imply(pl_piece_value(kind, p0, p1, p2, p3, x, m), neg, alpha, imp)


@jit
def _set_value(kind: int, p0: float, p1: float, p2: float, p3: float, neg: bool,
               alpha: float, imp: int, x: float) -> float:
    return _imply(mf_value(kind, p0, p1, p2, p3, x), neg, alpha, imp)


@jit
def _aggregate(acc: float, v: float, agg: int) -> float:
    """One more implied set's value ``v`` into the aggregate ``acc`` (max, sum, probor)."""
    if agg == L.AGG_MAX:
        return v if v > acc else acc
    if agg == L.AGG_SUM:
        return acc + v
    return acc + v - acc * v


@jit
def _agg_at(x: float, nset: int, imp: int, agg: int, fw: np.ndarray, iw: np.ndarray,
            K: int, sp: int) -> float:
    """Aggregated output membership at one point (pointwise MATLAB semantics)."""
    acc = 0.0
    for j in range(nset):
        q = sp + 4 * j
        v = _set_value(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], iw[K + j] != 0, fw[j],
                       imp, x)
        acc = _aggregate(acc, v, agg)
    return acc


@jit
def _agg_piece(x: float, m: float, nset: int, imp: int, agg: int, fw: np.ndarray,
               iw: np.ndarray, K: int, sp: int) -> float:
    """Aggregated membership at ``x`` using the linear pieces that contain ``m``."""
    acc = 0.0
    for j in range(nset):
        q = sp + 4 * j
        v = _set_value_pl(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], iw[K + j] != 0,
                          fw[j], imp, x, m)
        acc = _aggregate(acc, v, agg)
    return acc


@jit
def _implied_sets(vo: int, nfired: int, fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray,
                  iw: np.ndarray) -> int:
    """The implied sets of output variable ``vo`` into the work arrays (merged per term
    where the aggregation allows it); returns their number.

    Set ``j``: ``iw[j]`` kind, ``iw[K + j]`` negated (0/1), ``iw[2K + j]`` term index,
    ``fw[j]`` firing level alpha, ``fw[WSPAR + 4j : WSPAR + 4j + 4]`` shape parameters.
    """
    nvar = ispec[L.H_NVAR]
    tmax = ispec[L.H_TMAX]
    pmax = ispec[L.H_PMAX]
    K = ispec[L.H_KMAX]
    agg = ispec[L.H_AGG]
    o_rule = ispec[L.H_RULE]
    o_kind = ispec[L.H_KIND]
    o_par = ispec[L.H_PAR]
    sp = ispec[L.H_WSPAR]
    wfired = ispec[L.H_WFIRED]
    ifired = ispec[L.H_IFIRED]
    merge = agg == L.AGG_MAX or (agg == L.AGG_SUM and ispec[L.H_IMP] == L.IMP_PROD)
    nset = 0
    for qq in range(nfired):
        r = iw[ifired + qq]
        idx = ispec[o_rule + r * nvar + vo]
        a = fw[wfired + qq]
        if idx == 0:
            continue
        t = idx - 1 if idx > 0 else -idx - 1
        ng = 1 if idx < 0 else 0
        merged = False
        if merge:
            for j in range(nset):
                if iw[2 * K + j] == t and iw[K + j] == ng:
                    if agg == L.AGG_MAX:
                        if a > fw[j]:
                            fw[j] = a
                    else:
                        fw[j] += a
                    merged = True
                    break
        if not merged:
            iw[nset] = ispec[o_kind + vo * tmax + t]
            iw[K + nset] = ng
            iw[2 * K + nset] = t
            fw[nset] = a
            q = o_par + (vo * tmax + t) * pmax
            for pi in range(4):
                fw[sp + 4 * nset + pi] = fspec[q + pi]
            nset += 1
    return nset

"""Packing a system's tables into a spec ``(fspec, ispec)``, its work layout, and
copies of a spec with its paths switched (``docs/kernel.md``)."""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._defuzz import _centroid
from fuzzycoupling.fuzzy.kernel._grid import grid_table
from fuzzycoupling.fuzzy.kernel._jit import interpreted, jit_alloc
from fuzzycoupling.fuzzy.kernel._pieces import build_pieces, piece_capacity
from fuzzycoupling.fuzzy.kernel._ruspini import ruspini_table

#: Whether :func:`pack` switches the Ruspini path on where it applies (the header slot
#: ``H_RUSPINI``).  Off, every system takes the one-pass or the general path.
RUSPINI_DEFAULT = True

#: Whether :func:`pack` switches the fused grid front end on where it applies (the
#: header slot ``H_GRID``; :func:`grid_table`).  Its results are the same doubles.
GRID_DEFAULT = True


@jit_alloc
def _full_set_centroid(lo: float, hi: float, kind: int, p: np.ndarray, imp: int,
                       agg: int, smooth: bool | None) -> float:
    """Centroid of one unclipped term over [lo, hi], by the general path for a single
    implied set with strength 1 (NaN if it has no area there).  ``smooth=None``
    compiles the piecewise-linear case alone (:func:`_linear_only`)."""
    K = 1
    nbp = 5 + 6 * K
    fw = np.zeros(7 * K + nbp + 5 * (nbp + 1))
    iw = np.zeros(4 * K, dtype=np.int64)
    fw[0] = 1.0
    for q in range(4):
        fw[K + q] = p[q]
    iw[0] = kind
    sp, wfu, wfv, wbp = K, 5 * K, 6 * K, 7 * K
    wpc = wbp + nbp
    npc = build_pieces(lo, hi, 1, imp, agg, fw, iw, K, sp, wfu, wfv, wbp, wpc, 3 * K, True,
                       smooth)
    if npc < 0:
        return math.nan
    area, moment = _centroid(npc, lo, hi, 2, 1, imp, agg, fw, iw, K, sp, wpc, smooth)
    if not area > 0.0:
        return math.nan
    c = moment / area
    return min(max(c, lo), hi)


@functools.cache
def _linear_centroid() -> Any:
    """:func:`_full_set_centroid`, interpreted (:func:`interpreted`)."""
    return interpreted(_full_set_centroid)


def _linear_only(kind: int, agg: int) -> bool:
    """Whether a full term's centroid needs only the general path's linear pieces (a
    triangle or trapezoid, not under probor): then :func:`_full_set_centroid` compiles
    that case alone, a fraction of the general path."""
    return kind in (L.TRI, L.TRAP) and agg != L.AGG_PROBOR


def _term_centroids(var_f: np.ndarray, kinds: np.ndarray, pars: np.ndarray, n_in: int,
                    n_out: int, methods: tuple[int, int, int, int, int, int]) -> np.ndarray:
    """Full-set centroid of every output term (NaN where not a Mamdani shape)."""
    tmax = pars.shape[1]
    out = np.full(n_out * tmax, math.nan)
    if methods[5] != L.TYPE_MAMDANI:
        return out
    for o in range(n_out):
        v = n_in + o
        for t in range(tmax):
            kd = int(kinds[v, t])
            if kd == 0 or kd in (L.CONST, L.LINEAR):
                continue
            # a triangle's or trapezoid's by the interpreter: the same statements as the
            # compiled general path, which it saves compiling (tests/fuzzy/test_paths.py)
            linear = _linear_only(kd, methods[3])
            centroid = _linear_centroid() if linear else _full_set_centroid
            with np.errstate(all="ignore"):
                out[o * tmax + t] = centroid(float(var_f[v, 0]), float(var_f[v, 1]), kd,
                                             np.ascontiguousarray(pars[v, t, :4]),
                                             methods[2], methods[3], None if linear else True)
    return out


def _rule_columns(rule_idx: np.ndarray, n_in: int, tmax: int) -> np.ndarray:
    """Each rule's membership-table column per input (:func:`_read_inputs`)."""
    stride = 2 * tmax + 1
    cols = np.zeros((rule_idx.shape[0], n_in), dtype=np.int64)
    for r in range(rule_idx.shape[0]):
        for i in range(n_in):
            idx = int(rule_idx[r, i])
            col = idx - 1 if idx > 0 else (tmax - idx - 1 if idx < 0 else 2 * tmax)
            cols[r, i] = i * stride + col
    return cols


def _work_layout(head: np.ndarray, n_in: int, tmax: int, n_rules: int, kmax: int,
                 agg: int) -> None:
    """Offsets of the scratch areas in ``fwork``/``iwork`` into the header."""
    nbp = 5 + 6 * kmax
    head[L.H_NBP] = nbp
    sizes_f = ((L.H_WSPAR, 4 * kmax), (L.H_WFU, kmax), (L.H_WFV, kmax), (L.H_WBP, nbp),
               (L.H_WPC, 5 * piece_capacity(nbp, kmax, agg)), (L.H_WMU, n_in * (2 * tmax + 1)),
               (L.H_WXIN, n_in), (L.H_WFIRED, max(n_rules, 1)), (L.H_WPTS, 6 * kmax),
               (L.H_WSC, kmax), (L.H_WBUF, 5 * kmax), (L.H_WRUSP, tmax))
    w = kmax  # fwork[:kmax]: the implied sets' firing levels
    for slot, size in sizes_f:
        head[slot] = w
        w += size
    head[L.H_FWORK] = w
    w = 3 * kmax  # iwork[:3 kmax]: the implied sets' kinds, NOT flags, terms
    for slot, size in ((L.H_IFIRED, max(n_rules, 1)), (L.H_INPTS, kmax), (L.H_ICUR, kmax),
                       (L.H_ISEG, kmax), (L.H_IACT, kmax)):
        head[slot] = w
        w += size
    head[L.H_IWORK] = w


def pack(var_f: np.ndarray, var_nterm: np.ndarray, kinds: np.ndarray, pars: np.ndarray,
         rule_idx: np.ndarray, rule_w: np.ndarray, rule_or: np.ndarray, n_in: int, n_out: int,
         methods: tuple[int, int, int, int, int, int], matlab: bool, num_samples: int,
         clamp: bool, kmax: int) -> tuple[np.ndarray, np.ndarray]:
    """Pack a system's tables into ``(fspec, ispec)`` with the work layout in the header.

    ``methods`` is (and, or, implication, aggregation, defuzzifier, type) as codes.
    """
    nvar, tmax, pmax = pars.shape
    n_rules = rule_idx.shape[0]
    head = np.zeros(L.HEADER, dtype=np.int64)
    ints = [head]
    off = L.HEADER

    def add_int(a: np.ndarray) -> int:
        nonlocal off
        start = off
        ints.append(np.ascontiguousarray(a, dtype=np.int64).ravel())
        off += a.size
        return start

    head[L.H_NTERM] = add_int(var_nterm)
    head[L.H_KIND] = add_int(kinds)
    head[L.H_RULE] = add_int(rule_idx)
    head[L.H_RULEOR] = add_int(rule_or)
    floats = [np.ascontiguousarray(var_f, dtype=np.float64).ravel()]
    head[L.H_VAR] = 0
    head[L.H_PAR] = var_f.size
    floats.append(np.ascontiguousarray(pars, dtype=np.float64).ravel())
    head[L.H_RULEW] = var_f.size + pars.size
    floats.append(np.ascontiguousarray(rule_w, dtype=np.float64).ravel())
    # rule groups by the first input's term
    t0 = int(var_nterm[0])
    groups: list[list[int]] = [[] for _ in range(t0 + 1)]
    for r in range(n_rules):
        first = int(rule_idx[r, 0])
        groups[first - 1 if first > 0 and rule_or[r] == 0 else t0].append(r)
    starts = np.cumsum([0] + [len(g) for g in groups])
    head[L.H_RGRP] = add_int(starts)
    head[L.H_RLIST] = add_int(np.array([r for g in groups for r in g], dtype=np.int64))
    head[L.H_RCOL] = add_int(_rule_columns(rule_idx, n_in, tmax))
    head[L.H_TCENT] = var_f.size + pars.size + rule_w.size
    floats.append(_term_centroids(var_f, kinds, pars, n_in, n_out, methods))
    rflags, rpeaks = ruspini_table(var_f, var_nterm, kinds, pars, rule_idx, n_in, n_out,
                                   methods, matlab)
    head[L.H_RUSP] = add_int(rflags)
    head[L.H_RUSPP] = sum(a.size for a in floats)
    floats.append(rpeaks.ravel())
    head[L.H_RUSPINI] = 1 if RUSPINI_DEFAULT and bool(np.any(rflags[:, 0])) else 0
    grid = grid_table(var_nterm, kinds, pars, rule_idx, rule_or, n_in, methods[0])
    head[L.H_GRIDI] = add_int(grid[0] if grid is not None else np.zeros(1))
    head[L.H_GRIDF] = sum(a.size for a in floats)
    floats.append(grid[1] if grid is not None else np.zeros(1))
    head[L.H_GRID] = 1 if GRID_DEFAULT and grid is not None else 0
    head[L.H_NIN], head[L.H_NOUT], head[L.H_NVAR] = n_in, n_out, nvar
    head[L.H_TMAX], head[L.H_PMAX], head[L.H_KMAX] = tmax, pmax, kmax
    (head[L.H_AND], head[L.H_OR], head[L.H_IMP], head[L.H_AGG], head[L.H_DEFUZZ],
     head[L.H_TYPE]) = methods
    head[L.H_MATLAB] = 1 if matlab else 0
    head[L.H_NSAMP] = num_samples
    head[L.H_CLAMP] = 1 if clamp else 0
    head[L.H_ONEPASS] = 1
    _work_layout(head, n_in, tmax, n_rules, kmax, methods[3])
    return np.concatenate(floats), np.concatenate(ints)


def path_spec(fspec: np.ndarray, ispec: np.ndarray, *, one_pass: bool,
              ruspini: bool, grid: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A copy of a compiled spec with the one-pass and the Ruspini paths switched on or
    off (the Ruspini path only where :func:`ruspini_table` found it applies), and the
    fused grid front end off (``grid=False``) or on where :func:`grid_table` found it
    applies (``True``; ``None`` leaves it as it is)."""
    ispec2 = np.array(ispec, dtype=np.int64)
    if grid is not None:
        ispec2[L.H_GRID] = 1 if grid and ispec2[ispec2[L.H_GRIDI]] > 0 else 0
    ispec2[L.H_ONEPASS] = 1 if one_pass else 0
    flags = ispec2[ispec2[L.H_RUSP]: ispec2[L.H_RUSP] + ispec2[L.H_NOUT] * (ispec2[L.H_TMAX] + 1)]
    ispec2[L.H_RUSPINI] = 1 if ruspini and bool(np.any(flags[:: ispec2[L.H_TMAX] + 1])) else 0
    ispec2.setflags(write=False)
    return fspec, ispec2


def general_path_spec(fspec: np.ndarray, ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A copy of a compiled spec that always takes the general path (stored pieces),
    never the one-pass centroid: for the benchmark and the test comparing the two."""
    ispec2 = np.array(ispec, dtype=np.int64)
    ispec2[L.H_ONEPASS] = 0
    ispec2[L.H_RUSPINI] = 0
    ispec2.setflags(write=False)
    return fspec, ispec2


def ruspini_grid(ispec: np.ndarray) -> bool:
    """Whether a compiled system runs on the fused grid front end and the Ruspini path
    alone (exact mode, Mamdani, every output Ruspini): then ``infer_row(...,
    all_paths=None)``, a far smaller compilation, gives its outputs."""
    if (ispec[L.H_GRID] == 0 or ispec[L.H_MATLAB] != 0 or ispec[L.H_TYPE] != L.TYPE_MAMDANI
            or ispec[L.H_RUSPINI] == 0):
        return False
    stride = int(ispec[L.H_TMAX]) + 1
    return all(ispec[ispec[L.H_RUSP] + o * stride] != 0 for o in range(int(ispec[L.H_NOUT])))

"""The general path's pieces: the output range cut where the aggregate changes form.

The range is cut at every vertex of every implied set, every clip point and 0; on
each elementary interval every implied set is linear (piecewise-linear sets) or
smooth.  Rows ``(u, v, f(u), f(v), kind)`` of the pieces are stored for the
defuzzifiers (``docs/kernel.md``).
"""

from __future__ import annotations

import math

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._envelope import _envelope_pieces, _store_piece
from fuzzycoupling.fuzzy.kernel._implied import _agg_piece, _set_value_pl
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._kinks import _smooth_pieces


@jit
def _sort_range(a: np.ndarray, start: int, n: int) -> None:
    """Insertion sort of ``a[start:start + n]`` in place (short, nearly sorted runs)."""
    for i in range(start + 1, start + n):
        v = a[i]
        j = i - 1
        while j >= start and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@jit
def _add_point(fw: np.ndarray, nb_: int, x: float, lo: float, hi: float) -> int:
    if lo < x < hi:
        fw[nb_] = x
        nb_ += 1
    return nb_


@jit
def _smooth_points(kd: int, p0: float, p1: float, p2: float, p3: float, level: float,
                   clip: bool, lo: float, hi: float, fw: np.ndarray, nb_: int) -> int:
    """Breakpoints of a smooth set: centres, flank joints and analytic clip points,
    which help the quadrature."""
    if kd == L.GAUSS:
        nb_ = _add_point(fw, nb_, p1, lo, hi)
    elif kd == L.GAUSS2:
        nb_ = _add_point(fw, nb_, p1, lo, hi)
        nb_ = _add_point(fw, nb_, p3, lo, hi)
    elif kd == L.PIMF:
        for x in (p0, p1, p2, p3):
            nb_ = _add_point(fw, nb_, x, lo, hi)
    elif kd == L.ZMF or kd == L.SMF:
        nb_ = _add_point(fw, nb_, p0, lo, hi)
        nb_ = _add_point(fw, nb_, p1, lo, hi)
    if clip and (kd == L.GAUSS or kd == L.GAUSS2 or kd == L.GBELL or kd == L.SIG):
        if kd == L.GAUSS or kd == L.GAUSS2:
            r_ = math.sqrt(-2.0 * math.log(level))
            xl = p1 - abs(p0) * r_
            xr = p1 + abs(p0) * r_ if kd == L.GAUSS else p3 + abs(p2) * r_
        elif kd == L.GBELL:
            r_ = abs(p0) * math.pow(1.0 / level - 1.0, 1.0 / (2.0 * p1))
            xl = p2 - r_
            xr = p2 + r_
        else:
            xl = p1 - math.log(1.0 / level - 1.0) / p0
            xr = xl
        nb_ = _add_point(fw, nb_, xl, lo, hi)
        if xr != xl:
            nb_ = _add_point(fw, nb_, xr, lo, hi)
    return nb_


@jit
def _breakpoints(lo: float, hi: float, nset: int, imp: int, fw: np.ndarray, iw: np.ndarray,
                 K: int, sp: int, wbp: int) -> int:
    """The sorted breakpoints of ``[lo, hi]`` into ``fw[wbp:]``: ``lo``, ``hi``, 0 (when
    inside), and each set's vertices and clip points inside; returns their number."""
    nb_ = wbp
    fw[nb_] = lo
    fw[nb_ + 1] = hi
    nb_ += 2
    if lo < 0.0 < hi:
        fw[nb_] = 0.0
        nb_ += 1
    for j in range(nset):
        kd = iw[j]
        q = sp + 4 * j
        p0, p1, p2, p3 = fw[q], fw[q + 1], fw[q + 2], fw[q + 3]
        level = fw[j]
        if iw[K + j] != 0:
            level = 1.0 - level
        clip = imp == L.IMP_MIN and 0.0 < level < 1.0
        if kd != L.TRI and kd != L.TRAP:
            nb_ = _smooth_points(kd, p0, p1, p2, p3, level, clip, lo, hi, fw, nb_)
            continue
        for r in range(3 if kd == L.TRI else 4):
            nb_ = _add_point(fw, nb_, fw[q + r], lo, hi)
        if clip:
            fall_b, fall_c = (p1, p2) if kd == L.TRI else (p2, p3)
            if p1 > p0:
                nb_ = _add_point(fw, nb_, p0 + level * (p1 - p0), lo, hi)
            if fall_c > fall_b:
                nb_ = _add_point(fw, nb_, fall_c - level * (fall_c - fall_b), lo, hi)
    nbp = nb_ - wbp
    _sort_range(fw, wbp, nbp)
    return nbp


@jit
def piece_capacity(nbp: int, kmax: int, agg: int) -> int:
    """Most pieces the general path stores for ``nbp`` breakpoints and ``kmax`` sets: the
    upper envelope of k lines has at most k pieces on each elementary interval.  Smooth
    sets use the room for their kinks (:func:`_smooth_pieces`), never more."""
    return nbp * (kmax if agg == L.AGG_MAX else 1) + 1


@jit
def build_pieces(lo: float, hi: float, nset: int, imp: int, agg: int, fw: np.ndarray,
                 iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int, wbp: int,
                 wpc: int, iact: int, kinks: bool, smooth: bool | None = True) -> int:
    """Cut ``[lo, hi]`` into pieces on which the aggregated set has one simple form.

    Writes rows ``(u, v, f(u), f(v), kind)`` at ``fw[wpc + 5i]``, left to right, with 0
    always a boundary when ``lo < 0 < hi``; returns their number.  ``kinks``: split
    smooth pieces at the aggregate's kinks (for the integrals; the maxima need not).
    ``wfu``, ``wfv``, ``iact``: scratch for each set's values at an interval's ends and
    for the list of sets (:func:`_envelope_pieces`).  ``smooth=None`` compiles the
    piecewise-linear case alone (triangles and trapezoids under max or sum): any
    other set returns -1.
    """
    all_pl = True
    # kinks to locate: under max the crossings; otherwise only clip points that
    # _breakpoints cannot place analytically
    search = kinks and agg == L.AGG_MAX
    for j in range(nset):
        kd = iw[j]
        if kd != L.TRI and kd != L.TRAP:
            all_pl = False
        if kinks and imp == L.IMP_MIN and (
            kd == L.DSIG or kd == L.PSIG or kd == L.ZMF or kd == L.SMF or kd == L.PIMF
        ):
            search = True
    if smooth is None and (not all_pl or agg == L.AGG_PROBOR):
        return -1
    nbp = _breakpoints(lo, hi, nset, imp, fw, iw, K, sp, wbp)
    cap = piece_capacity(5 + 6 * K, K, agg) if search else 0
    npc = 0
    for i in range(nbp - 1):
        u = fw[wbp + i]
        v = fw[wbp + i + 1]
        if not v > u:
            continue
        if smooth is not None and not all_pl:
            # room for splits: the capacity less one piece for each interval still to come
            npc = _smooth_pieces(u, v, cap - npc - (nbp - 1 - i), nset, imp, agg, fw, iw, K,
                                 sp, wpc, npc)
            continue
        if smooth is not None and agg == L.AGG_PROBOR:
            npc = _store_piece(fw, wpc, npc, u, v, 0.0, 0.0, L.PIECE_POLY)
            continue
        m = 0.5 * (u + v)
        if agg == L.AGG_SUM:
            npc = _store_piece(fw, wpc, npc, u, v, _agg_piece(u, m, nset, imp, agg, fw, iw, K, sp),
                               _agg_piece(v, m, nset, imp, agg, fw, iw, K, sp), L.PIECE_LINEAR)
            continue
        # each set's line on [u, v] (0 outside its support), and the list of all sets
        for j in range(nset):
            q = sp + 4 * j
            ng = iw[K + j] != 0
            fu = 0.0
            fv = 0.0
            if ng or not (v <= fw[q] or u >= (fw[q + 2] if iw[j] == L.TRI else fw[q + 3])):
                fu = _set_value_pl(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], ng, fw[j],
                                   imp, u, m)
                fv = _set_value_pl(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], ng, fw[j],
                                   imp, v, m)
            fw[wfu + j] = fu
            fw[wfv + j] = fv
            iw[iact + j] = j
        npc += _envelope_pieces(u, v, m, nset, nset, imp, fw, iw, K, sp, wfu, wfv, iact,
                                wpc + 5 * npc)
    return npc

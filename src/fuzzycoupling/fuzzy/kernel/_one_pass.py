"""The one-pass centroid: piecewise-linear sets, ``max`` aggregation, the centroid.

The same breakpoints, the same envelope pieces and the same sums, in the same order,
as :func:`build_pieces` followed by the general centroid, without storing the pieces
of the whole range (``docs/kernel.md``).
"""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._envelope import _envelope_pieces
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._pieces import _add_point, _sort_range
from fuzzycoupling.fuzzy.kernel._quadrature import _area_moment


@jit
def _set_points(lo: float, hi: float, j: int, imp: int, fw: np.ndarray, iw: np.ndarray, K: int,
                sp: int, wpts: int) -> int:
    """Implied set ``j``'s breakpoints inside ``(lo, hi)`` into ``fw[wpts + 6j:]`` in
    order (left foot, rising clip point, shoulders, falling clip point, right foot);
    returns their number."""
    q = sp + 4 * j
    p0, p1, p2, p3 = fw[q], fw[q + 1], fw[q + 2], fw[q + 3]
    tri = iw[j] == L.TRI
    fall_b, fall_c = (p1, p2) if tri else (p2, p3)
    level = fw[j]
    if iw[K + j] != 0:
        level = 1.0 - level
    clip = imp == L.IMP_MIN and 0.0 < level < 1.0
    o = wpts + 6 * j
    n = _add_point(fw, o, p0, lo, hi)
    if clip and p1 > p0:
        n = _add_point(fw, n, p0 + level * (p1 - p0), lo, hi)
    n = _add_point(fw, n, p1, lo, hi)
    if not tri:
        n = _add_point(fw, n, p2, lo, hi)
    if clip and fall_c > fall_b:
        n = _add_point(fw, n, fall_c - level * (fall_c - fall_b), lo, hi)
    n = _add_point(fw, n, fall_c, lo, hi)
    # in order by construction; a clip point may round past its shoulder
    _sort_range(fw, o, n - o)
    return n - o


@jit
def _merge_points(lo: float, hi: float, nset: int, fw: np.ndarray, iw: np.ndarray, wpts: int,
                  inpts: int, icur: int, wbp: int) -> int:
    """``lo``, 0 (when inside), every set's breakpoints and ``hi`` merged into
    ``fw[wbp:]``, ascending, each value once (the sorted breakpoints of
    :func:`_breakpoints` without repeats); returns their number."""
    x = hi
    for j in range(nset):
        iw[icur + j] = 0
        if iw[inpts + j] > 0 and fw[wpts + 6 * j] < x:
            x = fw[wpts + 6 * j]
    fw[wbp] = lo
    nb_ = 1
    zero = lo < 0.0 < hi
    while True:
        if zero and x >= 0.0:
            zero = False
            if x > 0.0:
                fw[wbp + nb_] = 0.0
                nb_ += 1
        if not x < hi:
            break
        fw[wbp + nb_] = x
        nb_ += 1
        # step every list past x (repeats included), and find the next smallest head
        nx = hi
        for j in range(nset):
            c = iw[icur + j]
            n = iw[inpts + j]
            o = wpts + 6 * j
            while c < n and fw[o + c] <= x:
                c += 1
            iw[icur + j] = c
            if c < n and fw[o + c] < nx:
                nx = fw[o + c]
        x = nx
    fw[wbp + nb_] = hi
    return nb_ + 1


@jit
def _linear_segment(kd: int, a: float, b: float, c: float, d: float, m: float) -> int:
    """Which linear piece of a triangle ``(a, b, c)`` or trapezoid ``(a, b, c, d)``
    contains ``m`` (as :func:`pl_piece_value` decides): 0 zero, 1 rising, 2 falling,
    3 flat top."""
    right = c if kd == L.TRI else d
    if m <= a or m >= right:
        return 0
    if m < b:
        return 1
    if kd == L.TRAP and m <= c:
        return 3
    return 2


@jit
def _segment_value(kd: int, a: float, b: float, c: float, d: float, g: int, x: float) -> float:
    """The value at ``x`` of linear piece ``g`` (:func:`_linear_segment`), by the formula
    :func:`pl_piece_value` uses."""
    if g == 1:
        return (x - a) / (b - a)
    if g == 2:
        if kd == L.TRI:
            return (c - x) / (c - b)
        return (d - x) / (d - c)
    return 1.0 if g == 3 else 0.0


@jit
def _end_values(u: float, v: float, m: float, fwd: bool, nset: int, imp: int, fw: np.ndarray,
                iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int, wsc: int, iseg: int,
                iact: int) -> int:
    """Each implied set's value at both ends of the elementary interval ``[u, v]`` (midpoint
    ``m``) into ``fw[wfu + j]``, ``fw[wfv + j]``, and the list of the sets not zero on it
    into ``iw[iact:]``, in set order; returns its length.

    The term's value at the end shared with the previous interval (``u`` going right,
    ``fwd``; ``v`` going left) is the one computed there when the linear piece is the
    same: the same formula of the same doubles.
    """
    nact = 0
    for j in range(nset):
        q = sp + 4 * j
        kd = iw[j]
        ng = iw[K + j] != 0
        a, b, c, d = fw[q], fw[q + 1], fw[q + 2], fw[q + 3]
        if not ng and (v <= a or u >= (c if kd == L.TRI else d)):
            iw[iseg + j] = 0
            continue
        g = _linear_segment(kd, a, b, c, d, m)
        if g == 1 or g == 2:
            if fwd:
                su = fw[wsc + j] if iw[iseg + j] == g else _segment_value(kd, a, b, c, d, g, u)
                sv = _segment_value(kd, a, b, c, d, g, v)
                fw[wsc + j] = sv
            else:
                sv = fw[wsc + j] if iw[iseg + j] == g else _segment_value(kd, a, b, c, d, g, v)
                su = _segment_value(kd, a, b, c, d, g, u)
                fw[wsc + j] = su
        else:
            su = 1.0 if g == 3 else 0.0
            sv = su
        iw[iseg + j] = g
        if ng:
            su = 1.0 - su
            sv = 1.0 - sv
        alpha = fw[j]
        if imp == L.IMP_MIN:
            fw[wfu + j] = alpha if su > alpha else su
            fw[wfv + j] = alpha if sv > alpha else sv
        else:
            fw[wfu + j] = alpha * su
            fw[wfv + j] = alpha * sv
        iw[iact + nact] = j
        nact += 1
    return nact


@jit
def _sweep(i0: int, step: int, nb_: int, nset: int, imp: int, fw: np.ndarray, iw: np.ndarray,
           K: int, sp: int, ispec: np.ndarray) -> tuple[float, float]:
    """Area and moment of the intervals from ``i0`` on, in direction ``step`` (+1 to the
    right, -1 to the left; the pieces of an interval then right to left)."""
    wbp, wfu, wfv = ispec[L.H_WBP], ispec[L.H_WFU], ispec[L.H_WFV]
    wsc, wbuf, iseg, iact = ispec[L.H_WSC], ispec[L.H_WBUF], ispec[L.H_ISEG], ispec[L.H_IACT]
    for j in range(nset):
        iw[iseg + j] = 0
    fwd = step > 0
    a_acc = 0.0
    m_acc = 0.0
    i = i0
    while 0 <= i < nb_ - 1:
        u = fw[wbp + i]
        v = fw[wbp + i + 1]
        i += step
        m = 0.5 * (u + v)
        nact = _end_values(u, v, m, fwd, nset, imp, fw, iw, K, sp, wfu, wfv, wsc, iseg, iact)
        if nact == 0:
            continue  # the aggregate is 0 here: a piece that adds exactly 0
        npc = _envelope_pieces(u, v, m, nact, nset, imp, fw, iw, K, sp, wfu, wfv, iact, wbuf)
        for p in range(npc):
            o = wbuf + 5 * (p if fwd else npc - 1 - p)
            a0, a1 = _area_moment(fw[o], fw[o + 1], fw[o + 2], fw[o + 3])
            a_acc += a0
            m_acc += a1
    return a_acc, m_acc


@jit
def one_pass_centroid(lo: float, hi: float, nset: int, imp: int, fw: np.ndarray,
                      iw: np.ndarray, K: int, sp: int, ispec: np.ndarray) -> tuple[float, float]:
    """(area, moment) of the max-aggregate of ``nset`` piecewise-linear implied sets over
    ``[lo, hi]``, summed outward from 0 without storing the pieces: the same doubles as
    :func:`build_pieces` followed by :func:`_centroid`."""
    wpts, inpts = ispec[L.H_WPTS], ispec[L.H_INPTS]
    for j in range(nset):
        iw[inpts + j] = _set_points(lo, hi, j, imp, fw, iw, K, sp, wpts)
    nb_ = _merge_points(lo, hi, nset, fw, iw, wpts, inpts, ispec[L.H_ICUR], ispec[L.H_WBP])
    wbp = ispec[L.H_WBP]
    iz = nb_ - 1
    for i in range(nb_):
        if fw[wbp + i] >= 0.0:
            iz = i
            break
    ar, mr = _sweep(iz, 1, nb_, nset, imp, fw, iw, K, sp, ispec)
    al, ml = _sweep(iz - 1, -1, nb_, nset, imp, fw, iw, K, sp, ispec)
    return al + ar, ml + mr

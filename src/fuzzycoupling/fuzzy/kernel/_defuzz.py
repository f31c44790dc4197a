"""The general path's defuzzifiers, from the stored pieces of the whole range, and
MATLAB's, from samples of it."""

from __future__ import annotations

import math

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._implied import _agg_at
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._pieces import build_pieces
from fuzzycoupling.fuzzy.kernel._quadrature import _area_moment, _piece_integrals
from fuzzycoupling.fuzzy.quadrature import MAX_GL


@jit
def _centroid(npc: int, lo: float, hi: float, gl_n: int, nset: int, imp: int, agg: int,
              fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wpc: int,
              smooth: bool | None = True) -> tuple[float, float]:
    """(area, moment), summed outward from 0 for exact mirror symmetry (``smooth=None``:
    linear pieces only, NaN for any other)."""
    z = npc
    for i in range(npc):
        if fw[wpc + 5 * i] >= 0.0:
            z = i
            break
    ar = 0.0
    mr = 0.0
    al = 0.0
    ml = 0.0
    for side in range(2):
        start, stop, step = (z, npc, 1) if side == 0 else (z - 1, -1, -1)
        a_acc = 0.0
        m_acc = 0.0
        for i in range(start, stop, step):
            o = wpc + 5 * i
            if fw[o + 4] == L.PIECE_LINEAR:
                a0, a1 = _area_moment(fw[o], fw[o + 1], fw[o + 2], fw[o + 3])
            elif smooth is None:
                return math.nan, math.nan
            else:
                a0, a1 = _piece_integrals(o, fw[o], fw[o + 1], lo, hi, gl_n, nset, imp, agg,
                                          fw, iw, K, sp)
            a_acc += a0
            m_acc += a1
        if side == 0:
            ar, mr = a_acc, m_acc
        else:
            al, ml = a_acc, m_acc
    return al + ar, ml + mr


@jit
def _bisector(npc: int, total: float, lo: float, hi: float, gl_n: int, nset: int, imp: int,
              agg: int, fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wpc: int) -> float:
    """The point that splits the area under the aggregated set in two equal halves."""
    half_area = 0.5 * total
    cum = 0.0
    for i in range(npc):
        o = wpc + 5 * i
        u = float(fw[o])
        v = float(fw[o + 1])
        a0, _ = _piece_integrals(o, u, v, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp)
        if cum + a0 < half_area or a0 <= 0.0:
            cum += a0
            continue
        need = half_area - cum
        if int(fw[o + 4]) == L.PIECE_LINEAR:
            gu = fw[o + 2]
            gv = fw[o + 3]
            s = (gv - gu) / (v - u)
            # solve gu*t + s*t^2/2 = need for t in [0, v-u]  (stable root)
            disc = gu * gu + 2.0 * s * need
            disc = disc if disc > 0.0 else 0.0
            den = gu + math.sqrt(disc)
            t = 2.0 * need / den if den > 0.0 else 0.0
            x = u + t
            return min(max(x, u), v)
        a = u
        b = v
        for _ in range(200):
            c = 0.5 * (a + b)
            if c <= a or c >= b:
                break
            p0, _ = _piece_integrals(o, u, c, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp)
            if p0 < need:
                a = c
            else:
                b = c
        return 0.5 * (a + b)
    return float(fw[wpc + 5 * (npc - 1) + 1]) if npc > 0 else 0.5 * (lo + hi)


@jit
def _plateau_add(total: float, mean: float, u: float, v: float) -> tuple[float, float]:
    """Add the interval [u, v] to a running length-weighted mean of midpoints.

    Weights by the ratio ``(v - u) / total``, never by a product of two lengths,
    so tiny plateaus (1e-200 wide) neither underflow nor leave the interval.
    """
    w = v - u
    if not w > 0.0:
        return total, mean
    total += w
    mid = 0.5 * u + 0.5 * v
    return total, mean + (mid - mean) * (w / total)


@jit
def _golden_peak(a: float, b: float, nset: int, imp: int, agg: int, fw: np.ndarray,
                 iw: np.ndarray, K: int, sp: int) -> float:
    """The aggregated membership at its peak inside ``[a, b]`` (golden section)."""
    for _ in range(100):
        c1 = b - 0.6180339887498949 * (b - a)
        c2 = a + 0.6180339887498949 * (b - a)
        if _agg_at(c1, nset, imp, agg, fw, iw, K, sp) < _agg_at(c2, nset, imp, agg, fw, iw, K,
                                                                sp):
            a = c1
        else:
            b = c2
        if b - a < 1e-15 * (abs(a) + abs(b) + 1.0):
            break
    return _agg_at(0.5 * (a + b), nset, imp, agg, fw, iw, K, sp)


@jit
def _max_level(npc: int, nset: int, imp: int, agg: int, fw: np.ndarray, iw: np.ndarray,
               K: int, sp: int, wpc: int) -> float:
    """The largest aggregated membership: exact at linear piece ends; on curved pieces
    64 samples, refined by golden section around each interior sample maximum."""
    best = -1.0
    for i in range(npc):
        o = wpc + 5 * i
        if int(fw[o + 4]) == L.PIECE_LINEAR:
            best = max(best, fw[o + 2], fw[o + 3])
            continue
        u = fw[o]
        v = fw[o + 1]
        ns = 64
        for q in range(ns + 1):
            g = _agg_at(u + (v - u) * q / ns, nset, imp, agg, fw, iw, K, sp)
            if g > best:
                best = g
        for q in range(1, ns):
            a = u + (v - u) * (q - 1) / ns
            b = u + (v - u) * (q + 1) / ns
            gm = _agg_at(u + (v - u) * q / ns, nset, imp, agg, fw, iw, K, sp)
            ga = _agg_at(a, nset, imp, agg, fw, iw, K, sp)
            gb = _agg_at(b, nset, imp, agg, fw, iw, K, sp)
            if gm >= ga and gm >= gb and (gm > ga or gm > gb):
                g = _golden_peak(a, b, nset, imp, agg, fw, iw, K, sp)
                if g > best:
                    best = g
    return best


@jit
def _max_point_add(x: float, lo_pt: float, hi_pt: float, pt_sum: float, pt_n: int,
                   last_pt: float) -> tuple[float, float, float, int, float]:
    """Add an isolated point ``x`` of the maximal set to the running summary (a point
    equal to the last one added counts once)."""
    lo_pt = min(lo_pt, x)
    hi_pt = max(hi_pt, x)
    if x != last_pt:
        pt_sum += x
        pt_n += 1
        last_pt = x
    return lo_pt, hi_pt, pt_sum, pt_n, last_pt


@jit
def _maximal_linear(u: float, v: float, atu: bool, atv: bool, lo_pt: float, hi_pt: float,
                    plate_len: float, plate_mean: float, pt_sum: float, pt_n: int,
                    last_pt: float) -> tuple[float, float, float, float, float, int, float]:
    """Add a linear piece's share of the maximal set (a plateau, or its ends that reach
    the maximum) to the running summary."""
    if atu and atv:
        plate_len, plate_mean = _plateau_add(plate_len, plate_mean, u, v)
        return min(lo_pt, u), max(hi_pt, v), plate_len, plate_mean, pt_sum, pt_n, last_pt
    if atu:
        lo_pt, hi_pt, pt_sum, pt_n, last_pt = _max_point_add(u, lo_pt, hi_pt, pt_sum, pt_n,
                                                             last_pt)
    if atv:
        lo_pt, hi_pt, pt_sum, pt_n, last_pt = _max_point_add(v, lo_pt, hi_pt, pt_sum, pt_n,
                                                             last_pt)
    return lo_pt, hi_pt, plate_len, plate_mean, pt_sum, pt_n, last_pt


@jit
def _maximal_curved(u: float, v: float, best: float, lo_pt: float, hi_pt: float,
                    plate_len: float, plate_mean: float, nset: int, imp: int, agg: int,
                    fw: np.ndarray, iw: np.ndarray, K: int, sp: int
                    ) -> tuple[float, float, float, float]:
    """Add a curved piece's share of the maximal set: 256 cells, each end of the set
    inside a cell refined by bisection."""
    ns = 256
    tol_c = 1e-12 * max(best, 1e-300)
    for q in range(ns):
        a = u + (v - u) * q / ns
        b = u + (v - u) * (q + 1) / ns
        ina = _agg_at(a, nset, imp, agg, fw, iw, K, sp) >= best - tol_c
        inb = _agg_at(b, nset, imp, agg, fw, iw, K, sp) >= best - tol_c
        if ina and inb:
            plate_len, plate_mean = _plateau_add(plate_len, plate_mean, a, b)
            lo_pt = min(lo_pt, a)
            hi_pt = max(hi_pt, b)
        elif ina or inb:
            x0 = a
            x1 = b
            for _ in range(200):
                c = 0.5 * (x0 + x1)
                if c <= x0 or c >= x1:
                    break
                if (_agg_at(c, nset, imp, agg, fw, iw, K, sp) >= best - tol_c) == ina:
                    x0 = c
                else:
                    x1 = c
            e = 0.5 * (x0 + x1)
            if ina:
                plate_len, plate_mean = _plateau_add(plate_len, plate_mean, a, e)
                lo_pt = min(lo_pt, a)
                hi_pt = max(hi_pt, e)
            else:
                plate_len, plate_mean = _plateau_add(plate_len, plate_mean, e, b)
                lo_pt = min(lo_pt, e)
                hi_pt = max(hi_pt, b)
    return lo_pt, hi_pt, plate_len, plate_mean


@jit
def _maxima(npc: int, method: int, nset: int, imp: int, agg: int, fw: np.ndarray,
            iw: np.ndarray, K: int, sp: int, wpc: int) -> float:
    """Mean, smallest or largest of the set where the aggregated membership is maximal.

    For linear pieces the maximum is found exactly at piece ends.  For curved pieces
    it is located by sampling and golden-section refinement, and the ends of the
    maximal set by bisection; both converge to rounding.  The mean of maximum is
    the centroid of the maximal set (its plateaus); where it has no plateau, the
    mean of its isolated points.
    """
    best = _max_level(npc, nset, imp, agg, fw, iw, K, sp, wpc)
    tol = 8.0 * 2.220446049250313e-16 * max(best, 1e-300)
    lo_pt = math.inf
    hi_pt = -math.inf
    plate_len = 0.0
    plate_mean = 0.0  # running length-weighted mean of plateau midpoints
    pt_sum = 0.0
    pt_n = 0
    last_pt = -math.inf
    for i in range(npc):
        o = wpc + 5 * i
        u = fw[o]
        v = fw[o + 1]
        if int(fw[o + 4]) == L.PIECE_LINEAR:
            lo_pt, hi_pt, plate_len, plate_mean, pt_sum, pt_n, last_pt = _maximal_linear(
                u, v, fw[o + 2] >= best - tol, fw[o + 3] >= best - tol, lo_pt, hi_pt,
                plate_len, plate_mean, pt_sum, pt_n, last_pt)
        else:
            lo_pt, hi_pt, plate_len, plate_mean = _maximal_curved(
                u, v, best, lo_pt, hi_pt, plate_len, plate_mean, nset, imp, agg, fw, iw, K, sp)
    if method == L.DEF_SOM:
        return lo_pt
    if method == L.DEF_LOM:
        return hi_pt
    if plate_len > 0.0:
        return plate_mean
    if pt_n > 0:
        return pt_sum / pt_n
    return 0.5 * (lo_pt + hi_pt)


@jit
def _general_defuzz(lo: float, hi: float, default: float, nset: int, ispec: np.ndarray,
                    fw: np.ndarray, iw: np.ndarray) -> float:
    """Defuzzify from the stored pieces of the whole range (any set, any method)."""
    K = ispec[L.H_KMAX]
    sp = ispec[L.H_WSPAR]
    imp = ispec[L.H_IMP]
    agg = ispec[L.H_AGG]
    method = ispec[L.H_DEFUZZ]
    wpc = ispec[L.H_WPC]
    npc = build_pieces(lo, hi, nset, imp, agg, fw, iw, K, sp, ispec[L.H_WFU], ispec[L.H_WFV],
                       ispec[L.H_WBP], wpc, ispec[L.H_IACT],
                       method == L.DEF_CENTROID or method == L.DEF_BISECTOR)
    gl_n = (nset + 3) // 2
    if gl_n > MAX_GL:
        gl_n = MAX_GL
    if method == L.DEF_CENTROID or method == L.DEF_BISECTOR:
        area, moment = _centroid(npc, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp, wpc)
        if not area > 0.0:
            return default
        if method == L.DEF_CENTROID:
            c = moment / area
            return min(max(c, lo), hi)
        return _bisector(npc, area, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp, wpc)
    return _maxima(npc, method, nset, imp, agg, fw, iw, K, sp, wpc)


@jit
def _matlab_x(q: int, n1: int, lo: float, hi: float) -> float:
    # MATLAB linspace: d1 + (0:n1).*(d2 - d1)/n1, last point exactly d2
    return hi if q == n1 else lo + (q * (hi - lo)) / n1


@jit
def _matlab_defuzz(lo: float, hi: float, ns: int, method: int, nset: int, imp: int, agg: int,
                   fw: np.ndarray, iw: np.ndarray, K: int, sp: int) -> float:
    """MATLAB ``defuzz`` on ``ns`` samples of the output range (``evalfis`` default 101)."""
    n1 = ns - 1
    total = 0.0
    mom = 0.0
    best = -1.0
    for q in range(ns):
        x = _matlab_x(q, n1, lo, hi)
        g = _agg_at(x, nset, imp, agg, fw, iw, K, sp)
        total += g
        mom += g * x
        if g > best:
            best = g
    if total == 0.0:
        return 0.5 * (lo + hi)
    if method == L.DEF_CENTROID:
        return mom / total
    if method == L.DEF_BISECTOR:
        acc = 0.0
        for q in range(ns):
            x = _matlab_x(q, n1, lo, hi)
            acc += _agg_at(x, nset, imp, agg, fw, iw, K, sp)
            if acc >= 0.5 * total:
                return x
        return hi
    # mom / som / lom over the samples equal to the maximum (som/lom by |x|, as MATLAB)
    cnt = 0
    sm = 0.0
    small = math.inf
    large = -1.0
    xs = 0.0
    xl = 0.0
    for q in range(ns):
        x = _matlab_x(q, n1, lo, hi)
        if _agg_at(x, nset, imp, agg, fw, iw, K, sp) == best:
            cnt += 1
            sm += x
            if abs(x) < small:
                small = abs(x)
                xs = x
            if abs(x) > large:
                large = abs(x)
                xl = x
    if method == L.DEF_MOM:
        return sm / cnt
    if method == L.DEF_SOM:
        return xs
    return xl

"""Compiled inference kernel (numba), written once in plain Python.

The engine (:mod:`fuzzycoupling.fuzzy.engine`) compiles a fuzzy system into a
handful of flat arrays (a *spec*) and calls :func:`evaluate_into` on a batch of
input rows.  :func:`infer_point` evaluates one row and can be called from other
compiled code (the batch simulator).

Exact defuzzification
---------------------
For piecewise-linear output terms (triangles, trapezoids) aggregated by ``max``
or ``sum``, the aggregated membership is piecewise linear.  The output range is
cut at every vertex of every implied set, every clip point (where a term meets
its firing level under ``min`` implication), and 0; on each such elementary
interval every implied set is linear.  With ``max`` aggregation the upper
envelope of those lines is split further at each crossing of two lines.  On each
final piece the integrals of ``mu`` and ``y*mu`` are closed forms, so the
centroid, bisector and maxima are exact up to rounding.  ``probor`` aggregation
gives polynomial pieces, integrated exactly by Gauss-Legendre quadrature of
sufficient order.  Smooth output terms (Gaussian, bell, sigmoid, splines) are
integrated by adaptive Gauss-Kronrod (7-15) quadrature to a relative accuracy
well below 1e-10.

The centroid sums its pieces outward from 0 (right half left-to-right, left half
right-to-left), and every breakpoint and piece formula is written so that it is
exactly mirrored under ``y -> -y``.  A system that is symmetric about 0
therefore gives exactly 0, and a mirrored system gives exactly the negated
output, bit for bit.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Membership shape codes (MATLAB names in comments).
TRI = 1  # trimf
TRAP = 2  # trapmf
GAUSS = 3  # gaussmf
GAUSS2 = 4  # gauss2mf
GBELL = 5  # gbellmf
SIG = 6  # sigmf
DSIG = 7  # dsigmf
PSIG = 8  # psigmf
ZMF = 9  # zmf
SMF = 10  # smf
PIMF = 11  # pimf
CONST = 20  # Sugeno constant
LINEAR = 21  # Sugeno linear

# Operator codes.
AND_MIN, AND_PROD = 0, 1
OR_MAX, OR_PROBOR = 0, 1
IMP_MIN, IMP_PROD = 0, 1
AGG_MAX, AGG_SUM, AGG_PROBOR = 0, 1, 2
DEF_CENTROID, DEF_BISECTOR, DEF_MOM, DEF_SOM, DEF_LOM, DEF_WTAVER, DEF_WTSUM = range(7)
TYPE_MAMDANI, TYPE_SUGENO = 0, 1

# ``ispec`` header layout (int64).  A compiled system is two flat arrays, ``fspec``
# (float64) and ``ispec`` (int64), and its scratch space two more, ``fwork`` and
# ``iwork``: numba reference-counts every array argument of every call, so a hot
# kernel that takes four arrays instead of twenty is several times faster.
H_NIN, H_NOUT, H_NVAR, H_TMAX, H_PMAX, H_NRULE, H_KMAX = 0, 1, 2, 3, 4, 5, 6
H_AND, H_OR, H_IMP, H_AGG, H_DEFUZZ, H_TYPE, H_MATLAB, H_NSAMP, H_CLAMP = range(7, 16)
# offsets of the tables in ispec / fspec
H_NTERM, H_KIND, H_RULE, H_RULEOR = 16, 17, 18, 19
H_VAR, H_PAR, H_RULEW = 20, 21, 22
# work layout: offsets in fwork / iwork, and their sizes
H_NBP, H_NPIECE = 23, 24
H_WSPAR, H_WFU, H_WFV, H_WBP, H_WPC, H_WMU, H_WALPHA, H_WXIN = range(25, 33)
H_FWORK, H_IWORK = 33, 34
# rule groups by the first input's term (for skipping rules that cannot fire), the
# fired-rule list in the work arrays, and each output term's full-set centroid
H_RGRP, H_RLIST, H_TCENT, H_WFIRED, H_IFIRED = 35, 36, 37, 38, 39
HEADER = 40

# Piece kinds.
PIECE_LINEAR, PIECE_POLY, PIECE_SMOOTH = 0, 1, 2

MAX_GL = 32
_GLX = np.zeros((MAX_GL + 1, MAX_GL))
_GLW = np.zeros((MAX_GL + 1, MAX_GL))
for _n in range(1, MAX_GL + 1):
    _x, _w = np.polynomial.legendre.leggauss(_n)
    _GLX[_n, :_n] = _x
    _GLW[_n, :_n] = _w
GL_X = _GLX
GL_W = _GLW

# Gauss-Kronrod 7-15 nodes on [-1, 1] (abscissae >= 0; symmetric).
GK_X = np.array([
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000,
])
GK_WK = np.array([
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714,
])
GK_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                  0.381830050505118944950369775488975, 0.417959183673469387755102040816327])

jit = nb.njit(cache=True, nogil=True, error_model="numpy")


# --------------------------------------------------------------------------- memberships
@jit
def _sig(a: float, c: float, x: float) -> float:
    return 1.0 / (1.0 + math.exp(-a * (x - c)))


@jit
def _zmf(a: float, b: float, x: float) -> float:
    if a >= b:
        return 1.0 if x < 0.5 * (a + b) else 0.0
    if x <= a:
        return 1.0
    # the max/min only act where the midpoint rounds past an end (b - a subnormal):
    # the degree stays in [0, 1]
    if x <= 0.5 * (a + b):
        t = (x - a) / (b - a)
        return max(0.0, 1.0 - 2.0 * t * t)
    if x <= b:
        t = (b - x) / (b - a)
        return min(1.0, 2.0 * t * t)
    return 0.0


@jit
def _smf(a: float, b: float, x: float) -> float:
    if a >= b:
        return 1.0 if x >= 0.5 * (a + b) else 0.0
    if x <= a:
        return 0.0
    if x <= 0.5 * (a + b):
        t = (x - a) / (b - a)
        return min(1.0, 2.0 * t * t)
    if x <= b:
        t = (x - b) / (b - a)
        return max(0.0, 1.0 - 2.0 * t * t)
    return 1.0


@jit
def mf_value(kind: int, p0: float, p1: float, p2: float, p3: float, x: float) -> float:
    """Membership degree at ``x`` of a shape with parameters ``(p0, p1, p2, p3)``.

    MATLAB's parameter order and boundary conventions, including degenerate shapes.
    (Scalar arguments only: an array argument costs reference counting per call.)
    """
    if kind == TRI:
        a, b, c = p0, p1, p2
        if x == b:
            return 1.0
        if a < x < b:
            return (x - a) / (b - a)
        if b < x < c:
            return (c - x) / (c - b)
        return 0.0
    if kind == TRAP:
        a, b, c, d = p0, p1, p2, p3
        if x < a or x > d:
            return 0.0
        y1 = 1.0 if x >= b else (x - a) / (b - a)
        y2 = 1.0 if x <= c else (d - x) / (d - c)
        return y1 if y1 < y2 else y2
    if kind == GAUSS:
        z = (x - p1) / p0
        return math.exp(-0.5 * z * z)
    if kind == GAUSS2:
        y1 = 1.0
        y2 = 1.0
        if x <= p1:
            z = (x - p1) / p0
            y1 = math.exp(-0.5 * z * z)
        if x >= p3:
            z = (x - p3) / p2
            y2 = math.exp(-0.5 * z * z)
        return y1 * y2
    if kind == GBELL:
        z = abs((x - p2) / p0)
        return 1.0 / (1.0 + math.pow(z, 2.0 * p1))
    if kind == SIG:
        return _sig(p0, p1, x)
    if kind == DSIG:
        return abs(_sig(p0, p1, x) - _sig(p2, p3, x))
    if kind == PSIG:
        return _sig(p0, p1, x) * _sig(p2, p3, x)
    if kind == ZMF:
        return _zmf(p0, p1, x)
    if kind == SMF:
        return _smf(p0, p1, x)
    if kind == PIMF:
        return _smf(p0, p1, x) * _zmf(p2, p3, x)
    return 0.0


@jit
def mf_array(kind: int, p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Membership degrees of a 1-D array of points."""
    out = np.empty(x.shape[0])
    q = np.zeros(4)
    q[: min(4, p.shape[0])] = p[:4]
    for i in range(x.shape[0]):
        out[i] = mf_value(kind, q[0], q[1], q[2], q[3], x[i])
    return out


@jit
def pl_piece_value(kind: int, p0: float, p1: float, p2: float, p3: float, x: float,
                   m: float) -> float:
    """Value at ``x`` of the linear piece of a triangle/trapezoid that contains ``m``.

    Used on an elementary interval whose interior point is ``m``; evaluating the
    piece formula (rather than the membership at the end point) gives one-sided
    limits at vertical edges and keeps every value exactly mirror-symmetric.
    """
    if kind == TRI:
        a, b, c = p0, p1, p2
        if m <= a or m >= c:
            return 0.0
        if m < b:
            return (x - a) / (b - a)
        return (c - x) / (c - b)
    a, b, c, d = p0, p1, p2, p3
    if m <= a or m >= d:
        return 0.0
    if m < b:
        return (x - a) / (b - a)
    if m <= c:
        return 1.0
    return (d - x) / (d - c)


# --------------------------------------------------------------------------- implied sets
@jit
def _set_value_pl(kind: int, p0: float, p1: float, p2: float, p3: float, neg: bool,
                  alpha: float, imp: int, x: float, m: float) -> float:
    s = pl_piece_value(kind, p0, p1, p2, p3, x, m)
    if neg:
        s = 1.0 - s
    if imp == IMP_MIN:
        return alpha if s > alpha else s
    return alpha * s


@jit
def _set_value(kind: int, p0: float, p1: float, p2: float, p3: float, neg: bool,
               alpha: float, imp: int, x: float) -> float:
    s = mf_value(kind, p0, p1, p2, p3, x)
    if neg:
        s = 1.0 - s
    if imp == IMP_MIN:
        return alpha if s > alpha else s
    return alpha * s


# --------------------------------------------------------------------------- implied sets
# The active implied sets of one output live in the work arrays:
#   iwork[j] kind, iwork[K + j] negated (0/1), iwork[2K + j] term index,
#   fwork[j] firing level alpha, fwork[WSPAR + 4j : WSPAR + 4j + 4] shape parameters.
@jit
def _agg_at(x: float, nset: int, imp: int, agg: int, fw: np.ndarray, iw: np.ndarray,
            K: int, sp: int) -> float:
    """Aggregated output membership at one point (pointwise MATLAB semantics)."""
    acc = 0.0
    for j in range(nset):
        q = sp + 4 * j
        v = _set_value(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], iw[K + j] != 0, fw[j],
                       imp, x)
        if agg == AGG_MAX:
            if v > acc:
                acc = v
        elif agg == AGG_SUM:
            acc += v
        else:
            acc = acc + v - acc * v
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
        if agg == AGG_MAX:
            if v > acc:
                acc = v
        elif agg == AGG_SUM:
            acc += v
        else:
            acc = acc + v - acc * v
    return acc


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


# --------------------------------------------------------------------------- pieces
@jit
def build_pieces(lo: float, hi: float, nset: int, imp: int, agg: int, fw: np.ndarray,
                 iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int, wbp: int,
                 wpc: int) -> int:
    """Cut ``[lo, hi]`` into pieces on which the aggregated set has one simple form.

    Writes rows ``(u, v, f(u), f(v), kind)`` at ``fw[wpc + 5i]``, left to right, with 0
    always a boundary when ``lo < 0 < hi``; returns their number.
    """
    all_pl = True
    for j in range(nset):
        kd = iw[j]
        if kd != TRI and kd != TRAP:
            all_pl = False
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
        clip = imp == IMP_MIN and 0.0 < level < 1.0
        if kd == TRI or kd == TRAP:
            nv = 3 if kd == TRI else 4
            for r in range(nv):
                x = fw[q + r]
                if lo < x < hi:
                    fw[nb_] = x
                    nb_ += 1
            if clip:
                rise_a, rise_b = p0, p1
                fall_b, fall_c = (p1, p2) if kd == TRI else (p2, p3)
                if rise_b > rise_a:
                    x = rise_a + level * (rise_b - rise_a)
                    if lo < x < hi:
                        fw[nb_] = x
                        nb_ += 1
                if fall_c > fall_b:
                    x = fall_c - level * (fall_c - fall_b)
                    if lo < x < hi:
                        fw[nb_] = x
                        nb_ += 1
            continue
        # smooth shapes: centres, flank joints and analytic clip points help the quadrature
        if kd == GAUSS:
            if lo < p1 < hi:
                fw[nb_] = p1
                nb_ += 1
        elif kd == GAUSS2:
            for x in (p1, p3):
                if lo < x < hi:
                    fw[nb_] = x
                    nb_ += 1
        elif kd == PIMF:
            for x in (p0, p1, p2, p3):
                if lo < x < hi:
                    fw[nb_] = x
                    nb_ += 1
        elif kd == ZMF or kd == SMF:
            for x in (p0, p1):
                if lo < x < hi:
                    fw[nb_] = x
                    nb_ += 1
        if clip and (kd == GAUSS or kd == GAUSS2 or kd == GBELL or kd == SIG):
            if kd == GAUSS or kd == GAUSS2:
                r_ = math.sqrt(-2.0 * math.log(level))
                xl = p1 - abs(p0) * r_
                xr = p1 + abs(p0) * r_ if kd == GAUSS else p3 + abs(p2) * r_
            elif kd == GBELL:
                r_ = abs(p0) * math.pow(1.0 / level - 1.0, 1.0 / (2.0 * p1))
                xl = p2 - r_
                xr = p2 + r_
            else:
                xl = p1 - math.log(1.0 / level - 1.0) / p0
                xr = xl
            if lo < xl < hi:
                fw[nb_] = xl
                nb_ += 1
            if lo < xr < hi and xr != xl:
                fw[nb_] = xr
                nb_ += 1
    nbp = nb_ - wbp
    _sort_range(fw, wbp, nbp)
    npc = 0
    for i in range(nbp - 1):
        u = fw[wbp + i]
        v = fw[wbp + i + 1]
        if not v > u:
            continue
        if not all_pl or agg == AGG_PROBOR:
            o = wpc + 5 * npc
            fw[o] = u
            fw[o + 1] = v
            fw[o + 2] = 0.0
            fw[o + 3] = 0.0
            fw[o + 4] = PIECE_SMOOTH if not all_pl else PIECE_POLY
            npc += 1
            continue
        m = 0.5 * (u + v)
        if agg == AGG_SUM:
            o = wpc + 5 * npc
            fw[o] = u
            fw[o + 1] = v
            fw[o + 2] = _agg_piece(u, m, nset, imp, agg, fw, iw, K, sp)
            fw[o + 3] = _agg_piece(v, m, nset, imp, agg, fw, iw, K, sp)
            fw[o + 4] = PIECE_LINEAR
            npc += 1
            continue
        # max aggregation: upper envelope of nset lines on [u, v]
        ju = 0
        for j in range(nset):
            q = sp + 4 * j
            ng = iw[K + j] != 0
            right = fw[q + 2] if iw[j] == TRI else fw[q + 3]
            if not ng and (v <= fw[q] or u >= right):
                fu = 0.0  # [u, v] lies outside the set's support
                fv = 0.0
            else:
                fu = _set_value_pl(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], ng, fw[j],
                                   imp, u, m)
                fv = _set_value_pl(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], ng, fw[j],
                                   imp, v, m)
            fw[wfu + j] = fu
            fw[wfv + j] = fv
            if fu > fw[wfu + ju] or (fu == fw[wfu + ju] and fv > fw[wfv + ju]):
                ju = j
        dominated = True
        for j in range(nset):
            if fw[wfv + j] > fw[wfv + ju]:
                dominated = False
                break
        if dominated:
            o = wpc + 5 * npc
            fu = fw[wfu + ju]
            fv = fw[wfv + ju]
            fw[o] = u
            fw[o + 1] = v
            fw[o + 2] = fu if fu > 0.0 else 0.0
            fw[o + 3] = fv if fv > 0.0 else 0.0
            fw[o + 4] = PIECE_LINEAR
            npc += 1
            continue
        # walk the envelope: from the top line at u, jump to the earliest line that
        # overtakes it; each crossing uses the mirror-exact formula on [u, v].
        j = ju
        x0 = u
        g0 = _agg_piece(u, m, nset, imp, agg, fw, iw, K, sp)
        for _ in range(nset):
            bx = v
            bq = -1
            for q in range(nset):
                if q == j:
                    continue
                du = fw[wfu + j] - fw[wfu + q]
                dv = fw[wfv + j] - fw[wfv + q]
                if dv < 0.0 < du or (du == 0.0 and dv < 0.0 and x0 == u):
                    x = (u * dv - v * du) / (dv - du)
                    if x0 <= x < bx or (x == bx and bq >= 0 and fw[wfv + q] > fw[wfv + bq]):
                        bx = x
                        bq = q
            g1 = _agg_piece(bx, m, nset, imp, agg, fw, iw, K, sp)
            if bx > x0:
                o = wpc + 5 * npc
                fw[o] = x0
                fw[o + 1] = bx
                fw[o + 2] = g0
                fw[o + 3] = g1
                fw[o + 4] = PIECE_LINEAR
                npc += 1
            if bq < 0:
                break
            x0 = bx
            g0 = g1
            j = bq
    return npc


# --------------------------------------------------------------------------- integrals
@jit
def _gl_integrals(u: float, v: float, n: int, nset: int, imp: int, agg: int, fw: np.ndarray,
                  iw: np.ndarray, K: int, sp: int) -> tuple[float, float]:
    """Gauss-Legendre integrals of mu and y*mu (exact for polynomial pieces of degree
    <= 2n - 2)."""
    mid = 0.5 * (u + v)
    half = 0.5 * (v - u)
    a0 = 0.0
    a1 = 0.0
    for i in range(n):
        x = mid + half * GL_X[n, i]
        g = _agg_piece(x, mid, nset, imp, agg, fw, iw, K, sp)
        a0 += GL_W[n, i] * g
        a1 += GL_W[n, i] * g * x
    return half * a0, half * a1


@jit
def _gk(u: float, v: float, nset: int, imp: int, agg: int, fw: np.ndarray, iw: np.ndarray,
        K: int, sp: int) -> tuple[float, float, float, float]:
    """Gauss-Kronrod 7-15 integrals of mu and y*mu with their error estimates."""
    mid = 0.5 * (u + v)
    half = 0.5 * (v - u)
    g = _agg_at(mid, nset, imp, agg, fw, iw, K, sp)
    k0 = GK_WK[7] * g
    k1 = GK_WK[7] * g * mid
    g0 = GK_WG[3] * g
    g1 = GK_WG[3] * g * mid
    for i in range(7):
        for sgn in (-1.0, 1.0):
            x = mid + sgn * half * GK_X[i]
            g = _agg_at(x, nset, imp, agg, fw, iw, K, sp)
            k0 += GK_WK[i] * g
            k1 += GK_WK[i] * g * x
            if i % 2 == 1:
                g0 += GK_WG[i // 2] * g
                g1 += GK_WG[i // 2] * g * x
    return half * k0, half * k1, abs(half * (k0 - g0)), abs(half * (k1 - g1))


@jit
def _adaptive(u: float, v: float, tol0: float, tol1: float, nset: int, imp: int, agg: int,
              fw: np.ndarray, iw: np.ndarray, K: int, sp: int) -> tuple[float, float]:
    """Adaptive Gauss-Kronrod integrals of mu and y*mu over [u, v]."""
    stack = np.empty((200, 2))
    stack[0, 0] = u
    stack[0, 1] = v
    top = 1
    r0 = 0.0
    r1 = 0.0
    width = v - u
    while top > 0:
        top -= 1
        a = stack[top, 0]
        b = stack[top, 1]
        i0, i1, e0, e1 = _gk(a, b, nset, imp, agg, fw, iw, K, sp)
        frac = (b - a) / width
        if (e0 <= tol0 * frac and e1 <= tol1 * frac) or (b - a) < 1e-13 * width \
                or top >= 198:
            r0 += i0
            r1 += i1
        else:
            c = 0.5 * (a + b)
            stack[top, 0] = a
            stack[top, 1] = c
            stack[top + 1, 0] = c
            stack[top + 1, 1] = b
            top += 2
    return r0, r1


@jit
def _piece_integrals(o: int, u: float, v: float, lo: float, hi: float, gl_n: int, nset: int,
                     imp: int, agg: int, fw: np.ndarray, iw: np.ndarray, K: int,
                     sp: int) -> tuple[float, float]:
    """Integrals of mu and y*mu over [u, v], inside the piece stored at ``fw[o]``."""
    kind = int(fw[o + 4])
    if kind == PIECE_LINEAR:
        pu, pv, gu, gv = fw[o], fw[o + 1], fw[o + 2], fw[o + 3]
        if u != pu or v != pv:
            w = pv - pu
            gu2 = gu + (gv - gu) * ((u - pu) / w)
            gv2 = gu + (gv - gu) * ((v - pu) / w)
            gu, gv = gu2, gv2
        h = v - u
        return 0.5 * h * (gu + gv), h / 6.0 * (gu * (2.0 * u + v) + gv * (u + 2.0 * v))
    if kind == PIECE_POLY:
        return _gl_integrals(u, v, gl_n, nset, imp, agg, fw, iw, K, sp)
    tol0 = 1e-14 * (hi - lo)
    tol1 = tol0 * max(abs(lo), abs(hi), 1.0)
    return _adaptive(u, v, tol0, tol1, nset, imp, agg, fw, iw, K, sp)


# --------------------------------------------------------------------------- defuzzifiers
@jit
def _centroid(npc: int, lo: float, hi: float, gl_n: int, nset: int, imp: int, agg: int,
              fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wpc: int
              ) -> tuple[float, float]:
    """(area, moment), summed outward from 0 for exact mirror symmetry."""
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
            if fw[o + 4] == PIECE_LINEAR:
                u, v, gu, gv = fw[o], fw[o + 1], fw[o + 2], fw[o + 3]
                h = v - u
                a0 = 0.5 * h * (gu + gv)
                a1 = h / 6.0 * (gu * (2.0 * u + v) + gv * (u + 2.0 * v))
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
        if int(fw[o + 4]) == PIECE_LINEAR:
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
def _maxima(npc: int, method: int, nset: int, imp: int, agg: int, fw: np.ndarray,
            iw: np.ndarray, K: int, sp: int, wpc: int) -> float:
    """Mean, smallest or largest of the set where the aggregated membership is maximal.

    For linear pieces the maximum is found exactly at piece ends.  For curved pieces
    it is located by sampling and golden-section refinement, and the ends of the
    maximal set by bisection; both converge to rounding.  The mean of maximum is
    the centroid of the maximal set (its plateaus); where it has no plateau, the
    mean of its isolated points.
    """
    best = -1.0
    for i in range(npc):
        o = wpc + 5 * i
        if int(fw[o + 4]) == PIECE_LINEAR:
            best = max(best, fw[o + 2], fw[o + 3])
            continue
        u = fw[o]
        v = fw[o + 1]
        ns = 64
        for q in range(ns + 1):
            g = _agg_at(u + (v - u) * q / ns, nset, imp, agg, fw, iw, K, sp)
            if g > best:
                best = g
        # golden-section refinement around interior sample maxima
        for q in range(1, ns):
            a = u + (v - u) * (q - 1) / ns
            b = u + (v - u) * (q + 1) / ns
            gm = _agg_at(u + (v - u) * q / ns, nset, imp, agg, fw, iw, K, sp)
            ga = _agg_at(a, nset, imp, agg, fw, iw, K, sp)
            gb = _agg_at(b, nset, imp, agg, fw, iw, K, sp)
            if gm >= ga and gm >= gb and (gm > ga or gm > gb):
                for _ in range(100):
                    c1 = b - 0.6180339887498949 * (b - a)
                    c2 = a + 0.6180339887498949 * (b - a)
                    if _agg_at(c1, nset, imp, agg, fw, iw, K, sp) < _agg_at(
                            c2, nset, imp, agg, fw, iw, K, sp):
                        a = c1
                    else:
                        b = c2
                    if b - a < 1e-15 * (abs(a) + abs(b) + 1.0):
                        break
                g = _agg_at(0.5 * (a + b), nset, imp, agg, fw, iw, K, sp)
                if g > best:
                    best = g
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
        if int(fw[o + 4]) == PIECE_LINEAR:
            atu = fw[o + 2] >= best - tol
            atv = fw[o + 3] >= best - tol
            if atu and atv:
                plate_len, plate_mean = _plateau_add(plate_len, plate_mean, u, v)
                lo_pt = min(lo_pt, u)
                hi_pt = max(hi_pt, v)
            else:
                if atu:
                    lo_pt = min(lo_pt, u)
                    hi_pt = max(hi_pt, u)
                    if u != last_pt:
                        pt_sum += u
                        pt_n += 1
                        last_pt = u
                if atv:
                    lo_pt = min(lo_pt, v)
                    hi_pt = max(hi_pt, v)
                    if v != last_pt:
                        pt_sum += v
                        pt_n += 1
                        last_pt = v
            continue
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
                # refine the edge of the maximal set by bisection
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
                pt_sum += e
                pt_n += 1
    if method == DEF_SOM:
        return lo_pt
    if method == DEF_LOM:
        return hi_pt
    if plate_len > 0.0:
        return plate_mean
    if pt_n > 0:
        return pt_sum / pt_n
    return 0.5 * (lo_pt + hi_pt)


# --------------------------------------------------------------------------- MATLAB mode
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
    if method == DEF_CENTROID:
        return mom / total
    if method == DEF_BISECTOR:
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
    if method == DEF_MOM:
        return sm / cnt
    if method == DEF_SOM:
        return xs
    return xl


# --------------------------------------------------------------------------- inference
@jit
def infer_row(X: np.ndarray, Y: np.ndarray, n: int, fspec: np.ndarray, ispec: np.ndarray,
              fw: np.ndarray, iw: np.ndarray) -> None:
    """Evaluate input row ``X[n]`` into ``Y[n]``.

    ``fspec``/``ispec`` are a compiled system (``Engine.spec``); ``fw``/``iw`` its
    scratch space (:func:`make_work`).  Callable from other compiled code.
    """
    n_in = ispec[H_NIN]
    n_out = ispec[H_NOUT]
    nvar = ispec[H_NVAR]
    tmax = ispec[H_TMAX]
    pmax = ispec[H_PMAX]
    K = ispec[H_KMAX]
    matlab = ispec[H_MATLAB] != 0
    and_op = ispec[H_AND]
    or_op = ispec[H_OR]
    imp = ispec[H_IMP]
    agg = ispec[H_AGG]
    method = ispec[H_DEFUZZ]
    o_nterm = ispec[H_NTERM]
    o_kind = ispec[H_KIND]
    o_rule = ispec[H_RULE]
    o_ruleor = ispec[H_RULEOR]
    o_var = ispec[H_VAR]
    o_par = ispec[H_PAR]
    o_rulew = ispec[H_RULEW]
    sp = ispec[H_WSPAR]
    wmu = ispec[H_WMU]
    wxin = ispec[H_WXIN]
    # inputs: NaN (MATLAB mode) -> every output is mid-range
    for i in range(n_in):
        xi = X[n, i]
        if xi != xi:
            for o in range(n_out):
                vf = o_var + 3 * (n_in + o)
                Y[n, o] = 0.5 * (fspec[vf] + fspec[vf + 1]) if matlab else fspec[vf + 2]
            return
        if ispec[H_CLAMP] != 0:
            if xi < fspec[o_var + 3 * i]:
                xi = fspec[o_var + 3 * i]
            elif xi > fspec[o_var + 3 * i + 1]:
                xi = fspec[o_var + 3 * i + 1]
        fw[wxin + i] = xi
        for t in range(ispec[o_nterm + i]):
            q = o_par + (i * tmax + t) * pmax
            fw[wmu + i * tmax + t] = mf_value(ispec[o_kind + i * tmax + t], fspec[q],
                                              fspec[q + 1], fspec[q + 2], fspec[q + 3], xi)
    # firing strengths.  AND rules are grouped by their first input's term, so only the
    # groups of active terms are visited; OR rules and rules whose first entry is
    # "don't care" or NOT are in the last group, always visited.  Rules that fire
    # (strength > 0) are listed in the work arrays: nothing else can contribute.
    o_grp = ispec[H_RGRP]
    o_rlist = ispec[H_RLIST]
    wfired = ispec[H_WFIRED]
    ifired = ispec[H_IFIRED]
    nfired = 0
    t0 = ispec[o_nterm]
    for g in range(t0 + 1):
        if g < t0 and not fw[wmu + g] > 0.0:
            continue
        for qq in range(ispec[o_grp + g], ispec[o_grp + g + 1]):
            r = ispec[o_rlist + qq]
            is_or = ispec[o_ruleor + r] != 0
            acc = 0.0 if is_or else 1.0
            for i in range(n_in):
                idx = ispec[o_rule + r * nvar + i]
                if idx == 0:
                    continue
                m = fw[wmu + i * tmax + idx - 1] if idx > 0 else \
                    1.0 - fw[wmu + i * tmax - idx - 1]
                if is_or:
                    acc = (acc if acc > m else m) if or_op == OR_MAX else acc + m - acc * m
                    if acc == 1.0:
                        break
                else:
                    acc = (acc if acc < m else m) if and_op == AND_MIN else acc * m
                    if acc == 0.0:
                        break
            a = acc * fspec[o_rulew + r]
            if a > 0.0:
                iw[ifired + nfired] = r
                fw[wfired + nfired] = a
                nfired += 1
    # outputs
    sugeno = ispec[H_TYPE] == TYPE_SUGENO
    for o in range(n_out):
        vo = n_in + o
        lo = fspec[o_var + 3 * vo]
        hi = fspec[o_var + 3 * vo + 1]
        default = fspec[o_var + 3 * vo + 2]
        if sugeno:
            num = 0.0
            den = 0.0
            for qq in range(nfired):
                r = iw[ifired + qq]
                idx = ispec[o_rule + r * nvar + vo]
                a = fw[wfired + qq]
                if idx == 0:
                    # MATLAB (fis.c): a 0 consequent is an output of 0 that keeps its
                    # weight in the wtaver denominator
                    if matlab:
                        den += a
                    continue
                t = idx - 1 if idx > 0 else -idx - 1
                q = o_par + (vo * tmax + t) * pmax
                if ispec[o_kind + vo * tmax + t] == CONST:
                    z = fspec[q]
                else:
                    z = fspec[q + n_in]
                    for i in range(n_in):
                        z += fspec[q + i] * fw[wxin + i]
                num += a * z
                den += a
            if den == 0.0:
                Y[n, o] = 0.5 * (lo + hi) if matlab else default
            elif method == DEF_WTSUM:
                Y[n, o] = num
            else:
                Y[n, o] = num / den
            continue
        # Mamdani: implied sets (merged per term where the aggregation allows it)
        nset = 0
        merge = agg == AGG_MAX or (agg == AGG_SUM and imp == IMP_PROD)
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
                        if agg == AGG_MAX:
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
        if nset == 0:
            Y[n, o] = 0.5 * (lo + hi) if matlab else default
            continue
        if matlab:
            Y[n, o] = _matlab_defuzz(lo, hi, ispec[H_NSAMP], method, nset, imp, agg, fw, iw,
                                     K, sp)
            continue
        if nset == 1 and method == DEF_CENTROID and iw[K] == 0 and (
                fw[0] >= 1.0 if imp == IMP_MIN else fw[0] == 1.0):
            # one full, unclipped set (e.g. both inputs in the dead zone): its centroid,
            # computed by this same code when the system was compiled
            c = fspec[ispec[H_TCENT] + o * tmax + iw[2 * K]]
            if c == c:
                Y[n, o] = c
                continue
        wpc = ispec[H_WPC]
        npc = build_pieces(lo, hi, nset, imp, agg, fw, iw, K, sp, ispec[H_WFU], ispec[H_WFV],
                           ispec[H_WBP], wpc)
        gl_n = (nset + 3) // 2
        if gl_n > MAX_GL:
            gl_n = MAX_GL
        if method == DEF_CENTROID or method == DEF_BISECTOR:
            area, moment = _centroid(npc, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp, wpc)
            if not area > 0.0:
                Y[n, o] = default
            elif method == DEF_CENTROID:
                c = moment / area
                Y[n, o] = min(max(c, lo), hi)
            else:
                Y[n, o] = _bisector(npc, area, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp,
                                    wpc)
        else:
            Y[n, o] = _maxima(npc, method, nset, imp, agg, fw, iw, K, sp, wpc)


@jit
def make_work(ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scratch arrays ``(fwork, iwork)`` for :func:`infer_row`, sized for the worst case."""
    return np.empty(ispec[H_FWORK]), np.empty(ispec[H_IWORK], dtype=np.int64)


@jit
def evaluate_into(X: np.ndarray, Y: np.ndarray, fspec: np.ndarray, ispec: np.ndarray) -> None:
    """Evaluate every row of ``X`` (N, n_in) into ``Y`` (N, n_out)."""
    fw, iw = make_work(ispec)
    for n in range(X.shape[0]):
        infer_row(X, Y, n, fspec, ispec, fw, iw)


@jit
def _full_set_centroid(lo: float, hi: float, kind: int, p: np.ndarray, imp: int,
                       agg: int) -> float:
    """Centroid of one unclipped term over [lo, hi], by the path :func:`infer_row` takes
    for a single implied set with strength 1 (NaN if it has no area there)."""
    K = 1
    nbp = 5 + 6 * K
    fw = np.zeros(7 * K + nbp + 5 * (nbp + 1))
    iw = np.zeros(3 * K, dtype=np.int64)
    fw[0] = 1.0
    for q in range(4):
        fw[K + q] = p[q]
    iw[0] = kind
    sp, wfu, wfv, wbp = K, 5 * K, 6 * K, 7 * K
    wpc = wbp + nbp
    npc = build_pieces(lo, hi, 1, imp, agg, fw, iw, K, sp, wfu, wfv, wbp, wpc)
    area, moment = _centroid(npc, lo, hi, 2, 1, imp, agg, fw, iw, K, sp, wpc)
    if not area > 0.0:
        return math.nan
    c = moment / area
    return min(max(c, lo), hi)


def _term_centroids(var_f: np.ndarray, kinds: np.ndarray, pars: np.ndarray, n_in: int,
                    n_out: int, methods: tuple[int, int, int, int, int, int]) -> np.ndarray:
    """Full-set centroid of every output term (NaN where not a Mamdani shape)."""
    tmax = pars.shape[1]
    out = np.full(n_out * tmax, math.nan)
    if methods[5] != TYPE_MAMDANI:
        return out
    for o in range(n_out):
        v = n_in + o
        for t in range(tmax):
            kd = int(kinds[v, t])
            if kd == 0 or kd in (CONST, LINEAR):
                continue
            out[o * tmax + t] = _full_set_centroid(float(var_f[v, 0]), float(var_f[v, 1]), kd,
                                                   np.ascontiguousarray(pars[v, t, :4]),
                                                   methods[2], methods[3])
    return out


def pack(var_f: np.ndarray, var_nterm: np.ndarray, kinds: np.ndarray, pars: np.ndarray,
         rule_idx: np.ndarray, rule_w: np.ndarray, rule_or: np.ndarray, n_in: int, n_out: int,
         methods: tuple[int, int, int, int, int, int], matlab: bool, num_samples: int,
         clamp: bool, kmax: int) -> tuple[np.ndarray, np.ndarray]:
    """Pack a system's tables into ``(fspec, ispec)`` with the work layout in the header.

    ``methods`` is (and, or, implication, aggregation, defuzzifier, type) as codes.
    """
    nvar, tmax, pmax = pars.shape
    n_rules = rule_idx.shape[0]
    head = np.zeros(HEADER, dtype=np.int64)
    ints = [head]
    off = HEADER

    def add_int(a: np.ndarray) -> int:
        nonlocal off
        start = off
        ints.append(np.ascontiguousarray(a, dtype=np.int64).ravel())
        off += a.size
        return start

    head[H_NTERM] = add_int(var_nterm)
    head[H_KIND] = add_int(kinds)
    head[H_RULE] = add_int(rule_idx)
    head[H_RULEOR] = add_int(rule_or)
    floats = [np.ascontiguousarray(var_f, dtype=np.float64).ravel()]
    head[H_VAR] = 0
    head[H_PAR] = var_f.size
    floats.append(np.ascontiguousarray(pars, dtype=np.float64).ravel())
    head[H_RULEW] = var_f.size + pars.size
    floats.append(np.ascontiguousarray(rule_w, dtype=np.float64).ravel())
    # rule groups by the first input's term
    t0 = int(var_nterm[0])
    groups: list[list[int]] = [[] for _ in range(t0 + 1)]
    for r in range(n_rules):
        first = int(rule_idx[r, 0])
        groups[first - 1 if first > 0 and rule_or[r] == 0 else t0].append(r)
    starts = np.cumsum([0] + [len(g) for g in groups])
    head[H_RGRP] = add_int(starts)
    head[H_RLIST] = add_int(np.array([r for g in groups for r in g], dtype=np.int64))
    head[H_TCENT] = var_f.size + pars.size + rule_w.size
    floats.append(_term_centroids(var_f, kinds, pars, n_in, n_out, methods))
    head[H_NIN], head[H_NOUT], head[H_NVAR] = n_in, n_out, nvar
    head[H_TMAX], head[H_PMAX], head[H_NRULE], head[H_KMAX] = tmax, pmax, n_rules, kmax
    (head[H_AND], head[H_OR], head[H_IMP], head[H_AGG], head[H_DEFUZZ],
     head[H_TYPE]) = methods
    head[H_MATLAB] = 1 if matlab else 0
    head[H_NSAMP] = num_samples
    head[H_CLAMP] = 1 if clamp else 0
    nbp = 5 + 6 * kmax
    # the upper envelope of k lines has at most k pieces on each elementary interval
    npiece = nbp * (kmax if methods[3] == AGG_MAX else 1) + 1
    head[H_NBP], head[H_NPIECE] = nbp, npiece
    w = kmax
    head[H_WSPAR] = w
    w += 4 * kmax
    head[H_WFU] = w
    w += kmax
    head[H_WFV] = w
    w += kmax
    head[H_WBP] = w
    w += nbp
    head[H_WPC] = w
    w += 5 * npiece
    head[H_WMU] = w
    w += n_in * tmax
    head[H_WALPHA] = w
    w += max(n_rules, 1)
    head[H_WXIN] = w
    w += n_in
    head[H_WFIRED] = w
    w += max(n_rules, 1)
    head[H_FWORK] = w
    head[H_IFIRED] = 3 * kmax
    head[H_IWORK] = 3 * kmax + max(n_rules, 1)
    return np.concatenate(floats), np.concatenate(ints)

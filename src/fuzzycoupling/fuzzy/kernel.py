"""Compiled inference kernel (numba), written once in plain Python.

The engine (:mod:`fuzzycoupling.fuzzy.engine`) compiles a fuzzy system into a
handful of flat arrays (a *spec*) and calls :func:`evaluate_into` on a batch of
input rows.  :func:`infer_row` evaluates one row and can be called from other
compiled code (the batch simulator).  It runs in named stages: the input
memberships (:func:`_read_inputs`), the firing strengths (:func:`_fire_rules`),
then per output the Sugeno average (:func:`_sugeno_output`) or the implied sets
(:func:`_implied_sets`) and their defuzzification (:func:`_mamdani_output`).  A
two-input system whose input terms overlap only their neighbours, with a complete
``min`` AND grid of rules (the paper's), replaces the first two stages by a fused
front end (:func:`_fire_grid`; header ``H_GRID``, :data:`GRID_DEFAULT`,
:func:`grid_table`): it evaluates only the <= 2 terms per input that can be nonzero
and the <= 4 rules they fire, by the same code, so it gives the same doubles.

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
well below 1e-10, on pieces split at the aggregate's kinks that are no
breakpoint: under ``max`` where the top set changes (two sets cross) or meets its
clip level, and the clip points that have no closed form (dsigmf, psigmf, zmf,
smf, pimf); each is located by bisection to adjacent doubles
(:func:`_smooth_pieces`).  An interior kink fools the quadrature's error estimate
(errors of 1e-8 to 1e-5 were seen before).

The centroid sums its pieces outward from 0 (right half left-to-right, left half
right-to-left), and every breakpoint and piece formula is written so that it is
exactly mirrored under ``y -> -y``.  A system that is symmetric about 0
therefore gives exactly 0, and a mirrored system gives exactly the negated
output, bit for bit.

Three paths
-----------
Output sets that form a Ruspini partition of triangles (term k = (p[k-1], p[k],
p[k+1]) over sorted peaks from one range end to the other; the paper's nine), with
``max`` aggregation, the centroid and ``min`` or ``prod`` implication, take the
*Ruspini* path (:func:`ruspini_centroid`): between two adjacent peaks only those two
sets are nonzero, and their max is at most four linear pieces in closed form
(:func:`ruspini_interval`), computed in the interval's own coordinate from its end
nearer 0, so that mirrored intervals run the same operations.  It is exact up to
rounding like the others but not the same doubles (a few ulps of the output range;
tests/fuzzy/test_ruspini.py).  :func:`ruspini_table` decides at :func:`pack` time,
per output, and the header slot ``H_RUSPINI`` switches it (:data:`RUSPINI_DEFAULT`;
:func:`path_spec`).  The C export mirrors it.

The common case -- piecewise-linear output sets, ``max`` aggregation, the
centroid (the paper's system) -- takes the *one-pass* path
(:func:`one_pass_centroid`): each implied set lists its own breakpoints, already
in order; the lists are merged (no sort), and area and moment are accumulated
interval by interval, outward from 0, as the envelope is built, without storing
the pieces.  It skips the sets that are zero on an interval and reuses a set's
value at an interval end shared with the previous interval; otherwise it does the
same operations in the same order as the general path, so the two give the same
doubles.  Every other case takes the *general* path: :func:`build_pieces` stores
the pieces of the whole range, then :func:`_centroid`, :func:`_bisector` or
:func:`_maxima` reads them.  The header slot ``H_ONEPASS`` selects the path;
:func:`general_path_spec` clears it and ``H_RUSPINI`` (for the benchmark and the
test that compares the paths).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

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
H_NIN, H_NOUT, H_NVAR, H_TMAX, H_PMAX, H_KMAX = range(6)
H_AND, H_OR, H_IMP, H_AGG, H_DEFUZZ, H_TYPE, H_MATLAB, H_NSAMP, H_CLAMP = range(6, 15)
H_ONEPASS = 15  # 1: the one-pass centroid where it applies; 0: always the general path
# offsets of the tables in ispec / fspec
H_NTERM, H_KIND, H_RULE, H_RULEOR = 16, 17, 18, 19
H_VAR, H_PAR, H_RULEW = 20, 21, 22
# rule groups by the first input's term (for skipping rules that cannot fire), each
# output term's full-set centroid, and each AND rule's membership columns
H_RGRP, H_RLIST, H_TCENT, H_RCOL = 23, 24, 25, 26
# work layout: offsets in fwork / iwork, and their sizes
H_NBP = 27
H_WSPAR, H_WFU, H_WFV, H_WBP, H_WPC, H_WMU, H_WXIN, H_WFIRED = range(28, 36)
H_IFIRED, H_FWORK, H_IWORK = 36, 37, 38
# one-pass work: each set's breakpoints (6 per set), its cached end value, the
# pieces of one interval; iwork: each set's breakpoint count, merge cursor, linear
# piece on the last interval, and the list of sets active on an interval
H_WPTS, H_WSC, H_WBUF, H_INPTS, H_ICUR, H_ISEG, H_IACT = range(39, 46)
# Ruspini path (:func:`ruspini_centroid`): 1 where it applies and is switched on; the
# ispec table of each output's flag (0: not on the path; else 1 + the index of its
# first peak >= 0) and each term's position in its partition, the
# fspec table of each output's sorted peaks, and the fwork levels of one output
H_RUSPINI, H_RUSP, H_RUSPP, H_WRUSP = range(46, 50)
# fused grid front end (:func:`_fire_grid`): 1 where it applies and is switched on; the
# ispec table (per input its term count and its terms in support order, then the rule
# of each pair of terms) and the fspec table (per input its terms' support starts)
H_GRID, H_GRIDI, H_GRIDF = range(50, 53)
HEADER = 53

#: Whether :func:`pack` switches the Ruspini path on where it applies (the header slot
#: ``H_RUSPINI``).  Off, every system takes the one-pass or the general path.
RUSPINI_DEFAULT = True

#: Whether :func:`pack` switches the fused grid front end on where it applies (the
#: header slot ``H_GRID``; :func:`grid_table`).  Its results are the same doubles.
GRID_DEFAULT = True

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

# The kernel runs without numba's reference counting (``_nrt=False``): the counts of the
# work arrays, taken and dropped at every call between the stages, were more than half
# of an evaluation's time.  It allocates nothing; the few functions that allocate
# (the work arrays, the quadrature's stack, the tables built at compile time) keep it.
_NO_REFCOUNT: dict[str, Any] = {"_nrt": False}  # numba's option, absent from its stubs
_REFCOUNT: dict[str, Any] = {"_nrt": True}
if TYPE_CHECKING:
    jit = nb.njit(cache=True, nogil=True, error_model="numpy")
    jit_alloc = jit
else:
    jit = nb.njit(cache=True, nogil=True, error_model="numpy", **_NO_REFCOUNT)
    jit_alloc = nb.njit(cache=True, nogil=True, error_model="numpy", **_REFCOUNT)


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


@jit_alloc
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


# --------------------------------------------------------------------------- aggregation
# The active implied sets of one output live in the work arrays:
#   iwork[j] kind, iwork[K + j] negated (0/1), iwork[2K + j] term index,
#   fwork[j] firing level alpha, fwork[WSPAR + 4j : WSPAR + 4j + 4] shape parameters.
@jit
def _aggregate(acc: float, v: float, agg: int) -> float:
    """One more implied set's value ``v`` into the aggregate ``acc`` (max, sum, probor)."""
    if agg == AGG_MAX:
        return v if v > acc else acc
    if agg == AGG_SUM:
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
    if kd == GAUSS:
        nb_ = _add_point(fw, nb_, p1, lo, hi)
    elif kd == GAUSS2:
        nb_ = _add_point(fw, nb_, p1, lo, hi)
        nb_ = _add_point(fw, nb_, p3, lo, hi)
    elif kd == PIMF:
        for x in (p0, p1, p2, p3):
            nb_ = _add_point(fw, nb_, x, lo, hi)
    elif kd == ZMF or kd == SMF:
        nb_ = _add_point(fw, nb_, p0, lo, hi)
        nb_ = _add_point(fw, nb_, p1, lo, hi)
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
        clip = imp == IMP_MIN and 0.0 < level < 1.0
        if kd != TRI and kd != TRAP:
            nb_ = _smooth_points(kd, p0, p1, p2, p3, level, clip, lo, hi, fw, nb_)
            continue
        for r in range(3 if kd == TRI else 4):
            nb_ = _add_point(fw, nb_, fw[q + r], lo, hi)
        if clip:
            fall_b, fall_c = (p1, p2) if kd == TRI else (p2, p3)
            if p1 > p0:
                nb_ = _add_point(fw, nb_, p0 + level * (p1 - p0), lo, hi)
            if fall_c > fall_b:
                nb_ = _add_point(fw, nb_, fall_c - level * (fall_c - fall_b), lo, hi)
    nbp = nb_ - wbp
    _sort_range(fw, wbp, nbp)
    return nbp


@jit
def _store_piece(fw: np.ndarray, wpc: int, npc: int, u: float, v: float, gu: float, gv: float,
                 kind: int) -> int:
    o = wpc + 5 * npc
    fw[o] = u
    fw[o + 1] = v
    fw[o + 2] = gu
    fw[o + 3] = gv
    fw[o + 4] = kind
    return npc + 1


@jit
def _envelope_pieces(u: float, v: float, m: float, nset: int, imp: int, agg: int,
                     fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int,
                     wpc: int, npc: int) -> int:
    """Max aggregation on the elementary interval ``[u, v]``: the upper envelope of the
    ``nset`` implied lines, stored as pieces from ``npc`` on; returns the new count."""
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
        fu = fw[wfu + ju]
        fv = fw[wfv + ju]
        return _store_piece(fw, wpc, npc, u, v, fu if fu > 0.0 else 0.0,
                            fv if fv > 0.0 else 0.0, PIECE_LINEAR)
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
            npc = _store_piece(fw, wpc, npc, x0, bx, g0, g1, PIECE_LINEAR)
        if bq < 0:
            break
        x0 = bx
        g0 = g1
        j = bq
    return npc


# Smooth sets: the aggregate's kinks.  A smooth piece is split where the aggregate
# changes its formula -- under max where the top set changes (two sets cross) or
# the top set meets its clip level, under sum/probor where a set meets its clip
# level -- so that the adaptive quadrature only ever sees a smooth integrand (an
# interior kink can fool the Gauss-Kronrod error estimate by 1e-8).
KINK_CELLS = 32  # cells per elementary interval searched for a change of formula


@jit
def _kink_sig(x: float, nset: int, imp: int, agg: int, fw: np.ndarray, iw: np.ndarray,
              K: int, sp: int) -> int:
    """Which formula the aggregate has at ``x``: under max, the top set and whether it
    is clipped; otherwise the bit mask of the clipped sets (the first 62)."""
    best = 0.0
    top = -1
    mask = 0
    for j in range(nset):
        q = sp + 4 * j
        s = mf_value(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], x)
        if iw[K + j] != 0:
            s = 1.0 - s
        clipped = imp == IMP_MIN and s > fw[j]
        if agg == AGG_MAX:
            g = fw[j] if clipped else (s if imp == IMP_MIN else fw[j] * s)
            if g > best:
                best = g
                top = 2 * j + (1 if clipped else 0)
        elif clipped and j < 62:
            mask |= 1 << j
    return top if agg == AGG_MAX else mask


@jit
def _locate_kink(a: float, b: float, sa: int, nset: int, imp: int, agg: int,
                 fw: np.ndarray, iw: np.ndarray, K: int, sp: int) -> tuple[float, int]:
    """Bisect between ``a`` (formula ``sa``) and ``b`` (another) to adjacent doubles;
    returns the point on ``b``'s side and its formula.  ``a`` may lie right of ``b``;
    the midpoints are mirror-exact."""
    for _ in range(1100):
        c = 0.5 * (a + b)
        if c == a or c == b:
            break
        if _kink_sig(c, nset, imp, agg, fw, iw, K, sp) == sa:
            a = c
        else:
            b = c
    return b, _kink_sig(b, nset, imp, agg, fw, iw, K, sp)


@jit
def _smooth_pieces(u: float, v: float, extra: int, nset: int, imp: int, agg: int,
                   fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wpc: int,
                   npc: int) -> int:
    """Store ``[u, v]`` as smooth pieces, split at the aggregate's kinks inside (at most
    ``extra`` splits); returns the new count.

    ``KINK_CELLS`` equal cells are scanned for a change of formula, each change is
    bisected to adjacent doubles (several per cell in turn).  The scan runs outward
    from the end nearer 0, so a mirrored system finds the mirrored points; on the
    left of 0 the pieces are found right to left and reversed at the end.  A kink
    within rounding of an end (an analytic clip point there) adds no piece.
    """
    left = v <= 0.0
    inner = v if left else u
    outer = u if left else v
    w = outer - inner
    minw = 1e-12 * (v - u) + 8.0 * 2.220446049250313e-16 * max(abs(u), abs(v))
    start = npc
    last = inner
    if extra > 0 and (agg == AGG_MAX or imp == IMP_MIN):
        a = inner
        sa = _kink_sig(a, nset, imp, agg, fw, iw, K, sp)
        for i in range(1, KINK_CELLS + 1):
            b = outer if i == KINK_CELLS else inner + w * (i / KINK_CELLS)
            sb = _kink_sig(b, nset, imp, agg, fw, iw, K, sp)
            for _ in range(2 * nset + 2):
                if sa == sb:
                    break
                x, sa = _locate_kink(a, b, sa, nset, imp, agg, fw, iw, K, sp)
                a = x
                if abs(x - last) > minw and abs(outer - x) > minw and npc - start < extra:
                    npc = _store_piece(fw, wpc, npc, min(last, x), max(last, x), 0.0, 0.0,
                                       PIECE_SMOOTH)
                    last = x
            a = b
            sa = sb
    npc = _store_piece(fw, wpc, npc, min(last, outer), max(last, outer), 0.0, 0.0,
                       PIECE_SMOOTH)
    if left:  # found right to left: put the rows in order
        i = start
        j = npc - 1
        while i < j:
            for f in range(5):
                t = fw[wpc + 5 * i + f]
                fw[wpc + 5 * i + f] = fw[wpc + 5 * j + f]
                fw[wpc + 5 * j + f] = t
            i += 1
            j -= 1
    return npc


@jit
def build_pieces(lo: float, hi: float, nset: int, imp: int, agg: int, fw: np.ndarray,
                 iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int, wbp: int,
                 wpc: int, kinks: bool) -> int:
    """Cut ``[lo, hi]`` into pieces on which the aggregated set has one simple form.

    Writes rows ``(u, v, f(u), f(v), kind)`` at ``fw[wpc + 5i]``, left to right, with 0
    always a boundary when ``lo < 0 < hi``; returns their number.  ``kinks``: split
    smooth pieces at the aggregate's kinks (for the integrals; the maxima need not).
    """
    all_pl = True
    # kinks to locate: under max the crossings; otherwise only clip points that
    # _breakpoints cannot place analytically
    search = kinks and agg == AGG_MAX
    for j in range(nset):
        kd = iw[j]
        if kd != TRI and kd != TRAP:
            all_pl = False
        if kinks and imp == IMP_MIN and (kd == DSIG or kd == PSIG or kd == ZMF or kd == SMF
                               or kd == PIMF):
            search = True
    nbp = _breakpoints(lo, hi, nset, imp, fw, iw, K, sp, wbp)
    cap = piece_capacity(5 + 6 * K, K, agg) if search else 0
    npc = 0
    for i in range(nbp - 1):
        u = fw[wbp + i]
        v = fw[wbp + i + 1]
        if not v > u:
            continue
        if not all_pl:
            # room for splits: the capacity less one piece for each interval still to come
            npc = _smooth_pieces(u, v, cap - npc - (nbp - 1 - i), nset, imp, agg, fw, iw, K,
                                 sp, wpc, npc)
            continue
        if agg == AGG_PROBOR:
            npc = _store_piece(fw, wpc, npc, u, v, 0.0, 0.0, PIECE_POLY)
            continue
        m = 0.5 * (u + v)
        if agg == AGG_SUM:
            npc = _store_piece(fw, wpc, npc, u, v, _agg_piece(u, m, nset, imp, agg, fw, iw, K, sp),
                               _agg_piece(v, m, nset, imp, agg, fw, iw, K, sp), PIECE_LINEAR)
            continue
        npc = _envelope_pieces(u, v, m, nset, imp, agg, fw, iw, K, sp, wfu, wfv, wpc, npc)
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


@jit_alloc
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
def _maximal_linear(u: float, v: float, atu: bool, atv: bool, lo_pt: float, hi_pt: float,
                    plate_len: float, plate_mean: float, pt_sum: float, pt_n: int,
                    last_pt: float) -> tuple[float, float, float, float, float, int, float]:
    """Add a linear piece's share of the maximal set (a plateau, or its ends that reach
    the maximum) to the running summary."""
    if atu and atv:
        plate_len, plate_mean = _plateau_add(plate_len, plate_mean, u, v)
        return min(lo_pt, u), max(hi_pt, v), plate_len, plate_mean, pt_sum, pt_n, last_pt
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
        if int(fw[o + 4]) == PIECE_LINEAR:
            lo_pt, hi_pt, plate_len, plate_mean, pt_sum, pt_n, last_pt = _maximal_linear(
                u, v, fw[o + 2] >= best - tol, fw[o + 3] >= best - tol, lo_pt, hi_pt,
                plate_len, plate_mean, pt_sum, pt_n, last_pt)
        else:
            lo_pt, hi_pt, plate_len, plate_mean = _maximal_curved(
                u, v, best, lo_pt, hi_pt, plate_len, plate_mean, nset, imp, agg, fw, iw, K, sp)
    if method == DEF_SOM:
        return lo_pt
    if method == DEF_LOM:
        return hi_pt
    if plate_len > 0.0:
        return plate_mean
    if pt_n > 0:
        return pt_sum / pt_n
    return 0.5 * (lo_pt + hi_pt)


# --------------------------------------------------------------------------- one-pass centroid
# Piecewise-linear sets, max aggregation, centroid.  The same breakpoints, the same
# envelope pieces and the same sums, in the same order, as build_pieces + _centroid.
@jit
def _set_points(lo: float, hi: float, j: int, imp: int, fw: np.ndarray, iw: np.ndarray, K: int,
                sp: int, wpts: int) -> int:
    """Implied set ``j``'s breakpoints inside ``(lo, hi)`` into ``fw[wpts + 6j:]`` in
    order (left foot, rising clip point, shoulders, falling clip point, right foot);
    returns their number."""
    q = sp + 4 * j
    p0, p1, p2, p3 = fw[q], fw[q + 1], fw[q + 2], fw[q + 3]
    tri = iw[j] == TRI
    fall_b, fall_c = (p1, p2) if tri else (p2, p3)
    level = fw[j]
    if iw[K + j] != 0:
        level = 1.0 - level
    clip = imp == IMP_MIN and 0.0 < level < 1.0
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
    right = c if kd == TRI else d
    if m <= a or m >= right:
        return 0
    if m < b:
        return 1
    if kd == TRAP and m <= c:
        return 3
    return 2


@jit
def _segment_value(kd: int, a: float, b: float, c: float, d: float, g: int, x: float) -> float:
    """The value at ``x`` of linear piece ``g`` (:func:`_linear_segment`), by the formula
    :func:`pl_piece_value` uses."""
    if g == 1:
        return (x - a) / (b - a)
    if g == 2:
        if kd == TRI:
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
        if not ng and (v <= a or u >= (c if kd == TRI else d)):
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
        if imp == IMP_MIN:
            fw[wfu + j] = alpha if su > alpha else su
            fw[wfv + j] = alpha if sv > alpha else sv
        else:
            fw[wfu + j] = alpha * su
            fw[wfv + j] = alpha * sv
        iw[iact + nact] = j
        nact += 1
    return nact


@jit
def _agg_active(x: float, m: float, nact: int, imp: int, fw: np.ndarray, iw: np.ndarray, K: int,
                sp: int, iact: int) -> float:
    """:func:`_agg_piece` under max aggregation over the active sets (the others are 0)."""
    acc = 0.0
    for k in range(nact):
        j = iw[iact + k]
        q = sp + 4 * j
        g = _set_value_pl(iw[j], fw[q], fw[q + 1], fw[q + 2], fw[q + 3], iw[K + j] != 0, fw[j],
                          imp, x, m)
        if g > acc:
            acc = g
    return acc


@jit
def _walk(u: float, v: float, m: float, ju: int, nact: int, nset: int, imp: int,
          fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int, iact: int,
          wbuf: int) -> int:
    """The upper envelope of the active lines on ``[u, v]`` from the top line ``ju`` at
    ``u`` (as :func:`_envelope_pieces`), its pieces ``(u, v, g(u), g(v))`` into
    ``fw[wbuf:]`` left to right; returns their number."""
    g0 = 0.0
    gv = 0.0
    for k in range(nact):
        q = iw[iact + k]
        if fw[wfu + q] > g0:
            g0 = fw[wfu + q]
        if fw[wfv + q] > gv:
            gv = fw[wfv + q]
    j = ju
    x0 = u
    npc = 0
    for _ in range(nset):
        bx = v
        bq = -1
        for k in range(nact):
            q = iw[iact + k]
            if q == j:
                continue
            du = fw[wfu + j] - fw[wfu + q]
            dv = fw[wfv + j] - fw[wfv + q]
            if dv < 0.0 < du or (du == 0.0 and dv < 0.0 and x0 == u):
                x = (u * dv - v * du) / (dv - du)
                if x0 <= x < bx or (x == bx and bq >= 0 and fw[wfv + q] > fw[wfv + bq]):
                    bx = x
                    bq = q
        g1 = gv if bq < 0 else _agg_active(bx, m, nact, imp, fw, iw, K, sp, iact)
        if bx > x0:
            o = wbuf + 4 * npc
            fw[o] = x0
            fw[o + 1] = bx
            fw[o + 2] = g0
            fw[o + 3] = g1
            npc += 1
        if bq < 0:
            break
        x0 = bx
        g0 = g1
        j = bq
    return npc


@jit
def _area_moment(u: float, v: float, gu: float, gv: float) -> tuple[float, float]:
    """Integrals of mu and y*mu over a linear piece."""
    h = v - u
    return 0.5 * h * (gu + gv), h / 6.0 * (gu * (2.0 * u + v) + gv * (u + 2.0 * v))


@jit
def _sweep(i0: int, step: int, nb_: int, nset: int, imp: int, fw: np.ndarray, iw: np.ndarray,
           K: int, sp: int, ispec: np.ndarray) -> tuple[float, float]:
    """Area and moment of the intervals from ``i0`` on, in direction ``step`` (+1 to the
    right, -1 to the left; the pieces of an interval then right to left)."""
    wbp, wfu, wfv = ispec[H_WBP], ispec[H_WFU], ispec[H_WFV]
    wsc, wbuf, iseg, iact = ispec[H_WSC], ispec[H_WBUF], ispec[H_ISEG], ispec[H_IACT]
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
        ju = iw[iact]
        for k in range(1, nact):
            j = iw[iact + k]
            if fw[wfu + j] > fw[wfu + ju] or (fw[wfu + j] == fw[wfu + ju]
                                              and fw[wfv + j] > fw[wfv + ju]):
                ju = j
        dominated = True
        for k in range(nact):
            if fw[wfv + iw[iact + k]] > fw[wfv + ju]:
                dominated = False
                break
        if dominated:
            fu = fw[wfu + ju]
            fv = fw[wfv + ju]
            a0, a1 = _area_moment(u, v, fu if fu > 0.0 else 0.0, fv if fv > 0.0 else 0.0)
            a_acc += a0
            m_acc += a1
            continue
        npc = _walk(u, v, m, ju, nact, nset, imp, fw, iw, K, sp, wfu, wfv, iact, wbuf)
        for p in range(npc):
            o = wbuf + 4 * (p if fwd else npc - 1 - p)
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
    wpts, inpts = ispec[H_WPTS], ispec[H_INPTS]
    for j in range(nset):
        iw[inpts + j] = _set_points(lo, hi, j, imp, fw, iw, K, sp, wpts)
    nb_ = _merge_points(lo, hi, nset, fw, iw, wpts, inpts, ispec[H_ICUR], ispec[H_WBP])
    wbp = ispec[H_WBP]
    iz = nb_ - 1
    for i in range(nb_):
        if fw[wbp + i] >= 0.0:
            iz = i
            break
    ar, mr = _sweep(iz, 1, nb_, nset, imp, fw, iw, K, sp, ispec)
    al, ml = _sweep(iz - 1, -1, nb_, nset, imp, fw, iw, K, sp, ispec)
    return al + ar, ml + mr


# --------------------------------------------------------------------------- Ruspini path
# Output sets forming a Ruspini partition of triangles (term k = (p[k-1], p[k], p[k+1])
# over sorted peaks p[0] = lo .. p[n-1] = hi), ``max`` aggregation, the centroid.  On
# each interval [p[k], p[k+1]] only its two end sets are nonzero; in the local
# coordinate s in [0, 1] measured from the interval's INNER end (the end nearer 0),
# with ``a`` the inner set's level and ``b`` the outer set's, they are
# A(s) = min(a, 1 - s) and B(s) = min(b, s) (``min`` implication) or a (1 - s) and b s
# (``prod``).  A is nonincreasing and B nondecreasing, so their max is A up to one
# crossing c and B after it: at most four linear pieces, integrated in closed form.
# An interval and its mirror image therefore run the same operations on the same
# numbers, and the two halves are summed separately outward from 0: a mirrored
# system gives the same area and the negated moment, bit for bit.
@jit
def ruspini_interval(a: float, b: float, imp: int) -> tuple[float, float]:
    """(area, first moment in s) over s in [0, 1] of max(A, B), A the inner set with
    level ``a``, B the outer set with level ``b`` (see above).

    With ``min``: the crossing is c = a if a <= min(b, 1/2), c = 1 - b if b < a and
    b <= 1/2, else 1/2; A's kink 1 - a counts where it is < c, B's kink b where it is
    > c.  The four pieces (0, k), (k, c), (c, e), (e, 1) with k = min(1 - a, c) and
    e = max(b, c) have the levels a, a, gc (the value at c), b, b at their ends (where
    k = c, gc = a; where e = c, gc = b), a piece of zero width adding an exact 0: no
    data-dependent branch.  The moment's 1/6 is applied once to the interval's sum.
    """
    if imp == IMP_PROD:
        if not a + b > 0.0:
            return 0.0, 0.0
        c = a / (a + b)
        gc = a * (1.0 - c)
        return 0.5 * (c * (a + gc) + (1.0 - c) * (gc + b)), \
            (c * (a * c + gc * (2.0 * c)) + (1.0 - c) * (gc * (2.0 * c + 1.0)
                                                          + b * (c + 2.0))) / 6.0
    a = a if a < 1.0 else 1.0
    b = b if b < 1.0 else 1.0
    case1 = a <= b and a <= 0.5
    case2 = b < a and b <= 0.5
    c = a if case1 else (1.0 - b if case2 else 0.5)
    gc = a if case1 else (b if case2 else 0.5)
    k = 1.0 - a
    k = k if k < c else c
    e = b if b > c else c
    h1 = c - k
    h2 = e - c
    h3 = 1.0 - e
    area = 0.5 * (k * (a + a) + h1 * (a + gc) + h2 * (gc + b) + h3 * (b + b))
    mom = (k * (a * k + a * (2.0 * k)) + h1 * (a * (2.0 * k + c) + gc * (k + 2.0 * c))
           + h2 * (gc * (2.0 * c + e) + b * (c + 2.0 * e)) + h3 * (b * (2.0 * e + 1.0)
                                                                   + b * (e + 2.0))) / 6.0
    return area, mom


@jit
def ruspini_centroid(o: int, nset: int, fspec: np.ndarray, ispec: np.ndarray,
                     fw: np.ndarray, iw: np.ndarray) -> tuple[float, float]:
    """(area, moment) of output ``o``'s max-aggregate of its ``nset`` implied sets when
    its terms form a Ruspini partition of triangles (header ``H_RUSPINI``)."""
    tmax = ispec[H_TMAX]
    K = ispec[H_KMAX]
    imp = ispec[H_IMP]
    n = ispec[ispec[H_NTERM] + ispec[H_NIN] + o]
    row = ispec[H_RUSP] + o * (tmax + 1) + 1
    pk = ispec[H_RUSPP] + o * tmax
    lv = ispec[H_WRUSP]
    iz = ispec[row - 1] - 1  # the first peak >= 0 (or the last peak)
    for k in range(n):
        fw[lv + k] = 0.0
    # the nonzero levels lie in positions [kmin, kmax]: only intervals touching them
    # can add anything (the others add exact zeros)
    kmin = n
    kmax = -1
    for j in range(nset):
        k = ispec[row + iw[2 * K + j]]
        fw[lv + k] = fw[j]
        kmin = k if k < kmin else kmin
        kmax = k if k > kmax else kmax
    ar = 0.0
    mr = 0.0
    k0 = kmin - 1 if kmin - 1 > iz else iz
    for k in range(k0, min(kmax + 1, n - 1)):
        u = fspec[pk + k]
        w = fspec[pk + k + 1] - u
        a0, m0 = ruspini_interval(fw[lv + k], fw[lv + k + 1], imp)
        ar += w * a0
        mr += w * (u * a0 + w * m0)
    al = 0.0
    ml = 0.0
    k0 = kmax + 1 if kmax + 1 < iz else iz
    for k in range(k0, max(kmin - 1, 0), -1):
        u = fspec[pk + k]
        w = u - fspec[pk + k - 1]
        a0, m0 = ruspini_interval(fw[lv + k], fw[lv + k - 1], imp)
        al += w * a0
        ml -= w * (-u * a0 + w * m0)
    return al + ar, ml + mr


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
def _read_inputs(X: np.ndarray, n: int, fspec: np.ndarray, ispec: np.ndarray,
                 fw: np.ndarray) -> bool:
    """Row ``n``'s inputs (clamped when the system clamps) into ``fw[wxin:]``, and each
    input's membership table into ``fw[wmu:]``; False when an input is NaN.

    Input ``i``'s table, ``2 tmax + 1`` wide: its terms' degrees, their complements
    (for NOT), and 1.0 (for "don't care"), so an AND rule reads one column per input.
    """
    n_in = ispec[H_NIN]
    tmax = ispec[H_TMAX]
    pmax = ispec[H_PMAX]
    o_var = ispec[H_VAR]
    o_par = ispec[H_PAR]
    o_kind = ispec[H_KIND]
    o_nterm = ispec[H_NTERM]
    wmu = ispec[H_WMU]
    wxin = ispec[H_WXIN]
    stride = 2 * tmax + 1
    clamp = ispec[H_CLAMP] != 0
    for i in range(n_in):
        xi = X[n, i]
        if xi != xi:
            return False
        if clamp:
            if xi < fspec[o_var + 3 * i]:
                xi = fspec[o_var + 3 * i]
            elif xi > fspec[o_var + 3 * i + 1]:
                xi = fspec[o_var + 3 * i + 1]
        fw[wxin + i] = xi
        row = wmu + i * stride
        for t in range(ispec[o_nterm + i]):
            q = o_par + (i * tmax + t) * pmax
            mu = mf_value(ispec[o_kind + i * tmax + t], fspec[q], fspec[q + 1], fspec[q + 2],
                          fspec[q + 3], xi)
            fw[row + t] = mu
            fw[row + tmax + t] = 1.0 - mu
        fw[row + 2 * tmax] = 1.0
    return True


@jit
def _or_strength(r: int, ispec: np.ndarray, fw: np.ndarray) -> float:
    """Firing strength of OR rule ``r`` (max or probor of its clauses)."""
    n_in = ispec[H_NIN]
    nvar = ispec[H_NVAR]
    stride = 2 * ispec[H_TMAX] + 1
    o_rule = ispec[H_RULE]
    wmu = ispec[H_WMU]
    or_max = ispec[H_OR] == OR_MAX
    acc = 0.0
    for i in range(n_in):
        idx = ispec[o_rule + r * nvar + i]
        if idx == 0:
            continue
        m = fw[wmu + i * stride + idx - 1] if idx > 0 else \
            1.0 - fw[wmu + i * stride - idx - 1]
        acc = (acc if acc > m else m) if or_max else acc + m - acc * m
        if acc == 1.0:
            break
    return acc


@jit
def _fire_rules(fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray, iw: np.ndarray) -> int:
    """List the rules that fire (strength > 0; nothing else can contribute) with their
    strengths in the work arrays; returns their number.

    AND rules are grouped by their first input's term, so only the groups of active
    terms are visited; OR rules and rules whose first entry is "don't care" or NOT
    are in the last group, always visited.  An AND rule reads one column of each
    input's membership table (:func:`_read_inputs`): a "don't care" column holds 1,
    which leaves a min or a product unchanged.
    """
    n_in = ispec[H_NIN]
    and_min = ispec[H_AND] == AND_MIN
    o_ruleor = ispec[H_RULEOR]
    o_rulew = ispec[H_RULEW]
    o_rcol = ispec[H_RCOL]
    o_grp = ispec[H_RGRP]
    o_rlist = ispec[H_RLIST]
    wmu = ispec[H_WMU]
    wfired = ispec[H_WFIRED]
    ifired = ispec[H_IFIRED]
    nfired = 0
    t0 = ispec[ispec[H_NTERM]]
    for g in range(t0 + 1):
        if g < t0 and not fw[wmu + g] > 0.0:
            continue
        for qq in range(ispec[o_grp + g], ispec[o_grp + g + 1]):
            r = ispec[o_rlist + qq]
            if ispec[o_ruleor + r] != 0:
                acc = _or_strength(r, ispec, fw)
            else:
                acc = 1.0
                col = o_rcol + r * n_in
                for i in range(n_in):
                    m = fw[wmu + ispec[col + i]]
                    acc = (acc if acc < m else m) if and_min else acc * m
            a = acc * fspec[o_rulew + r]
            iw[ifired + nfired] = r
            fw[wfired + nfired] = a
            if a > 0.0:
                nfired += 1
    return nfired


@jit
def _grid_input(i: int, xi: float, fspec: np.ndarray, ispec: np.ndarray
                ) -> tuple[int, int, float, int, float]:
    """Input ``i``'s terms that can be nonzero at ``xi`` (:func:`grid_table`): their
    number (0-2) and (term, degree) of each, in term order.

    Sorted by support start, a term's support ends before the start of the term two
    places on, so only the last term starting at or before ``xi`` and the one before
    it can be nonzero; the degrees come from :func:`mf_value`, as in
    :func:`_read_inputs`.
    """
    tmax = ispec[H_TMAX]
    pmax = ispec[H_PMAX]
    nt = ispec[ispec[H_GRIDI] + i]
    srt = ispec[H_GRIDI] + 2 + i * tmax
    starts = ispec[H_GRIDF] + i * tmax
    j = -1
    for s in range(nt):
        if not fspec[starts + s] <= xi:
            break
        j = s
    if j < 0:
        return 0, 0, 0.0, 0, 0.0
    ta = ispec[srt + (j - 1 if j > 0 else 0)]
    tb = ispec[srt + j]
    if tb < ta:
        ta, tb = tb, ta
    q = ispec[H_PAR] + (i * tmax + ta) * pmax
    ma = mf_value(ispec[ispec[H_KIND] + i * tmax + ta], fspec[q], fspec[q + 1],
                  fspec[q + 2], fspec[q + 3], xi)
    if j == 0:
        return 1, ta, ma, ta, ma
    q = ispec[H_PAR] + (i * tmax + tb) * pmax
    mb = mf_value(ispec[ispec[H_KIND] + i * tmax + tb], fspec[q], fspec[q + 1],
                  fspec[q + 2], fspec[q + 3], xi)
    return 2, ta, ma, tb, mb


@jit
def _fire_grid(X: np.ndarray, n: int, fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray,
               iw: np.ndarray) -> int:
    """The fused front end of a two-input grid system (header ``H_GRID``): row ``n``'s
    inputs, then only the <= 4 rules whose terms can be nonzero, listed as
    :func:`_fire_rules` lists them (by the first input's term, then by rule); -1 when
    an input is NaN.  Every other rule would have strength exactly 0 (not listed).
    """
    tmax = ispec[H_TMAX]
    o_var = ispec[H_VAR]
    clamp = ispec[H_CLAMP] != 0
    for i in range(2):
        xi = X[n, i]
        if xi != xi:
            return -1
        if clamp:
            if xi < fspec[o_var + 3 * i]:
                xi = fspec[o_var + 3 * i]
            elif xi > fspec[o_var + 3 * i + 1]:
                xi = fspec[o_var + 3 * i + 1]
        fw[ispec[H_WXIN] + i] = xi
    c0, s0, m0, s1, m1 = _grid_input(0, fw[ispec[H_WXIN]], fspec, ispec)
    c1, u0, v0, u1, v1 = _grid_input(1, fw[ispec[H_WXIN] + 1], fspec, ispec)
    rt = ispec[H_GRIDI] + 2 + 2 * tmax
    o_rulew = ispec[H_RULEW]
    wfired = ispec[H_WFIRED]
    ifired = ispec[H_IFIRED]
    nfired = 0
    for qa in range(c0):
        ta = s0 if qa == 0 else s1
        ma = m0 if qa == 0 else m1
        ra = ispec[rt + ta * tmax + u0]
        rb = ispec[rt + ta * tmax + u1]
        swap = c1 == 2 and rb < ra
        for qb in range(c1):
            first = (qb == 0) != swap
            r = ra if first else rb
            mb = v0 if first else v1
            acc = 1.0
            acc = acc if acc < ma else ma
            acc = acc if acc < mb else mb
            a = acc * fspec[o_rulew + r]
            iw[ifired + nfired] = r
            fw[wfired + nfired] = a
            if a > 0.0:
                nfired += 1
    return nfired


@jit
def _sugeno_output(vo: int, nfired: int, fspec: np.ndarray, ispec: np.ndarray,
                   fw: np.ndarray, iw: np.ndarray) -> float:
    """Weighted average (or sum) of the fired rules' constant or linear consequents."""
    n_in = ispec[H_NIN]
    nvar = ispec[H_NVAR]
    tmax = ispec[H_TMAX]
    pmax = ispec[H_PMAX]
    o_rule = ispec[H_RULE]
    o_par = ispec[H_PAR]
    o_kind = ispec[H_KIND]
    o_var = ispec[H_VAR]
    wxin = ispec[H_WXIN]
    wfired = ispec[H_WFIRED]
    ifired = ispec[H_IFIRED]
    matlab = ispec[H_MATLAB] != 0
    num = 0.0
    den = 0.0
    for qq in range(nfired):
        r = iw[ifired + qq]
        idx = ispec[o_rule + r * nvar + vo]
        a = fw[wfired + qq]
        if idx == 0:
            # MATLAB (fis.c): a 0 consequent is an output of 0 that keeps its weight in
            # the wtaver denominator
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
        lo = float(fspec[o_var + 3 * vo])
        hi = float(fspec[o_var + 3 * vo + 1])
        return 0.5 * (lo + hi) if matlab else float(fspec[o_var + 3 * vo + 2])
    if ispec[H_DEFUZZ] == DEF_WTSUM:
        return num
    return num / den


@jit
def _implied_sets(vo: int, nfired: int, fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray,
                  iw: np.ndarray) -> int:
    """The implied sets of output variable ``vo`` into the work arrays (merged per term
    where the aggregation allows it); returns their number.

    Set ``j``: ``iw[j]`` kind, ``iw[K + j]`` negated (0/1), ``iw[2K + j]`` term index,
    ``fw[j]`` firing level alpha, ``fw[WSPAR + 4j : WSPAR + 4j + 4]`` shape parameters.
    """
    nvar = ispec[H_NVAR]
    tmax = ispec[H_TMAX]
    pmax = ispec[H_PMAX]
    K = ispec[H_KMAX]
    agg = ispec[H_AGG]
    o_rule = ispec[H_RULE]
    o_kind = ispec[H_KIND]
    o_par = ispec[H_PAR]
    sp = ispec[H_WSPAR]
    wfired = ispec[H_WFIRED]
    ifired = ispec[H_IFIRED]
    merge = agg == AGG_MAX or (agg == AGG_SUM and ispec[H_IMP] == IMP_PROD)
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
    return nset


@jit
def _general_defuzz(lo: float, hi: float, default: float, nset: int, ispec: np.ndarray,
                    fw: np.ndarray, iw: np.ndarray) -> float:
    """Defuzzify from the stored pieces of the whole range (any set, any method)."""
    K = ispec[H_KMAX]
    sp = ispec[H_WSPAR]
    imp = ispec[H_IMP]
    agg = ispec[H_AGG]
    method = ispec[H_DEFUZZ]
    wpc = ispec[H_WPC]
    npc = build_pieces(lo, hi, nset, imp, agg, fw, iw, K, sp, ispec[H_WFU], ispec[H_WFV],
                       ispec[H_WBP], wpc, method == DEF_CENTROID or method == DEF_BISECTOR)
    gl_n = (nset + 3) // 2
    if gl_n > MAX_GL:
        gl_n = MAX_GL
    if method == DEF_CENTROID or method == DEF_BISECTOR:
        area, moment = _centroid(npc, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp, wpc)
        if not area > 0.0:
            return default
        if method == DEF_CENTROID:
            c = moment / area
            return min(max(c, lo), hi)
        return _bisector(npc, area, lo, hi, gl_n, nset, imp, agg, fw, iw, K, sp, wpc)
    return _maxima(npc, method, nset, imp, agg, fw, iw, K, sp, wpc)


@jit
def _mamdani_output(o: int, nset: int, fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray,
                    iw: np.ndarray) -> float:
    """Defuzzify output ``o``'s ``nset`` implied sets: MATLAB's sampling, a full set's
    precomputed centroid, the one-pass centroid, or the general path."""
    vo = ispec[H_NIN] + o
    o_var = ispec[H_VAR]
    lo = float(fspec[o_var + 3 * vo])
    hi = float(fspec[o_var + 3 * vo + 1])
    default = float(fspec[o_var + 3 * vo + 2])
    matlab = ispec[H_MATLAB] != 0
    if nset == 0:
        return 0.5 * (lo + hi) if matlab else default
    K = ispec[H_KMAX]
    sp = ispec[H_WSPAR]
    imp = ispec[H_IMP]
    agg = ispec[H_AGG]
    method = ispec[H_DEFUZZ]
    if matlab:
        return _matlab_defuzz(lo, hi, ispec[H_NSAMP], method, nset, imp, agg, fw, iw, K, sp)
    if nset == 1 and method == DEF_CENTROID and iw[K] == 0 and (
            fw[0] >= 1.0 if imp == IMP_MIN else fw[0] == 1.0):
        # one full, unclipped set (e.g. both inputs in the dead zone): its centroid,
        # computed by this same code when the system was compiled
        c = float(fspec[ispec[H_TCENT] + o * ispec[H_TMAX] + iw[2 * K]])
        if c == c:
            return c
    if ispec[H_RUSPINI] != 0 and ispec[ispec[H_RUSP] + o * (ispec[H_TMAX] + 1)] != 0:
        area, moment = ruspini_centroid(o, nset, fspec, ispec, fw, iw)
        if not area > 0.0:
            return default
        c = moment / area
        return min(max(c, lo), hi)
    one_pass = ispec[H_ONEPASS] != 0 and agg == AGG_MAX and method == DEF_CENTROID
    for j in range(nset):
        if iw[j] != TRI and iw[j] != TRAP:
            one_pass = False
    if not one_pass:
        return _general_defuzz(lo, hi, default, nset, ispec, fw, iw)
    area, moment = one_pass_centroid(lo, hi, nset, imp, fw, iw, K, sp, ispec)
    if not area > 0.0:
        return default
    c = moment / area
    return min(max(c, lo), hi)


@jit
def infer_row(X: np.ndarray, Y: np.ndarray, n: int, fspec: np.ndarray, ispec: np.ndarray,
              fw: np.ndarray, iw: np.ndarray) -> None:
    """Evaluate input row ``X[n]`` into ``Y[n]``.

    ``fspec``/``ispec`` are a compiled system (``Engine.spec``); ``fw``/``iw`` its
    scratch space (:func:`make_work`).  Callable from other compiled code.
    """
    n_in = ispec[H_NIN]
    n_out = ispec[H_NOUT]
    o_var = ispec[H_VAR]
    nfired = _fire_grid(X, n, fspec, ispec, fw, iw) if ispec[H_GRID] != 0 else 0
    if nfired < 0 or (ispec[H_GRID] == 0 and not _read_inputs(X, n, fspec, ispec, fw)):
        # a NaN input (MATLAB mode; exact mode refuses it before): every output mid-range
        for o in range(n_out):
            vf = o_var + 3 * (n_in + o)
            Y[n, o] = 0.5 * (fspec[vf] + fspec[vf + 1]) if ispec[H_MATLAB] != 0 \
                else fspec[vf + 2]
        return
    if ispec[H_GRID] == 0:
        nfired = _fire_rules(fspec, ispec, fw, iw)
    sugeno = ispec[H_TYPE] == TYPE_SUGENO
    for o in range(n_out):
        if sugeno:
            Y[n, o] = _sugeno_output(n_in + o, nfired, fspec, ispec, fw, iw)
        else:
            nset = _implied_sets(n_in + o, nfired, fspec, ispec, fw, iw)
            Y[n, o] = _mamdani_output(o, nset, fspec, ispec, fw, iw)


@jit_alloc
def make_work(ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scratch arrays ``(fwork, iwork)`` for :func:`infer_row`, sized for the worst case."""
    return np.empty(ispec[H_FWORK]), np.empty(ispec[H_IWORK], dtype=np.int64)


@jit_alloc
def evaluate_into(X: np.ndarray, Y: np.ndarray, fspec: np.ndarray, ispec: np.ndarray) -> None:
    """Evaluate every row of ``X`` (N, n_in) into ``Y`` (N, n_out)."""
    fw, iw = make_work(ispec)
    for n in range(X.shape[0]):
        infer_row(X, Y, n, fspec, ispec, fw, iw)


@jit_alloc
def evaluate_scalars(x0: float, x1: float, x2: float, x3: float, fspec: np.ndarray,
                     ispec: np.ndarray) -> float:
    """The first output at one row of up to four inputs (the rest ignored): the scalar
    call of ``Engine.evaluate``, with one dispatch instead of numpy's row arrays."""
    X = np.empty((1, 4))
    X[0, 0] = x0
    X[0, 1] = x1
    X[0, 2] = x2
    X[0, 3] = x3
    Y = np.empty((1, ispec[H_NOUT]))
    fw, iw = make_work(ispec)
    infer_row(X, Y, 0, fspec, ispec, fw, iw)
    return float(Y[0, 0])


@jit_alloc
def _full_set_centroid(lo: float, hi: float, kind: int, p: np.ndarray, imp: int,
                       agg: int) -> float:
    """Centroid of one unclipped term over [lo, hi], by the general path for a single
    implied set with strength 1 (NaN if it has no area there)."""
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
    npc = build_pieces(lo, hi, 1, imp, agg, fw, iw, K, sp, wfu, wfv, wbp, wpc, True)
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


@jit
def piece_capacity(nbp: int, kmax: int, agg: int) -> int:
    """Most pieces the general path stores for ``nbp`` breakpoints and ``kmax`` sets: the
    upper envelope of k lines has at most k pieces on each elementary interval.  Smooth
    sets use the room for their kinks (:func:`_smooth_pieces`), never more."""
    return nbp * (kmax if agg == AGG_MAX else 1) + 1


def _work_layout(head: np.ndarray, n_in: int, tmax: int, n_rules: int, kmax: int,
                 agg: int) -> None:
    """Offsets of the scratch areas in ``fwork``/``iwork`` into the header."""
    nbp = 5 + 6 * kmax
    head[H_NBP] = nbp
    sizes_f = ((H_WSPAR, 4 * kmax), (H_WFU, kmax), (H_WFV, kmax), (H_WBP, nbp),
               (H_WPC, 5 * piece_capacity(nbp, kmax, agg)), (H_WMU, n_in * (2 * tmax + 1)),
               (H_WXIN, n_in), (H_WFIRED, max(n_rules, 1)), (H_WPTS, 6 * kmax),
               (H_WSC, kmax), (H_WBUF, 4 * kmax), (H_WRUSP, tmax))
    w = kmax  # fwork[:kmax]: the implied sets' firing levels
    for slot, size in sizes_f:
        head[slot] = w
        w += size
    head[H_FWORK] = w
    w = 3 * kmax  # iwork[:3 kmax]: the implied sets' kinds, NOT flags, terms
    for slot, size in ((H_IFIRED, max(n_rules, 1)), (H_INPTS, kmax), (H_ICUR, kmax),
                       (H_ISEG, kmax), (H_IACT, kmax)):
        head[slot] = w
        w += size
    head[H_IWORK] = w


def ruspini_table(var_f: np.ndarray, var_nterm: np.ndarray, kinds: np.ndarray,
                  pars: np.ndarray, rule_idx: np.ndarray, n_in: int, n_out: int,
                  methods: tuple[int, int, int, int, int, int], matlab: bool
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Which outputs take the Ruspini path (:func:`ruspini_centroid`).

    Returns the int table (per output: 0 if it does not qualify, else 1 + the index of
    its first peak >= 0 (the last if none); then each term's position in its
    partition) and the float table (per output: the sorted peaks).  An output
    qualifies when the system is Mamdani with ``max`` aggregation, the centroid, and
    ``min`` or ``prod`` implication (exact mode); every one of its n >= 2 terms is a
    triangle; sorted by peak p[0] < ... < p[n-1], term k runs from p[k-1] to p[k+1]
    exactly (the outer terms' outer feet anywhere outside the range); p[0] and
    p[n-1] are the range ends; no rule uses a NOT consequent for it; and 0 is a peak
    or outside the open range (an interval straddling 0 would need a split there).
    """
    tmax = pars.shape[1]
    flags = np.zeros((n_out, tmax + 1), dtype=np.int64)
    peaks = np.zeros((n_out, tmax))
    if (methods[5] != TYPE_MAMDANI or methods[3] != AGG_MAX or methods[4] != DEF_CENTROID
            or methods[2] not in (IMP_MIN, IMP_PROD) or matlab):
        return flags, peaks
    for o in range(n_out):
        v = n_in + o
        n = int(var_nterm[v])
        lo, hi = float(var_f[v, 0]), float(var_f[v, 1])
        if n < 2 or any(int(kinds[v, t]) != TRI for t in range(n)):
            continue
        if rule_idx.shape[0] and bool(np.any(rule_idx[:, v] < 0)):
            continue
        order = sorted(range(n), key=lambda t: float(pars[v, t, 1]))
        p = [float(pars[v, t, 1]) for t in order]
        ok = p[0] == lo and p[-1] == hi and all(p[k] < p[k + 1] for k in range(n - 1))
        for k, t in enumerate(order):
            a, c = float(pars[v, t, 0]), float(pars[v, t, 2])
            if (k > 0 and a != p[k - 1]) or (k == 0 and not a <= lo) \
                    or (k < n - 1 and c != p[k + 1]) or (k == n - 1 and not c >= hi):
                ok = False
        if ok and lo < 0.0 < hi and 0.0 not in p:
            ok = False
        if not ok:
            continue
        flags[o, 0] = 1 + next((k for k in range(n) if p[k] >= 0.0), n - 1)
        for k, t in enumerate(order):
            flags[o, 1 + t] = k
            peaks[o, k] = p[k]
    return flags, peaks


def grid_table(var_nterm: np.ndarray, kinds: np.ndarray, pars: np.ndarray,
               rule_idx: np.ndarray, rule_or: np.ndarray, n_in: int, and_op: int
               ) -> tuple[np.ndarray, np.ndarray] | None:
    """The tables of the fused front end (:func:`_fire_grid`), or None if it does not
    apply.  It applies to two inputs with ``min`` AND and a complete grid rule base
    (every pair of terms exactly once, AND, no NOT or "don't care" antecedent) whose
    input terms are triangles and trapezoids (MATLAB parameters in order) that,
    sorted by support start, each end before the start of the term two places on (or
    at it, if the term is 0 at its end): then at most two adjacent terms are nonzero
    at any input.
    Returns the int table (per input: its term count; per input: its terms in
    support order; per pair of terms: the rule) and the float table (per input: the
    sorted support starts)."""
    tmax = pars.shape[1]
    if n_in != 2 or and_op != AND_MIN or rule_idx.shape[0] == 0 or bool(np.any(rule_or)):
        return None
    ints = np.zeros(2 + 2 * tmax + tmax * tmax, dtype=np.int64)
    starts = np.zeros(2 * tmax)
    for i in range(2):
        n = int(var_nterm[i])
        ints[i] = n
        lo_hi = []
        for t in range(n):
            kd = int(kinds[i, t])
            p = [float(v) for v in pars[i, t, : (3 if kd == TRI else 4)]]
            if kd not in (TRI, TRAP) or not all(math.isfinite(v) for v in p) \
                    or any(p[q] > p[q + 1] for q in range(len(p) - 1)):
                return None
            # zero at its support's end (mf_value) unless it ends on its top
            lo_hi.append((p[0], p[-1], p[-2] < p[-1], t))
        lo_hi.sort()
        for s, (a, b, open_end, t) in enumerate(lo_hi):
            ints[2 + i * tmax + s] = t
            starts[i * tmax + s] = a
            nxt = lo_hi[s + 2][0] if s + 2 < n else math.inf
            if not (b < nxt or (b == nxt and open_end)):
                return None
    seen = np.full((tmax, tmax), -1, dtype=np.int64)
    for r in range(rule_idx.shape[0]):
        t0, t1 = int(rule_idx[r, 0]) - 1, int(rule_idx[r, 1]) - 1
        if t0 < 0 or t1 < 0 or seen[t0, t1] >= 0:
            return None
        seen[t0, t1] = r
    if rule_idx.shape[0] != ints[0] * ints[1]:
        return None
    ints[2 + 2 * tmax:] = seen.ravel()
    return ints, starts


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
    head[H_RCOL] = add_int(_rule_columns(rule_idx, n_in, tmax))
    head[H_TCENT] = var_f.size + pars.size + rule_w.size
    floats.append(_term_centroids(var_f, kinds, pars, n_in, n_out, methods))
    rflags, rpeaks = ruspini_table(var_f, var_nterm, kinds, pars, rule_idx, n_in, n_out,
                                   methods, matlab)
    head[H_RUSP] = add_int(rflags)
    head[H_RUSPP] = sum(a.size for a in floats)
    floats.append(rpeaks.ravel())
    head[H_RUSPINI] = 1 if RUSPINI_DEFAULT and bool(np.any(rflags[:, 0])) else 0
    grid = grid_table(var_nterm, kinds, pars, rule_idx, rule_or, n_in, methods[0])
    head[H_GRIDI] = add_int(grid[0] if grid is not None else np.zeros(1))
    head[H_GRIDF] = sum(a.size for a in floats)
    floats.append(grid[1] if grid is not None else np.zeros(1))
    head[H_GRID] = 1 if GRID_DEFAULT and grid is not None else 0
    head[H_NIN], head[H_NOUT], head[H_NVAR] = n_in, n_out, nvar
    head[H_TMAX], head[H_PMAX], head[H_KMAX] = tmax, pmax, kmax
    (head[H_AND], head[H_OR], head[H_IMP], head[H_AGG], head[H_DEFUZZ],
     head[H_TYPE]) = methods
    head[H_MATLAB] = 1 if matlab else 0
    head[H_NSAMP] = num_samples
    head[H_CLAMP] = 1 if clamp else 0
    head[H_ONEPASS] = 1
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
        ispec2[H_GRID] = 1 if grid and ispec2[ispec2[H_GRIDI]] > 0 else 0
    ispec2[H_ONEPASS] = 1 if one_pass else 0
    flags = ispec2[ispec2[H_RUSP]: ispec2[H_RUSP] + ispec2[H_NOUT] * (ispec2[H_TMAX] + 1)]
    ispec2[H_RUSPINI] = 1 if ruspini and bool(np.any(flags[:: ispec2[H_TMAX] + 1])) else 0
    ispec2.setflags(write=False)
    return fspec, ispec2


def general_path_spec(fspec: np.ndarray, ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A copy of a compiled spec that always takes the general path (stored pieces),
    never the one-pass centroid: for the benchmark and the test comparing the two."""
    ispec2 = np.array(ispec, dtype=np.int64)
    ispec2[H_ONEPASS] = 0
    ispec2[H_RUSPINI] = 0
    ispec2.setflags(write=False)
    return fspec, ispec2

"""The Ruspini path: output sets forming a Ruspini partition of triangles.

Term k is ``(p[k-1], p[k], p[k+1])`` over sorted peaks ``p[0] = lo .. p[n-1] = hi``,
with ``max`` aggregation and the centroid.  On each interval ``[p[k], p[k+1]]`` only
its two end sets are nonzero; in the local coordinate s in [0, 1] measured from the
interval's inner end (the end nearer 0), with ``a`` the inner set's level and ``b``
the outer set's, they are A(s) = min(a, 1 - s) and B(s) = min(b, s) (``min``
implication) or a (1 - s) and b s (``prod``).  A is nonincreasing and B
nondecreasing, so their max is A up to one crossing c and B after it: at most four
linear pieces, integrated in closed form.  An interval and its mirror image run the
same operations on the same numbers, and the two halves are summed separately
outward from 0: a mirrored system gives the same area and the negated moment, bit
for bit.
"""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._jit import jit


@jit
def ruspini_interval(a: float, b: float, imp: int) -> tuple[float, float]:
    """(area, first moment in s) over s in [0, 1] of max(A, B), A the inner set with
    level ``a``, B the outer set with level ``b`` (see the module docstring).

    With ``min``: the crossing is c = a if a <= min(b, 1/2), c = 1 - b if b < a and
    b <= 1/2, else 1/2; A's kink 1 - a counts where it is < c, B's kink b where it is
    > c.  The four pieces (0, k), (k, c), (c, e), (e, 1) with k = min(1 - a, c) and
    e = max(b, c) have the levels a, a, gc (the value at c), b, b at their ends (where
    k = c, gc = a; where e = c, gc = b), a piece of zero width adding an exact 0: no
    data-dependent branch.  The moment's 1/6 is applied once to the interval's sum.
    """
    if imp == L.IMP_PROD:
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
    tmax = ispec[L.H_TMAX]
    K = ispec[L.H_KMAX]
    imp = ispec[L.H_IMP]
    n = ispec[ispec[L.H_NTERM] + ispec[L.H_NIN] + o]
    row = ispec[L.H_RUSP] + o * (tmax + 1) + 1
    pk = ispec[L.H_RUSPP] + o * tmax
    lv = ispec[L.H_WRUSP]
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
    if (methods[5] != L.TYPE_MAMDANI or methods[3] != L.AGG_MAX or methods[4] != L.DEF_CENTROID
            or methods[2] not in (L.IMP_MIN, L.IMP_PROD) or matlab):
        return flags, peaks
    for o in range(n_out):
        v = n_in + o
        n = int(var_nterm[v])
        lo, hi = float(var_f[v, 0]), float(var_f[v, 1])
        if n < 2 or any(int(kinds[v, t]) != L.TRI for t in range(n)):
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

"""Smooth output sets: pieces split at the aggregate's kinks.

A smooth piece is split where the aggregate changes its formula -- under max where
the top set changes (two sets cross) or the top set meets its clip level, under
sum/probor where a set meets its clip level -- so that the adaptive quadrature only
ever sees a smooth integrand (an interior kink can fool the Gauss-Kronrod error
estimate).
"""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._envelope import _store_piece
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._membership import mf_value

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
        clipped = imp == L.IMP_MIN and s > fw[j]
        if agg == L.AGG_MAX:
            g = fw[j] if clipped else (s if imp == L.IMP_MIN else fw[j] * s)
            if g > best:
                best = g
                top = 2 * j + (1 if clipped else 0)
        elif clipped and j < 62:
            mask |= 1 << j
    return top if agg == L.AGG_MAX else mask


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
    if extra > 0 and (agg == L.AGG_MAX or imp == L.IMP_MIN):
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
                                       L.PIECE_SMOOTH)
                    last = x
            a = b
            sa = sb
    npc = _store_piece(fw, wpc, npc, min(last, outer), max(last, outer), 0.0, 0.0,
                       L.PIECE_SMOOTH)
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

"""Max aggregation on one elementary interval: the upper envelope of the implied lines.

On an elementary interval ``[u, v]`` every implied set is linear, given by its values
``fw[wfu + j]`` at ``u`` and ``fw[wfv + j]`` at ``v``.  Both the general path (all
sets) and the one-pass path (the sets not zero there) store the envelope of a list
of them, ``iw[iact:iact + nact]``, by this one stage, as linear pieces.
"""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._implied import _set_value_pl
from fuzzycoupling.fuzzy.kernel._jit import jit


@jit
def _store_piece(fw: np.ndarray, wpc: int, npc: int, u: float, v: float, gu: float, gv: float,
                 kind: int) -> int:
    """Write the piece row ``(u, v, gu, gv, kind)`` at ``fw[wpc + 5 npc]``; returns
    ``npc + 1``."""
    o = wpc + 5 * npc
    fw[o] = u
    fw[o + 1] = v
    fw[o + 2] = gu
    fw[o + 3] = gv
    fw[o + 4] = kind
    return npc + 1


@jit
def _agg_active(x: float, m: float, nact: int, imp: int, fw: np.ndarray, iw: np.ndarray, K: int,
                sp: int, iact: int) -> float:
    """The max-aggregate at ``x`` of the listed sets, by their linear pieces that contain
    ``m`` (the unlisted sets are 0 there)."""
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
def _envelope_pieces(u: float, v: float, m: float, nact: int, nset: int, imp: int,
                     fw: np.ndarray, iw: np.ndarray, K: int, sp: int, wfu: int, wfv: int,
                     iact: int, out: int) -> int:
    """The upper envelope on ``[u, v]`` (midpoint ``m``) of the ``nact`` listed lines of
    the ``nset`` implied sets, as linear piece rows at ``fw[out:]``; returns their
    number.

    A line on top at both ends is one piece.  Otherwise the walk starts at the top line
    at ``u`` and jumps to the earliest line that overtakes it, until none does; each
    crossing is the mirror-exact formula on ``[u, v]``.
    """
    ju = iw[iact]
    g0 = 0.0
    gv = 0.0
    for k in range(nact):
        j = iw[iact + k]
        if fw[wfu + j] > fw[wfu + ju] or (fw[wfu + j] == fw[wfu + ju]
                                          and fw[wfv + j] > fw[wfv + ju]):
            ju = j
        g0 = fw[wfu + j] if fw[wfu + j] > g0 else g0
        gv = fw[wfv + j] if fw[wfv + j] > gv else gv
    dominated = True
    for k in range(nact):
        if fw[wfv + iw[iact + k]] > fw[wfv + ju]:
            dominated = False
            break
    if dominated:
        fu = fw[wfu + ju]
        fv = fw[wfv + ju]
        return _store_piece(fw, out, 0, u, v, fu if fu > 0.0 else 0.0,
                            fv if fv > 0.0 else 0.0, L.PIECE_LINEAR)
    npc = 0
    j = ju
    x0 = u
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
            npc = _store_piece(fw, out, npc, x0, bx, g0, g1, L.PIECE_LINEAR)
        if bq < 0:
            break
        x0 = bx
        g0 = g1
        j = bq
    return npc

"""The fused front end of a two-input grid system (header ``H_GRID``).

A two-input system whose input terms overlap only their neighbours, with a complete
``min`` AND grid of rules (the paper's), evaluates only the <= 2 terms per input
that can be nonzero and the <= 4 rules they fire, by the same code as
:func:`_read_inputs` and :func:`_fire_rules`, so it gives the same doubles.
"""

from __future__ import annotations

import math

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._firing import _clamp_input, _record_fired
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._membership import mf_value


@jit
def _grid_input(i: int, xi: float, fspec: np.ndarray, ispec: np.ndarray
                ) -> tuple[int, int, float, int, float]:
    """Input ``i``'s terms that can be nonzero at ``xi`` (:func:`grid_table`): their
    number (0-2) and (term, degree) of each, in term order.

    Sorted by support start, a term's support ends before the start of the term two
    places on, so only the last term starting at or before ``xi`` and the one before
    it can be nonzero; the degrees come from :func:`mf_value` (its triangle and
    trapezoid alone, the only shapes :func:`grid_table` accepts), as in
    :func:`_read_inputs`.
    """
    tmax = ispec[L.H_TMAX]
    pmax = ispec[L.H_PMAX]
    nt = ispec[ispec[L.H_GRIDI] + i]
    srt = ispec[L.H_GRIDI] + 2 + i * tmax
    starts = ispec[L.H_GRIDF] + i * tmax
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
    q = ispec[L.H_PAR] + (i * tmax + ta) * pmax
    ma = mf_value(ispec[ispec[L.H_KIND] + i * tmax + ta], fspec[q], fspec[q + 1],
                  fspec[q + 2], fspec[q + 3], xi, None)
    if j == 0:
        return 1, ta, ma, ta, ma
    q = ispec[L.H_PAR] + (i * tmax + tb) * pmax
    mb = mf_value(ispec[ispec[L.H_KIND] + i * tmax + tb], fspec[q], fspec[q + 1],
                  fspec[q + 2], fspec[q + 3], xi, None)
    return 2, ta, ma, tb, mb


@jit
def _fire_grid(X: np.ndarray, n: int, fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray,
               iw: np.ndarray) -> int:
    """The fused front end of a two-input grid system (header ``H_GRID``): row ``n``'s
    inputs, then only the <= 4 rules whose terms can be nonzero, listed as
    :func:`_fire_rules` lists them (by the first input's term, then by rule); -1 when
    an input is NaN.  Every other rule would have strength exactly 0 (not listed).
    """
    tmax = ispec[L.H_TMAX]
    o_var = ispec[L.H_VAR]
    clamp = ispec[L.H_CLAMP] != 0
    for i in range(2):
        xi = X[n, i]
        if xi != xi:
            return -1
        fw[ispec[L.H_WXIN] + i] = _clamp_input(xi, i, fspec, o_var, clamp)
    c0, s0, m0, s1, m1 = _grid_input(0, fw[ispec[L.H_WXIN]], fspec, ispec)
    c1, u0, v0, u1, v1 = _grid_input(1, fw[ispec[L.H_WXIN] + 1], fspec, ispec)
    rt = ispec[L.H_GRIDI] + 2 + 2 * tmax
    o_rulew = ispec[L.H_RULEW]
    wfired = ispec[L.H_WFIRED]
    ifired = ispec[L.H_IFIRED]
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
            nfired = _record_fired(r, acc * fspec[o_rulew + r], nfired, ifired, wfired, iw, fw)
    return nfired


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
    if n_in != 2 or and_op != L.AND_MIN or rule_idx.shape[0] == 0 or bool(np.any(rule_or)):
        return None
    ints = np.zeros(2 + 2 * tmax + tmax * tmax, dtype=np.int64)
    starts = np.zeros(2 * tmax)
    for i in range(2):
        n = int(var_nterm[i])
        ints[i] = n
        lo_hi = []
        for t in range(n):
            kd = int(kinds[i, t])
            p = [float(v) for v in pars[i, t, : (3 if kd == L.TRI else 4)]]
            if kd not in (L.TRI, L.TRAP) or not all(math.isfinite(v) for v in p) \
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

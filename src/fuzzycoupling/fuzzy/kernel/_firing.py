"""The front end: the input memberships and the rules' firing strengths."""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._jit import jit
from fuzzycoupling.fuzzy.kernel._membership import mf_value


@jit
def _clamp_input(xi: float, i: int, fspec: np.ndarray, o_var: int, clamp: bool) -> float:
    """Input ``i``'s value ``xi``, clamped to its range when the system clamps."""
    if clamp:
        if xi < fspec[o_var + 3 * i]:
            xi = fspec[o_var + 3 * i]
        elif xi > fspec[o_var + 3 * i + 1]:
            xi = fspec[o_var + 3 * i + 1]
    return xi


@jit
def _read_inputs(X: np.ndarray, n: int, fspec: np.ndarray, ispec: np.ndarray,
                 fw: np.ndarray) -> bool:
    """Row ``n``'s inputs (clamped when the system clamps) into ``fw[wxin:]``, and each
    input's membership table into ``fw[wmu:]``; False when an input is NaN.

    Input ``i``'s table, ``2 tmax + 1`` wide: its terms' degrees, their complements
    (for NOT), and 1.0 (for "don't care"), so an AND rule reads one column per input.
    """
    n_in = ispec[L.H_NIN]
    tmax = ispec[L.H_TMAX]
    pmax = ispec[L.H_PMAX]
    o_var = ispec[L.H_VAR]
    o_par = ispec[L.H_PAR]
    o_kind = ispec[L.H_KIND]
    o_nterm = ispec[L.H_NTERM]
    wmu = ispec[L.H_WMU]
    wxin = ispec[L.H_WXIN]
    stride = 2 * tmax + 1
    clamp = ispec[L.H_CLAMP] != 0
    for i in range(n_in):
        xi = X[n, i]
        if xi != xi:
            return False
        xi = _clamp_input(xi, i, fspec, o_var, clamp)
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
    n_in = ispec[L.H_NIN]
    nvar = ispec[L.H_NVAR]
    stride = 2 * ispec[L.H_TMAX] + 1
    o_rule = ispec[L.H_RULE]
    wmu = ispec[L.H_WMU]
    or_max = ispec[L.H_OR] == L.OR_MAX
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
def _record_fired(r: int, a: float, nfired: int, ifired: int, wfired: int, iw: np.ndarray,
                  fw: np.ndarray) -> int:
    """Store rule ``r``'s firing strength ``a`` in the next slot of the fired list; the
    slot is kept (and the count grows) only when ``a > 0``."""
    iw[ifired + nfired] = r
    fw[wfired + nfired] = a
    return nfired + 1 if a > 0.0 else nfired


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
    n_in = ispec[L.H_NIN]
    and_min = ispec[L.H_AND] == L.AND_MIN
    o_ruleor = ispec[L.H_RULEOR]
    o_rulew = ispec[L.H_RULEW]
    o_rcol = ispec[L.H_RCOL]
    o_grp = ispec[L.H_RGRP]
    o_rlist = ispec[L.H_RLIST]
    wmu = ispec[L.H_WMU]
    wfired = ispec[L.H_WFIRED]
    ifired = ispec[L.H_IFIRED]
    nfired = 0
    t0 = ispec[ispec[L.H_NTERM]]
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
            nfired = _record_fired(r, acc * fspec[o_rulew + r], nfired, ifired, wfired, iw, fw)
    return nfired

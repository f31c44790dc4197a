"""Inference of one row, and of a batch: the stages in order (``docs/kernel.md``)."""

from __future__ import annotations

import math

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._defuzz import _general_defuzz, _matlab_defuzz
from fuzzycoupling.fuzzy.kernel._firing import _fire_rules, _read_inputs
from fuzzycoupling.fuzzy.kernel._grid import _fire_grid
from fuzzycoupling.fuzzy.kernel._implied import _implied_sets
from fuzzycoupling.fuzzy.kernel._jit import jit, jit_alloc
from fuzzycoupling.fuzzy.kernel._one_pass import one_pass_centroid
from fuzzycoupling.fuzzy.kernel._ruspini import ruspini_centroid


@jit
def _sugeno_output(vo: int, nfired: int, fspec: np.ndarray, ispec: np.ndarray,
                   fw: np.ndarray, iw: np.ndarray) -> float:
    """Weighted average (or sum) of the fired rules' constant or linear consequents."""
    n_in = ispec[L.H_NIN]
    nvar = ispec[L.H_NVAR]
    tmax = ispec[L.H_TMAX]
    pmax = ispec[L.H_PMAX]
    o_rule = ispec[L.H_RULE]
    o_par = ispec[L.H_PAR]
    o_kind = ispec[L.H_KIND]
    o_var = ispec[L.H_VAR]
    wxin = ispec[L.H_WXIN]
    wfired = ispec[L.H_WFIRED]
    ifired = ispec[L.H_IFIRED]
    matlab = ispec[L.H_MATLAB] != 0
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
        if ispec[o_kind + vo * tmax + t] == L.CONST:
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
    if ispec[L.H_DEFUZZ] == L.DEF_WTSUM:
        return num
    return num / den


@jit
def _mamdani_output(o: int, nset: int, fspec: np.ndarray, ispec: np.ndarray, fw: np.ndarray,
                    iw: np.ndarray, all_paths: bool | None = True) -> float:
    """Defuzzify output ``o``'s ``nset`` implied sets: MATLAB's sampling, a full set's
    precomputed centroid, the Ruspini path, the one-pass centroid, or the general path
    (``all_paths``: see :func:`infer_row`)."""
    vo = ispec[L.H_NIN] + o
    o_var = ispec[L.H_VAR]
    lo = float(fspec[o_var + 3 * vo])
    hi = float(fspec[o_var + 3 * vo + 1])
    default = float(fspec[o_var + 3 * vo + 2])
    matlab = ispec[L.H_MATLAB] != 0
    if nset == 0:
        return 0.5 * (lo + hi) if matlab else default
    K = ispec[L.H_KMAX]
    sp = ispec[L.H_WSPAR]
    imp = ispec[L.H_IMP]
    agg = ispec[L.H_AGG]
    method = ispec[L.H_DEFUZZ]
    if matlab:
        if all_paths is None:
            return math.nan
        return _matlab_defuzz(lo, hi, ispec[L.H_NSAMP], method, nset, imp, agg, fw, iw, K, sp)
    if nset == 1 and method == L.DEF_CENTROID and iw[K] == 0 and (
            fw[0] >= 1.0 if imp == L.IMP_MIN else fw[0] == 1.0):
        # one full, unclipped set (e.g. both inputs in the dead zone): its centroid,
        # computed by this same code when the system was compiled
        c = float(fspec[ispec[L.H_TCENT] + o * ispec[L.H_TMAX] + iw[2 * K]])
        if c == c:
            return c
    if ispec[L.H_RUSPINI] != 0 and ispec[ispec[L.H_RUSP] + o * (ispec[L.H_TMAX] + 1)] != 0:
        area, moment = ruspini_centroid(o, nset, fspec, ispec, fw, iw)
        if not area > 0.0:
            return default
        c = moment / area
        return min(max(c, lo), hi)
    if all_paths is None:
        return math.nan
    one_pass = ispec[L.H_ONEPASS] != 0 and agg == L.AGG_MAX and method == L.DEF_CENTROID
    for j in range(nset):
        if iw[j] != L.TRI and iw[j] != L.TRAP:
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
              fw: np.ndarray, iw: np.ndarray, all_paths: bool | None = True) -> None:
    """Evaluate input row ``X[n]`` into ``Y[n]``.

    ``fspec``/``ispec`` are a compiled system (``Engine.spec``); ``fw``/``iw`` its
    scratch space (:func:`make_work`).  Callable from other compiled code.

    ``all_paths``: a bool (or left out), every path is compiled.  ``None`` (the type
    decides, when numba compiles), only the fused grid front end and the Ruspini path
    are: a far smaller compilation, for the systems :func:`ruspini_grid` accepts, with
    the same doubles; a system that needs another path gets NaN outputs, which a
    coupling latches as a fault.
    """
    n_in = ispec[L.H_NIN]
    n_out = ispec[L.H_NOUT]
    o_var = ispec[L.H_VAR]
    if all_paths is None and (ispec[L.H_GRID] == 0 or ispec[L.H_TYPE] != L.TYPE_MAMDANI):
        for o in range(n_out):
            Y[n, o] = math.nan
        return
    nfired = _fire_grid(X, n, fspec, ispec, fw, iw) if ispec[L.H_GRID] != 0 else 0
    if nfired < 0 or (all_paths is not None and ispec[L.H_GRID] == 0
                      and not _read_inputs(X, n, fspec, ispec, fw)):
        # a NaN input (MATLAB mode; exact mode refuses it before): every output mid-range
        for o in range(n_out):
            vf = o_var + 3 * (n_in + o)
            Y[n, o] = 0.5 * (fspec[vf] + fspec[vf + 1]) if ispec[L.H_MATLAB] != 0 \
                else fspec[vf + 2]
        return
    if all_paths is None:  # grid and Ruspini alone: no rule loop, no Sugeno
        for o in range(n_out):
            nset = _implied_sets(n_in + o, nfired, fspec, ispec, fw, iw)
            Y[n, o] = _mamdani_output(o, nset, fspec, ispec, fw, iw, None)
        return
    if ispec[L.H_GRID] == 0:
        nfired = _fire_rules(fspec, ispec, fw, iw)
    sugeno = ispec[L.H_TYPE] == L.TYPE_SUGENO
    for o in range(n_out):
        if sugeno:
            Y[n, o] = _sugeno_output(n_in + o, nfired, fspec, ispec, fw, iw)
        else:
            nset = _implied_sets(n_in + o, nfired, fspec, ispec, fw, iw)
            Y[n, o] = _mamdani_output(o, nset, fspec, ispec, fw, iw)


@jit_alloc
def make_work(ispec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scratch arrays ``(fwork, iwork)`` for :func:`infer_row`, sized for the worst case."""
    return np.empty(ispec[L.H_FWORK]), np.empty(ispec[L.H_IWORK], dtype=np.int64)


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
    Y = np.empty((1, ispec[L.H_NOUT]))
    fw, iw = make_work(ispec)
    infer_row(X, Y, 0, fspec, ispec, fw, iw)
    return float(Y[0, 0])

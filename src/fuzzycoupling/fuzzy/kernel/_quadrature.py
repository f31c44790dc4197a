"""Integrals of mu and y*mu over one piece: closed forms on linear pieces,
Gauss-Legendre on polynomial ones (``probor``), adaptive Gauss-Kronrod (7-15) on
smooth ones."""

from __future__ import annotations

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._implied import _agg_at, _agg_piece
from fuzzycoupling.fuzzy.kernel._jit import jit, jit_alloc
from fuzzycoupling.fuzzy.quadrature import GK_WG, GK_WK, GK_X, GL_W, GL_X


@jit
def _area_moment(u: float, v: float, gu: float, gv: float) -> tuple[float, float]:
    """Integrals of mu and y*mu over a linear piece."""
    h = v - u
    return 0.5 * h * (gu + gv), h / 6.0 * (gu * (2.0 * u + v) + gv * (u + 2.0 * v))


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
    if kind == L.PIECE_LINEAR:
        pu, pv, gu, gv = fw[o], fw[o + 1], fw[o + 2], fw[o + 3]
        if u != pu or v != pv:
            w = pv - pu
            gu2 = gu + (gv - gu) * ((u - pu) / w)
            gv2 = gu + (gv - gu) * ((v - pu) / w)
            gu, gv = gu2, gv2
        return _area_moment(u, v, gu, gv)
    if kind == L.PIECE_POLY:
        return _gl_integrals(u, v, gl_n, nset, imp, agg, fw, iw, K, sp)
    tol0 = 1e-14 * (hi - lo)
    tol1 = tol0 * max(abs(lo), abs(hi), 1.0)
    return _adaptive(u, v, tol0, tol1, nset, imp, agg, fw, iw, K, sp)

"""Membership degrees of the kernel's shapes, by MATLAB's formulas and conventions."""

from __future__ import annotations

import math

import numpy as np

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.kernel._jit import jit, jit_alloc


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
def mf_value(kind: int, p0: float, p1: float, p2: float, p3: float, x: float,
             smooth: bool | None = True) -> float:
    """Membership degree at ``x`` of a shape with parameters ``(p0, p1, p2, p3)``.

    MATLAB's parameter order and boundary conventions, including degenerate shapes.
    (Scalar arguments only: an array argument costs reference counting per call.)
    ``smooth=None`` compiles the triangle and the trapezoid alone (NaN for another
    shape), for callers that only ever see those.
    """
    if kind == L.TRI:
        a, b, c = p0, p1, p2
        if x == b:
            return 1.0
        if a < x < b:
            return (x - a) / (b - a)
        if b < x < c:
            return (c - x) / (c - b)
        return 0.0
    if kind == L.TRAP:
        a, b, c, d = p0, p1, p2, p3
        if x < a or x > d:
            return 0.0
        y1 = 1.0 if x >= b else (x - a) / (b - a)
        y2 = 1.0 if x <= c else (d - x) / (d - c)
        return y1 if y1 < y2 else y2
    if smooth is None:
        return math.nan
    if kind == L.GAUSS:
        z = (x - p1) / p0
        return math.exp(-0.5 * z * z)
    if kind == L.GAUSS2:
        y1 = 1.0
        y2 = 1.0
        if x <= p1:
            z = (x - p1) / p0
            y1 = math.exp(-0.5 * z * z)
        if x >= p3:
            z = (x - p3) / p2
            y2 = math.exp(-0.5 * z * z)
        return y1 * y2
    if kind == L.GBELL:
        z = abs((x - p2) / p0)
        return 1.0 / (1.0 + math.pow(z, 2.0 * p1))
    if kind == L.SIG:
        return _sig(p0, p1, x)
    if kind == L.DSIG:
        return abs(_sig(p0, p1, x) - _sig(p2, p3, x))
    if kind == L.PSIG:
        return _sig(p0, p1, x) * _sig(p2, p3, x)
    if kind == L.ZMF:
        return _zmf(p0, p1, x)
    if kind == L.SMF:
        return _smf(p0, p1, x)
    if kind == L.PIMF:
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
    if kind == L.TRI:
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

"""Membership functions (terms) of fuzzy variables.

Every term is a small frozen value with a name and its parameters, in the
parameter order MATLAB's Fuzzy Logic Toolbox uses (``Triangle.params`` is
``(a, b, c)`` as in ``trimf``).  Calling a term evaluates its membership on
a scalar or an array; the evaluation is the same compiled scalar function the
inference kernel uses (:func:`fuzzycoupling.fuzzy.kernel.mf_value`), so there
is one implementation of each shape.

A class declares its parameters with :func:`param` (checked finite, and ``> 0``
where the shape needs it, when a term is made); :data:`TERMS` lists the classes, from
which the file formats derive their tables.

The boundary conventions follow MATLAB exactly, including degenerate shapes:
``Triangle("s", 1, 1, 1)`` is 1 at ``x == 1`` and 0 elsewhere.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.validate import check_real, invalid


def _finite(owner: str, field_name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise invalid(f"{owner}.{field_name}", value, "a real number", TypeError) from None
    except OverflowError:  # an int beyond ±1.8e308: check_real names its digits
        check_real(f"{owner}.{field_name}", value)
        raise invalid(f"{owner}.{field_name}", value, "finite") from None
    if not math.isfinite(v):
        raise invalid(f"{owner}.{field_name}", value, "finite")
    return v


def _ordered(owner: str, names: tuple[str, ...], values: tuple[float, ...]) -> None:
    for (n1, v1), (n2, v2) in zip(
        zip(names, values, strict=True), zip(names[1:], values[1:], strict=True), strict=False
    ):
        if v1 > v2:
            order = " <= ".join(names)
            raise invalid(f"{owner}.{n2}", v2, f">= {n1} = {v1!r} ({order})")


def param(default: float, *, positive: bool = False, finite: bool = True) -> float:
    """A parameter field of a term: a float, checked finite (``finite``) and ``> 0``
    (``positive``) when the term is made.  :attr:`Term.params` lists these fields in
    the order the class declares them."""
    return field(default=default, metadata={"param": (positive, finite)})


_PARAM_FIELDS: dict[type, tuple[tuple[str, bool, bool], ...]] = {}
_OWNERS: dict[type, str] = {}


def _param_fields(cls: type[Term]) -> tuple[tuple[str, bool, bool], ...]:
    """``(name, positive, finite)`` of the :func:`param` fields of ``cls`` (cached)."""
    spec = _PARAM_FIELDS.get(cls)
    if spec is None:
        spec = _PARAM_FIELDS[cls] = tuple(
            (f.name, f.metadata["param"][0], f.metadata["param"][1])
            for f in fields(cls) if "param" in f.metadata)
    return spec


def param_names(cls: type[Term]) -> tuple[str, ...]:
    """The names of the :func:`param` fields of a term class, in MATLAB order; empty
    for the terms of any number of parameters (:class:`Linear`, :class:`Discrete`)."""
    return tuple(n for n, _, _ in _param_fields(cls))


def _owner(cls: type[Term]) -> str:
    """The class named in messages: the one that defines ``mf_type`` (so a subclass
    that only adds fields, such as a .fis reader's, reports its shape's name)."""
    name = _OWNERS.get(cls)
    if name is None:
        name = _OWNERS[cls] = next(c.__name__ for c in cls.__mro__ if "mf_type" in vars(c))
    return name


@dataclass(frozen=True)
class Term:
    """Base class of a named membership function.

    Subclasses set ``kind`` (the kernel's shape code) and ``mf_type`` (the
    MATLAB name), and declare their parameters with :func:`param`, in MATLAB
    order; they are checked when the term is made (:meth:`_check` adds a class's
    own rules) and :attr:`params` lists them.
    """

    name: str
    kind: ClassVar[int] = 0
    mf_type: ClassVar[str] = ""
    piecewise_linear: ClassVar[bool] = False
    params_ordered: ClassVar[bool] = False
    """The parameters are non-decreasing (``a <= b <= c``)."""

    def __post_init__(self) -> None:
        self._check_name()
        owner = _owner(type(self))
        specs = _param_fields(type(self))
        for n, _, finite in specs:
            if finite:
                object.__setattr__(self, n, _finite(owner, n, getattr(self, n)))
        for n, positive, _ in specs:
            if positive and getattr(self, n) <= 0.0:
                raise invalid(f"{owner}.{n}", getattr(self, n), "> 0")
        if self.params_ordered:
            _ordered(owner, param_names(type(self)), self.params)
        self._check()

    def _check(self) -> None:
        """A class's own rules on its (already finite) parameters."""

    @property
    def params(self) -> tuple[float, ...]:
        """Parameters in MATLAB order."""
        return tuple(getattr(self, n) for n, _, _ in _param_fields(type(self)))

    def _check_name(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise invalid(f"{type(self).__name__}.name", self.name, "a non-empty string")

    def __call__(self, x: ArrayLike) -> NDArray[np.float64] | float:
        """Membership degree of ``x`` (scalar in, float out; array in, array out)."""
        arr = np.asarray(x, dtype=np.float64)
        p = np.asarray(self.params, dtype=np.float64)
        from fuzzycoupling.fuzzy.kernel import mf_array

        out = mf_array(self.kind, p, arr.ravel()).reshape(arr.shape)
        if arr.ndim == 0:
            return float(out)
        return out

    def vertices(self) -> tuple[float, ...]:
        """Abscissae where a piecewise-linear term changes slope (empty otherwise)."""
        return ()


@dataclass(frozen=True)
class Triangle(Term):
    """Triangle ``trimf`` with feet ``a``, ``c`` and peak ``b`` (a <= b <= c)."""

    a: float = param(0.0)
    b: float = param(0.0)
    c: float = param(0.0)
    kind: ClassVar[int] = L.TRI
    mf_type: ClassVar[str] = "trimf"
    piecewise_linear: ClassVar[bool] = True
    params_ordered: ClassVar[bool] = True

    def vertices(self) -> tuple[float, ...]:
        return self.params


@dataclass(frozen=True)
class Trapezoid(Term):
    """Trapezoid ``trapmf`` with feet ``a``, ``d`` and flat top ``[b, c]``.

    A shoulder is a trapezoid whose foot lies at or beyond the end of the
    variable's range (``a == b`` is a vertical left edge, as in MATLAB).
    """

    a: float = param(0.0)
    b: float = param(0.0)
    c: float = param(0.0)
    d: float = param(0.0)
    kind: ClassVar[int] = L.TRAP
    mf_type: ClassVar[str] = "trapmf"
    piecewise_linear: ClassVar[bool] = True
    params_ordered: ClassVar[bool] = True

    def vertices(self) -> tuple[float, ...]:
        return self.params


@dataclass(frozen=True, init=False)
class DeadZone(Trapezoid):
    """The paper's zero set Z with a dead zone (Fig. 4).

    Membership is exactly 1 on the flat top ``[center - dead_zone/2,
    center + dead_zone/2]`` and falls linearly to 0 at ``center +/- half_support``.
    ``dead_zone`` is the full width ``d`` of the flat top; ``0 <= d < 2*half_support``.
    It is a trapezoid (its :attr:`params` are the trapezoid's ``a, b, c, d``), and is
    written to ``.fis`` files as ``trapmf``.
    """

    dead_zone: float = 0.0
    half_support: float = 0.5
    center: float = 0.0

    def __init__(
        self, name: str, dead_zone: float, half_support: float = 0.5, center: float = 0.0
    ) -> None:
        d = _finite("DeadZone", "dead_zone", dead_zone)
        h = _finite("DeadZone", "half_support", half_support)
        c = _finite("DeadZone", "center", center)
        if h <= 0.0:
            raise invalid("DeadZone.half_support", half_support, "> 0")
        if not 0.0 <= d < 2.0 * h:
            raise invalid("DeadZone.dead_zone", dead_zone,
                          f"in [0, 2*half_support) = [0, {2 * h!r})")
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "dead_zone", d)
        object.__setattr__(self, "half_support", h)
        object.__setattr__(self, "center", c)
        object.__setattr__(self, "a", c - h)
        object.__setattr__(self, "b", c - 0.5 * d)
        object.__setattr__(self, "c", c + 0.5 * d)
        object.__setattr__(self, "d", c + h)
        self._check_name()

    def __repr__(self) -> str:
        return (f"DeadZone(name={self.name!r}, dead_zone={self.dead_zone!r}, "
                f"half_support={self.half_support!r}, center={self.center!r})")


@dataclass(frozen=True)
class Gaussian(Term):
    """Gaussian ``gaussmf``: ``exp(-(x - mean)**2 / (2 sigma**2))``, sigma > 0."""

    sigma: float = param(1.0, positive=True)
    mean: float = param(0.0)
    kind: ClassVar[int] = L.GAUSS
    mf_type: ClassVar[str] = "gaussmf"


@dataclass(frozen=True)
class Gaussian2(Term):
    """Two-sided Gaussian ``gauss2mf``: left flank (sigma1, mean1), right (sigma2, mean2)."""

    sigma1: float = param(1.0, positive=True)
    mean1: float = param(0.0)
    sigma2: float = param(1.0, positive=True)
    mean2: float = param(0.0)
    kind: ClassVar[int] = L.GAUSS2
    mf_type: ClassVar[str] = "gauss2mf"


@dataclass(frozen=True)
class Bell(Term):
    """Generalized bell ``gbellmf``: ``1 / (1 + |(x - c)/a|**(2b))``, a != 0."""

    a: float = param(1.0)
    b: float = param(1.0)
    c: float = param(0.0)
    kind: ClassVar[int] = L.GBELL
    mf_type: ClassVar[str] = "gbellmf"

    def _check(self) -> None:
        if self.a == 0.0:
            raise invalid("Bell.a", self.a, "non-zero (it is the width)")


@dataclass(frozen=True)
class Sigmoid(Term):
    """Sigmoid ``sigmf``: ``1 / (1 + exp(-slope (x - center)))``."""

    slope: float = param(1.0)
    center: float = param(0.0)
    kind: ClassVar[int] = L.SIG
    mf_type: ClassVar[str] = "sigmf"


@dataclass(frozen=True)
class DiffSigmoid(Term):
    """Difference of two sigmoids ``dsigmf``: ``|sig(slope1, center1) - sig(slope2, center2)|``."""

    slope1: float = param(1.0)
    center1: float = param(0.0)
    slope2: float = param(1.0)
    center2: float = param(0.0)
    kind: ClassVar[int] = L.DSIG
    mf_type: ClassVar[str] = "dsigmf"


@dataclass(frozen=True)
class ProdSigmoid(DiffSigmoid):
    """Product of two sigmoids ``psigmf``: ``sig(slope1, center1) * sig(slope2, center2)``."""

    kind: ClassVar[int] = L.PSIG
    mf_type: ClassVar[str] = "psigmf"


@dataclass(frozen=True)
class ZShape(Term):
    """Z-shaped spline ``zmf``: 1 below ``a``, 0 above ``b``, quadratic between."""

    a: float = param(0.0)
    b: float = param(1.0)
    kind: ClassVar[int] = L.ZMF
    mf_type: ClassVar[str] = "zmf"


@dataclass(frozen=True)
class SShape(ZShape):
    """S-shaped spline ``smf``: 0 below ``a``, 1 above ``b``, quadratic between."""

    kind: ClassVar[int] = L.SMF
    mf_type: ClassVar[str] = "smf"


@dataclass(frozen=True)
class PiShape(Term):
    """Pi-shaped spline ``pimf``: ``smf(a, b) * zmf(c, d)``."""

    a: float = param(0.0)
    b: float = param(0.0)
    c: float = param(0.0)
    d: float = param(0.0)
    kind: ClassVar[int] = L.PIMF
    mf_type: ClassVar[str] = "pimf"


@dataclass(frozen=True)
class _SugenoTerm(Term):
    """An output term of a Sugeno system: a value, not a membership function."""

    def __call__(self, x: ArrayLike) -> NDArray[np.float64] | float:
        raise TypeError(f"{type(self).__name__} term {self.name!r} is a Sugeno output, not "
                        "a membership function; it has no membership degree")


@dataclass(frozen=True)
class Constant(_SugenoTerm):
    """Sugeno constant output term ``constant``: the value ``value``."""

    value: float = param(0.0)
    kind: ClassVar[int] = L.CONST
    mf_type: ClassVar[str] = "constant"


@dataclass(frozen=True)
class Linear(_SugenoTerm):
    """Sugeno linear output term ``linear``: ``sum(coefficients[i] * x_i) + coefficients[-1]``."""

    coefficients: tuple[float, ...] = field(default=(0.0,))
    kind: ClassVar[int] = L.LINEAR
    mf_type: ClassVar[str] = "linear"

    def __post_init__(self) -> None:
        self._check_name()
        coeffs = tuple(
            _finite("Linear", f"coefficients[{i}]", c) for i, c in enumerate(self.coefficients)
        )
        if not coeffs:
            raise invalid("Linear.coefficients", self.coefficients,
                          "non-empty (at least the constant term)")
        object.__setattr__(self, "coefficients", coeffs)

    @property
    def params(self) -> tuple[float, ...]:
        return self.coefficients

    @classmethod
    def of_inputs(cls, name: str, coefficients: Sequence[float], n_inputs: int) -> Linear:
        """The term of a system with ``n_inputs`` inputs: refused (``ValueError``) unless
        it has one coefficient per input and a constant."""
        if len(coefficients) != n_inputs + 1:
            raise ValueError(f"term {name!r}: a linear output term needs {n_inputs + 1} "
                             f"coefficients (one per input and a constant), got "
                             f"{len(coefficients)}")
        return cls(name, tuple(coefficients))


# --------------------------------------------------------------------------- fuzzylite terms
# The shapes below come from fuzzylite's vocabulary.  They are evaluated by numpy
# (``membership``), not by the compiled kernel, so an engine that uses one takes the
# general evaluation path (:mod:`fuzzycoupling.fuzzy._general`).


@dataclass(frozen=True)
class _NumpyTerm(Term):
    """A term evaluated by numpy: subclasses define :meth:`membership`."""

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Membership degrees of an array of points."""
        raise NotImplementedError

    def __call__(self, x: ArrayLike) -> NDArray[np.float64] | float:
        arr = np.asarray(x, dtype=np.float64)
        out = self.membership(arr.ravel()).reshape(arr.shape)
        if arr.ndim == 0:
            return float(out)
        return out


@dataclass(frozen=True)
class Ramp(_NumpyTerm):
    """Ramp: 0 at ``start``, rising (or falling) linearly to 1 at ``end``."""

    start: float = param(0.0)
    end: float = param(1.0)
    mf_type: ClassVar[str] = "rampmf"
    piecewise_linear: ClassVar[bool] = True

    def vertices(self) -> tuple[float, ...]:
        return self.params

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        s, e = self.start, self.end
        if s == e:
            return np.zeros_like(x)
        return np.clip((x - s) / (e - s), 0.0, 1.0)

    def tsukamoto(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """The point where the ramp reaches degree ``w`` (Tsukamoto inference)."""
        return self.start + w * (self.end - self.start)


@dataclass(frozen=True)
class Rectangle(_NumpyTerm):
    """Rectangle: 1 on ``[start, end]``, 0 elsewhere."""

    start: float = param(0.0)
    end: float = param(1.0)
    mf_type: ClassVar[str] = "rectmf"
    piecewise_linear: ClassVar[bool] = True
    params_ordered: ClassVar[bool] = True

    def vertices(self) -> tuple[float, ...]:
        return self.params

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return ((x >= self.start) & (x <= self.end)).astype(np.float64)


@dataclass(frozen=True)
class Binary(_NumpyTerm):
    """Binary step: 1 from ``start`` towards ``direction`` (either side), 0 elsewhere."""

    start: float = param(0.0)
    direction: float = param(math.inf, finite=False)
    mf_type: ClassVar[str] = "binarymf"
    piecewise_linear: ClassVar[bool] = True

    def _check(self) -> None:
        d = float(self.direction)
        if d != d or d == self.start:
            raise invalid("Binary.direction", self.direction,
                          f"a number other than start = {self.start!r} (inf allowed)")
        object.__setattr__(self, "direction", d)

    def vertices(self) -> tuple[float, ...]:
        return (self.start,)

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        up = self.direction > self.start
        return ((x >= self.start) if up else (x <= self.start)).astype(np.float64)


@dataclass(frozen=True)
class Cosine(_NumpyTerm):
    """Raised cosine of full ``width`` about ``center`` (0 outside), width > 0."""

    center: float = param(0.0)
    width: float = param(1.0, positive=True)
    mf_type: ClassVar[str] = "cosinemf"

    def vertices(self) -> tuple[float, ...]:
        return (self.center - 0.5 * self.width, self.center, self.center + 0.5 * self.width)

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        inside = np.abs(x - self.center) <= 0.5 * self.width
        y = 0.5 * (1.0 + np.cos(2.0 * math.pi * (x - self.center) / self.width))
        return np.where(inside, y, 0.0)


@dataclass(frozen=True)
class Spike(_NumpyTerm):
    """Spike ``exp(-|10 (x - center) / width|)``, width > 0."""

    center: float = param(0.0)
    width: float = param(1.0, positive=True)
    mf_type: ClassVar[str] = "spikemf"

    def vertices(self) -> tuple[float, ...]:
        return (self.center,)

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.exp(-np.abs(10.0 * (x - self.center) / self.width))


@dataclass(frozen=True)
class Concave(_NumpyTerm):
    """Concave: ``(e - i) / (2e - i - x)`` rising to 1 at ``end`` (or falling when
    ``inflection > end``); 0.5 at the inflection point."""

    inflection: float = param(0.0)
    end: float = param(1.0)
    mf_type: ClassVar[str] = "concavemf"

    def _check(self) -> None:
        if self.inflection == self.end:
            raise invalid("Concave.inflection", self.inflection,
                          f"other than end = {self.end!r}")

    def vertices(self) -> tuple[float, ...]:
        return (self.end,)

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        i, e = self.inflection, self.end
        with np.errstate(divide="ignore", invalid="ignore"):
            if i < e:
                return np.where(x < e, (e - i) / (2.0 * e - i - x), 1.0)
            return np.where(x > e, (i - e) / (i - 2.0 * e + x), 1.0)

    def tsukamoto(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """The point where the concave term reaches degree ``w`` (``w > 0``)."""
        i, e = self.inflection, self.end
        with np.errstate(divide="ignore"):
            return (i - e) / w + 2.0 * e - i


@dataclass(frozen=True)
class SemiEllipse(_NumpyTerm):
    """Upper half of the ellipse over ``[start, end]`` with height 1."""

    start: float = param(0.0)
    end: float = param(1.0)
    mf_type: ClassVar[str] = "semiellipsemf"

    def _check(self) -> None:
        if not self.start < self.end:
            raise invalid("SemiEllipse.end", self.end, f"> start = {self.start!r}")

    def vertices(self) -> tuple[float, ...]:
        return self.params

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        c = 0.5 * (self.start + self.end)
        r = 0.5 * (self.end - self.start)
        z = (x - c) / r
        return np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))


@dataclass(frozen=True)
class Discrete(_NumpyTerm):
    """Piecewise-linear term through the points ``xy = (x0, y0, x1, y1, ...)``.

    The x are non-decreasing and every y lies in [0, 1]; the end values are held
    constant beyond the first and last points.
    """

    xy: tuple[float, ...] = (0.0, 0.0, 1.0, 1.0)
    mf_type: ClassVar[str] = "discretemf"
    piecewise_linear: ClassVar[bool] = True

    def __post_init__(self) -> None:
        self._check_name()
        vals = tuple(_finite("Discrete", f"xy[{i}]", v) for i, v in enumerate(self.xy))
        if len(vals) < 2 or len(vals) % 2:
            raise invalid("Discrete.xy", self.xy,
                          f"pairs x y, at least one (got {len(vals)} numbers)")
        xs, ys = vals[0::2], vals[1::2]
        if any(b < a for a, b in itertools.pairwise(xs)):
            raise invalid("Discrete.xy x values", xs, "non-decreasing")
        if any(not 0.0 <= y <= 1.0 for y in ys):
            raise invalid("Discrete.xy y values", ys, "in [0, 1]")
        object.__setattr__(self, "xy", vals)

    @property
    def params(self) -> tuple[float, ...]:
        return self.xy

    def vertices(self) -> tuple[float, ...]:
        return self.xy[0::2]

    def membership(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(np.interp(x, np.array(self.xy[0::2]), np.array(self.xy[1::2])),
                          dtype=np.float64)


TERMS: tuple[type[Term], ...] = (
    Triangle, Trapezoid, Gaussian, Gaussian2, Bell, Sigmoid, DiffSigmoid, ProdSigmoid, ZShape,
    SShape, PiShape, Constant, Ramp, Cosine, Spike, Concave, Rectangle, Binary, SemiEllipse,
    Discrete, Linear)
"""Every shape, one class each (not :class:`DeadZone`, which is a :class:`Trapezoid`):
the file formats find a term's class here by ``mf_type`` or class name."""


def term_membership(term: Term, x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Membership of ``term`` on a 1-D array: the kernel for its shapes, numpy for the rest."""
    if isinstance(term, _NumpyTerm):
        return term.membership(x)
    q = np.zeros(4)
    p = np.asarray(term.params, dtype=np.float64)
    q[: min(4, p.size)] = p[:4]
    from fuzzycoupling.fuzzy.kernel import mf_array

    return np.asarray(mf_array(term.kind, q, np.ascontiguousarray(x, dtype=np.float64)))

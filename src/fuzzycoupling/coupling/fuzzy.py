"""The fuzzy set-point-weighted virtual coupling of eq. (4) and Fig. 3."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.coupling import kernels as k
from fuzzycoupling.coupling.base import KernelCoupling, step_input
from fuzzycoupling.coupling.pid import FirstSample, _pid_params
from fuzzycoupling.fuzzy import Engine, paper_engine
from fuzzycoupling.fuzzy.kernel import ruspini_grid
from fuzzycoupling.validate import check_real

__all__ = ["FuzzyComponents", "FuzzyCoupling"]


@dataclass(frozen=True)
class FuzzyComponents:
    """The terms of the last tick: forces in N·m, δ and f dimensionless."""

    p: float
    i: float
    d: float
    delta: float
    f: float
    output: float
    saturated: bool
    displacement_error: float
    error_rate: float


def _check_engine(name: str, engine: object) -> Engine:
    if not isinstance(engine, Engine):
        raise TypeError(f"FuzzyCoupling.{name} = {engine!r}: must be a "
                        "fuzzycoupling.fuzzy.Engine")
    if len(engine.inputs) != 2 or len(engine.outputs) != 1:
        raise ValueError(f"FuzzyCoupling.{name} = an engine of {len(engine.inputs)} inputs "
                         f"and {len(engine.outputs)} outputs: must have 2 inputs (Δx, Δẋ) "
                         "and 1 output (f)")
    return engine


class FuzzyCoupling(KernelCoupling):
    """Adaptive virtual coupling, eq. (4): a PID coupling with a fuzzy set-point weight.

    ``F_i(nT) = K·(δ(nT)·x_r(nT) − x_i(nT)) + I(nT) + D(nT)``, ``δ = 1 + g·f(nT)``,
    where I and D are the trapezoidal integral and backward-difference derivative
    of Δx = x_r − x_i exactly as in eq. (3) (:class:`PIDCoupling`), and
    ``f = engine(Δx/error_scale, Δẋ/rate_scale)`` with Δẋ = (Δx(nT) − Δx((n−1)T))/T.

    Rule table by the sign of x_r (Fig. 3): ``engine`` for x_r > 0 (upper table),
    the negative engine for x_r < 0 (lower table).  At x_r == 0 (either sign of
    zero) the engine is not evaluated: f = 0, δ = 1.  Since δ multiplies x_r = 0
    there, F_i is the same for any f, and F_i is continuous in x_r at 0.

    Inside the dead zone on both scaled inputs the paper engine gives f = 0.0
    exactly, so δ = 1.0 and the output equals :class:`PIDCoupling` bit for bit.

    Parameters
    ----------
    K, B, Ki, T, output_limits, first_sample
        As :class:`PIDCoupling` (the first-sample rule also sets Δẋ(0)).
    engine
        Fuzzy system f(Δx, Δẋ) with two inputs and one output; default
        ``paper_engine()`` (dead zone 0.1, Fig. 3 upper table).
    negative_engine
        System used when x_r < 0.  None (default) derives it from ``engine`` by
        point reflection, f₋(e, ė) = f₊(−e, −ė); then F_i(−x_r, −x_i) = −F_i(x_r, x_i)
        exactly.  For the paper engine this *is* Fig. 3's lower table
        (``paper_engine(reference_sign=-1)``), bit for bit.
    error_scale
        Δx that maps to engine input 1 (rad), > 0.
    rate_scale
        Δẋ that maps to engine input 1 (rad/s), > 0.
    weight_gain
        g in δ = 1 + g·f (the paper: g = 1), >= 0.
    """

    _T_SLOT = k.FuzzyParam.T
    _FAULT_SLOT = k.PIDState.FAULT
    _KERNEL_NAME = "fuzzy"

    _owner = "FuzzyCoupling"

    def __init__(self, K: float, B: float, Ki: float, T: float, *,
                 engine: Engine | None = None, negative_engine: Engine | None = None,
                 error_scale: float = 1.0, rate_scale: float = 1.0,
                 weight_gain: float = 1.0,
                 output_limits: tuple[float | None, float | None] | None = None,
                 first_sample: FirstSample = "zero") -> None:
        owner = self._owner
        slots = _pid_params(owner, K, B, Ki, T, output_limits, first_sample)
        slots["error_scale"] = check_real(f"{owner}.error_scale", error_scale, positive=True)
        slots["rate_scale"] = check_real(f"{owner}.rate_scale", rate_scale, positive=True)
        slots["weight_gain"] = check_real(f"{owner}.weight_gain", weight_gain,
                                          nonnegative=True)
        self._engine = _check_engine("engine", paper_engine() if engine is None else engine)
        self._negative_engine = (None if negative_engine is None
                                 else _check_engine("negative_engine", negative_engine))
        slots["neg_mirror"] = 1.0 if negative_engine is None else 0.0
        params = k.FuzzyParam.pack(**slots)
        params.setflags(write=False)
        self._params = params
        self._state = np.zeros(k.PIDState.size())
        pos = self._engine.spec
        neg = pos if self._negative_engine is None else self._negative_engine.spec
        self._engine_arrays: tuple[NDArray[np.generic], ...] = (
            pos.fspec, pos.ispec, neg.fspec, neg.ispec)
        self._work = k.make_fuzzy_work(pos.ispec, neg.ispec)
        # both specs on the grid and Ruspini paths: compile only those (same doubles)
        fast = ruspini_grid(pos.ispec) and ruspini_grid(neg.ispec)
        self._args: tuple[Any, ...] = (*self._engine_arrays, *self._work,
                                       *((None,) if fast else ()))
        self._kernel = k.fuzzy_step

    @property
    def engine(self) -> Engine:
        """The fuzzy system for x_r > 0."""
        return self._engine

    @property
    def negative_engine(self) -> Engine | None:
        """The fuzzy system for x_r < 0, or None when derived by point reflection."""
        return self._negative_engine

    def step(self, x_r: float, x_i: float) -> float:
        """Command F_i(nT) (N·m) from x_r and x_i (rad).  A non-finite input returns 0.0
        and latches :attr:`fault`."""
        return self._kernel(self._params, self._state, step_input(x_r), step_input(x_i),
                            *self._args)

    @property
    def components(self) -> FuzzyComponents:
        s = k.PIDState.unpack(self._state)
        return FuzzyComponents(p=s["p"], i=s["i"], d=s["d"], delta=s["delta"], f=s["f"],
                               output=s["out"], saturated=bool(s["saturated"]),
                               displacement_error=s["e_prev"], error_rate=s["rate"])

    # ------------------------------------------------------------------ compiled use
    @property
    def engine_arrays(self) -> tuple[NDArray[np.generic], ...]:
        """``(pos_fspec, pos_ispec, neg_fspec, neg_ispec)`` for
        :func:`~fuzzycoupling.coupling.kernels.fuzzy_step` (the negative pair is the
        positive one when derived by reflection)."""
        return self._engine_arrays

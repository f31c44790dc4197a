"""The constant virtual coupling of eq. (3): PID on the displacement error Δx = x_r - x_i."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.coupling import kernels as k
from fuzzycoupling.coupling.base import KernelCoupling, step_input
from fuzzycoupling.validate import check_choice, check_limits, check_real

__all__ = ["PIDComponents", "PIDCoupling", "PIDGains", "ziegler_nichols"]

FirstSample = Literal["zero", "bumpless"]
_FIRST_SAMPLE = ("zero", "bumpless")


@dataclass(frozen=True)
class PIDComponents:
    """The terms of the last tick (forces in N·m; ``output`` after saturation)."""

    p: float
    i: float
    d: float
    output: float
    saturated: bool
    displacement_error: float
    error_rate: float


def _pid_params(owner: str, K: float, B: float, Ki: float, T: float,
                output_limits: tuple[float | None, float | None] | None,
                first_sample: str) -> dict[str, float]:
    """The :class:`~fuzzycoupling.coupling.kernels.PIDParam` slots, validated."""
    slots = {"k": check_real(f"{owner}.K", K, nonnegative=True),
             "b": check_real(f"{owner}.B", B, nonnegative=True),
             "ki": check_real(f"{owner}.Ki", Ki, nonnegative=True),
             "t": check_real(f"{owner}.T", T, positive=True)}
    slots["out_min"], slots["out_max"] = check_limits(f"{owner}.output_limits",
                                                      output_limits)
    fs = check_choice(f"{owner}.first_sample", first_sample, _FIRST_SAMPLE)
    slots["bumpless"] = 1.0 if fs == "bumpless" else 0.0
    return slots


class PIDCoupling(KernelCoupling):
    """Constant virtual coupling, eq. (3) of the paper.

    ``f_i(nT) = K·Δx + K_i·(T/2)·(1+z⁻¹)/(1−z⁻¹)·Δx + B·(1/T)·(1−z⁻¹)·Δx`` with
    Δx = x_r − x_i: trapezoidal integral, backward-difference derivative.

    Parameters
    ----------
    K, B, Ki
        Proportional (N·m/rad), derivative (N·m·s/rad) and integral (N·m/(rad·s))
        gains, each >= 0.
    T
        Sampling period (s), > 0.
    output_limits
        ``(low, high)`` saturation of the command (None: no limit on that side).
        Anti-windup by integrator clamping: while saturated, the integrator moves
        at most to where the command meets the limit and stops there; it resumes
        as soon as its step points back into the range.
    first_sample
        ``"zero"`` (default): Δx(−T) = 0, the zero initial state of eq. (3), so the
        sequence of commands is exactly the response of :meth:`to_transfer_function`.
        ``"bumpless"``: Δx(−T) = Δx(0), so the first derivative (and trapezoid) sees
        no jump from zero: no derivative kick when the coupling engages with an
        existing error.
    """

    _T_SLOT = k.PIDParam.T
    _FAULT_SLOT = k.PIDState.FAULT
    _KERNEL_NAME = "pid"

    _owner = "PIDCoupling"

    def __init__(self, K: float, B: float, Ki: float, T: float, *,
                 output_limits: tuple[float | None, float | None] | None = None,
                 first_sample: FirstSample = "zero") -> None:
        self._params = k.PIDParam.pack(**_pid_params(self._owner, K, B, Ki, T,
                                                     output_limits, first_sample))
        self._params.setflags(write=False)
        self._state = np.zeros(k.PIDState.size())
        self._kernel = k.pid_step

    # ------------------------------------------------------------------ protocol
    @property
    def K(self) -> float:
        return float(self._params[k.PIDParam.K])

    @property
    def B(self) -> float:
        return float(self._params[k.PIDParam.B])

    @property
    def Ki(self) -> float:
        return float(self._params[k.PIDParam.KI])

    def step(self, x_r: float, x_i: float) -> float:
        """Command f_i(nT) (N·m) from the VE displacement x_r and device displacement x_i
        (rad).  A non-finite input returns 0.0 and latches :attr:`fault`."""
        return self._kernel(self._params, self._state, step_input(x_r), step_input(x_i))

    @property
    def components(self) -> PIDComponents:
        s = k.PIDState.unpack(self._state)
        return PIDComponents(p=s["p"], i=s["i"], d=s["d"], output=s["out"],
                             saturated=bool(s["saturated"]), displacement_error=s["e_prev"],
                             error_rate=s["rate"])

    # ------------------------------------------------------------------ compiled use
    # ------------------------------------------------------------------ analysis
    def coefficients(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Eq. (3) as ``(num, den)`` in descending powers of z: F_i(z)/ΔX(z).

        Multiplying (3) by z²(1 − z⁻¹):
        num = [K + K_i·T/2 + B/T, −K + K_i·T/2 − 2B/T, B/T], den = [1, −1, 0].
        """
        K, B, Ki, T = self.K, self.B, self.Ki, self.T
        num = np.array([K + Ki * T / 2 + B / T, -K + Ki * T / 2 - 2 * B / T, B / T])
        den = np.array([1.0, -1.0, 0.0])
        return num, den

    def to_transfer_function(self) -> object:
        """Eq. (3) as a python-control ``TransferFunction`` with ``dt = T``."""
        import control

        num, den = self.coefficients()
        return control.tf(num, den, dt=self.T)

    def __repr__(self) -> str:
        lo, hi = self._params[k.PIDParam.OUT_MIN], self._params[k.PIDParam.OUT_MAX]
        lim = "None" if (lo, hi) == (-np.inf, np.inf) else f"({float(lo)!r}, {float(hi)!r})"
        fs = "bumpless" if self._params[k.PIDParam.BUMPLESS] else "zero"
        return (f"{type(self).__name__}(K={self.K!r}, B={self.B!r}, Ki={self.Ki!r}, "
                f"T={self.T!r}, output_limits={lim}, first_sample={fs!r})")


# --------------------------------------------------------------------------- tuning
@dataclass(frozen=True)
class PIDGains:
    """Gains in the paper's notation and in :class:`PIDCoupling`'s order: K
    (proportional, N·m/rad), B (derivative, N·m·s/rad), Ki (integral, N·m/(rad·s))."""

    K: float
    B: float
    Ki: float


#: rule -> (Kp/Ku, Ti/Tu, Td/Tu); Ti = inf means no integral action.
ZIEGLER_NICHOLS_RULES: dict[str, tuple[float, float, float]] = {
    "classic": (0.6, 0.5, 0.125),
    "p": (0.5, float("inf"), 0.0),
    "pi": (0.45, 1.0 / 1.2, 0.0),
    "pd": (0.8, float("inf"), 0.125),
    "pessen": (0.7, 0.4, 0.15),
    "some_overshoot": (0.33, 0.5, 1.0 / 3.0),
    "no_overshoot": (0.2, 0.5, 1.0 / 3.0),
}


def ziegler_nichols(ultimate_gain: float, ultimate_period: float,
                    rule: str = "classic") -> PIDGains:
    """Ziegler–Nichols ultimate-cycle tuning: K, Ki = K/Ti, B = K·Td.

    Rules (Kp/Ku, Ti/Tu, Td/Tu): ``classic`` (0.6, 1/2, 1/8), ``p`` (0.5, –, –),
    ``pi`` (0.45, 1/1.2, –) from J. G. Ziegler and N. B. Nichols, "Optimum settings
    for automatic controllers", Trans. ASME 64 (1942) 759–768; ``pd`` (0.8, –, 1/8);
    ``pessen`` (0.7, 2/5, 3/20), Pessen's integral rule; ``some_overshoot``
    (0.33, 1/2, 1/3) and ``no_overshoot`` (0.2, 1/2, 1/3), the usual modified
    rules (tabulated with the classic one in K. J. Åström and T. Hägglund, *PID
    Controllers: Theory, Design, and Tuning*, ISA, 1995).

    Parameters
    ----------
    ultimate_gain
        Proportional gain Ku at which the loop oscillates steadily (N·m/rad), > 0.
    ultimate_period
        Period Tu of that oscillation (s), > 0.
    rule
        One of :data:`ZIEGLER_NICHOLS_RULES`.
    """
    Ku = check_real("ziegler_nichols.ultimate_gain", ultimate_gain, positive=True)
    Tu = check_real("ziegler_nichols.ultimate_period", ultimate_period, positive=True)
    name = check_choice("ziegler_nichols.rule", rule, tuple(ZIEGLER_NICHOLS_RULES))
    kp, ti, td = ZIEGLER_NICHOLS_RULES[name]
    K = kp * Ku
    Ki = 0.0 if ti == float("inf") else K / (ti * Tu)
    return PIDGains(K=K, B=K * td * Tu, Ki=Ki)

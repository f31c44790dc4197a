"""Whole-sample delays: the computational delay (command applied late) and the
feedback-signal delay (device measurements reach the controller late), Section 4.2.

A delay is a ring buffer of ``n`` samples.  A delay in seconds must be a whole number
of sampling periods: ``delay / period`` within 1e-9 (relative) of an integer;
anything else is refused with the two nearest valid delays, rather than silently
rounded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzycoupling.models.kernels import ring_push
from fuzzycoupling.validate import check_int, check_real, invalid

__all__ = ["DelayLine", "Delays", "delay_samples"]


def delay_samples(name: str, delay: float, period: float) -> int:
    """``delay`` (s) as a whole number of samples of ``period`` (s), or ValueError."""
    d = check_real(name, delay, nonnegative=True)
    p = check_real("period", period, positive=True)
    ratio = d / p
    if not math.isfinite(ratio):
        raise invalid(name, delay, f"fewer sampling periods of {period!r} s than a float "
                      f"can count (use a longer period or a shorter {name})")
    n = round(ratio)
    if abs(d / p - n) > 1e-9 * max(1.0, abs(d / p)):
        lo = int(d // p)
        raise invalid(name, delay, f"a whole number of sampling periods (period "
                      f"{period!r} s); nearest: {lo * p!r} or {(lo + 1) * p!r}")
    return int(n)


@dataclass(frozen=True)
class Delays:
    """Feedback-signal and computational delay (s), each a whole number of samples.

    ``feedback`` delays the encoder angle (and its velocity estimate) on its way to the
    coupling; ``computation`` delays the coupling's command on its way to the motor.
    """

    feedback: float = 0.0
    computation: float = 0.0

    def __post_init__(self) -> None:
        for name in ("feedback", "computation"):
            object.__setattr__(self, name,
                               check_real(name, getattr(self, name), nonnegative=True))

    def samples(self, period: float) -> tuple[int, int]:
        """``(feedback, computation)`` in samples."""
        return (delay_samples("feedback", self.feedback, period),
                delay_samples("computation", self.computation, period))


class DelayLine:
    """A delay of ``samples`` ticks, starting filled with ``initial``."""

    def __init__(self, samples: int, initial: float = 0.0) -> None:
        n = check_int("samples", samples, nonnegative=True)
        self._buf = np.full(n, float(initial))
        self._pos = np.zeros(1, dtype=np.int64)

    @property
    def samples(self) -> int:
        """The delay in samples."""
        return int(self._buf.shape[0])

    def push(self, value: float) -> float:
        """Push one sample; returns the sample from ``samples`` ticks ago."""
        return float(ring_push(self._buf, self._pos, float(value)))

    def apply(self, signal: ArrayLike) -> NDArray[np.float64]:
        """Push every sample of ``signal`` in turn; returns the delayed signal."""
        s = np.asarray(signal, dtype=np.float64).reshape(-1)
        return np.array([self.push(v) for v in s])

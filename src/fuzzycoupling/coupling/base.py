"""What every coupling class shares: it owns its kernel's parameter and state arrays."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray


def step_input(value: float) -> float:
    """A measurement as the kernels take it: ``float(value)``, except that a number too
    large for a float (an ``int`` beyond ±1.8e308) becomes NaN, so the kernel latches
    a fault instead of the caller seeing ``OverflowError``."""
    try:
        return float(value)
    except OverflowError:
        return math.nan


class KernelCoupling:
    """Owner of one compiled coupling kernel's arrays (slot layouts in ``kernels``).

    Subclasses set ``_params`` (read-only) and ``_state`` in ``__init__`` and name the
    slots of the sampling period and of the latched fault flag.
    """

    _T_SLOT: ClassVar[int]
    _FAULT_SLOT: ClassVar[int]
    _KERNEL_NAME: ClassVar[str]
    _params: NDArray[np.float64]
    _state: NDArray[np.float64]

    @property
    def T(self) -> float:
        """Sampling period (s)."""
        return float(self._params[self._T_SLOT])

    def reset(self) -> None:
        """Zero the kernel's state (integrator, history); clear a latched fault."""
        self._state[:] = 0.0

    @property
    def fault(self) -> bool:
        """True once a NaN/inf input (or overflow) was seen; cleared by :meth:`reset`."""
        return bool(self._state[self._FAULT_SLOT])

    @property
    def kernel_name(self) -> str:
        """Which compiled kernel steps these arrays (``"pid"``, ``"fuzzy"``,
        ``"spring_damper"``, ...): what the simulator's loop and the C export
        dispatch on."""
        return self._KERNEL_NAME

    @property
    def params(self) -> NDArray[np.float64]:
        """The kernel's read-only parameter array."""
        return self._params

    @property
    def state(self) -> NDArray[np.float64]:
        """The kernel's live state array."""
        return self._state

"""``type = "none"``: the coupling that always commands zero."""

from __future__ import annotations

from fuzzycoupling.validate import check_real

__all__ = ["NullCoupling"]


class NullCoupling:
    """Always zero torque (a scenario with no coupling; still guarded by the safety
    layer).  It has no kernel: the simulator's loop writes the zero itself."""

    def __init__(self, T: float) -> None:
        self._T = check_real("NullCoupling.T", T, positive=True)

    @property
    def T(self) -> float:
        """Sampling period (s)."""
        return self._T

    def reset(self) -> None:
        """Nothing to reset."""

    def step(self, a: float, b: float, /) -> float:
        """0.0, whatever the inputs."""
        return 0.0

    @property
    def kernel_name(self) -> str:
        """``"none"``: the simulator's loop and the C export write the zero."""
        return "none"

    @property
    def components(self) -> object:
        return None

    @property
    def fault(self) -> bool:
        """Never faults."""
        return False

    def __repr__(self) -> str:
        return f"NullCoupling(T={self._T!r})"

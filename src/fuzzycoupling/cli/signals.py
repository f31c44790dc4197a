"""The signal handlers of the long-running commands (``servo``, ``device serve``).

``fuzzycoupling servo`` imports numpy, numba and the compiled kernels before it can
run: seconds on a slow machine.  A SIGTERM in that time must still end the run
cleanly (an E-stop, exit 128 + 15), so :func:`fuzzycoupling.cli.main` installs the
servo's handlers first (:func:`servo_signals`), before importing any of that, and
``servo`` picks up the events.  This module imports only the standard library.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType

__all__ = ["RunSignals", "servo_signals"]


class RunSignals:
    """``stop`` is set by SIGINT/SIGTERM (``seen`` lists them); ``reset`` by SIGUSR1
    when :meth:`install` catches it."""

    def __init__(self) -> None:
        self.stop = threading.Event()
        self.reset = threading.Event()
        self.seen: list[int] = []

    def install(self, *, reset: bool = True) -> None:
        """Install the handlers (main thread only); ``reset``: catch SIGUSR1 too (a
        command without a reset leaves it to its default action)."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_stop)
        usr1 = getattr(signal, "SIGUSR1", None)
        if reset and usr1 is not None:
            signal.signal(usr1, self._on_reset)

    def _on_stop(self, signum: int, frame: FrameType | None) -> None:
        self.seen.append(signum)
        self.stop.set()

    def _on_reset(self, signum: int, frame: FrameType | None) -> None:
        self.reset.set()


_installed: RunSignals | None = None


def servo_signals() -> RunSignals:
    """The process's servo handlers (SIGUSR1 resets a fault), installed on the first
    call."""
    global _installed
    if _installed is None:
        _installed = RunSignals()
        _installed.install()
    return _installed

"""The process's signal handlers for ``servo``, installed before anything slow.

``fuzzycoupling servo`` imports numpy, numba and the compiled kernels before it can
run: seconds on a slow machine.  A SIGTERM in that time must still end the run
cleanly (an E-stop, exit 128 + 15), so :func:`fuzzycoupling.cli.main` installs these
handlers first, before importing any of that, and ``servo`` picks up the events.
This module imports only the standard library.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType

__all__ = ["ServoSignals", "servo_signals"]


class ServoSignals:
    """``stop`` is set by SIGINT/SIGTERM (``seen`` lists them), ``reset`` by SIGUSR1."""

    def __init__(self) -> None:
        self.stop = threading.Event()
        self.reset = threading.Event()
        self.seen: list[int] = []

    def install(self) -> None:
        """Install the handlers (main thread only)."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_stop)
        usr1 = getattr(signal, "SIGUSR1", None)
        if usr1 is not None:
            signal.signal(usr1, self._on_reset)

    def _on_stop(self, signum: int, frame: FrameType | None) -> None:
        self.seen.append(signum)
        self.stop.set()

    def _on_reset(self, signum: int, frame: FrameType | None) -> None:
        self.reset.set()


_installed: ServoSignals | None = None


def servo_signals() -> ServoSignals:
    """The process's servo handlers, installed on the first call."""
    global _installed
    if _installed is None:
        _installed = ServoSignals()
        _installed.install()
    return _installed

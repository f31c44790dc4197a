"""The ``fuzzycoupling`` command line: a thin layer over the library.

This package's ``__init__`` imports nothing heavy, so that :func:`main` can install
``servo``'s signal handlers before numpy, numba or any kernel loads; the commands
live in :mod:`.commands` (the app, simulation) and one sibling module
per area (``fis``, ``runtime``, ``analysis``, ``experiments``, ``export``, ``studio``);
every command reports an error through :func:`.errors.fail`.

Exit codes of every command: 0 success; 2 bad input or usage (a file that does not
load, a value out of range, an unknown option), with a one-line ``error:`` message
naming the file or field; 1 a failure during the run (a simulation that overflows or
runs out of memory, an output that cannot be written).  ``servo`` adds 3 (a fault
latched), 4 (device lost) and 128 + signal.
"""

from __future__ import annotations

import sys
from typing import Any

from fuzzycoupling.cli.signals import servo_signals

__all__ = ["app", "main"]


def __getattr__(name: str) -> Any:
    if name == "app":
        from fuzzycoupling.cli.commands import app

        return app
    raise AttributeError(f"module 'fuzzycoupling.cli' has no attribute {name!r}")


def main() -> None:
    """Console-script entry point."""
    if sys.argv[1:2] == ["servo"]:
        servo_signals()
    from fuzzycoupling.cli.commands import app

    app()

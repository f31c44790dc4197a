"""The ``fuzzycoupling`` command line: a thin layer over the library.

This package's ``__init__`` imports nothing heavy, so that :func:`main` can install
``servo``'s signal handlers before numpy, numba or any kernel loads; the commands
live in :mod:`.commands` (the app, fuzzy systems, simulation) and one sibling module
per area (``runtime``, ``analysis``, ``experiments``).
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

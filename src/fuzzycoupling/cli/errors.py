"""How every command reports an error: one ``error:`` line on stderr, then the exit
code (see :mod:`fuzzycoupling.cli` for what each code means)."""

from __future__ import annotations

from typing import NoReturn

import typer

__all__ = ["echo_error", "fail"]


def echo_error(message: object) -> None:
    """Print ``error: message`` to stderr (for a command that goes on, or exits with a
    code chosen later)."""
    typer.echo(f"error: {message}", err=True)


def fail(message: object, code: int = 2) -> NoReturn:
    """Print ``error: message`` to stderr and exit with ``code``: 2 (the default) for
    bad input or usage, 1 for a failure during the run.

    Called inside an ``except`` block, the exception being handled is not chained to
    the exit (``from None``): the message says what went wrong."""
    echo_error(message)
    raise typer.Exit(code) from None

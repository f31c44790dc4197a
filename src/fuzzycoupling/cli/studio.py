"""Command line of :mod:`fuzzycoupling.studio`: ``studio``, the tuning page on a local
server; a thin layer, added by :func:`register`."""

from __future__ import annotations

import os
import sys
from typing import Annotated

import typer

from fuzzycoupling.cli.errors import fail
from fuzzycoupling.cli.progress import compiles

__all__ = ["register"]

_INSTALL = 'the studio needs Dash: pip install "fuzzycoupling[studio]" (or ".[studio]" ' \
           "in a checkout)"


def _single_threaded_blas() -> None:
    """One BLAS thread, unless the user chose otherwise: the studio's linear algebra is
    on 3×3 matrices (each run's exact discretization), where waking BLAS threads costs
    more than the work (several times the run itself on a busy 2-core machine).
    Must run before numpy loads."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def studio(
    scenario: Annotated[str, typer.Argument(help="Scenario TOML file or shipped name.")]
    = "reproduce_exp1_adaptive",
    port: Annotated[int, typer.Option("--port", help="TCP port (0: any free port).")]
    = 8050,
    no_browser: Annotated[bool, typer.Option("--no-browser", help="Do not open a "
                                             "browser.")] = False,
    host: Annotated[str, typer.Option("--host", help="Bind address.")] = "127.0.0.1",
    allow_remote: Annotated[bool, typer.Option("--allow-remote", help="Allow a "
                                               "non-loopback bind address.")] = False,
) -> None:
    """Open the tuning studio: edit the coupling, see both step responses, the fuzzy
    surface and the stability figures; export TOML, .fis and the CLI command.
    Prints the URL; Ctrl-C stops it."""
    _single_threaded_blas()
    from fuzzycoupling.sim import ScenarioError
    from fuzzycoupling.studio.server import check_host, serve

    try:
        bind = check_host(host, allow_remote)
    except ValueError as exc:
        fail(exc)
    try:
        from fuzzycoupling.studio.app import create_app
    except ImportError as exc:
        fail(f"{_INSTALL} ({exc})")
    try:
        app = create_app(scenario)
    except ScenarioError as exc:
        fail(exc)

    def ready(url: str) -> None:
        typer.echo(f"fuzzycoupling studio: {url}  (Ctrl-C stops it)")
        sys.stdout.flush()

    try:
        serve(app.server, bind, port, open_browser=not no_browser, on_ready=ready)
    except OSError as exc:
        fail(f"cannot listen on {bind}:{port}: {exc}")
    typer.echo("studio stopped")


def register(app: typer.Typer) -> None:
    """Add ``studio`` to ``app``."""
    app.command("studio")(compiles()(studio))

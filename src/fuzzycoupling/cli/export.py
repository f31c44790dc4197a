"""Command-line commands of :mod:`fuzzycoupling.export`: ``export c``; a thin layer
over the library, added by :func:`register`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from fuzzycoupling.cli.errors import fail
from fuzzycoupling.cli.progress import compiles

__all__ = ["register"]

export_app = typer.Typer(help="Export a tuned controller or a fuzzy system.",
                         no_args_is_help=True)


def _source(source: str) -> str:
    """``source`` as :func:`~fuzzycoupling.export.export_c` reads it: a file of that
    name wins; else a shipped fuzzy system's name becomes its ``.fis`` file; else it
    is a scenario file or name (the scenario lookup refuses an unknown one with the
    close scenario names).  A bare name close to a shipped fuzzy system's exits 2
    with the close names of both."""
    from fuzzycoupling.fuzzy.examples import EXAMPLES, example_path
    from fuzzycoupling.sim import scenario_names
    from fuzzycoupling.validate import did_you_mean

    path = Path(source)
    if path.exists():
        return source
    for ex in EXAMPLES.values():
        if source in (ex.name, ex.file):
            return str(example_path(ex.name))
    if (path.suffix or path.parent != Path() or source in scenario_names()
            or not did_you_mean(source, EXAMPLES)):
        return source  # a path, a shipped scenario, or a name the scenario lookup refuses
    fail(f"no such file, shipped scenario or shipped fuzzy system: {source}; "
         + did_you_mean(source, [*scenario_names(), *EXAMPLES]))


@export_app.command("c")
@compiles("the controller")
def export_c_command(
    source: Annotated[str, typer.Argument(
        metavar="SOURCE", help="Scenario TOML file or shipped name, or a MATLAB .fis file "
                               "or shipped fuzzy system (`fuzzycoupling fis examples`).")],
    out: Annotated[Path, typer.Option("--out", help="Directory for NAME.h, NAME.c, "
                                                    "README.md.")],
    prefix: Annotated[str, typer.Option("--prefix", help="C name prefix NAME.")] = "fc",
) -> None:
    """Write C99 code: a scenario's coupling with its safety layer (NAME_step,
    NAME_guarded_step), or a .fis system's evaluator (NAME_eval)."""
    from fuzzycoupling.export import ExportError, export_c
    from fuzzycoupling.runtime.config import SERVO_DEFAULT_SAFETY
    from fuzzycoupling.sim import ScenarioError

    source = _source(source)
    try:
        paths = export_c(source, out, prefix=prefix, default_safety=SERVO_DEFAULT_SAFETY)
    except (ExportError, ScenarioError, ValueError) as exc:
        fail(exc)
    except OSError as exc:  # reading SOURCE: bad input (2); writing into --out: 1
        unread = exc.filename is not None and Path(exc.filename) == Path(source)
        fail(exc, 2 if unread else 1)
    typer.echo("wrote " + ", ".join(str(p) for p in paths))


def register(app: typer.Typer) -> None:
    """Add the ``export`` group to ``app``."""
    app.add_typer(export_app, name="export")

"""The ``fuzzycoupling`` app and its simulation commands; each other area registers its
commands from a sibling module (``fis``, ``runtime``, ``analysis``, ``experiments``,
``export``)."""

from __future__ import annotations

import inspect
import re
from pathlib import Path
from typing import Annotated, Any

import typer

from fuzzycoupling import __version__
from fuzzycoupling.cli.errors import fail
from fuzzycoupling.cli.progress import compiles

app = typer.Typer(
    name="fuzzycoupling",
    help="Fuzzy virtual coupling for stable, high-performance haptic display.",
    no_args_is_help=True,
    add_completion=False,
)


@app.command()
def version() -> None:
    """Print the installed version."""
    typer.echo(__version__)


# --------------------------------------------------------------------------- simulation
scenarios_app = typer.Typer(help="Shipped example scenarios.", no_args_is_help=True)
app.add_typer(scenarios_app, name="scenarios")


@app.command()
@compiles()
def run(
    scenario: Annotated[str, typer.Argument(help="Scenario TOML file or shipped name.")],
    out: Annotated[Path, typer.Option("--out", help="Directory for trace.csv, metrics.json.")],
) -> None:
    """Simulate a scenario; write DIR/trace.csv and DIR/metrics.json (each atomically;
    a metric that does not exist, e.g. the settling time of a run that never settles,
    is ``null``, with ``"settling_time_note": "not settled"`` beside it)."""
    from rich.console import Console

    from fuzzycoupling.cli.metrics import metrics_table
    from fuzzycoupling.files import write_json
    from fuzzycoupling.sim import ScenarioError, compute_metrics, load_scenario, simulate

    try:
        sc = load_scenario(scenario)
    except ScenarioError as exc:
        fail(exc)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        fail(f"--out {str(out)!r}: cannot create the folder: {exc.strerror or exc}", 1)
    try:
        trace = simulate(sc)
        metrics = compute_metrics(trace)
        trace.to_csv(out / "trace.csv")
        write_json(out / "metrics.json", metrics.as_json())
    except (ArithmeticError, MemoryError, ValueError, OSError) as exc:
        fail(f"run of {sc.name!r} failed: {type(exc).__name__}: {exc}", 1)
    Console().print(metrics_table(metrics, sc.name, f"{sc.coupling.type} coupling, "
                                                    f"{sc.sim.duration:g} s"))
    typer.echo(f"wrote {out / 'trace.csv'} and {out / 'metrics.json'}")


@scenarios_app.command("list")
def scenarios_list() -> None:
    """List the shipped scenarios, each marked [calibrated] (its test bed, gains and
    fuzzy scalings from the calibration protocol: the ones that reproduce Table 2) or
    [sketch] (an uncalibrated sketch of the paper's set-up, actuator gain 1)."""
    from fuzzycoupling.scenarios import catalogue

    for s in catalogue():
        mark = "[calibrated]" if s.calibrated else "[sketch]"
        typer.echo(f"{s.name} {mark}: {s.description}")


@scenarios_app.command("show")
def scenarios_show(name: Annotated[str, typer.Argument(help="A shipped scenario.")]) -> None:
    """Print a shipped scenario's TOML."""
    from fuzzycoupling.scenarios import shipped_text

    try:
        typer.echo(shipped_text(name))
    except ValueError as exc:
        fail(exc)


def _register_areas() -> None:
    from fuzzycoupling.cli import analysis, experiments, export, fis, runtime, studio

    for area in (fis, experiments, runtime, analysis, export, studio):
        area.register(app)


def _help_text(doc: str | None) -> str | None:
    r"""A docstring as ``--help`` should print it in rich markup mode: each paragraph
    on one line, for rich to wrap (typer keeps the line breaks of every paragraph but
    the first, and of the first in the command list); RST double-backtick code as
    single-backtick code; a ``[`` that rich would read as markup escaped.  A paragraph
    that starts with ``\b`` is kept as written."""
    if doc is None:
        return None
    paragraphs = inspect.cleandoc(doc).split("\n\n")
    text = "\n\n".join(p if p.startswith("\b") else " ".join(p.split()) for p in paragraphs)
    text = re.sub(r"``([^`]+)``", r"`\1`", text)
    return re.sub(r"(?<!\\)\[(?=[a-zA-Z#/@])", r"\\[", text)


def _show_flags_as_flags(command: typer.core.TyperCommand | typer.core.TyperGroup,
                         ctx: Any) -> None:
    """Give every flag of ``command`` (``--json``, ``--progress/--no-progress``,
    ``--help``) an empty metavar, so that the help shows the flag alone: typer's rich
    help prints the type of every option, a flag's as ``<bool>``, as if it took a
    value.  Parsing never reads a flag's metavar.  (``ctx`` and the formatter are
    typer's own click classes, which it does not export: hence ``Any``.)"""
    for param in command.get_params(ctx):
        if (isinstance(param, typer.core.TyperOption) and param.is_flag
                and param.metavar is None):
            param.metavar = ""


class _Command(typer.core.TyperCommand):
    """A command whose ``--help`` shows flags as flags (:func:`_show_flags_as_flags`)."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        _show_flags_as_flags(self, ctx)
        super().format_help(ctx, formatter)


class _Group(typer.core.TyperGroup):
    """A group whose ``--help`` shows flags as flags (:func:`_show_flags_as_flags`)."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        _show_flags_as_flags(self, ctx)
        super().format_help(ctx, formatter)


def _tidy_help(typer_app: typer.Typer) -> None:
    """Apply :func:`_help_text` to every command and group under ``typer_app``, and
    make each one a :class:`_Command` or :class:`_Group` (flags shown as flags)."""
    if isinstance(typer_app.info.help, str):
        typer_app.info.help = _help_text(typer_app.info.help)
    if typer_app.info.cls in (None, typer.core.TyperGroup) or not isinstance(
            typer_app.info.cls, type):  # typer's default (a placeholder)
        typer_app.info.cls = _Group
    for info in typer_app.registered_commands:
        info.help = _help_text(info.help or inspect.getdoc(info.callback))
        if info.cls in (None, typer.core.TyperCommand):  # typer's default
            info.cls = _Command
    for group in typer_app.registered_groups:
        if isinstance(group.help, str):
            group.help = _help_text(group.help)
        if group.typer_instance is not None:
            _tidy_help(group.typer_instance)


_register_areas()
_tidy_help(app)


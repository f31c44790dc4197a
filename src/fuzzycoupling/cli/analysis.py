"""Command-line commands of :mod:`fuzzycoupling.analysis`: ``stability``, ``zwidth``,
``tune`` and ``sweep``; a thin layer over the library, added by :func:`register`."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from fuzzycoupling.cli.errors import fail
from fuzzycoupling.cli.progress import compiles

if TYPE_CHECKING:
    from fuzzycoupling.sim import Scenario

__all__ = ["register"]

stability_app = typer.Typer(help="Stability checks of a virtual coupling.",
                            no_args_is_help=True)


_SCENARIO_HELP = ("Scenario TOML file or shipped name whose device (damping b: viscous "
                  "friction plus the operator's damping at the handle), sampling period "
                  "and actuator gain to use; an option given beside it overrides its "
                  "value.")
_CHECK_HELP = "Exit 1 when the verdict is {}, 0 otherwise (without --check: always 0)."


def _load(scenario: str | None) -> Scenario | None:
    """The scenario of a SCENARIO argument (None without one); exit 2 if it does not
    load."""
    from fuzzycoupling.sim import ScenarioError, load_scenario

    if scenario is None:
        return None
    try:
        return load_scenario(scenario)
    except ScenarioError as exc:
        fail(exc)


@stability_app.command("wall")
def stability_wall(
    scenario: Annotated[str | None, typer.Argument(help=_SCENARIO_HELP + " K and B "
                                                   "default to its coupling's.")] = None,
    stiffness: Annotated[float | None, typer.Option(
        "--stiffness", help="K (N·m/rad, coupling units); required without SCENARIO.")]
    = None,
    damping: Annotated[float | None, typer.Option(
        "--damping", help="B (N·m·s/rad, coupling units); required without SCENARIO.")]
    = None,
    period: Annotated[float | None, typer.Option(
        "--period", help="T (s); required without SCENARIO.")] = None,
    device_damping: Annotated[float | None, typer.Option(
        "--device-damping", help="b (N·m·s/rad); required without SCENARIO.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    check: Annotated[bool, typer.Option("--check", help=_CHECK_HELP.format("not passive"))]
    = False,
) -> None:
    """Colgate–Schenkel passivity of a sampled wall: passive iff b > g·K·T/2 + g·|B|
    (g the actuator gain: 1 without SCENARIO)."""
    from fuzzycoupling.analysis import device_damping_of, wall_passivity
    from fuzzycoupling.files import json_text

    sc = _load(scenario)
    given = {"--stiffness": stiffness, "--damping": damping, "--period": period,
             "--device-damping": device_damping}
    if sc is not None:
        theirs = {"--stiffness": sc.coupling.K, "--damping": sc.coupling.B,
                  "--period": sc.sim.period, "--device-damping": device_damping_of(sc)}
        given = {k: theirs[k] if v is None else v for k, v in given.items()}
    values = {k: v for k, v in given.items() if v is not None}
    missing = [k for k in given if k not in values]
    if missing:
        fail(f"give {', '.join(missing)} (or a SCENARIO to take them from)")
    gain = sc.device.actuator_gain if sc is not None else 1.0
    try:
        r = wall_passivity(values["--stiffness"], values["--damping"], values["--period"],
                           values["--device-damping"], gain)
    except (TypeError, ValueError) as exc:
        fail(exc)
    if as_json:
        typer.echo(json_text(r.as_dict(), indent=None), nl=False)
    else:
        word = "passive" if r.passive else "NOT passive"
        typer.echo(f"{word}: margin b − g·K·T/2 − g·|B| = {r.margin:.6g} N·m·s/rad; "
                   f"largest passive K at this B: {r.max_stiffness:.6g} N·m/rad")
    if check and not r.passive:
        raise typer.Exit(1)


@stability_app.command("twoport")
def stability_twoport(
    stiffness: Annotated[float, typer.Option("--stiffness", help="Coupling K.")],
    damping: Annotated[float, typer.Option("--damping", help="Coupling B.")],
    period: Annotated[float, typer.Option("--period", help="T (s).")],
    inertia: Annotated[float, typer.Option("--inertia", help="Device M (kg·m²).")],
    device_damping: Annotated[float, typer.Option("--device-damping", help="b.")],
    integral: Annotated[float, typer.Option("--integral", help="Coupling Ki.")] = 0.0,
    causality: Annotated[str, typer.Option("--causality",
                                           help="impedance | admittance")] = "impedance",
    proxy_mass: Annotated[float, typer.Option(
        "--proxy-mass", help="Admittance: VE mass the force acts through.")] = 0.0,
    proxy_damping: Annotated[float, typer.Option(
        "--proxy-damping", help="Admittance: VE damping b_p (N·m·s/rad).")] = 0.0,
    plot: Annotated[Path | None, typer.Option("--plot", help="PNG to write.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    check: Annotated[bool, typer.Option(
        "--check", help=_CHECK_HELP.format("not absolutely stable"))] = False,
) -> None:
    """Llewellyn's absolute stability of the device-plus-coupling two-port
    (h-parameters in impedance causality, g-parameters in admittance causality)."""
    from fuzzycoupling.analysis import haptic_two_port, llewellyn, plot_llewellyn
    from fuzzycoupling.coupling import PIDCoupling
    from fuzzycoupling.files import json_text
    from fuzzycoupling.models import LinearPlant

    try:
        net = haptic_two_port(LinearPlant(inertia, device_damping, 0.0),
                              PIDCoupling(stiffness, damping, integral, period),
                              causality=causality, proxy_mass=proxy_mass,
                              proxy_damping=proxy_damping)
    except (TypeError, ValueError) as exc:
        fail(exc)
    try:
        r = llewellyn(net)
        if plot is not None:
            plot_llewellyn(r, str(plot))
    except (ArithmeticError, MemoryError, ValueError, OSError) as exc:
        fail(f"two-port check failed: {type(exc).__name__}: {exc}", 1)
    d = {"parameters": net.kind, "absolutely_stable": r.absolutely_stable,
         "margin": r.margin,
         "omega_worst": r.omega_worst, "min_re_p11": r.min_re_p11,
         "omega_p11": r.omega_p11, "min_re_p22": r.min_re_p22, "omega_p22": r.omega_p22}
    if as_json:
        typer.echo(json_text(d, indent=None), nl=False)
    else:
        for k, v in d.items():
            typer.echo(f"{k}: {v}")
    if check and not r.absolutely_stable:
        raise typer.Exit(1)


def zwidth(
    out: Annotated[Path, typer.Option("--out", help="Folder for zwidth.csv, .png.")],
    scenario: Annotated[str | None, typer.Argument(help=_SCENARIO_HELP + " Its mass "
                                                   "(the operator's at the handle "
                                                   "included) too; not its delays: "
                                                   "give --delay.")] = None,
    period: Annotated[float | None, typer.Option(
        "--period", help="T (s); default the scenario's, else 0.001.")] = None,
    duration: Annotated[float, typer.Option("--duration", help="Run per point (s).")] = 2.0,
    device_damping: Annotated[float | None, typer.Option(
        "--device-damping", help="b (N·m·s/rad); default the scenario's, else 0.05.")]
    = None,
    k_max: Annotated[float, typer.Option("--k-max", help="Largest K.")] = 300.0,
    b_max: Annotated[float, typer.Option("--b-max", help="Largest B.")] = 0.1,
    n: Annotated[int, typer.Option("--n", help="Grid points per axis.")] = 40,
    delay: Annotated[float, typer.Option("--delay", help="Feedback delay (s).")] = 0.0,
    scheduler: Annotated[str | None, typer.Option("--scheduler",
                                                  help="tcp://HOST:PORT")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", min=1, help="Worker processes; default every core, 1 runs in "
        "this process.")] = None,
) -> None:
    """Z-width map of a directly rendered sampled wall, with the analytic boundary: on
    an ideal linear device (no Coulomb friction, no torque limit, no operator), by
    default of T = 1 ms and b = 0.05 N·m·s/rad, or SCENARIO's device."""
    import numpy as np

    from fuzzycoupling.analysis import (
        MAX_POINTS,
        plot_zwidth,
        zwidth_device,
        zwidth_map,
        zwidth_scenario,
    )

    if not 1 <= n <= math.isqrt(MAX_POINTS):
        fail(f"--n {n}: must be 1 to {math.isqrt(MAX_POINTS)} (a map has at "
             f"most {MAX_POINTS} points)")
    if not 0 < k_max < math.inf:
        fail(f"--k-max {k_max!r}: must be finite and > 0")
    if not 0 <= b_max < math.inf:
        fail(f"--b-max {b_max!r}: must be finite and >= 0")
    _check_workers(workers, scheduler)
    sc = _load(scenario)
    try:
        if sc is None:
            base = zwidth_scenario(period=1e-3 if period is None else period,
                                   duration=duration,
                                   device_damping=0.05 if device_damping is None
                                   else device_damping, feedback_delay=delay)
        else:
            base = zwidth_scenario(period=sc.sim.period if period is None else period,
                                   duration=duration, feedback_delay=delay,
                                   device=zwidth_device(sc, device_damping))
    except (TypeError, ValueError) as exc:
        fail(exc)
    try:
        z = zwidth_map(base, np.linspace(k_max / n, k_max, n), np.linspace(0.0, b_max, n),
                       scheduler=scheduler, workers=workers)
        out.mkdir(parents=True, exist_ok=True)
        z.to_csv(out / "zwidth.csv")
        plot_zwidth(z, out / "zwidth.png")
    except ValueError as exc:  # a --scheduler address that does not parse, a bad point
        fail(exc)
    except (ArithmeticError, MemoryError, OSError) as exc:
        fail(f"z-width map failed: {type(exc).__name__}: {exc}", 1)
    dev = base.device
    typer.echo(f"T = {base.sim.period:g} s, b = {dev.viscous_friction:g} N·m·s/rad, "
               f"g = {dev.actuator_gain:g}: {int(z.stable.sum())} of {z.stable.size} "
               f"points renderable; wrote {out / 'zwidth.csv'} and {out / 'zwidth.png'}")


def tune(
    scenario: Annotated[str, typer.Argument(help="Scenario TOML file or shipped name.")],
    out: Annotated[str | None, typer.Option(
        "--out", help="Where to write the tuned scenario: a .toml file, or a folder "
        "(an existing one, or a path ending in /) for NAME_tuned.toml; default "
        "NAME_tuned.toml in the current folder.")] = None,
    starts: Annotated[int, typer.Option(
        "--starts", help="Local searches from the best stable points of the "
        "screen, beside the two from the scenario's own gains and the Ziegler–Nichols "
        "point (0: those two only).")] = 3,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the screen.")] = 0,
    workers: Annotated[int | None, typer.Option(
        "--workers", min=1, help="Worker processes; default every core, 1 runs in "
        "this process.")] = None,
) -> None:
    """Choose the coupling's parameters to minimise IAE subject to stability, each
    within its bounds: K 0.01–100 N·m/rad, B 0–2 N·m·s/rad, Ki 0–20 N·m/(rad·s),
    dead_zone 0–0.9, error_scale 0.1–20 rad, rate_scale 0.5–100 rad/s, weight_gain
    0–1 (`fuzzycoupling.analysis.tuning.BOUNDS`). Writes the tuned scenario, its description
    stating the tuned values, and prints "wrote PATH".
    """
    from rich.console import Console
    from rich.table import Table

    from fuzzycoupling.analysis import tune as tune_scenario
    from fuzzycoupling.sim import ScenarioError, load_scenario, write_scenario

    try:
        sc = load_scenario(scenario)
        r = tune_scenario(sc, starts=starts, seed=seed, workers=workers)
    except (ScenarioError, ValueError) as exc:
        fail(exc)
    except (ArithmeticError, MemoryError) as exc:
        fail(f"tuning failed: {type(exc).__name__}: {exc}", 1)
    table = Table(title=f"{sc.name}: {sc.coupling.type} coupling tuned for IAE")
    for col in ("parameter", "given", "Ziegler–Nichols", "tuned"):
        table.add_column(col, justify="right")
    zn = r.zn.gains if r.zn is not None else None
    for k, v in r.parameters.items():
        znv = getattr(zn, k, None) if zn is not None else None
        table.add_row(k, f"{getattr(sc.coupling, k):.6g}",
                      "–" if znv is None else f"{znv:.6g}", f"{v:.6g}")
    table.add_row("IAE (rad·s)", f"{r.initial_iae:.6g}",
                  "–" if zn is None else f"{r.zn_iae:.6g}", f"{r.iae:.6g}")
    table.add_row("stable", str(r.initial_stable), "–" if zn is None else str(r.zn_stable),
                  str(r.verdict.stable))
    Console().print(table)
    if r.zn is not None:
        typer.echo(f"ultimate cycle: Ku = {r.zn.ultimate_gain:.6g} N·m/rad, "
                   f"Tu = {r.zn.ultimate_period:.6g} s")
    name = f"{sc.name}_tuned"
    path = Path(f"{name}.toml") if out is None else Path(out)
    if out is not None and (path.is_dir() or out.endswith(("/", "\\"))):
        path = path / f"{name}.toml"
    values = ", ".join(f"{k} = {v:.6g}" for k, v in r.parameters.items())
    tuned = r.scenario.replace(
        name=name, description=f"{sc.name} ({sc.coupling.type}) tuned for IAE by "
        f"fuzzycoupling tune: {values}; IAE {r.iae:.6g} rad·s (given: "
        f"{r.initial_iae:.6g}).")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_scenario(path, tuned)
    except OSError as exc:
        fail(f"cannot write {str(path)!r}: {exc.strerror or exc}", 1)
    typer.echo(f"wrote {path}")


def sweep(
    sweep_file: Annotated[Path, typer.Argument(metavar="SWEEP.toml", help="Sweep file.")],
    out: Annotated[Path, typer.Option("--out", help="Results folder (resumable).")],
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", help="Dask scheduler tcp://HOST:PORT; default local.")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", min=1, help="Worker processes; default every core, 1 runs in "
        "this process.")] = None,
    progress: Annotated[bool, typer.Option("--progress/--no-progress")] = True,
) -> None:
    """Grid or Monte Carlo sweep over scenario keys; tidy CSV and stability maps."""
    from fuzzycoupling.analysis import SweepError, load_sweep, run_sweep
    from fuzzycoupling.sim import ScenarioError

    _check_workers(workers, scheduler)
    try:
        spec = load_sweep(sweep_file)
        r = run_sweep(spec, out, scheduler=scheduler, workers=workers, progress=progress)
    except (SweepError, ScenarioError, ValueError) as exc:  # ValueError: bad --scheduler
        fail(exc)
    except (ArithmeticError, MemoryError, OSError) as exc:
        fail(f"sweep failed: {type(exc).__name__}: {exc}", 1)
    damaged = f", {r.recomputed_chunks} damaged and recomputed" if r.recomputed_chunks else ""
    typer.echo(f"{r.n_points} points in {r.n_chunks} chunks ({r.resumed_chunks} resumed"
               f"{damaged}); "
               f"wrote {r.results}" + "".join(f", {m}" for m in r.maps))


def _check_workers(workers: int | None, scheduler: str | None) -> None:
    if workers is not None and scheduler is not None:
        fail(f"--workers {workers} with --scheduler {scheduler}: --workers "
             "sizes the local pool; a Dask cluster brings its own workers and "
             "'sync' runs in this process, so give one or the other")


def register(app: typer.Typer) -> None:
    """Add ``stability``, ``zwidth``, ``tune`` and ``sweep`` to ``app``."""
    app.add_typer(stability_app, name="stability")
    app.command("zwidth")(compiles()(zwidth))
    app.command("tune")(compiles()(tune))
    app.command("sweep")(compiles()(sweep))

"""Command line of :mod:`fuzzycoupling.runtime`: ``device serve``, ``servo``, ``replay``.

A thin layer: parse options, call the library, print.  Exit codes of ``servo``: 0 the
run completed without a fault latched at its end (faults cleared by SIGUSR1 are listed
in the summary's ``fault_resets``); 2 bad input or usage; 1 a failure during the run;
3 a fault latched; 4 the device was lost or never answered; 128 + signal number after
SIGINT/SIGTERM (E-stop).

Signals (:mod:`.signals`): SIGINT/SIGTERM end a ``servo`` run with an E-stop and stop
``device serve``; SIGUSR1 resets a latched fault of ``servo`` (``kill -USR1 PID``): the
torque ramps up from zero again.
"""

from __future__ import annotations

import signal
import sys
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from fuzzycoupling.cli.errors import echo_error, fail
from fuzzycoupling.cli.progress import compiles
from fuzzycoupling.cli.signals import RunSignals, servo_signals

if TYPE_CHECKING:
    from fuzzycoupling.runtime.server import DeviceServer

__all__ = ["register"]


_REALTIME_HELP = ("Run the loop SCHED_FIFO (needs root or CAP_SYS_NICE; falls back to "
                  "normal scheduling with a note).")
_CPU_HELP = "Pin the loop to this CPU (e.g. server on 0, servo on 1)."


def serve(
    udp: Annotated[int | None, typer.Option("--udp", min=0, max=65535,
                                            help="Serve on this UDP port "
                                            "(0: any free port).")] = None,
    serial: Annotated[str | None, typer.Option("--serial", help="Serve on this serial "
                                               "port, or 'pty' for a new pseudo-terminal."
                                               )] = None,
    scenario: Annotated[str, typer.Option("--scenario", help="Scenario whose device, "
                                          "sensors and operator to simulate.")]
    = "paper_exp1_fuzzy",
    host: Annotated[str, typer.Option("--host", help="Bind address.")] = "127.0.0.1",
    allow_remote: Annotated[bool, typer.Option("--allow-remote", help="Allow a "
                                               "non-loopback bind address.")] = False,
    physics_rate: Annotated[float, typer.Option("--physics-rate", help="Hz, >= 1000.")
                            ] = 10_000.0,
    sample_rate: Annotated[float, typer.Option("--sample-rate", help="Hz, at most "
                                               "--physics-rate.")] = 10_000.0,
    baudrate: Annotated[int, typer.Option("--baud", min=1)] = 115200,
    delay: Annotated[float, typer.Option("--delay", help="Feedback delay (s).")] = 0.0,
    jitter: Annotated[float, typer.Option("--jitter", help="Extra delay U[0, j] (s).")]
    = 0.0,
    loss: Annotated[float, typer.Option("--loss", help="Packet loss probability.")] = 0.0,
    spike_at: Annotated[float | None, typer.Option("--spike-at", help="Delay spike "
                                                   "start (s after first command).")] = None,
    spike_duration: Annotated[float, typer.Option("--spike-duration", help="s.")] = 0.05,
    nan_at: Annotated[float | None, typer.Option("--nan-at", help="Send one NaN force "
                                                 "sample at this time (s).")] = None,
    spike_at_command: Annotated[int | None, typer.Option(
        "--spike-at-command", help="Delay spike from the n-th command received (the "
        "hello is 1).")] = None,
    nan_at_command: Annotated[int | None, typer.Option(
        "--nan-at-command", help="Send one NaN force sample after the n-th command "
        "received (the hello is 1).")] = None,
    garbage_rate: Annotated[float, typer.Option("--garbage-rate", help="Garbage "
                                                "packets per second.")] = 0.0,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    command_timeout: Annotated[float, typer.Option("--command-timeout", help="Zero "
                                                   "torque after this long without a "
                                                   "command (s; 0: never).")] = 0.1,
    duration: Annotated[float | None, typer.Option("--duration", help="Stop after s.")]
    = None,
    stats: Annotated[Path | None, typer.Option("--stats", help="Write counters (JSON) "
                                               "on exit.")] = None,
    realtime: Annotated[bool, typer.Option("--realtime", help=_REALTIME_HELP)] = False,
    cpu: Annotated[int | None, typer.Option("--cpu", min=0, help=_CPU_HELP)] = None,
) -> None:
    """Run the simulated device as a server (UDP or serial), in real time. Every
    option is checked before the port is opened."""
    from fuzzycoupling.runtime.config import load_servo_scenario
    from fuzzycoupling.runtime.server import DeviceServer, Impairments, check_server_settings
    from fuzzycoupling.sim import ScenarioError

    if (udp is None) == (serial is None):
        fail("give exactly one of --udp PORT or --serial PATH")
    try:
        check_server_settings(physics_rate=physics_rate, sample_rate=sample_rate,
                              command_timeout=command_timeout, duration=duration)
        sc = load_servo_scenario(scenario).scenario
        imp = Impairments(delay=delay, jitter=jitter, loss=loss, spike_at=spike_at,
                          spike_duration=spike_duration, nan_at=nan_at,
                          garbage_rate=garbage_rate, seed=seed,
                          spike_at_command=spike_at_command, nan_at_command=nan_at_command)
        kw: dict[str, Any] = {"physics_rate": physics_rate, "sample_rate": sample_rate,
                              "impairments": imp, "command_timeout": command_timeout}
        if serial is not None:
            server = DeviceServer.serial(sc, serial, baudrate, **kw)
        else:
            server = DeviceServer.udp(sc, udp or 0, host, allow_remote=allow_remote, **kw)
    except (ScenarioError, ValueError, OSError) as exc:
        fail(exc)
    _serve_until_stopped(server, "udp" if udp is not None else "serial", duration,
                         realtime, cpu, stats)


def _serve_until_stopped(server: DeviceServer, kind: str, duration: float | None,
                         realtime: bool, cpu: int | None, stats: Path | None) -> None:
    """Serve until ``duration`` or a signal, close, write the counters; exit 1 on an
    error of the server or of the counters' file."""
    sigs = RunSignals()
    sigs.install(reset=False)
    typer.echo(f"listening {kind} {server.address}")
    sys.stdout.flush()
    error = None
    try:
        server.serve(duration=duration, should_stop=sigs.stop.is_set, realtime=realtime,
                     cpu=cpu)
    except (OSError, ValueError) as exc:
        error = f"the device server failed: {type(exc).__name__}: {exc}"
    finally:
        server.close()
        if stats is not None:
            try:
                server.write_stats(stats)
            except OSError as exc:
                error = error or f"--stats {str(stats)!r}: cannot write: {exc.strerror or exc}"
    if error is not None:
        fail(error, 1)


def servo(
    scenario: Annotated[str, typer.Argument(help="Scenario TOML (with an optional "
                                            "\\[safety] table) or shipped name.")],
    device: Annotated[str, typer.Option("--device", help="udp://127.0.0.1:PORT, "
                                        "serial:///dev/ttyX, sim:// (real time) or "
                                        "sim://?lockstep=1 (one period per tick)")],
    rate: Annotated[float | None, typer.Option("--rate", help="Hz; default 1/period. "
                                               "Checked against a timed warm-up: a "
                                               "warning says what this machine holds.")]
    = None,
    duration: Annotated[float | None, typer.Option("--duration", help="s; default the "
                                                   "scenario's.")] = None,
    record: Annotated[Path | None, typer.Option("--record", help="CSV of every tick.")]
    = None,
    json_out: Annotated[Path | None, typer.Option("--json", help="Summary JSON (default "
                                                  "beside --record).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No live status line.")] = False,
    realtime: Annotated[bool, typer.Option("--realtime", help=_REALTIME_HELP)] = False,
    cpu: Annotated[int | None, typer.Option("--cpu", min=0, help=_CPU_HELP)] = None,
) -> None:
    """Run the scenario's coupling against a device at a fixed rate.

    The controller is the one `fuzzycoupling run` simulates for the same file. A
    file without a [safety] table runs with the default limits (0.25 s start ramp,
    30 rad/s velocity limit, 10-period watchdog), which `run` does not simulate: for a
    servo run equal to `run`, state the [safety] table. Prints "running" on stdout
    when tick 0 starts.

    Before tick 0 it times a few hundred ticks of the controller and warns on stderr
    when this machine cannot hold --rate. After the run, a note on stderr names the
    [safety] key or option that relaxes a fault that latched.
    """
    sigs = servo_signals()  # already installed by main(), before the slow imports
    from rich.console import Console

    from fuzzycoupling.coupling import SafetyError
    from fuzzycoupling.runtime import (
        ServoStatus,
        check_timing,
        device_opener,
        load_servo_scenario,
        run_servo,
    )
    from fuzzycoupling.sim import ScenarioError

    try:
        cfg = load_servo_scenario(scenario)
        eff_rate, _ = check_timing(cfg, rate, duration)
        connect = device_opener(device, cfg.scenario, period=1.0 / eff_rate)
    except (ScenarioError, SafetyError, ValueError, OSError) as exc:
        fail(exc)
    recorder = None if record is None else _open_recorder(record, cfg, eff_rate, device)
    console = Console(stderr=True)
    status = ServoStatus()
    live_stop = threading.Event()
    live_thread = None
    if not quiet and console.is_terminal:
        live_thread = threading.Thread(target=_live, args=(console, status, live_stop),
                                       daemon=True)
        live_thread.start()

    def ready() -> None:
        typer.echo(f"running {cfg.scenario.name} at {eff_rate:g} Hz")
        sys.stdout.flush()

    try:
        result = run_servo(connect, cfg, rate=rate, duration=duration, recorder=recorder,
                           stop=sigs.stop, status=status, reset=sigs.reset,
                           realtime=realtime, cpu=cpu, on_start=ready,
                           on_warning=lambda line: typer.echo(line, err=True))
    except (ValueError, OSError) as exc:
        fail(exc, 1)
    finally:
        live_stop.set()
        if live_thread is not None:
            live_thread.join(1.0)
    _finish(console, cfg, result, sigs.seen, recorder, record, json_out)


def _open_recorder(record: Path, cfg: Any, rate: float, device: str) -> Any:
    """The ``--record`` file's recorder, its header naming the run; exit 1 when it
    cannot be written."""
    from fuzzycoupling.runtime import Recorder

    try:
        return Recorder(record, {"scenario": cfg.scenario.name, "rate": rate,
                                 "device": device, "safety": cfg.safety.as_dict(),
                                 "scenario_toml": cfg.text})
    except OSError as exc:
        fail(f"--record {str(record)!r}: cannot write: {exc.strerror or exc}", 1)


def _finish(console: Any, cfg: Any, result: Any, seen: list[int], recorder: Any,
            record: Path | None, json_out: Path | None) -> None:
    """Summary table, what relaxes a fault, and JSON, then the exit code: 128 + signal,
    4 device lost, 3 a fault latched, else 1 if the JSON cannot be written."""
    from fuzzycoupling.files import write_json
    from fuzzycoupling.runtime.headroom import fault_hints

    summary = result.as_dict()
    if seen:
        summary["signal"] = signal.Signals(seen[0]).name
    if recorder is not None:
        recorder.close({"summary": summary})
        summary["records_written"] = recorder.written
        summary["records_dropped"] = recorder.dropped
        summary["recorder_error"] = recorder.error
    _summary_table(console, cfg.scenario.name, summary)
    for hint in fault_hints(result.fault, cfg.safety, result.timing.rate,
                            result.timing.missed_deadlines):
        typer.echo(f"note: {hint}", err=True)
    out = json_out if json_out is not None else (
        record.with_suffix(".json") if record is not None else None)
    unwritten = False
    if out is not None:
        try:
            write_json(out, summary, default=str)
        except OSError as exc:
            echo_error(f"{str(out)!r}: cannot write the summary: {exc.strerror or exc}")
            unwritten = True
    if seen:
        raise typer.Exit(128 + seen[0])
    if result.ended == "device lost":
        raise typer.Exit(4)
    if result.fault != "none":
        raise typer.Exit(3)
    if unwritten:
        raise typer.Exit(1)


def _live(console: Any, status: Any, stop: threading.Event) -> None:
    from rich.live import Live
    from rich.text import Text

    def line() -> Text:
        return Text(f"tick {status.tick}  rate {status.rate:8.1f} Hz  jitter max "
                    f"{status.max_jitter_us:7.1f} µs  |τ|max {status.peak_torque:.3f} N·m  "
                    f"fault {status.fault}  overruns {status.overruns}  missed "
                    f"{status.missed}  drops {status.drops}  resets {status.resets}")

    with Live(line(), console=console, refresh_per_second=4, transient=False) as live:
        while not stop.wait(0.25):
            live.update(line())


def _summary_table(console: Any, name: str, s: dict[str, Any]) -> None:
    from rich.table import Table

    t = s["timing"]
    table = Table(title=f"servo {name}: {t['rate']:g} Hz, ended: {s['ended']}")
    table.add_column("figure")
    table.add_column("value", justify="right")
    rows = [
        ("ticks", f"{t['ticks']}"), ("achieved rate (Hz)", f"{t['achieved_rate']:.2f}"),
        ("period jitter p50/p99/max (µs)",
         f"{t['jitter_p50']:.1f} / {t['jitter_p99']:.1f} / {t['jitter_max']:.1f}"),
        ("lateness p50/p99/max (µs)",
         f"{t['lateness_p50']:.1f} / {t['lateness_p99']:.1f} / {t['lateness_max']:.1f}"),
        ("work p50/p99/max (µs)",
         f"{t['work_p50']:.1f} / {t['work_p99']:.1f} / {t['work_max']:.1f}"),
        ("overruns", f"{t['overruns']}"), ("missed deadlines", f"{t['missed_deadlines']}"),
        ("largest torque (N·m)", f"{s['peak_torque']:.4f}"),
        ("clamped ticks", f"{s['clamped_ticks']}"),
        ("fault", f"{s['fault']} (tick {s['fault_tick']})"),
        ("faults reset (SIGUSR1)", f"{len(s.get('fault_resets', []))}"),
        ("realtime / cpu", f"{s['extra']['realtime']['realtime']} / "
                           f"{s['extra']['realtime']['cpu']} "
                           f"{'; '.join(s['extra']['realtime']['notes'])}"),
        ("fresh samples", f"{s['fresh_samples']}"),
        ("connect to tick 0 (ms)", f"{s['extra']['connect_to_tick0_s'] * 1e3:.1f}"),
        ("packets dropped", f"{sum(s['packet_drops'].values())} {s['packet_drops']}"),
        ("device errors", f"{s['device_errors']}"),
        ("records dropped", f"{s.get('records_dropped', 0)}"),
    ]
    for k, v in rows:
        table.add_row(k, v)
    console.print(table)


def replay(
    recording: Annotated[Path, typer.Argument(help="A servo recording (CSV).")],
    out: Annotated[Path | None, typer.Option("--out", help="PNG (default beside the "
                                             "recording).")] = None,
) -> None:
    """Plot a recording and compute the metrics of ``fuzzycoupling run``."""
    from rich.console import Console

    from fuzzycoupling.cli.metrics import metrics_table
    from fuzzycoupling.files import write_json
    from fuzzycoupling.runtime import plot_recording, read_recording, recording_to_trace
    from fuzzycoupling.sim import ScenarioError, compute_metrics

    try:
        rec = read_recording(recording)
        trace, filled = recording_to_trace(rec)
    except (OSError, ValueError, ScenarioError) as exc:
        fail(exc)
    metrics_path = recording.with_suffix(".metrics.json")
    try:
        metrics = compute_metrics(trace)
        png = plot_recording(rec, out if out is not None else recording.with_suffix(".png"))
        write_json(metrics_path, metrics.as_json())
    except (ArithmeticError, MemoryError, ValueError, OSError) as exc:
        fail(f"replay failed: {type(exc).__name__}: {exc}", 1)
    Console().print(metrics_table(metrics, f"replay of {recording.name}",
                                  f"{trace.scenario.name}, {len(rec)} ticks, "
                                  f"{filled} filled"))
    if not rec.complete:
        typer.echo("note: the recording has no footer (the run did not end cleanly)")
    typer.echo(f"wrote {png} and {metrics_path}")


def register(app: typer.Typer) -> None:
    """Add ``device serve``, ``servo`` and ``replay`` to ``app``."""
    device_app = typer.Typer(help="The simulated haptic device.", no_args_is_help=True)
    device_app.command("serve")(compiles("the device simulation")(serve))
    app.add_typer(device_app, name="device")
    app.command("servo")(compiles("the coupling")(servo))
    app.command("replay")(compiles()(replay))

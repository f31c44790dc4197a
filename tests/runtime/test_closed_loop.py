"""The servo loop against the device server over UDP loopback, and against a
pseudo-terminal serial line; fault injection.  Every process runs under a timeout."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from runtime_helpers import CLI, Server, servo, wait_handler, wait_running, write_scenario

from fuzzycoupling.runtime import COLUMNS, Recording, read_recording
from fuzzycoupling.runtime.config import load_servo_scenario
from fuzzycoupling.sim import Scenario, shipped_scenario_text, simulate


def _check_safe(rec_path: Path, torque_limit: float, watchdog: int) -> dict[str, object]:
    """Assertions every run must satisfy; returns the recording's footer summary."""
    rec = read_recording(rec_path)
    assert rec.complete, "recording has no footer"
    assert rec.footer["dropped"] == 0 and rec.footer["records"] == len(rec)
    tau = rec["torque"]
    assert np.all(np.abs(tau) <= torque_limit + 1e-12)
    # zero within the watchdog time: after `watchdog` ticks without a fresh sample
    stale = 0
    for k in range(len(rec)):
        stale = 0 if rec["fresh"][k] else stale + 1
        if stale >= watchdog or rec["fault"][k]:
            assert tau[k] == 0.0, f"torque {tau[k]} at row {k} (stale {stale})"
    summary = rec.footer["summary"]
    assert isinstance(summary, dict)
    return summary


def _placement() -> tuple[list[str], list[str]]:
    """CLI options that give the server and the servo a CPU each (when there are two)
    and run both SCHED_FIFO (they fall back to normal scheduling where refused)."""
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if len(cpus) >= 2:
        return (["--realtime", "--cpu", str(cpus[0])],
                ["--realtime", "--cpu", str(cpus[-1])])
    return ["--realtime"], ["--realtime"]


def _stall_free_prefix(rec: Recording, T: float, stall: float = 1e-3) -> int:
    """Rows before the first host stall: a tick that started more than ``stall`` s
    late, or a skipped tick (a missed deadline)."""
    late = rec["wall_t"] - rec["t"]
    k = rec["tick"].astype(int)
    bad = (late > stall) | np.concatenate([[k[0] != 0], np.diff(k) != 1])
    return int(np.argmax(bad)) if bad.any() else len(rec)


def _delay_sensitivity(sc: Scenario) -> float:
    """rad per s of extra loop delay: max |Δx_i| / Δτ of ``simulate`` with one and two
    periods more feedback delay, but at least the peak speed (a delay τ shifts a
    trajectory moving at v by v·τ)."""
    T = sc.sim.period
    base = simulate(sc)
    slope = 0.0
    for n in (1, 2):
        tr = simulate(sc.with_values(delay__feedback=sc.delay.feedback + n * T))
        slope = max(slope, float(np.max(np.abs(tr.x_i - base.x_i))) / (n * T))
    return max(slope, float(np.max(np.abs(base.v_i))))


Client = Callable[[Server, Path, Path, float, list[str]], subprocess.CompletedProcess[str]]


def _python_servo(srv: Server, scen: Path, rec_path: Path, duration: float,
                  opts: list[str]) -> subprocess.CompletedProcess[str]:
    res = servo(scen, srv.url, rec_path, "--duration", str(duration), *opts)
    assert isinstance(res, subprocess.CompletedProcess)
    return res


def _closed_loop_vs_simulation(tmp_path: Path, scen: Path, duration: float,
                               server_args: tuple[str, ...] = (),
                               attempts: int = 5,
                               client: Client = _python_servo) -> dict[str, Any]:
    """Run ``scen`` over UDP against the device server and compare with ``simulate``.

    ``client`` runs one servo loop (default ``fuzzycoupling servo``; the exported C
    loop in ``test_c_servo.py``) against the server into a recording.

    Argument for the tolerance.  The server integrates the same exact-ZOH model in
    0.1 ms sub-steps, so with ideal timing the two runs agree to rounding.  The real
    loop adds an extra loop delay τ to the scenario's feedback delay d: the sample is
    ``sample_age`` old when the command computed from it goes out (send time minus the
    sample's device timestamp, which is the physics time it describes; one clock; d of
    it is the injected delay), the tick starts ``lateness`` after its deadline, and
    the command takes effect at the first physics sub-step after it arrives, which
    the server measures per command as the latency from the command's send stamp to
    the physics time its torque first applies.  So τ_max = max(sample_age) − d +
    max(lateness) + max(command latency), all measured.  An extra delay τ moves
    the trajectory by at most S·τ, where S (rad/s) is measured on the model itself:
    ``simulate`` with one and two periods more feedback delay, and at least the peak
    speed.  τ varies from tick to tick, so we allow 3·S·τ_max, plus 2 encoder counts
    (the f32 wire format and quantization).  The recorded position is the sample the
    host used, d old, so it is compared with the simulated measurement d earlier.

    Host stalls (tens of ms on a shared 2-core VM, even for a SCHED_FIFO thread)
    make τ_max, and so the bound, large but not wrong; and after a stall the two
    trajectories differ by what the stall did.  So: the IAE over the whole run is
    always checked, against the whole run's bound times the duration; the pointwise
    check is always made on the stall-free prefix of the run (its own τ_max, at
    least 0.5 s, the step's transient), and on the whole run when it was stall-free.
    Up to ``attempts`` runs are made, stopping at the first stall-free one (or after
    three once one had a stall-free first 0.5 s); the one with the longest stall-free
    prefix is checked.
    """
    cfg = load_servo_scenario(scen)
    sc = cfg.scenario.with_values(sim__duration=duration)
    T = sc.sim.period
    d = sc.delay.feedback
    tr = simulate(sc)
    S = _delay_sensitivity(sc)
    q = sc.sensors.encoder_resolution
    n_ticks = sc.sim.n_steps
    lim = float(cfg.safety.torque_limit or 0.0)
    srv_opts, servo_opts = _placement()
    min_prefix = round(0.5 / T)
    best: tuple[int, Recording, dict[str, float], dict[int, float]] | None = None
    best_path = tmp_path / "run0.csv"
    for attempt in range(attempts):
        srv = Server(tmp_path, "--udp", "0", *srv_opts, *server_args)
        rec_path = tmp_path / f"run{attempt}.csv"
        try:
            res = client(srv, scen, rec_path, duration, servo_opts)
        finally:
            srv.stop()
        assert res.returncode == 0, res.stderr
        summary = _check_safe(rec_path, lim, cfg.safety.watchdog_periods)
        timing = summary["timing"]
        assert isinstance(timing, dict)
        stats = json.loads(srv.stats.read_text())
        # command seq -> send-to-physics latency (s); seq 1 is the client's hello, the
        # tick-k command is seq k + 2 while no tick is skipped
        latency = {int(q): ns * 1e-9 for q, ns in stats["command_latency"]}
        rec = read_recording(rec_path)
        prefix = _stall_free_prefix(rec, T)
        if best is None or prefix > best[0]:
            best = (prefix, rec, timing, latency)
            best_path = rec_path
        if prefix == len(rec) == n_ticks:
            break
        if attempt >= 2 and best[0] >= min_prefix:
            break
    assert best is not None
    prefix, rec, timing, latency = best
    k = rec["tick"].astype(int)
    assert len(rec) >= 0.5 * n_ticks, "fewer than half the ticks ran"

    lat_all = max(latency.values())

    def bound(rows: slice, cmd_latency: float) -> tuple[float, float]:
        late = rec["wall_t"][rows] - rec["t"][rows]
        tau = float(np.max(rec["sample_age"][rows]) - d + max(float(np.max(late)), 0.0)
                    + max(cmd_latency, 0.0))
        return 3.0 * S * tau + 2 * q, tau

    tol, tau = bound(slice(None), lat_all)
    # the recording holds the position the host saw, d old: compare it with the
    # simulated measurement d earlier (the simulator's delayed feedback)
    n_d = round(d / T)
    x_seen = tr.x_i_measured[np.maximum(k - n_d, 0)]
    iae_rt = float(np.sum(np.abs(rec["x_r"] - rec["x_i"]))) * T
    iae_sim = float(np.sum(np.abs(tr.x_r[k] - x_seen))) * T
    assert abs(iae_rt - iae_sim) <= tol * duration, (iae_rt, iae_sim, tol, timing)
    err = np.abs(rec["x_i"] - x_seen)
    if prefix >= min_prefix:
        # the prefix's own commands (ticks 0 .. prefix-1: seqs 2 .. prefix+1)
        p_lat = max(latency.get(j + 2, lat_all) for j in range(prefix))
        ptol, ptau = bound(slice(0, prefix), p_lat)
        e = float(err[:prefix].max())
        assert e <= ptol, f"max |Δx| {e:.3g} rad > {ptol:.3g} over the first {prefix} ticks " \
                          f"(τ={ptau:.3g} s)"
    full = prefix == len(rec) == n_ticks
    if full:
        assert float(err.max()) <= tol, f"max |Δx| {err.max():.3g} rad > {tol:.3g} (τ={tau:.3g})"
    # evidence for the report (pytest -s shows it)
    print(f"closed loop vs simulate: stall-free prefix {prefix}/{len(rec)} ticks, "
          f"pointwise over the whole run: {full}, attempts {attempt + 1}, tol {tol:.3g} rad "
          f"(τ={tau * 1e3:.3g} ms), max |Δx| {err.max():.3g} rad, IAE {iae_rt:.4g} vs "
          f"{iae_sim:.4g}; prefix tol {ptol if prefix >= min_prefix else math.nan:.3g} "
          f"rad, max |Δx| {float(err[:prefix].max()):.3g} rad, τ "
          f"{ptau * 1e3 if prefix >= min_prefix else math.nan:.3g} ms, command latency "
          f"max {lat_all * 1e3:.3g} ms")
    return {"prefix": prefix, "rows": len(rec), "full": float(full), "tol": tol,
            "iae_rt": iae_rt, "iae_sim": iae_sim, "recording": str(best_path)}


def test_udp_closed_loop_matches_offline_simulation(tmp_path: Path) -> None:
    """The fuzzy coupling on the paper's step (exp. 1, no delay), 2 s at 1 kHz over UDP,
    against ``simulate`` of the same scenario (see :func:`_closed_loop_vs_simulation`)."""
    scen = write_scenario(tmp_path, torque_limit=2.8, ramp_time=0.0, watchdog=1000,
                          device_timeout=2.0)
    _closed_loop_vs_simulation(tmp_path, scen, 2.0)


def test_udp_closed_loop_with_feedback_delay_matches_simulation(tmp_path: Path) -> None:
    """The paper's experiment 2: a 0.1 s feedback delay injected by the server
    (``--delay 0.1``) against ``simulate`` of the scenario with ``[delay] feedback =
    0.1``; 3 s at 1 kHz (the delayed loop overshoots to 2.35 rad and swings back)."""
    scen = tmp_path / "exp2.toml"
    scen.write_text(shipped_scenario_text("paper_exp2_fuzzy") + "\n[safety]\ntorque_limit = 2.8\n"
                    "ramp_time = 0.0\nwatchdog_periods = 1000\ndevice_timeout = 2.0\n",
                    encoding="utf-8")
    assert load_servo_scenario(scen).scenario.delay.feedback == 0.1
    _closed_loop_vs_simulation(tmp_path, scen, 3.0, ("--delay", "0.1"))


def test_udp_closed_loop_calibrated_scenario_matches_simulation(tmp_path: Path) -> None:
    """A calibrated scenario (actuator gain 0.294, Coulomb friction 0.08 N·m): the
    servo must apply the gain exactly as ``run`` does.  The server simulates the same
    file's device (``--scenario``)."""
    scen = tmp_path / "calibrated.toml"
    scen.write_text(shipped_scenario_text("reproduce_exp1_adaptive")
                    + "\n[safety]\nramp_time = 0.0\nwatchdog_periods = 1000\n"
                    "device_timeout = 2.0\n", encoding="utf-8")
    assert load_servo_scenario(scen).scenario.device.actuator_gain != 1.0
    _closed_loop_vs_simulation(tmp_path, scen, 2.0, ("--scenario", str(scen)))


def _servo_with(tmp_path: Path, *server_args: str, watchdog: int = 10,
                device_timeout: float = 0.5, duration: float = 2.5,
                ) -> tuple[subprocess.CompletedProcess[str], dict[str, object], Server]:
    scen = write_scenario(tmp_path, torque_limit=1.0, watchdog=watchdog,
                          device_timeout=device_timeout)
    srv = Server(tmp_path, "--udp", "0", *server_args)
    rec = tmp_path / "run.csv"
    try:
        res = servo(scen, srv.url, rec, "--duration", str(duration))
    finally:
        srv.stop()
    assert isinstance(res, subprocess.CompletedProcess)
    assert "Traceback" not in res.stderr, res.stderr
    return res, _check_safe(rec, 1.0, watchdog), srv


def test_packet_loss_ten_percent(tmp_path: Path) -> None:
    res, summary, _ = _servo_with(tmp_path, "--loss", "0.1")
    # a watchdog fault is allowed only as the machine's doing (10 % loss of a 10 kHz
    # stream leaves ~9 fresh samples per tick)
    assert res.returncode in (0, 3), res.stderr
    assert summary["fresh_samples"] > 1000


def test_delay_spike_trips_the_watchdog(tmp_path: Path) -> None:
    # from the 1000th command received: tick 998, 1 s into the run
    res, summary, _ = _servo_with(tmp_path, "--spike-at-command", "1000",
                                  "--spike-duration", "0.05")
    assert res.returncode == 3, res.stderr
    assert "WATCHDOG" in str(summary["fault"])


@pytest.mark.parametrize("command", [1, 5, 500])
def test_nan_force_sample_faults(tmp_path: Path, command: int) -> None:
    """A NaN force sample sent right after the n-th command the server receives: the
    1st is the hello on connect (the NaN arrives before tick 0, in the first sample
    or what the drain discards), the 5th is tick 3's, the 500th tick 498's.  Each
    latches SAMPLE_NOT_FINITE, in every run, however slow the host."""
    res, summary, _ = _servo_with(tmp_path, "--nan-at-command", str(command),
                                  watchdog=1000, device_timeout=2.0, duration=1.0)
    assert res.returncode == 3, res.stderr
    assert "SAMPLE_NOT_FINITE" in str(summary["fault"])
    tick = summary["fault_tick"]
    assert isinstance(tick, int)
    if command == 1:
        assert tick == 0 and "before tick 0" in str(summary["extra"])
    else:
        # the NaN goes out after command n (tick n − 2) and reaches a later tick
        assert tick >= command - 2


def test_garbage_flood_is_dropped(tmp_path: Path) -> None:
    res, summary, _ = _servo_with(tmp_path, "--garbage-rate", "20000")
    assert res.returncode in (0, 3), res.stderr
    drops = summary["packet_drops"]
    assert isinstance(drops, dict) and sum(drops.values()) > 1000
    assert "NOT_FINITE" not in str(summary["fault"])


def test_device_killed_mid_run(tmp_path: Path) -> None:
    scen = write_scenario(tmp_path, torque_limit=1.0, device_timeout=0.5)
    srv = Server(tmp_path, "--udp", "0")
    rec = tmp_path / "run.csv"
    proc = servo(scen, srv.url, rec, "--duration", "5", popen=True)
    assert isinstance(proc, subprocess.Popen)
    wait_running(proc)  # the loop runs: pull the device away
    srv.proc.kill()
    srv.stop()  # reaps it and closes its pipes
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err, err
    assert proc.returncode == 4, err
    summary = _check_safe(rec, 1.0, 10)
    assert summary["ended"] == "device lost"


def test_sigterm_to_servo_sends_zero_torque(tmp_path: Path) -> None:
    scen = write_scenario(tmp_path, torque_limit=1.0)
    srv = Server(tmp_path, "--udp", "0", "--command-timeout", "0")
    rec = tmp_path / "run.csv"
    proc = servo(scen, srv.url, rec, "--duration", "8", popen=True)
    assert isinstance(proc, subprocess.Popen)
    wait_running(proc)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    srv.stop()
    assert "Traceback" not in err, err
    assert proc.returncode == 128 + signal.SIGTERM, err
    summary = _check_safe(rec, 1.0, 10)
    assert summary["ended"] == "stopped" and "ESTOP" in str(summary["fault"])
    stats = json.loads(srv.stats.read_text())
    assert stats["estop_received"] and stats["last_torque"] == 0.0


def test_sigterm_during_start_up_exits_cleanly(tmp_path: Path) -> None:
    """SIGTERM as soon as the servo can catch it (its handler is installed before the
    slow imports and numba cache loads): no traceback, exit 128 + 15, and the device
    still gets the E-stop's zero command."""
    scen = write_scenario(tmp_path, torque_limit=1.0)
    srv = Server(tmp_path, "--udp", "0", "--command-timeout", "0")
    proc = servo(scen, srv.url, tmp_path / "run.csv", "--duration", "8", popen=True)
    assert isinstance(proc, subprocess.Popen)
    wait_handler(proc.pid, signal.SIGTERM)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    srv.stop()
    assert "Traceback" not in err, err
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert not out.startswith("running")  # tick 0 never ran
    stats = json.loads(srv.stats.read_text())
    assert stats["estop_received"] and stats["last_torque"] == 0.0


def test_serial_device_over_pseudo_terminal(tmp_path: Path) -> None:
    """The server creates the pty pair (os.openpty) and serves on its master end; the
    servo's SerialDevice (pyserial) opens the slave end."""
    scen = write_scenario(tmp_path, torque_limit=1.0, watchdog=20)
    srv = Server(tmp_path, "--serial", "pty", "--sample-rate", "2000")
    rec = tmp_path / "run.csv"
    try:
        res = servo(scen, f"serial://{srv.address}", rec, "--duration", "1.5")
    finally:
        srv.stop()
    assert isinstance(res, subprocess.CompletedProcess)
    assert "Traceback" not in res.stderr, res.stderr
    assert res.returncode in (0, 3), res.stderr
    summary = _check_safe(rec, 1.0, 20)
    assert summary["fresh_samples"] > 500
    r = read_recording(rec)
    # the link moved toward the 1.744 rad step (its peak, not its last value: a host
    # stall of > 20 ms latches the watchdog, and with zero torque the link coasts on,
    # possibly back past the start: J / b = 2.4 s)
    assert float(np.max(r["x_i"])) > 0.5


def test_replay_computes_metrics_and_plots(tmp_path: Path) -> None:
    scen = write_scenario(tmp_path, torque_limit=2.8, ramp_time=0.0, watchdog=1000,
                          device_timeout=2.0)
    rec = tmp_path / "run.csv"
    res = subprocess.run([*CLI, "servo", str(scen), "--device", "sim://", "--record",
                          str(rec), "--duration", "1", "--quiet"], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    out = subprocess.run([*CLI, "replay", str(rec)], capture_output=True, text=True,
                         timeout=60, env={**os.environ, "COLUMNS": "200"})
    assert out.returncode == 0, out.stderr
    assert "iae" in out.stdout
    assert rec.with_suffix(".png").stat().st_size > 1000
    metrics = json.loads(rec.with_suffix(".metrics.json").read_text())
    assert math.isfinite(metrics["iae"]) and metrics["iae"] > 0


def test_server_refuses_remote_bind(tmp_path: Path) -> None:
    res = subprocess.run([*CLI, "device", "serve", "--udp", "0", "--host", "0.0.0.0",
                          "--duration", "1"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "--allow-remote" in res.stderr


def _rows_with_fault(path: Path) -> bool:
    """Whether the recording written so far has a row with a latched fault."""
    if not path.exists():
        return False
    col = list(COLUMNS).index("fault")
    for line in path.read_text(encoding="utf-8").splitlines():
        if line and not line.startswith("#") and not line.startswith("tick"):
            cells = line.split(",")
            if len(cells) == len(COLUMNS) and float(cells[col]) != 0.0:
                return True
    return False


def test_sigusr1_resets_a_latched_fault(tmp_path: Path) -> None:
    """A NaN force sample (after the 500th command: tick 498) latches
    SAMPLE_NOT_FINITE; SIGUSR1 resets it while the servo runs and the torque ramps up
    from zero again over ramp_time.  The watchdog is set loose so that a host stall
    cannot latch a second fault."""
    ramp = 0.2
    scen = write_scenario(tmp_path, torque_limit=1.0, ramp_time=ramp, watchdog=1000,
                          device_timeout=2.0)
    srv = Server(tmp_path, "--udp", "0", "--nan-at-command", "500")
    rec_path = tmp_path / "run.csv"
    proc = servo(scen, srv.url, rec_path, "--duration", "4", popen=True)
    assert isinstance(proc, subprocess.Popen)
    try:
        wait_running(proc)
        # the recorder flushes every 0.25 s: wait (bounded) until the fault shows
        deadline = time.monotonic() + 30.0
        while not (seen := _rows_with_fault(rec_path)) and proc.poll() is None:
            assert time.monotonic() < deadline, "no fault latched within 30 s"
            time.sleep(0.05)  # polling the recording, not ordering events
        if seen:
            proc.send_signal(signal.SIGUSR1)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        srv.stop()
    assert seen, "the NaN sample never latched a fault"
    assert "Traceback" not in err, err
    assert proc.returncode == 0, err
    summary = _check_safe(rec_path, 1.0, 1000)
    assert summary["fault"] == "none"
    resets = summary["fault_resets"]
    assert isinstance(resets, list) and len(resets) == 1
    assert resets[0]["fault"] == "SAMPLE_NOT_FINITE"
    rec = read_recording(rec_path)
    k = rec["tick"].astype(int)
    r = int(resets[0]["tick"])
    faulted = rec["fault"] != 0
    assert faulted.any() and not faulted[k >= r].any()
    assert np.all(rec["torque"][faulted] == 0.0)
    after = k >= r
    t_after = rec["t"][after] - r * 1e-3
    tau = rec["torque"][after]
    assert tau[0] == 0.0
    # re-ramped: the coupling output scaled by (t − t_reset) / ramp_time, then clamped
    ramped = np.abs(rec["f_i"][after]) * np.minimum(1.0, t_after / ramp)
    assert np.all(np.abs(tau) <= np.minimum(ramped, 1.0) + 1e-9)
    assert np.any(tau != 0.0), "no torque after the reset"

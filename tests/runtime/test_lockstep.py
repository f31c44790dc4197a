"""``servo`` runs exactly what ``run`` simulates: the lockstep device, in-process and
through the CLI, and the start-up checks of the servo loop."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from runtime_helpers import CLI

from fuzzycoupling.runtime import (
    LockstepDevice,
    Recorder,
    Recording,
    Sample,
    ServoResult,
    load_servo_scenario,
    open_device,
    read_recording,
    recording_to_trace,
    run_servo,
)
from fuzzycoupling.sim import (
    compute_metrics,
    load_scenario,
    scenario_names,
    shipped_scenario_text,
    simulate,
)

SAFETY = "\n[safety]\nramp_time = 0.25\n"


def _file(tmp_path: Path, name: str, safety: str = SAFETY) -> Path:
    p = tmp_path / f"{name}.toml"
    p.write_text(shipped_scenario_text(name) + safety, encoding="utf-8")
    return p


def _recorded(tmp_path: Path, scen: Path, url: str = "sim://?lockstep=1"
              ) -> tuple[Recording, ServoResult]:
    cfg = load_servo_scenario(scen)
    rec = Recorder(tmp_path / "rec.csv", {"scenario": cfg.scenario.name,
                                          "scenario_toml": cfg.text})
    res = run_servo(open_device(url, cfg.scenario), cfg, recorder=rec)
    rec.close({"summary": res.as_dict()})
    return read_recording(tmp_path / "rec.csv"), res


@pytest.mark.parametrize("name", scenario_names())
def test_lockstep_servo_equals_run_pointwise(tmp_path: Path, name: str) -> None:
    """Every shipped scenario with a ``[safety]`` table (the servo's default limits,
    so the 0.25 s ramp and the 30 rad/s velocity limit are in both): the recorded
    position, coupling output and
    command equal the simulation's to 1e-9 rad / N·m (the recording's own print
    precision is 17 digits, so this is rounding, and in practice 0)."""
    scen = _file(tmp_path, name)
    sc = load_scenario(scen)
    tr = simulate(sc)
    rec, res = _recorded(tmp_path, scen)
    # a baseline that goes unstable (Adams-Hannaford with a delay) latches OVERSPEED:
    # the simulated safety layer latches at the same tick, so the runs still agree
    assert res.ended == "duration"
    T = sc.sim.period
    fb, comp = sc.delay.samples(T)
    k = rec["tick"].astype(int)
    assert np.array_equal(k, np.arange(sc.sim.n_steps))
    # the sample the servo used at tick k is the encoder of tick k − fb (0 before)
    x_seen = np.where(k >= fb, tr.x_i_measured[np.maximum(k - fb, 0)], 0.0)
    assert np.max(np.abs(rec["x_i"] - x_seen)) <= 1e-9
    assert np.max(np.abs(rec["f_i"] - tr.f_i[k])) <= 1e-9
    # the servo records the command it sends; the motor gets it comp ticks later
    sent = np.concatenate([np.zeros(comp), rec["torque"]])[:k.size]
    assert np.max(np.abs(sent - tr.torque[k])) <= 1e-9


@pytest.mark.parametrize("name", ["reproduce_exp1_adaptive", "reproduce_exp1_constant"])
def test_lockstep_iae_matches_run(tmp_path: Path, name: str) -> None:
    """The calibrated scenarios (actuator gain 0.294) through ``servo``: IAE of the
    replayed recording within 0.1 % of ``run`` (the recording has ticks 0..n−1, the
    trace also tick n: that last sample is the only difference)."""
    scen = _file(tmp_path, name, "\n[safety]\nramp_time = 0.0\n")
    m_run = compute_metrics(simulate(load_scenario(scen)))
    rec, _ = _recorded(tmp_path, scen)
    trace, _ = recording_to_trace(rec)
    assert compute_metrics(trace).iae == pytest.approx(m_run.iae, rel=1e-3)


def test_lockstep_through_the_cli(tmp_path: Path) -> None:
    scen = _file(tmp_path, "paper_exp2_fuzzy")
    rec = tmp_path / "cli.csv"
    res = subprocess.run([*CLI, "servo", str(scen), "--device", "sim://?lockstep=1",
                          "--record", str(rec), "--duration", "1", "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("running paper_exp2_fuzzy at 1000 Hz")
    summary = json.loads(rec.with_suffix(".json").read_text())
    assert summary["extra"]["lockstep"] is True
    r = read_recording(rec)
    tr = simulate(load_scenario(scen).with_values(sim__duration=1.0))
    fb = 100
    k = r["tick"].astype(int)
    x_seen = np.where(k >= fb, tr.x_i_measured[np.maximum(k - fb, 0)], 0.0)
    assert np.max(np.abs(r["x_i"] - x_seen)) <= 1e-9


def test_lockstep_option_is_checked() -> None:
    sc = load_scenario("paper_exp1_pid")
    with pytest.raises(ValueError, match=r"^device 'sim://\?lockstep=yes' lockstep = 'yes': must "
                                         r"be 0 or 1$"):
        open_device("sim://?lockstep=yes", sc)
    with pytest.raises(ValueError, match=r"^device 'sim://\?speed=2' option = 'speed': must be "
                                         r"one of "
                       r"\['lockstep', 'rate'\]$"):
        open_device("sim://?speed=2", sc)
    with pytest.raises(ValueError, match=r"^device 'sim://\?rate=fast' rate = 'fast': must be a "
                                         r"number >= 1000 \(Hz\)$"):
        open_device("sim://?rate=fast", sc)
    assert isinstance(open_device("sim://?lockstep=1", sc), LockstepDevice)


class _NaNFirst:
    """A device whose samples before tick 0 include a NaN: the ``n``-th read returns
    it, later reads a finite sample (as a bridge whose NaN is superseded)."""

    lockstep = True

    def __init__(self, nan_read: int) -> None:
        self.reads = 0
        self.nan_read = nan_read
        self.writes: list[float] = []

    def read(self) -> Sample:
        self.reads += 1
        f = float("nan") if self.reads == self.nan_read else 0.0
        return Sample(self.reads, self.reads * 1_000_000, 0.0, f)

    def write(self, torque: float, flags: int = 0) -> None:
        self.writes.append(torque)

    def close(self) -> None:
        pass


@pytest.mark.parametrize(("nan_read", "where"), [(1, "first sample"), (2, "drain")])
def test_non_finite_sample_before_tick0_latches(nan_read: int, where: str) -> None:
    """The first sample and the drained one are checked like every tick's: a NaN in
    either latches SAMPLE_NOT_FINITE at tick 0, and no torque is ever sent."""
    cfg = load_servo_scenario("paper_exp1_pid")
    dev = _NaNFirst(nan_read)
    res = run_servo(dev, cfg, duration=0.05)
    assert res.fault == "SAMPLE_NOT_FINITE" and res.fault_tick == 0
    assert where in res.extra["startup_fault"]
    assert all(t == 0.0 for t in dev.writes)


def test_servo_connects_after_set_up() -> None:
    """Given a callable, run_servo connects after building the controller: the
    connect-to-tick-0 time is reported, and the device it opened is closed."""
    cfg = load_servo_scenario("paper_exp1_pid")
    opened: list[LockstepDevice] = []

    def connect() -> LockstepDevice:
        dev = LockstepDevice(cfg.scenario)
        opened.append(dev)
        return dev

    res = run_servo(connect, cfg, duration=0.1)
    assert len(opened) == 1 and res.ended == "duration"
    assert 0.0 < res.extra["connect_to_tick0_s"] < 5.0

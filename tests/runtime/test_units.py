"""Safety layer, recorder, virtual environment and scenario loading, in-process."""

from __future__ import annotations

import io
import math
import threading
from pathlib import Path

import numpy as np
import pytest

import fuzzycoupling.runtime as rt
from fuzzycoupling.coupling import Fault, SafetyError, SafetyLimits, parse_safety
from fuzzycoupling.models import VirtualEnvironment
from fuzzycoupling.runtime import (
    Recorder,
    SafetyLayer,
    Sample,
    load_servo_scenario,
    read_recording,
)
from fuzzycoupling.sim import load_scenario, simulate


def test_all_lists_public_names() -> None:
    assert sorted(rt.__all__) == sorted(n for n in dir(rt) if not n.startswith("_")
                                        and n not in {"config", "device", "packet",
                                                      "headroom", "physics", "recording",
                                                      "replay", "safety", "scheduler", "link",
                                                      "server", "servo"})


class Echo:
    """A coupling returning a fixed value (to drive the layer)."""

    def __init__(self, value: float) -> None:
        self.value = value
        self.resets = 0

    T = 1e-3
    components = None
    fault = False

    def reset(self) -> None:
        self.resets += 1

    def step(self, a: float, b: float, /) -> float:
        return self.value


def _s(seq: int, x: float = 0.0, f: float = 0.0, t_ms: float | None = None) -> Sample:
    return Sample(seq, round((seq if t_ms is None else t_ms) * 1e6), x, f)


def _layer(value: float, **kw: float) -> SafetyLayer:
    lim = SafetyLimits(**{"torque_limit": 1.0, "ramp_time": 0.0, **kw})  # type: ignore[arg-type]
    return SafetyLayer(Echo(value), lim)


def test_clamp_and_ramp() -> None:
    s = _layer(5.0)
    assert s.command(0, 0.0, 0.0, _s(1), True) == 1.0
    assert s.clamped_ticks == 1
    r = _layer(0.5, ramp_time=0.1)
    out = [r.command(k, k * 1e-3, 0.0, _s(k + 1), True) for k in range(200)]
    assert out[0] == 0.0 and out[50] == pytest.approx(0.25) and out[150] == 0.5


def test_watchdog_latches_and_needs_reset() -> None:
    s = _layer(0.5, watchdog_periods=3)
    s.command(0, 0.0, 0.0, _s(1), True)
    outs = [s.command(k, 0.0, 0.0, _s(1), False) for k in range(1, 4)]
    assert outs[:2] == [0.5, 0.5] and outs[2] == 0.0 and s.fault == Fault.WATCHDOG
    # fresh samples again: still latched
    assert s.command(5, 0.0, 0.0, _s(2), True) == 0.0
    s.reset()
    assert s.command(6, 0.0, 0.0, _s(3), True) == 0.5


@pytest.mark.parametrize("x, f", [(math.nan, 0.0), (0.0, math.inf), (0.0, math.nan)])
def test_non_finite_sample(x: float, f: float) -> None:
    s = _layer(0.5)
    assert s.command(0, 0.0, 0.0, _s(1, x, f), True) == 0.0
    assert Fault.SAMPLE_NOT_FINITE in s.fault


def test_non_finite_output() -> None:
    s = _layer(math.nan)
    assert s.command(0, 0.0, 0.0, _s(1), True) == 0.0
    assert Fault.OUTPUT_NOT_FINITE in s.fault


def test_overspeed_brakes_with_damping() -> None:
    s = _layer(0.5, velocity_limit=10.0, brake_damping=0.05)
    s.command(0, 0.0, 0.0, _s(1, 0.0, t_ms=0.0), True)
    tau = s.command(1, 1e-3, 0.0, _s(2, 0.02, t_ms=1.0), True)  # 20 rad/s
    assert s.fault == Fault.OVERSPEED and tau == pytest.approx(-0.05 * 20.0)


def test_safety_table_validation(tmp_path: Path) -> None:
    assert parse_safety({"torque_limit": 2}).torque_limit == 2.0
    with pytest.raises(SafetyError, match="unknown key 'torque'"):
        parse_safety({"torque": 1.0})
    with pytest.raises(SafetyError, match="watchdog_periods"):
        parse_safety({"watchdog_periods": 0})
    p = tmp_path / "s.toml"
    p.write_text('[coupling]\ntype = "pid"\n[safety]\nramp_time = 0.5\n', encoding="utf-8")
    cfg = load_servo_scenario(p)
    assert cfg.safety.ramp_time == 0.5 and cfg.safety.torque_limit == 2.8
    assert cfg.scenario.coupling.type == "pid"


class Stalled(io.StringIO):
    """A sink whose writes block until released: a stalled disk."""

    def __init__(self) -> None:
        super().__init__()
        self.release = threading.Event()

    def write(self, s: str) -> int:
        self.release.wait(10.0)
        return super().write(s)


def test_recorder_never_blocks_and_counts_drops() -> None:
    sink = Stalled()
    rec = Recorder(None, {"scenario": "x"}, max_queue=100, sink=sink)
    row = tuple(float(i) for i in range(len(rt.COLUMNS)))
    done = threading.Event()

    def pusher() -> None:
        for _ in range(10_000):
            rec.push(row)
        done.set()

    threading.Thread(target=pusher, daemon=True).start()
    assert done.wait(5.0), "push blocked on a stalled sink"
    assert rec.dropped >= 10_000 - 100 - 512
    sink.release.set()
    rec.close(timeout=10.0)
    assert rec.written + rec.dropped == 10_000


def test_recorder_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "r.csv"
    rec = Recorder(path, {"scenario": "x", "rate": 1000.0})
    rows = [tuple(float(k * 100 + i) for i in range(len(rt.COLUMNS))) for k in range(1000)]
    for r in rows:
        rec.push(r)
    rec.close({"summary": {"a": 1}})
    back = read_recording(path)
    assert back.complete and len(back) == 1000 and back.header["rate"] == 1000.0
    assert back.footer["summary"] == {"a": 1}
    np.testing.assert_array_equal(back["x_r"], [r[6] for r in rows])


@pytest.mark.parametrize("env", ["wall", "free_mass", "delayed_wall"])
def test_virtual_environment_matches_simulator(env: str) -> None:
    """Driven by the simulated f_h, the per-tick VE reproduces the simulator's x_r."""
    sc = load_scenario("paper_exp1_pid")
    table = {"wall": {"position": 0.5}, "free_mass": {"initial_velocity": 1.0},
             "delayed_wall": {"position": 0.5, "delay": 0.005}}[env]
    from fuzzycoupling.models import DelayedWall, FreeMass, Wall
    cls = {"wall": Wall, "free_mass": FreeMass, "delayed_wall": DelayedWall}[env]
    sc = sc.replace(environment=cls(**table)).with_values(sim__duration=1.0)
    tr = simulate(sc)
    ve = VirtualEnvironment(sc.environment, sc.sim.period)
    xr = []
    for k in range(tr.t.size):
        xr.append(ve.reference(k))
        ve.advance(float(tr.f_r[k]))
    np.testing.assert_allclose(xr, tr.x_r, rtol=1e-12, atol=1e-12)


def test_reset_re_ramps_from_zero() -> None:
    s = _layer(0.5, ramp_time=0.1)
    for k in range(150):
        s.command(k, k * 1e-3, 0.0, _s(k + 1), True)
    s.latch(Fault.OUTPUT_NOT_FINITE, 150)
    assert s.command(151, 0.151, 0.0, _s(152), True) == 0.0
    s.reset()
    out = [s.command(k, k * 1e-3, 0.0, _s(k + 1), True) for k in range(200, 400)]
    assert out[0] == 0.0 and out[50] == pytest.approx(0.25) and out[150] == 0.5


class _NanOnce:
    """A SimulatedDevice whose ``nan_read``-th read is a NaN force sample, and which
    requests a fault reset (as SIGUSR1 would) at its ``reset_read``-th read."""

    def __init__(self, dev: rt.SimulatedDevice, reset: threading.Event,
                 nan_read: int, reset_read: int) -> None:
        self.dev, self.reset = dev, reset
        self.n, self.nan_read, self.reset_read = 0, nan_read, reset_read

    def read(self) -> Sample | None:
        self.n += 1
        s = self.dev.read()
        if self.n == self.reset_read:
            self.reset.set()
        if s is not None and self.n == self.nan_read:
            return Sample(s.seq + 10**6, s.timestamp_ns, s.position, math.nan)
        return s

    def write(self, torque: float, flags: int = 0) -> None:
        self.dev.write(torque, flags)

    def close(self) -> None:
        self.dev.close()


def test_run_servo_reset_event_clears_fault(tmp_path: Path) -> None:
    text = ('[sim]\nduration = 1.5\n[environment]\ntype = "step"\namplitude = 1.0\n'
            '[safety]\nramp_time = 0.1\nwatchdog_periods = 100000\ndevice_timeout = 5.0\n')
    cfg = rt.parse_servo_scenario(text)
    reset = threading.Event()
    dev = _NanOnce(rt.SimulatedDevice(cfg.scenario), reset, 300, 500)
    rec = Recorder(tmp_path / "r.csv", {"scenario_toml": text, "rate": 1000.0})
    try:
        res = rt.run_servo(dev, cfg, rate=1000.0, duration=1.5, recorder=rec, reset=reset)
    finally:
        rec.close()
    assert res.fault == "none" and len(res.fault_resets) == 1
    assert res.fault_resets[0]["fault"] == "SAMPLE_NOT_FINITE"
    back = read_recording(tmp_path / "r.csv")
    r = res.fault_resets[0]["tick"]
    k = back["tick"].astype(int)
    assert (back["fault"][k < r] != 0).any() and not (back["fault"][k >= r] != 0).any()
    tau = back["torque"][k >= r]
    t = back["t"][k >= r] - r * 1e-3
    lim = cfg.safety.torque_limit
    ramped = np.abs(back["f_i"][k >= r]) * np.minimum(1.0, t / 0.1)
    assert tau[0] == 0.0 and np.all(np.abs(tau) <= np.minimum(ramped, lim) + 1e-9)
    assert np.any(tau != 0.0)

"""The servo's start-up check of the rate (a timed warm-up of its tick) and the notes
that name what relaxes a fault.  The cost of a tick is injected: nothing here depends
on how fast this machine is."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.coupling import Fault, SafetyLimits
from fuzzycoupling.runtime import (
    TickCost,
    device_opener,
    fault_hints,
    load_servo_scenario,
    measure_tick,
    rate_warning,
    run_servo,
)
from fuzzycoupling.runtime import servo as servo_module

LIMITS = SafetyLimits()
#: a tick whose work takes 400 µs at the 99th percentile: 1.6 ms per period, 625 Hz
SLOW = TickCost(work_p50=300e-6, work_p99=400e-6, sleep_overshoot=60e-6, spin=250e-6)


def test_a_slow_tick_warns_with_the_rate_it_holds() -> None:
    assert SLOW.holdable_rate() == pytest.approx(625.0)
    text = rate_warning(SLOW, 1000.0, LIMITS)
    assert text is not None
    assert text.startswith("warning: this machine holds about 625 Hz of this tick")
    assert "--rate 1000 will miss deadlines; try --rate 500" in text
    assert "[safety] watchdog_periods (now 10)" in text
    assert rate_warning(SLOW, 600.0, LIMITS) is None
    fast = TickCost(work_p50=100e-6, work_p99=145e-6, sleep_overshoot=0.0, spin=250e-6)
    assert "holds about 1720 Hz" in (rate_warning(fast, 8000.0, LIMITS) or "")


def test_a_sleep_that_overshoots_the_spin_counts() -> None:
    late = TickCost(work_p50=10e-6, work_p99=20e-6, sleep_overshoot=1250e-6, spin=250e-6)
    assert late.needed_period() == pytest.approx(4 * (20e-6 + 1e-3))
    assert TickCost(0.0, 0.0, 0.0, 250e-6).holdable_rate() == math.inf


def test_the_warning_comes_before_tick_0() -> None:
    cfg = load_servo_scenario("paper_exp1_pid")
    events: list[str] = []
    connect = device_opener("sim://", cfg.scenario, period=1e-3)
    run_servo(connect, cfg, rate=1000.0, duration=0.005, tick_cost=SLOW,
              on_warning=lambda line: events.append(line),
              on_start=lambda: events.append("tick 0"))
    assert len(events) == 2 and events[0].startswith("warning: this machine holds about")
    assert events[1] == "tick 0"


def test_no_warning_in_lockstep_or_when_the_rate_is_held() -> None:
    cfg = load_servo_scenario("paper_exp1_pid")
    seen: list[str] = []
    lock = device_opener("sim://?lockstep=1", cfg.scenario, period=1e-3)
    run_servo(lock, cfg, rate=1000.0, duration=0.005, tick_cost=SLOW, on_warning=seen.append)
    fast = TickCost(work_p50=5e-6, work_p99=10e-6, sleep_overshoot=0.0, spin=250e-6)
    real = device_opener("sim://", cfg.scenario, period=1e-3)
    r = run_servo(real, cfg, rate=1000.0, duration=0.005, tick_cost=fast,
                  on_warning=seen.append)
    assert seen == []
    assert r.extra["tick_cost"]["work_p99"] == 10e-6


def test_measure_tick_times_the_real_tick() -> None:
    cfg = load_servo_scenario("paper_exp1_fuzzy")
    loop = servo_module._prepare(cfg, 1000.0, 0.01, None, None, None, None)
    before = loop.coupling.state.copy()
    cost = measure_tick(loop, ticks=50, sleeps=2)
    assert cost.ticks == 50
    assert 0 < cost.work_p50 <= cost.work_p99 < 1.0
    assert cost.sleep_overshoot >= 0 and cost.spin == pytest.approx(250e-6)
    assert (loop.coupling.state == before).all()  # the coupling was reset


def test_servo_cli_prints_the_warning_on_stderr(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(servo_module, "measure_tick", lambda loop: SLOW)
    r = CliRunner().invoke(app, ["servo", "paper_exp1_pid", "--device", "sim://",
                                 "--rate", "1000", "--duration", "0.005", "--quiet"])
    assert r.exit_code == 0, r.output
    assert "warning: this machine holds about 625 Hz" in r.stderr
    assert "try --rate 500" in r.stderr


def test_fault_notes_name_the_safety_key_and_the_option() -> None:
    watchdog = " ".join(fault_hints("WATCHDOG", LIMITS, 1000.0))
    assert "[safety] watchdog_periods = 10" in watchdog and "--rate" in watchdog
    missed = " ".join(fault_hints(Fault.NONE, LIMITS, 1000.0, missed_deadlines=3))
    assert "3 missed deadlines at --rate 1000" in missed
    assert "--realtime" in missed and "[safety] watchdog_periods" in missed
    both = fault_hints(Fault.DEVICE_LOST | Fault.OVERSPEED, LIMITS, 1000.0)
    assert "[safety] device_timeout = 1 s" in both[0]
    assert "[safety] velocity_limit = 30 rad/s" in both[1]
    assert fault_hints("none", LIMITS, 1000.0) == []
    assert fault_hints("ESTOP", LIMITS, 1000.0) == []

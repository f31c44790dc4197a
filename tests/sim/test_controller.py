"""One controller from scenario to device: the object :func:`build_coupling` returns is
the controller the simulator runs, bit for bit, for every shipped scenario; the
actuator gain and the ``[safety]`` table are part of it."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fuzzycoupling.coupling import (
    FuzzyCoupling,
    NullCoupling,
    PIDCoupling,
    SafetyLimits,
    SpringDamperCoupling,
)
from fuzzycoupling.runtime import SafetyLayer, Sample
from fuzzycoupling.sim import (
    Scenario,
    ScenarioError,
    Trace,
    build_coupling,
    build_safety,
    load_scenario,
    parse_scenario,
    scenario_names,
    shipped_scenario_text,
    simulate,
)

SHIPPED = scenario_names()


def _coupling_inputs(trace: Trace) -> tuple[np.ndarray, np.ndarray]:
    """``(x_r, x_fb)``: what the coupling received at each tick, x_fb being the
    measured angle delayed by the scenario's feedback delay (0 before it)."""
    s = trace.scenario
    n = s.delay.samples(s.sim.period)[0]
    x_fb = np.concatenate([np.zeros(n), trace.x_i_measured])[:trace.t.size]
    return trace.x_r, x_fb


def _feed(coupling: object, x_r: np.ndarray, x_fb: np.ndarray) -> np.ndarray:
    step = coupling.step  # type: ignore[attr-defined]
    return np.array([step(float(a), float(b)) for a, b in zip(x_r, x_fb, strict=True)])


@pytest.mark.parametrize("name", SHIPPED)
def test_runtime_controller_reproduces_the_trace_bit_for_bit(name: str) -> None:
    """The servo's controller, fed the simulator's own recorded inputs, gives the
    trace's f_i exactly (not to a tolerance: the same kernel on the same arrays)."""
    sc = load_scenario(name)
    tr = simulate(sc)
    x_r, x_fb = _coupling_inputs(tr)
    f_i = _feed(build_coupling(sc), x_r, x_fb)
    np.testing.assert_array_equal(f_i, tr.f_i)


@pytest.mark.parametrize("name", ["reproduce_exp1_adaptive", "reproduce_exp2_constant"])
def test_controller_with_safety_table_reproduces_the_trace(name: str) -> None:
    """With a ``[safety]`` table the simulator runs the servo's safety layer: the
    runtime's SafetyLayer over the same samples gives the trace's commands."""
    text = shipped_scenario_text(name) + "\n[safety]\nramp_time = 0.3\ntorque_limit = 0.4\n"
    sc = parse_scenario(tomllib.loads(text), name=name)
    tr = simulate(sc)
    x_r, x_fb = _coupling_inputs(tr)
    limits = build_safety(sc)
    assert limits is not None and limits.torque_limit == 0.4
    layer = SafetyLayer(build_coupling(sc), limits)
    T = sc.sim.period
    tau = [layer.command(k, k * T, float(a), Sample(k + 1, k * 1_000_000, float(b), 0.0),
                         True) for k, (a, b) in enumerate(zip(x_r, x_fb, strict=True))]
    n_comp = sc.delay.samples(T)[1]
    expected = np.concatenate([np.zeros(n_comp), tau])[:tr.t.size]
    np.testing.assert_array_equal(tr.torque, expected)
    assert layer.fault.describe() == "none"


def test_safety_table_ramps_and_clamps_the_simulated_torque() -> None:
    """Independent of the kernel: τ = clip(f_i · min(1, t / ramp), ±limit) while no
    fault latches (no computation delay here)."""
    ramp, lim = 0.5, 0.3
    text = shipped_scenario_text("paper_exp1_pid") + \
        f"\n[safety]\nramp_time = {ramp}\ntorque_limit = {lim}\nvelocity_limit = inf\n"
    tr = simulate(parse_scenario(tomllib.loads(text)))
    expected = np.clip(tr.f_i * np.minimum(1.0, tr.t / ramp), -lim, lim)
    np.testing.assert_allclose(tr.torque, expected, rtol=4e-16, atol=0.0)
    assert np.max(np.abs(tr.torque)) == lim  # the clamp was reached


def test_overspeed_in_simulation_latches_zero_torque() -> None:
    """A velocity limit below the step's peak speed latches: the command is zero from
    the first tick the measured speed exceeds it, to the end of the run."""
    text = (shipped_scenario_text("paper_exp1_pid")
            + "\n[safety]\nramp_time = 0.0\nvelocity_limit = 1.0\n")
    tr = simulate(parse_scenario(tomllib.loads(text)))
    v = np.diff(tr.x_i_measured) / tr.scenario.sim.period
    k = int(np.argmax(np.abs(v) > 1.0)) + 1  # the tick whose measured speed is over
    assert k > 1
    assert np.all(tr.torque[k:] == 0.0) and np.any(tr.torque[:k] != 0.0)


def test_no_safety_table_changes_nothing() -> None:
    s = load_scenario("reproduce_exp1_adaptive")
    assert s.safety is None and build_safety(s) is None
    # an infinite ramp-free, clamp-free safety layer is the identity on the commands
    loose = s.replace(safety=SafetyLimits(torque_limit=1e300, ramp_time=0.0,
                                          velocity_limit=math.inf))
    a, b = simulate(s), simulate(loose)
    np.testing.assert_array_equal(a.x_i, b.x_i)
    np.testing.assert_array_equal(a.torque, b.torque)


@pytest.mark.parametrize(("kind", "cls"), [("pid", PIDCoupling), ("fuzzy", FuzzyCoupling),
                                           ("spring_damper", SpringDamperCoupling),
                                           ("none", NullCoupling)])
def test_build_coupling_applies_the_actuator_gain(kind: str, cls: type) -> None:
    """Gains are K·g, B·g, Ki·g (f_i in joint N·m), output limits at the torque limit."""
    g = 0.29389112393594274
    sc = Scenario().with_values(coupling__type=kind, coupling__K=3.5, coupling__B=0.12,
                                coupling__Ki=0.25, device__actuator_gain=g,
                                device__torque_limit=2.8)
    c = build_coupling(sc)
    assert type(c) is cls
    if kind == "none":
        assert c.step(1.0, 0.0) == 0.0
        return
    p = c.params  # type: ignore[attr-defined]
    assert p[0] == 3.5 * g and p[1] == 0.12 * g and c.T == sc.sim.period
    if kind != "spring_damper":
        assert p[2] == 0.25 * g
        assert p[4:6].tolist() == [-2.8, 2.8]
    # a large error saturates eq. (3) at the torque limit, not at the gain's scale
    assert c.step(100.0, 0.0) == (2.8 if kind != "spring_damper" else
                                  pytest.approx(g * (3.5 + 0.12 / sc.sim.period) * 100.0))


def test_actuator_gain_scales_the_whole_run() -> None:
    """Simulated with gain g, a scenario is the scenario with gains × g and gain 1: the
    two build couplings with identical parameter arrays, so the runs are identical.
    (g = 0.375 = 3/8: K·g, B·g, Ki·g are exact in binary, so both paths agree bit for
    bit; the trace's torque is bounded by the unchanged torque limit.)"""
    g = 0.375
    base = load_scenario("paper_exp1_fuzzy").with_values(sim__duration=1.0)
    c = base.coupling
    with_gain = base.with_values(device__actuator_gain=g)
    scaled = base.with_values(coupling__K=c.K * g, coupling__B=c.B * g,
                              coupling__Ki=c.Ki * g)
    np.testing.assert_array_equal(build_coupling(with_gain).params,  # type: ignore[attr-defined]
                                  build_coupling(scaled).params)  # type: ignore[attr-defined]
    a, b = simulate(with_gain), simulate(scaled)
    np.testing.assert_array_equal(a.x_i, b.x_i)
    # and the gain matters: the unscaled run differs
    assert not np.array_equal(a.x_i, simulate(base).x_i)


def test_run_accepts_and_validates_the_safety_table() -> None:
    s = parse_scenario(tomllib.loads("[safety]\nramp_time = 0.1\n"))
    assert s.safety is not None and s.safety.ramp_time == 0.1
    with pytest.raises(ScenarioError, match=r"\[safety\] unknown key 'ramp'"):
        parse_scenario(tomllib.loads("[safety]\nramp = 0.1\n"))
    with pytest.raises(ScenarioError, match="watchdog_periods = 0"):
        parse_scenario(tomllib.loads("[safety]\nwatchdog_periods = 0\n"))
    with pytest.raises(ScenarioError, match="velocity_limit = -1"):
        parse_scenario(tomllib.loads("[safety]\nvelocity_limit = -1\n"))
    assert Scenario().with_values(safety__ramp_time=0.0).safety == SafetyLimits(ramp_time=0.0)


def test_sweep_keys_reach_the_safety_table() -> None:
    from fuzzycoupling.analysis._evaluate import apply_values

    s = apply_values(load_scenario("paper_exp1_pid"),
                     {"safety.ramp_time": 0.1, "safety.watchdog_periods": 5.0})
    assert s.safety == SafetyLimits(ramp_time=0.1, watchdog_periods=5)


def test_run_cli_simulates_the_safety_table(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from fuzzycoupling.cli import app

    scen = tmp_path / "s.toml"
    scen.write_text(shipped_scenario_text("paper_exp1_pid")
                    .replace("duration = 5.0", "duration = 0.5")
                    + "\n[safety]\ntorque_limit = 0.25\nramp_time = 0.0\n", encoding="utf-8")
    res = CliRunner().invoke(app, ["run", str(scen), "--out", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    tau = np.loadtxt(tmp_path / "out" / "trace.csv", delimiter=",", skiprows=1,
                     usecols=Trace.signal_names().index("torque"))
    assert np.max(np.abs(tau)) == 0.25

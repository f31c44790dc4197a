"""The exported C coupling against the Python controller of the same scenario: over
every shipped scenario's own simulated trace, over 10^5 random ticks (sign changes of
x_r, saturation, NaN/inf and resets), and through the safety layer.

Tolerance.  The C step is the Python kernel's statements in the same order on the
same doubles (parameters printed with ``repr``, which round-trips), compiled without
contraction; IEEE-754 makes every +, -, *, / correctly rounded, and the coupling
calls no libm function.  So the outputs must be *identical*; the issue's bound
1e-12 · max|f_i| is checked too, but equality is what a correct port gives.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from c_build import CCoupling, compile_lib

from fuzzycoupling.coupling import SafetyLimits
from fuzzycoupling.coupling.safety import Fault
from fuzzycoupling.export import ExportError, export_scenario
from fuzzycoupling.runtime import SafetyLayer, Sample
from fuzzycoupling.sim import (
    Scenario,
    build_coupling,
    build_safety,
    load_scenario,
    parse_scenario,
    scenario_names,
    shipped_scenario_text,
    simulate,
)

#: every shipped scenario whose coupling exports (the PO/PC is not exported yet)
SHIPPED = [n for n in scenario_names() if load_scenario(n).coupling.type != "passivity"]


def test_passivity_is_refused_clearly() -> None:
    with pytest.raises(ExportError, match=r"^coupling = <.*PassivityController object at .*>: "
                                          r"must be of a type exported; "
                       r"allowed types: .*passivity: not yet\)$"):
        export_scenario(load_scenario("reproduce_exp1_passivity"), prefix="p")


def _inputs(sc: Scenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x_r, x_fb, f_i)`` of the scenario's simulation: what its coupling received
    (x_fb: the measured angle, delayed by the feedback delay) and returned."""
    tr = simulate(sc)
    n = sc.delay.samples(sc.sim.period)[0]
    x_fb = np.concatenate([np.zeros(n), tr.x_i_measured])[:tr.t.size]
    return tr.x_r, x_fb, tr.f_i


@pytest.fixture(scope="module")
def shipped_lib(tmp_path_factory: pytest.TempPathFactory) -> dict[str, CCoupling]:
    """Every shipped scenario exported (prefix s0, s1, ...) into one library."""
    tmp = tmp_path_factory.mktemp("shipped")
    exports = [export_scenario(load_scenario(n), prefix=f"s{i}",
                               scenario_toml=shipped_scenario_text(n))
               for i, n in enumerate(SHIPPED)]
    lib = compile_lib(exports, tmp)
    return {n: CCoupling(lib, f"s{i}") for i, n in enumerate(SHIPPED)}


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_reproduces_the_simulated_f_i(name: str,
                                                        shipped_lib: dict[str, CCoupling]
                                                        ) -> None:
    x_r, x_fb, f_i = _inputs(load_scenario(name))
    c = shipped_lib[name]
    c.reset()
    out = np.array([c.step(float(a), float(b)) for a, b in zip(x_r, x_fb, strict=True)])
    scale = float(np.max(np.abs(f_i)))
    assert float(np.max(np.abs(out - f_i))) <= 1e-12 * scale
    np.testing.assert_array_equal(out, f_i)  # bit for bit (module docstring)
    assert not c.fault


def _random_ticks(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """x_r: held levels in [-2.5, 2.5] rad with sign changes, exact zeros (both signs)
    and NaN/inf; x_i: a random walk around x_r with jumps far enough to saturate."""
    levels = rng.uniform(-2.5, 2.5, size=n // 20 + 1)
    levels[rng.random(levels.size) < 0.1] = 0.0
    levels[rng.random(levels.size) < 0.05] = -0.0
    x_r = np.repeat(levels, 20)[:n]
    x_i = x_r + np.cumsum(rng.normal(0.0, 0.02, n)) * 0.1
    jumps = rng.random(n) < 0.01
    x_i[jumps] += rng.normal(0.0, 20.0, int(jumps.sum()))
    bad = rng.choice(n, 12, replace=False)
    x_r[bad[:4]] = math.nan
    x_i[bad[4:8]] = math.nan
    x_i[bad[8:10]] = math.inf
    x_r[bad[10:]] = -math.inf
    return x_r, x_i


@pytest.mark.parametrize("name", ["reproduce_exp1_adaptive", "paper_exp2_fuzzy",
                                  "paper_exp1_pid"])
def test_random_ticks_match_the_python_controller(name: str,
                                                  shipped_lib: dict[str, CCoupling]
                                                  ) -> None:
    """10^5 ticks; after a NaN/inf both latch, hold 0, and are reset a few ticks on."""
    rng = np.random.default_rng(10)
    sc = load_scenario(name)
    py = build_coupling(sc)
    c = shipped_lib[name]
    c.reset()
    x_r, x_i = _random_ticks(rng, 100_000)
    out_py = np.empty(x_r.size)
    out_c = np.empty(x_r.size)
    faults = 0
    reset_at = -1
    for k in range(x_r.size):
        if k == reset_at:
            py.reset()
            c.reset()
        out_py[k] = py.step(float(x_r[k]), float(x_i[k]))
        out_c[k] = c.step(float(x_r[k]), float(x_i[k]))
        assert py.fault == c.fault, k
        if py.fault and reset_at < k:
            faults += 1
            reset_at = k + int(rng.integers(1, 20))
    assert faults >= 8
    lim = sc.device.torque_limit
    assert np.any(np.abs(out_py) == lim), "no tick saturated"
    assert np.any(np.diff(np.sign(x_r[np.isfinite(x_r)])) != 0)
    assert float(np.max(np.abs(out_c - out_py))) <= 1e-12 * float(np.max(np.abs(out_py)))
    np.testing.assert_array_equal(out_c, out_py)


def test_nan_latches_until_reset(shipped_lib: dict[str, CCoupling]) -> None:
    c = shipped_lib["reproduce_exp1_adaptive"]
    c.reset()
    assert c.step(1.744, 0.0) != 0.0 and not c.fault
    assert c.step(math.nan, 0.0) == 0.0 and c.fault
    assert c.step(1.744, 0.0) == 0.0 and c.fault   # latched
    c.reset()
    assert not c.fault and c.step(1.744, 0.0) != 0.0


@pytest.mark.parametrize("name", ["reproduce_exp1_adaptive", "reproduce_exp2_constant"])
def test_guarded_step_reproduces_the_simulated_safety_layer(name: str,
                                                            tmp_path: Path) -> None:
    """With a ``[safety]`` table the simulator runs the safety kernel; the C guarded
    step over the same inputs gives the trace's torque (before the computation
    delay), bit for bit."""
    text = shipped_scenario_text(name) + "\n[safety]\nramp_time = 0.3\ntorque_limit = 0.4\n"
    sc = parse_scenario(tomllib.loads(text), name=name)
    c = CCoupling(compile_lib([export_scenario(sc, prefix="g", scenario_toml=text)],
                              tmp_path), "g")
    tr = simulate(sc)
    n = sc.delay.samples(sc.sim.period)
    x_fb = np.concatenate([np.zeros(n[0]), tr.x_i_measured])[:tr.t.size]
    tau = [c.guarded(float(a), float(b), True) for a, b in zip(tr.x_r, x_fb, strict=True)]
    expected = tr.torque[n[1]:]
    np.testing.assert_array_equal(np.asarray(tau)[:expected.size], expected)
    assert c.safety_fault == 0


def test_guarded_random_ticks_match_the_servo_safety_layer(tmp_path: Path) -> None:
    """Random freshness (the watchdog), over-speed with a brake, NaN samples, resets:
    the C guarded step against the servo's SafetyLayer.  Velocities come from sample
    timestamps in Python and from tick counts in C (Δk·T vs Δk·10⁶ ns · 1e-9), which
    may differ in the last bit, hence the relative 1e-12 bound instead of equality."""
    limits = SafetyLimits(torque_limit=0.5, ramp_time=0.05, velocity_limit=40.0,
                          brake_damping=0.01, watchdog_periods=4)
    sc = load_scenario("reproduce_exp1_adaptive").replace(safety=limits)
    c = CCoupling(compile_lib([export_scenario(sc, prefix="r")], tmp_path), "r")
    resolved = build_safety(sc)
    assert resolved is not None
    layer = SafetyLayer(build_coupling(sc), resolved)
    rng = np.random.default_rng(11)
    n = 100_000
    x_r, x_i = _random_ticks(rng, n)
    x_r[~np.isfinite(x_r)] = 1.0
    fresh = rng.random(n) < 0.93
    for start in rng.choice(n - 10, 40, replace=False):  # stale bursts: the watchdog
        fresh[start:start + int(rng.integers(2, 9))] = False
    T = sc.sim.period
    tau_py = np.empty(n)
    tau_c = np.empty(n)
    seq = 0
    last_x = 0.0
    reset_at = -1
    kinds: set[int] = set()
    for k in range(n):
        if k == reset_at:
            layer.reset()
            c.reset()
        if fresh[k]:
            seq += 1
            last_x = float(x_i[k])
        sample = Sample(seq, k * 1_000_000, last_x, 0.0)
        tau_py[k] = layer.command(k, k * T, float(x_r[k]), sample, bool(fresh[k]))
        tau_c[k] = c.guarded(float(x_r[k]), last_x, bool(fresh[k]))
        assert int(layer.fault) == c.safety_fault, k
        if layer.fault and reset_at < k:
            kinds.add(int(layer.fault))
            reset_at = k + int(rng.integers(1, 50))
    assert {int(Fault.WATCHDOG), int(Fault.OVERSPEED)} <= {b for f in kinds for b in
                                                          (1, 2, 4, 8) if f & b}
    assert float(np.max(np.abs(tau_c - tau_py))) <= 1e-12 * 0.5


@pytest.mark.parametrize("kind", ["spring_damper", "none"])
def test_every_coupling_type_exports(kind: str, tmp_path: Path) -> None:
    """The types no shipped scenario uses, over their own simulation and random
    ticks (NaN included) against build_coupling's object."""
    sc = load_scenario("reproduce_exp1_adaptive").with_values(coupling__type=kind)
    c = CCoupling(compile_lib([export_scenario(sc, prefix="k")], tmp_path), "k")
    x_r, x_fb, f_i = _inputs(sc)
    out = np.array([c.step(float(a), float(b)) for a, b in zip(x_r, x_fb, strict=True)])
    np.testing.assert_array_equal(out, f_i)
    c.reset()
    py = build_coupling(sc)
    xr, xi = _random_ticks(np.random.default_rng(15), 20_000)
    for k in range(xr.size):
        a, b = py.step(float(xr[k]), float(xi[k])), c.step(float(xr[k]), float(xi[k]))
        assert a == b and py.fault == c.fault, k
        if py.fault:
            py.reset()
            c.reset()


def test_header_compiles_as_cpp_and_names_its_provenance(tmp_path: Path) -> None:
    """extern "C": a C++ translation unit includes the header and links the C object;
    the header states the scenario, the protocol version and the safety source."""
    import shutil
    import subprocess

    cxx = shutil.which("c++")
    if cxx is None:
        pytest.skip("no C++ compiler")
    text = shipped_scenario_text("reproduce_exp1_adaptive")
    e = export_scenario(load_scenario("reproduce_exp1_adaptive"), prefix="cpp",
                        scenario_toml=text)
    assert "'reproduce_exp1_adaptive'" in e.header
    assert "calibration protocol v1" in e.header
    assert "servo defaults" in e.header and "Worst case per cpp_step" in e.header
    d = tmp_path / "cpp"
    e.write(d)
    (d / "main.cpp").write_text('#include "cpp.h"\n#include <cstdio>\nint main() {\n'
                                "  cpp_state s;\n  cpp_init(&s);\n"
                                "  double t = cpp_guarded_step(&s, 1.744, 0.0, 1);\n"
                                '  std::printf("%.17g %d\\n", cpp_step(&s, 1.744, 0.0), '
                                "cpp_fault(&s));\n  return t == 0.0 ? 0 : 1;\n}\n",
                                encoding="utf-8")
    cc = subprocess.run(["cc", "-std=c99", "-O2", "-c", str(d / "cpp.c"), "-o",
                         str(d / "cpp.o")], capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    res = subprocess.run([cxx, "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic",
                          f"-I{d}", str(d / "main.cpp"), str(d / "cpp.o"), "-lm", "-o",
                          str(d / "main")], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    run = subprocess.run([str(d / "main")], capture_output=True, text=True)
    assert run.returncode == 0   # the 0.25 s start ramp: the first guarded torque is 0
    py = build_coupling(load_scenario("reproduce_exp1_adaptive"))
    py.step(1.744, 0.0)
    assert float(run.stdout.split()[0]) == py.step(1.744, 0.0)


def test_scenario_table_is_named_as_the_safety_source() -> None:
    text = shipped_scenario_text("paper_exp1_pid") + "\n[safety]\ntorque_limit = 0.7\n"
    e = export_scenario(parse_scenario(tomllib.loads(text), name="t"), prefix="t",
                        scenario_toml=text)
    assert "the scenario's [safety] table" in e.header
    assert "#define T_TORQUE_LIMIT 0.7" in e.source
    assert "no calibration protocol" in e.header

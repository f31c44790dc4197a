"""Bit-identity pins of the compiled loop: a batch equals its single runs bit for bit
(whatever the order and neighbours, so no scratch state leaks between scenarios); the
slot layouts round-trip; the scalar ZOH exponential equals the dense 3x3 algorithm
bit for bit; the VE kernels equal the VE written out in plain Python."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fuzzycoupling.coupling import SafetyLimits
from fuzzycoupling.coupling import kernels as ck
from fuzzycoupling.models import (
    DelayedWall,
    EnvironmentKind,
    EnvironmentParam,
    ForceProfile,
    ForceShape,
    FreeMass,
    Hand,
    NoOperator,
    Step,
    VirtualEnvironment,
    Wall,
    environment_row,
)
from fuzzycoupling.models.operator import FORCE_SHAPES
from fuzzycoupling.sim import Scenario, Trace, load_scenario, simulate, simulate_batch
from fuzzycoupling.sim.loop import (
    SIGNALS,
    DeviceParam,
    SensingParam,
    Signal,
    expm_zoh,
)


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def _mixed() -> list[Scenario]:
    """Every coupling kernel, VE, operator, delay, friction, noise and safety path."""
    base = load_scenario("paper_exp1_fuzzy").with_values(sim__duration=0.3)
    hand = Hand(force=ForceProfile(shape="sine", amplitude=2.0, start=0.01, frequency=5.0))
    safety = SafetyLimits(torque_limit=0.5, ramp_time=0.02, velocity_limit=3.0)
    return [
        base,
        base.with_values(coupling__type="pid", delay__feedback=0.005, sensors__force_noise=0.02,
                         sim__seed=3),
        base.with_values(coupling__type="spring_damper", device__coulomb_friction=0.2),
        base.with_values(coupling__type="adams_hannaford", coupling__K=2.0, coupling__B=0.05,
                         delay__computation=0.002),
        base.with_values(coupling__type="passivity", coupling__wraps="pid",
                         coupling__alpha_max=2.0).replace(environment=FreeMass(
                             initial_velocity=1.0, damping=0.1)),
        base.with_values(coupling__type="none").replace(operator=hand),
        base.replace(environment=DelayedWall(position=0.2, stiffness=50.0, delay=0.004,
                                             initial_velocity=2.0, causality="impedance")),
        base.replace(environment=Wall(position=0.1, causality="impedance"), safety=safety,
                     operator=NoOperator()),
        base.with_values(sensors__force_noise=0.05, sim__seed=7, device__torque_limit=0.3),
    ]


def test_batch_equals_singles_bit_for_bit_in_any_order() -> None:
    scen = _mixed()
    singles = [simulate(s) for s in scen]
    for order in (list(range(len(scen))), list(reversed(range(len(scen))))):
        batch = simulate_batch([scen[i] for i in order])
        for i, tr in zip(order, batch, strict=True):
            for name in Trace.signal_names():
                np.testing.assert_array_equal(_bits(getattr(tr, name)),
                                              _bits(getattr(singles[i], name)),
                                              err_msg=f"{scen[i].name} #{i} {name}")


def test_a_noisy_neighbour_leaves_no_trace() -> None:
    """The noise generator's state and the ring positions are scratch shared across a
    batch, reset per scenario."""
    scen = _mixed()
    quiet = scen[1]  # its own seed and a feedback delay
    noisy = scen[8]
    alone = simulate(quiet)
    after = simulate_batch([noisy, quiet, noisy])[1]
    np.testing.assert_array_equal(_bits(after.f_h), _bits(alone.f_h))
    np.testing.assert_array_equal(_bits(after.x_i), _bits(alone.x_i))


@pytest.mark.parametrize("layout", [ck.PIDParam, ck.FuzzyParam, ck.PIDState,
                                    ck.SpringDamperParam, ck.SpringDamperState,
                                    ck.PassivityParam, ck.PassivityState, DeviceParam,
                                    SensingParam])
def test_layouts_round_trip(layout: type[ck.Layout]) -> None:
    assert [int(m) for m in layout] == list(range(layout.size()))
    values = {m.name.lower(): 1.5 + int(m) for m in layout}
    packed = layout.pack(**values)
    assert packed.shape == (layout.size(),)
    assert layout.unpack(packed) == values
    with pytest.raises(ValueError, match="no slot 'nope'"):
        layout.pack(nope=1.0)


def test_fuzzy_params_extend_the_pid_ones() -> None:
    for m in ck.PIDParam:
        assert ck.FuzzyParam[m.name] == m


def test_coupling_arrays_unpack_to_their_components() -> None:
    from fuzzycoupling.coupling import PIDCoupling

    c = PIDCoupling(3.5, 0.12, 0.1, 1e-3, output_limits=(-2.0, 2.0))
    assert ck.PIDParam.unpack(c.params) == {"k": 3.5, "b": 0.12, "ki": 0.1, "t": 1e-3,
                                            "out_min": -2.0, "out_max": 2.0,
                                            "bumpless": 0.0}
    c.step(1.0, 0.25)
    st = ck.PIDState.unpack(c.state)
    comp = c.components
    assert (comp.p, comp.i, comp.d, comp.output) == (st["p"], st["i"], st["d"], st["out"])
    assert comp.p == 3.5 * 0.75


def test_signal_and_shape_names() -> None:
    assert Trace.signal_names() == SIGNALS
    assert SIGNALS[Signal.X_I_MEASURED] == "x_i_measured"
    assert [ForceProfile(shape=s).code for s in FORCE_SHAPES] == [int(f) for f in ForceShape]


def _expm_dense(M: float, b: float, k: float, tau: float) -> list[float]:
    """The dense 3x3 scaling-and-squaring Taylor exponential, in plain Python."""
    A = [[0.0] * 3 for _ in range(3)]
    A[0][1] = tau
    A[1][0] = -k / M * tau
    A[1][1] = -b / M * tau
    A[1][2] = tau / M
    nrm = 0.0
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += abs(A[i][j])
        nrm = max(nrm, s)
    sq = 0
    while nrm > 0.5:
        nrm *= 0.5
        sq += 1
    scale = 0.5**sq
    A = [[a * scale for a in row] for row in A]
    E = [[float(i == j) for j in range(3)] for i in range(3)]
    term = [row[:] for row in E]
    for n in range(1, 21):
        tmp = [[0.0] * 3 for _ in range(3)]
        for i in range(3):
            for j in range(3):
                s = 0.0
                for m in range(3):
                    s += term[i][m] * A[m][j]
                tmp[i][j] = s / n
        term = tmp
        E = [[E[i][j] + tmp[i][j] for j in range(3)] for i in range(3)]
    for _ in range(sq):
        tmp = [[0.0] * 3 for _ in range(3)]
        for i in range(3):
            for j in range(3):
                s = 0.0
                for m in range(3):
                    s += E[i][m] * E[m][j]
                tmp[i][j] = s
        E = tmp
    return [E[0][0], E[0][1], E[1][0], E[1][1], E[0][2], E[1][2]]


def test_scalar_zoh_exponential_is_the_dense_one_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    for _ in range(400):
        M = float(10 ** rng.uniform(-4, 1))
        b = float(rng.choice([0.0, 10 ** rng.uniform(-4, 1)]))
        k = float(rng.choice([0.0, 10 ** rng.uniform(-3, 3)]))
        tau = float(rng.choice([10 ** rng.uniform(-9, -0.5), 1e-3, 5e-4]))
        got = np.array(expm_zoh(M, b, k, tau))
        np.testing.assert_array_equal(_bits(got), _bits(np.array(_expm_dense(M, b, k, tau))),
                                      err_msg=f"M={M!r} b={b!r} k={k!r} tau={tau!r}")


def _ve_reference(env: object, T: float, forces: list[float]) -> list[float]:
    """The VE of models.environment's docstring, written out: x_r per tick."""
    x = 0.0
    v = 0.0 if isinstance(env, Step) else env.initial_velocity  # type: ignore[attr-defined]
    hist: list[float] = []
    n = round(env.delay / T) if isinstance(env, DelayedWall) else 0
    out = []
    for k, f in enumerate(forces):
        if isinstance(env, Step):
            x = env.amplitude if k >= math.floor(env.step_time / T + 0.5) else 0.0
            out.append(x)
            continue
        out.append(x)
        hist.append(x)
        x_spring = (hist[-1 - n] if len(hist) > n else 0.0) if n else x
        if isinstance(env, FreeMass):
            f_wall = env.damping * v
        else:
            f_wall = env.stiffness * (x_spring - env.position) if x_spring > env.position \
                else 0.0  # type: ignore[attr-defined]
            if x > env.position:  # type: ignore[attr-defined]
                f_wall += env.damping * v  # type: ignore[attr-defined]
        v = v + T * (f - f_wall) / env.mass  # type: ignore[attr-defined]
        x = x + T * v
    return out


@pytest.mark.parametrize("env", [Step(amplitude=0.7, step_time=0.0123), Wall(position=0.05),
                                 FreeMass(damping=0.2, initial_velocity=-1.0),
                                 DelayedWall(position=0.02, delay=0.003, initial_velocity=3.0)])
def test_virtual_environment_kernels_match_the_written_out_model(env: object) -> None:
    T = 1e-3
    forces = [0.3 * math.sin(0.05 * k) + 0.1 for k in range(400)]
    ve = VirtualEnvironment(env, T)  # type: ignore[arg-type]
    got = []
    for k, f in enumerate(forces):
        got.append(ve.reference(k))
        ve.advance(f)
    np.testing.assert_array_equal(_bits(np.array(got)),
                                  _bits(np.array(_ve_reference(env, T, forces))))
    row = environment_row(env, T)  # type: ignore[arg-type]
    kinds = {Step: EnvironmentKind.STEP, Wall: EnvironmentKind.WALL,
             FreeMass: EnvironmentKind.FREE_MASS, DelayedWall: EnvironmentKind.DELAYED_WALL}
    assert row.kind == kinds[type(env)]
    assert row.params.shape == (len(EnvironmentParam),)


def test_scenario_rows_use_the_named_slots() -> None:
    from fuzzycoupling.sim.simulate import device_rows

    s = load_scenario("paper_exp1_pid")
    s = dataclasses.replace(s, operator=Hand(mass=0.4, force=ForceProfile(
        shape="pulse", amplitude=1.0, start=0.1, duration=0.2)))
    D, SO = device_rows(s, 1e-3)
    d = DeviceParam.unpack(D)
    assert d["coulomb_friction"] == s.device.coulomb_friction
    assert d["torque_limit"] == s.device.torque_limit
    so = SensingParam.unpack(SO)
    assert so["operator_mass"] == 0.4
    assert so["force_shape"] == ForceShape.PULSE
    assert (so["force_start"], so["force_duration"]) == (0.1, 0.2)

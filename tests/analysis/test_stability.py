"""Analytic references: Colgate–Schenkel's wall, Llewellyn on hand-derived networks,
the stability criterion and passivity-observer energy on simulations."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from fuzzycoupling.analysis import (
    ImmittanceMatrix,
    StabilityCriterion,
    SweepSpec,
    analytic_boundary,
    assess,
    haptic_two_port,
    llewellyn,
    plot_llewellyn,
    port_energy,
    wall_passivity,
    zwidth_map,
    zwidth_scenario,
)
from fuzzycoupling.cli import app
from fuzzycoupling.coupling import PIDCoupling
from fuzzycoupling.models import Device, LinearPlant
from fuzzycoupling.sim import simulate

B_DEV, T = 0.05, 1e-3  # device damping (N·m·s/rad), period (s): K_passive = 2b/T = 100


@pytest.mark.parametrize(("K", "B", "passive", "margin"), [
    (50.0, 0.0, True, 0.025), (100.0, 0.0, False, 0.0), (50.0, -0.02, True, 0.005),
    (50.0, 0.03, False, -0.005), (0.0, 0.0, True, 0.05)])
def test_wall_passivity_colgate(K: float, B: float, passive: bool, margin: float) -> None:
    r = wall_passivity(K, B, T, B_DEV)
    assert r.passive is passive
    assert r.margin == pytest.approx(margin, abs=1e-15)
    assert r.max_stiffness == pytest.approx(max(0.0, 2 * (B_DEV - abs(B)) / T))


def test_wall_cli_json() -> None:
    res = CliRunner().invoke(app, ["stability", "wall", "--stiffness", "300", "--damping",
                                   "0", "--period", "0.001", "--device-damping", "0.05",
                                   "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["passive"] is False
    assert d["margin"] == pytest.approx(0.05 - 0.15)
    bad = CliRunner().invoke(app, ["stability", "wall", "--stiffness", "1", "--damping",
                                   "0", "--period", "0", "--device-damping", "0.05"])
    assert bad.exit_code == 2 and "period" in bad.output


@pytest.mark.parametrize(("factor", "passive"), [(0.3, True), (3.0, False)])
def test_wall_energy_by_simulation(factor: float, passive: bool) -> None:
    """Well inside the passive side the energy the wall delivers to the device stays
    below E0·b/(b − KT/2) (E0 = K a²/2 initially stored; the sampled spring acts as
    a negative damper KT/2 the device damping must outweigh); well outside it grows
    without bound and the detector calls it unstable."""
    K = factor * 2 * B_DEV / T
    base = zwidth_scenario(period=T, duration=2.0, device_damping=B_DEV, amplitude=0.1)
    tr = simulate(base.with_values(coupling__K=K))
    E = port_energy(tr).actuator
    E0 = 0.5 * K * 0.1**2
    verdict = assess(tr)
    assert wall_passivity(K, 0.0, T, B_DEV).passive is passive
    if passive:
        assert verdict.stable
        assert E.max() <= 1.05 * E0 * B_DEV / (B_DEV - K * T / 2)
    else:
        assert not verdict.stable
        assert E[-1] > 100 * E0
    # with the force held, the observer is the simulator's exact work
    np.testing.assert_allclose(E, tr.energy_actuator, rtol=1e-9, atol=1e-12)


def test_zwidth_matches_analytic_boundary_without_damping() -> None:
    """At B = 0 passivity (Colgate) and the device's own stability limit coincide at
    K = 2b/T; the simulated map flips within one grid step of it, and every point the
    analytic test calls passive is renderable."""
    base = zwidth_scenario(period=T, duration=2.0, device_damping=B_DEV)
    Ks = np.linspace(10.0, 200.0, 20)
    z = zwidth_map(base, Ks, np.array([0.0, 0.02, 0.04]))
    step = Ks[1] - Ks[0]
    assert abs(z.max_stiffness()[0] - 100.0) <= step
    passive = Ks[:, None] < z.boundary[None, :]
    assert z.stable[passive].all()
    # damping widens the device-alone region toward 2(b + B)/T
    assert np.all(np.abs(z.max_stiffness()[1:] - z.isolated_boundary[1:]) <= 2 * step)


def test_boundary_counts_the_actuator_gain() -> None:
    """With gains in the coupling's units and g N·m per unit, the device feels the wall
    (g·K, g·B): Colgate's edge is K = 2(b − g|B|)/(g·T), drawn alike by the z-width map,
    the sweep's overlay and the verdict; at B = 0 the simulated map flips there too."""
    g = 0.25
    dev = Device(viscous_friction=B_DEV, coulomb_friction=0.0, torque_limit=float("inf"),
                 actuator_gain=g)
    base = zwidth_scenario(period=T, duration=2.0, device=dev)
    Ks = np.linspace(40.0, 800.0, 20)
    Bs = np.array([0.0, 0.02])
    z = zwidth_map(base, Ks, Bs[:1])
    step = Ks[1] - Ks[0]
    assert abs(z.max_stiffness()[0] - 2 * B_DEV / (g * T)) <= step  # 400, not 100
    z2 = zwidth_map(base.with_values(sim__duration=0.01), Ks[:1], Bs)
    np.testing.assert_allclose(z2.boundary, 2 * (B_DEV - g * Bs) / (g * T), rtol=1e-12)
    np.testing.assert_allclose(z2.isolated_boundary, 2 * (B_DEV + g * Bs) / (g * T),
                               rtol=1e-12)
    spec = SweepSpec(scenario=base, method="grid", keys=("coupling.K", "coupling.B"),
                     points=((1.0, 0.0), (1.0, 0.02)))
    edge = analytic_boundary(spec, n=2)
    assert edge is not None and list(edge.x) == list(z2.boundary)
    for K, B in ((300.0, 0.0), (500.0, 0.0), (100.0, 0.02)):
        w = wall_passivity(K, B, T, B_DEV, actuator_gain=g)
        felt = wall_passivity(g * K, g * B, T, B_DEV)
        assert w.passive is felt.passive and w.margin == felt.margin
        assert w.max_stiffness == pytest.approx(felt.max_stiffness / g, rel=1e-12)


def test_criterion_thresholds() -> None:
    t = np.linspace(0, 1, 1001)
    decaying = np.exp(-3 * t) * np.sin(40 * t)
    growing = np.exp(3 * t) * np.sin(40 * t)
    x = np.zeros((4, t.size))
    v = np.stack([decaying, growing, 1e-4 * growing, np.sin(40 * t)])
    x[3, -1] = np.nan
    status, _, _ = StabilityCriterion().assess_arrays(x, v)
    assert status.tolist() == [0, 1, 0, 2]


def _network(z11: complex, z12: complex, z21: complex, z22: complex) -> ImmittanceMatrix:
    w = np.array([1.0, 10.0])
    return ImmittanceMatrix(w, *(np.full(2, c, dtype=complex) for c in (z11, z12, z21, z22)))


@pytest.mark.parametrize(("R1", "R2", "R3", "stable"), [
    (1.0, 2.0, 3.0, True), (0.0, 0.0, 5.0, True), (1.0, 1.0, -0.4, True),
    (1.0, 1.0, -0.6, False)])
def test_llewellyn_resistive_tee(R1: float, R2: float, R3: float, stable: bool) -> None:
    """T network: z = [[R1+R3, R3], [R3, R2+R3]]; the slack is by hand
    2(R1+R3)(R2+R3) − 2R3² = 2(R1R2 + R1R3 + R2R3)."""
    r = llewellyn(_network(R1 + R3, R3, R3, R2 + R3))
    assert r.absolutely_stable is stable
    assert r.margin == pytest.approx(2 * (R1 * R2 + R1 * R3 + R2 * R3))


def test_llewellyn_amplifier() -> None:
    """A unilateral amplifier (z12 = 0) is absolutely stable iff its port resistances
    are; a feedback pair z12 = z21 = jX with Re z11 = Re z22 = R: slack 2R² − X²
    (|−X²| + Re(−X²) = 0 for jX·jX = −X²; so stable) versus z12 = z21 = X (real):
    slack 2R² − 2X²."""
    assert llewellyn(_network(1.0, 0.0, 50.0, 2.0)).absolutely_stable
    r = llewellyn(_network(1.0, 3j, 3j, 1.0))
    assert r.absolutely_stable and r.margin == pytest.approx(2.0)
    r = llewellyn(_network(1.0, 3.0, 3.0, 1.0))
    assert not r.absolutely_stable and r.margin == pytest.approx(2.0 - 18.0)


def _sampled(K: float, B: float, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """By hand, without python-control: Z_c = C·T/(z − 1), Z_e = C·T z/(z − 1) with
    C = K + B(1 − z⁻¹)/T at z = e^{jωT}."""
    z = np.exp(1j * w * T)
    C = K + B * (1 - 1 / z) / T
    return C * T / (z - 1), C * T * z / (z - 1)


@pytest.mark.parametrize(("K", "B"), [(50.0, 0.0), (50.0, 0.02), (20.0, 0.04)])
def test_two_port_impedance_by_hand(K: float, B: float) -> None:
    """Impedance causality, h = [[Z_d, 1], [−z⁻¹, 1/Z_e]].  By hand, with θ = ωT:
    Re h11 = b; Z_e = (B + KT/2) − j(KT/2)cot(θ/2), so Re h22 = (B + KT/2)/|Z_e|²;
    h12 h21 = −e^{−jθ}, so |h12 h21| + Re(h12 h21) = 1 − cos θ, and the slack is
    2b(B + KT/2)/|Z_e|² − (1 − cos θ)."""
    M = 0.031
    r = llewellyn(haptic_two_port(LinearPlant(M, B_DEV, 0.0), PIDCoupling(K, B, 0.0, T)))
    th = r.omega * T
    ze2 = (B + K * T / 2) ** 2 + (K * T / 2 / np.tan(th / 2)) ** 2
    np.testing.assert_allclose(r.matrix.p11.real, B_DEV, rtol=1e-12)
    np.testing.assert_allclose(r.slack, 2 * B_DEV * (B + K * T / 2) / ze2 - (1 - np.cos(th)),
                               rtol=1e-7, atol=1e-12)
    assert r.matrix.kind == "h"


@pytest.mark.parametrize(("B", "side"), [(0.0, 0.99), (0.0, 1.01), (0.03, 0.99),
                                         (0.03, 1.01)])
def test_two_port_impedance_colgate_boundary(B: float, side: float) -> None:
    """The hand slack above, with s = sin(θ/2), c = cos(θ/2) (1 − cos θ = 2s²,
    cot² = c²/s²): slack >= 0 ⟺ b(B + KT/2) >= s²(B + KT/2)² + c²(KT/2)².  The right
    side is a convex combination of (B + KT/2)² and (KT/2)², largest as θ → π, so the
    spring-damper coupling is absolutely stable iff b >= KT/2 + B: Colgate's
    condition with the coupling's own K and B.  Both sides of K* = 2(b − B)/T; the
    same verdict from the z-parameters z = [[Z_d + Z_c, Z_e], [Z_c, Z_e]] (the same
    network, another form)."""
    K = side * 2 * (B_DEV - B) / T
    net = haptic_two_port(LinearPlant(0.031, B_DEV, 0.0), PIDCoupling(K, B, 0.0, T))
    r = llewellyn(net)
    assert r.absolutely_stable is (side < 1)
    assert r.absolutely_stable is wall_passivity(K, B, T, B_DEV).passive
    Zc, Ze = _sampled(K, B, net.omega)
    zform = ImmittanceMatrix(net.omega, net.p11 + Zc, Ze, Zc, Ze, kind="z")
    assert llewellyn(zform).absolutely_stable is r.absolutely_stable
    if side > 1:  # the violation sits at Nyquist, as derived
        assert r.omega_worst == pytest.approx(np.pi / T, rel=1e-6)


def _admittance_threshold(K: float, B: float, M: float) -> tuple[np.ndarray, float]:
    """By hand: g = [[1/Z_s, −Z_e/Z_s], [1, b_p]] with Z_s = Z_d + Z_c and a damper
    proxy b_p.  Multiplying the third condition by |Z_s|² > 0:
    2 b_p Re Z_s >= |Z_e||Z_s| − Re(Z_e Z_s*), so (with Re Z_s > 0, i.e. Colgate)
    absolutely stable iff b_p >= b_p* = max_ω (|Z_e||Z_s| − Re(Z_e Z_s*))/(2 Re Z_s)."""
    from fuzzycoupling.analysis import nyquist_grid

    w = nyquist_grid(T)
    Zc, Ze = _sampled(K, B, w)
    Zs = 1j * w * M + B_DEV + Zc
    need = (np.abs(Ze) * np.abs(Zs) - (Ze * np.conj(Zs)).real) / (2 * Zs.real)
    return Zs, float(need.max())


@pytest.mark.parametrize("side", [0.98, 1.02])
def test_two_port_admittance_damped_proxy(side: float) -> None:
    """Admittance causality with the measured force acting through a VE damper b_p:
    both sides of the hand threshold b_p* (Colgate holds: b > KT/2 + B)."""
    K, B, M = 40.0, 0.02, 0.031
    Zs, bstar = _admittance_threshold(K, B, M)
    net = haptic_two_port(LinearPlant(M, B_DEV, 0.0), PIDCoupling(K, B, 0.0, T),
                          causality="admittance", proxy_damping=side * bstar)
    assert net.kind == "g"
    np.testing.assert_allclose(net.p11, 1 / Zs, rtol=1e-9)
    r = llewellyn(net)
    assert r.absolutely_stable is (side > 1)
    # Colgate violated: Re g11 < 0 near Nyquist, no proxy damping helps
    bad = llewellyn(haptic_two_port(LinearPlant(M, B_DEV, 0.0),
                                    PIDCoupling(K, 0.04, 0.0, T), causality="admittance",
                                    proxy_damping=100 * bstar))
    assert not bad.absolutely_stable and bad.min_re_p11 < 0


def test_two_port_admittance_force_forwarded(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The paper's bare structure (f_r = f_h straight to the VE port, no proxy):
    g22 = 0, g21 = 1, so the slack is −(|g12| + Re g12) <= 0 and it is not
    absolutely stable whatever the gains."""
    r = llewellyn(haptic_two_port(LinearPlant(0.031, B_DEV, 0.0),
                                  PIDCoupling(3.5, 0.12, 0.1, T), causality="admittance"))
    p = r.matrix
    np.testing.assert_allclose(p.p22, 0.0)
    np.testing.assert_allclose(r.slack, -(np.abs(p.p12) + p.p12.real), rtol=1e-9, atol=1e-12)
    assert r.margin < 0 and not r.absolutely_stable
    plot_llewellyn(r, str(tmp_path / "l.png"))
    assert (tmp_path / "l.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="proxy"):
        haptic_two_port(LinearPlant(0.031, B_DEV, 0.0), PIDCoupling(1.0, 0.0, 0.0, T),
                        proxy_damping=1.0)


def test_twoport_cli() -> None:
    args = ["stability", "twoport", "--stiffness", "50", "--damping", "0.02", "--period",
            "0.001", "--inertia", "0.031", "--device-damping", "0.05", "--json"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["parameters"] == "h" and d["absolutely_stable"] is True
    res = CliRunner().invoke(app, [*args, "--causality", "admittance", "--proxy-damping",
                                   "1000"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["parameters"] == "g"
    res = CliRunner().invoke(app, [*args, "--causality", "nope"])
    assert res.exit_code == 2


WALL_ARGS = ["--damping", "0", "--period", "0.001", "--device-damping", "0.05"]


@pytest.mark.parametrize(("command", "passing", "failing"), [
    (["stability", "wall", *WALL_ARGS], ["--stiffness", "50"], ["--stiffness", "300"]),
    (["stability", "twoport", "--damping", "0.02", "--period", "0.001", "--inertia",
      "0.031", "--device-damping", "0.05"], ["--stiffness", "50"], ["--stiffness", "500"]),
])
def test_check_exits_1_when_the_verdict_fails(command: list[str], passing: list[str],
                                              failing: list[str]) -> None:
    """``--check``: 1 for not passive / not absolutely stable, 0 otherwise; without it
    always 0."""
    for extra, code in ((passing, 0), (failing, 1)):
        res = CliRunner().invoke(app, [*command, *extra, "--check"])
        assert res.exit_code == code, res.output
    assert CliRunner().invoke(app, [*command, *failing]).exit_code == 0


def test_wall_takes_a_scenario_and_options_override_it() -> None:
    from fuzzycoupling.analysis import device_damping_of, wall_passivity
    from fuzzycoupling.sim import load_scenario

    sc = load_scenario("reproduce_exp1_adaptive")
    res = CliRunner().invoke(app, ["stability", "wall", "reproduce_exp1_adaptive", "--json"])
    assert res.exit_code == 0, res.output
    want = wall_passivity(sc.coupling.K, sc.coupling.B, sc.sim.period, device_damping_of(sc),
                          sc.device.actuator_gain)
    assert json.loads(res.output) == pytest.approx(want.as_dict())
    res = CliRunner().invoke(app, ["stability", "wall", "reproduce_exp1_adaptive", "--json",
                                   "--period", "0.002", "--device-damping", "1"])
    d = json.loads(res.output)
    assert d["period"] == 0.002 and d["device_damping"] == 1.0 and d["passive"] is True
    assert d["actuator_gain"] == sc.device.actuator_gain
    res = CliRunner().invoke(app, ["stability", "wall", "--stiffness", "3"])
    assert res.exit_code == 2 and "--damping" in res.output


def test_zwidth_uses_the_scenario_device_and_period(tmp_path: Path) -> None:
    """``zwidth SCENARIO``: the map of the scenario's T, damping (operator's included),
    mass and actuator gain, as the analysis functions make it."""
    import dataclasses

    from fuzzycoupling.analysis import device_damping_of, zwidth_map, zwidth_scenario
    from fuzzycoupling.sim import load_scenario

    sc = load_scenario("reproduce_exp1_adaptive")
    args = ["--n", "2", "--k-max", "120", "--b-max", "0.05", "--duration", "0.2",
            "--workers", "1"]
    res = CliRunner().invoke(app, ["zwidth", "reproduce_exp1_adaptive", "--out",
                                   str(tmp_path / "z"), *args])
    assert res.exit_code == 0, res.output
    assert "T = 0.001 s, b = 0.01 N·m·s/rad" in res.output
    op = sc.operator
    device = dataclasses.replace(sc.device, viscous_friction=device_damping_of(sc),
                                 coulomb_friction=0.0, torque_limit=float("inf"),
                                 inertia=sc.device.inertia + op.mass * op.radius**2)
    base = zwidth_scenario(period=sc.sim.period, duration=0.2, device=device)
    want = zwidth_map(base, np.linspace(60.0, 120.0, 2), np.linspace(0.0, 0.05, 2),
                      workers=1)
    want.to_csv(tmp_path / "want.csv")
    got = (tmp_path / "z" / "zwidth.csv").read_text()
    assert got == (tmp_path / "want.csv").read_text()
    # not today's default device (b = 0.05, g = 1): the boundary column differs
    res = CliRunner().invoke(app, ["zwidth", "--out", str(tmp_path / "d"), *args])
    assert res.exit_code == 0 and (tmp_path / "d" / "zwidth.csv").read_text() != got
    # an option beside the scenario overrides its value
    res = CliRunner().invoke(app, ["zwidth", "reproduce_exp1_adaptive", "--out",
                                   str(tmp_path / "o"), *args, "--period", "0.002",
                                   "--device-damping", "0.03"])
    assert res.exit_code == 0 and "T = 0.002 s, b = 0.03 N·m·s/rad" in res.output

"""The baselines the paper cites: design rules against the two-port boundary, the
scenario types, the shipped files, and the robustness maps."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from fuzzycoupling.analysis import (
    adams_hannaford_admittance,
    haptic_two_port,
    llewellyn,
    port_energy,
)
from fuzzycoupling.coupling import (
    AdamsHannafordCoupling,
    PassivityController,
    PIDCoupling,
    adams_hannaford_design,
    colgate_design,
)
from fuzzycoupling.experiments import EXPERIMENTS, load_calibration
from fuzzycoupling.experiments.baselines import (
    BASELINES,
    baseline_files,
    baseline_scenario,
)
from fuzzycoupling.experiments.robustness import PAPER_RATIOS, claim_robustness
from fuzzycoupling.models import LinearPlant
from fuzzycoupling.sim import (
    ScenarioError,
    build_coupling,
    iae,
    load_scenario,
    parse_scenario,
    scenario_names,
    shipped_scenario_text,
    simulate,
)

M, B_DEV, T = 0.0335, 0.01, 1e-3


def _verdict(K: float, B: float, **kw: float) -> bool:
    plant = LinearPlant(M, B_DEV, 0.0)
    net = haptic_two_port(plant, PIDCoupling(K, B, 0.0, T), **kw)  # type: ignore[arg-type]
    return llewellyn(net).absolutely_stable


@pytest.mark.parametrize("rule", [adams_hannaford_design, colgate_design])
def test_design_rules_sit_inside_the_two_port_boundary(rule: object) -> None:
    """The rule's coupling is absolutely stable (Llewellyn, computed numerically over
    the Nyquist band by :func:`haptic_two_port`, independent of the closed form the
    rule uses); scaled onto the boundary K·T/2 + B = b it stays so to within 2 %, and
    2 % past it it is not: the rule and the computed boundary agree."""
    d = rule(M, B_DEV, T) if rule is adams_hannaford_design else rule(B_DEV, T)  # type: ignore[operator]
    assert d.K * T / 2 + d.B == pytest.approx(0.9 * B_DEV, rel=1e-12)
    assert _verdict(d.K, d.B)
    on = 1.0 / 0.9
    assert _verdict(d.K * on * 0.98, d.B * on * 0.98)
    assert not _verdict(d.K * on * 1.02, d.B * on * 1.02)


def test_adams_hannaford_split_and_errors() -> None:
    d = adams_hannaford_design(M, B_DEV, T, margin=0.5)
    assert d.K * T / 2 == pytest.approx(d.B) and d.B == pytest.approx(0.25 * B_DEV)
    with pytest.raises(ValueError, match=r"^adams_hannaford_design\.damping = 0\.0: must be > 0 "):
        adams_hannaford_design(M, 0.0, T)
    with pytest.raises(ValueError, match=r"^adams_hannaford_design\.margin = 1\.5: "
                                         r"must be in \(0, 1\]$"):
        adams_hannaford_design(M, B_DEV, T, margin=1.5)


def test_admittance_proxy_is_the_smallest_absolutely_stable_damping() -> None:
    d = adams_hannaford_admittance(LinearPlant(M, B_DEV, 0.0), T)
    assert d.proxy_mass == M and d.proxy_damping >= 2 * M / T
    kw = {"causality": "admittance", "proxy_mass": M}
    assert _verdict(d.K, d.B, proxy_damping=d.proxy_damping, **kw)  # type: ignore[arg-type]
    # 1 % less damping is not absolutely stable (the bisection's tolerance is 0.1 %)
    assert not _verdict(d.K, d.B, proxy_damping=0.99 * d.proxy_damping, **kw)  # type: ignore[arg-type]


def _with_coupling(name: str, table: str) -> str:
    t = shipped_scenario_text(name)
    i, j = t.index("[coupling]"), t.index("[delay]")
    return t[:i] + table + "\n" + t[j:]


def test_adams_hannaford_without_gains_uses_the_rule() -> None:
    s = parse_scenario(tomllib.loads(_with_coupling("reproduce_exp1_constant",
                                                    '[coupling]\ntype = "adams_hannaford"\n')))
    g = s.device.actuator_gain
    r = s.operator.radius
    plant = s.device.plant(extra_inertia=s.operator.mass * r * r)
    d = adams_hannaford_design(plant.inertia, plant.damping, s.sim.period)
    assert s.coupling.design == "adams_hannaford"
    assert (s.coupling.K * g, s.coupling.B * g) == pytest.approx((d.K, d.B), rel=1e-15)
    c = build_coupling(s)
    assert isinstance(c, AdamsHannafordCoupling) and c.ports == "position"
    with pytest.raises(ScenarioError, match=r"^\[coupling\] adams_hannaford K = 1\.0: must be "
                                            r"given with "
                       r"the other of K and B, or neither"):
        parse_scenario(tomllib.loads('[coupling]\ntype = "adams_hannaford"\nK = 1.0\n'))


def test_adams_hannaford_on_positions_is_the_network_on_differenced_positions() -> None:
    """The position-port form equals the velocity-port network fed backward-difference
    velocities (zero initial state), to rounding of the integrated differences."""
    rng = np.random.default_rng(3)
    xr, xi = np.cumsum(rng.normal(size=(2, 400)) * 0.01, axis=1)
    pos = AdamsHannafordCoupling(20.0, 0.3, T, ports="position")
    vel = AdamsHannafordCoupling(20.0, 0.3, T)
    prev = (0.0, 0.0)
    for a, b in zip(xr, xi, strict=True):
        f_pos = pos.step(a, b)
        f_vel = vel.step((a - prev[0]) / T, (b - prev[1]) / T)
        prev = (a, b)
        assert f_pos == pytest.approx(f_vel, rel=1e-9, abs=1e-9)


def test_passivity_scenario_runs_the_observer_on_the_wrapped_coupling() -> None:
    text = _with_coupling("reproduce_exp2_constant", '[coupling]\ntype = "passivity"\n'
                          'wraps = "pid"\nK = 0.5\nB = 0.12\nKi = 0.0\nalpha_max = 5.0\n')
    s = parse_scenario(tomllib.loads(text))
    c = build_coupling(s)
    assert isinstance(c, PassivityController) and isinstance(c.coupling, PIDCoupling)
    tr = simulate(s)
    # the runtime object fed the trace's own inputs gives the trace's commands
    f = [c.step(float(a), float(b)) for a, b in
         zip(tr.x_r, np.concatenate([np.zeros(100), tr.x_i_measured])[:tr.t.size],
             strict=True)]
    np.testing.assert_array_equal(np.array(f), tr.f_i)
    with pytest.raises(ScenarioError, match="wraps = 'spring'"):
        parse_scenario(tomllib.loads('[coupling]\ntype = "passivity"\nwraps = "spring"\n'))
    with pytest.raises(ScenarioError, match="unknown key 'dead_zone'"):
        parse_scenario(tomllib.loads('[coupling]\ntype = "passivity"\nwraps = "pid"\n'
                                     "dead_zone = 0.1\n"))


@pytest.mark.parametrize("exp", EXPERIMENTS, ids=lambda e: e.key)
def test_po_pc_never_acts_on_the_step(exp: object) -> None:
    """What the report states: on the paper's step the observed energy stays > 0 after
    the first sample, so the PO/PC adds no damping and equals the adaptive coupling."""
    cal = load_calibration()
    s = baseline_scenario(exp, "passivity", cal)  # type: ignore[arg-type]
    tr = simulate(s)
    c = build_coupling(s)
    assert isinstance(c, PassivityController)
    n = s.delay.samples(s.sim.period)[0]
    x_fb = np.concatenate([np.zeros(n), tr.x_i_measured])[:tr.t.size]
    energy = []
    for a, b in zip(tr.x_r, x_fb, strict=True):
        c.step(float(a), float(b))
        energy.append(c.components.observed_energy)
    assert min(energy) > 0.0
    adaptive = simulate(baseline_scenario(exp, "adaptive", cal))  # type: ignore[arg-type]
    np.testing.assert_array_equal(tr.x_i, adaptive.x_i)


@pytest.mark.parametrize("exp", EXPERIMENTS[:2], ids=lambda e: e.key)
def test_shipped_baseline_scenarios_agree(exp: object) -> None:
    cal = load_calibration()
    for kind in (*BASELINES[2:4], "passivity"):
        s = baseline_scenario(exp, kind, cal)  # type: ignore[arg-type]
        assert s.name in scenario_names()
        assert load_scenario(s.name) == s


def test_shipped_files_are_what_calibrate_writes() -> None:
    """Every shipped baseline file is the text ``calibrate`` writes (``tune`` re-run:
    deterministic for its seed)."""
    for fname, text in baseline_files(load_calibration()).items():
        assert shipped_scenario_text(fname[:-5]) == text, fname


def test_tuned_baseline_beats_the_paper_gains() -> None:
    cal = load_calibration()
    for e in EXPERIMENTS:
        tuned = simulate(baseline_scenario(e, "tuned", cal))
        assert iae(tuned) < iae(simulate(baseline_scenario(e, "constant", cal)))


def test_display_energy_of_a_resting_run_is_zero() -> None:
    s = load_scenario("reproduce_exp1_constant").with_values(environment__amplitude=0.0)
    assert port_energy(simulate(s)).display[-1] == 0.0


def test_robustness_ratio_equals_single_runs() -> None:
    """A corner of a small map equals two single ``simulate`` runs' IAE ratio."""
    cal = load_calibration()
    m = claim_robustness(cal, n=3, duration=1.0)
    doc = m.summary()
    from fuzzycoupling.experiments.protocol import build_scenario, experiment

    e = experiment("feedback_delay_0.1s")
    g, tc = m.plants["second"]
    common = {"actuator_gain": g, "coulomb_friction": tc, "Ki": cal.Ki, "duration": 1.0}
    a = simulate(build_scenario(e, "adaptive", error_scale=float(m.error_scale[2]),
                                rate_scale=float(m.rate_scale[0]),
                                weight_gain=cal.weight_gain, **common))  # type: ignore[arg-type]
    c = simulate(build_scenario(e, "constant", **common))  # type: ignore[arg-type]
    assert m.ratio["second"]["feedback_delay_0.1s"][0, 2] == iae(a) / iae(c)
    frac = doc["fraction_adaptive_better"]["second"]["feedback_delay_0.1s"]
    assert frac == float(np.mean(m.ratio["second"]["feedback_delay_0.1s"] < 1.0))
    assert set(doc["paper_ratios"]) == set(PAPER_RATIOS)
    assert all(math.isfinite(v) for r in m.ratio.values() for a in r.values()
               for v in a.ravel())


def test_tune_searches_a_baselines_gains() -> None:
    """``tune`` accepts the baseline types: an Adams-Hannaford coupling's K and B (the
    tuned gains are then stated, not the rule's), a passivity coupling's wrapped gains."""
    from fuzzycoupling.analysis import tune
    from fuzzycoupling.sim import dumps_scenario

    s = parse_scenario(tomllib.loads(_with_coupling(
        "reproduce_exp1_constant", '[coupling]\ntype = "adams_hannaford"\n')))
    s = s.with_values(sim__duration=0.5)
    res = tune(s, screen=8, starts=1, max_evaluations=12)
    assert set(res.parameters) == {"K", "B"} and res.scenario.coupling.design == ""
    again = parse_scenario(tomllib.loads(dumps_scenario(res.scenario)))
    assert again.coupling.K == res.scenario.coupling.K
    p = load_scenario("reproduce_exp2_passivity").with_values(sim__duration=0.5)
    res = tune(p, screen=8, starts=1, max_evaluations=12)
    assert res.scenario.coupling.type == "passivity"
    assert "error_scale" in res.parameters

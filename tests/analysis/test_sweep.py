"""Sweeps: Dask cluster equals in-process, an interrupted sweep resumes to identical
results; dead-zone design, tuning and the CLI on small, seeded problems."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import fuzzycoupling.analysis as fa
from fuzzycoupling.analysis import (
    StabilityCriterion,
    SweepError,
    analytic_boundary,
    dead_zone_design,
    parse_sweep,
    read_results,
    run_sweep,
    stability_map,
    tune,
    ultimate_cycle,
)
from fuzzycoupling.cli import app
from fuzzycoupling.sim import (
    dumps_scenario,
    load_scenario,
    parse_scenario,
    scenario_names,
    simulate,
)

SWEEP = {
    "scenario": "paper_exp2_fuzzy", "method": "grid", "chunk_size": 3,
    "parameters": {"coupling.K": [0.3, 1.0, 3.0], "coupling.dead_zone": [0.0, 0.3],
                   "delay.feedback": [0.05, 0.1]},
}


@pytest.fixture(scope="module")
def spec() -> fa.SweepSpec:
    s = parse_sweep(SWEEP)
    # a 1 s run keeps the suite fast; the physics is the same
    return fa.SweepSpec(scenario=s.scenario.with_values(sim__duration=1.0),
                        method=s.method, keys=s.keys, points=s.points,
                        chunk_size=s.chunk_size, criterion=s.criterion)


def test_all_names_exported() -> None:
    assert sorted(fa.__all__) == sorted(n for n in dir(fa) if not n.startswith("_")
                                        and n not in {"criterion", "dead_zone", "energy",
                                                      "parallel", "sweep", "tuning", "twoport",
                                                      "wall", "zwidth"})


def test_dask_cluster_equals_in_process(spec: fa.SweepSpec, tmp_path: Path) -> None:
    from distributed import Client, LocalCluster

    ref = run_sweep(spec, tmp_path / "sync", scheduler="sync", progress=False)
    with LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        got = run_sweep(spec, tmp_path / "dask", scheduler=client, progress=False)
    assert ref.n_points == got.n_points == 12
    assert (tmp_path / "sync" / "results.csv").read_bytes() == \
        (tmp_path / "dask" / "results.csv").read_bytes()
    assert ref.maps and ref.maps[0].stat().st_size > 1000


def test_interrupted_sweep_resumes_identically(spec: fa.SweepSpec, tmp_path: Path) -> None:
    ref = run_sweep(spec, tmp_path / "ref", scheduler="sync", progress=False, maps=False)

    def kill_after_two(i: int) -> None:
        if i == 1:
            raise KeyboardInterrupt

    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, scheduler="sync", progress=False, on_chunk=kill_after_two)
    done = sorted(p.name for p in (out / "chunks").glob("chunk_*.csv"))
    assert done == ["chunk_00000.csv", "chunk_00001.csv"]
    (out / "chunks" / "chunk_00002.csv.tmp999").write_text("half a chunk")  # torn write
    seen: list[int] = []
    r = run_sweep(spec, out, scheduler="sync", progress=False, maps=False,
                  on_chunk=seen.append)
    assert r.resumed_chunks == 2 and sorted(seen) == [2, 3]
    assert (out / "results.csv").read_bytes() == ref.results.read_bytes()
    other = fa.SweepSpec(scenario=spec.scenario, method="grid", keys=spec.keys,
                         points=spec.points[:3], chunk_size=3, criterion=spec.criterion)
    with pytest.raises(SweepError, match="another sweep"):
        run_sweep(other, out, scheduler="sync", progress=False)


def test_monte_carlo_is_seeded() -> None:
    data = {"scenario": "paper_exp1_pid", "method": "monte_carlo", "samples": 5,
            "seed": 3, "parameters": {"coupling.K": {"low": 0.1, "high": 10.0,
                                                     "log": True}}}
    a, b = parse_sweep(data), parse_sweep(data)
    assert a.points == b.points
    assert all(0.1 <= p[0] <= 10.0 for p in a.points)
    with pytest.raises(SweepError, match=r"^\[parameters\] 'coupling\.K' = \[1\.0\]: must be a "
                       r"monte_carlo parameter: \{low, high\[, log\]\}$"):
        parse_sweep({**data, "parameters": {"coupling.K": [1.0]}})
    with pytest.raises(ValueError, match=r"^sweep key = 'coupling\.nope': must be a scenario "
                       r"value "):
        parse_sweep({**SWEEP, "parameters": {"coupling.nope": [1.0]}})


def test_dead_zone_design_and_map() -> None:
    s = load_scenario("paper_exp2_fuzzy").with_values(sim__duration=1.0)
    d = dead_zone_design(s, np.array([0.0, 0.2, 0.5]), np.array([0.5, 1.0]),
                         delay=0.1, ve_bound=1.0)
    assert d.stable.shape == (3, 2) and d.delay == 0.1 and d.ve_bound == 1.0
    assert np.isfinite(d.iae).all()
    m = stability_map(s, np.array([0.5, 50.0]), np.array([0.1, 0.5]),
                      np.array([0.0, 0.1]))
    assert m.stable.shape == (2, 2, 2)
    assert m.stable[0].all()  # a soft coupling is stable at both delays
    assert not m.stable[1, :, 1].any()  # a stiff one is not, behind a 0.1 s delay


def test_scenario_toml_round_trip() -> None:
    for name in scenario_names():
        s = load_scenario(name)
        assert parse_scenario(tomllib.loads(dumps_scenario(s)), name=name) == s


def _hand_ultimate(s: fa.SweepSpec | object) -> tuple[float, float]:
    """No delay, by hand.  With a = b/M, e = e^{−aT}, the ZOH equivalent of
    1/(M s² + b s) is G(z) = (αz + β)/(b(z − 1)(z − e)), α = T − (1 − e)/a,
    β = (1 − e)/a − Te.  Under K the characteristic polynomial is
    z² + (Kα/b − 1 − e) z + (e + Kβ/b); its roots leave the unit circle as a complex
    pair when the constant term reaches 1: Ku = b(1 − e)/β (→ 2b/T as aT → 0), at
    the angle θ with 2cos θ = 1 + e − Ku α/b, so Tu = 2πT/θ."""
    sc = load_scenario("paper_exp1_pid")
    op = sc.operator
    M = sc.device.joint_inertia + op.mass * op.radius**2
    b, T = sc.device.viscous_friction, sc.sim.period
    a = b / M
    e = math.exp(-a * T)
    al, be = T - (1 - e) / a, (1 - e) / a - T * e
    Ku = b * (1 - e) / be
    return Ku, 2 * math.pi * T / math.acos((1 + e - Ku * al / b) / 2)


def test_ultimate_cycle_without_delay_by_hand() -> None:
    Ku, Tu = _hand_ultimate(None)
    zn = ultimate_cycle(load_scenario("paper_exp1_pid"))
    assert zn is not None
    assert zn.ultimate_gain == pytest.approx(Ku, rel=1e-9)
    assert zn.ultimate_period == pytest.approx(Tu, rel=1e-9)
    assert zn.gains.K == pytest.approx(0.6 * Ku, rel=1e-9)


def test_ultimate_cycle_with_feedback_delay() -> None:
    """Experiment 2 (0.1 s feedback delay, n = 100 samples).  Reference 1: the
    continuous limit, loop K e^{−sτ'}/(s(Ms + b)) with τ' = τ + T/2 (the hold's half
    sample): the phase −90° − atan(ωM/b) − ωτ' reaches −180° where
    atan(ωM/b) + ωτ' = π/2, and Ku = ω√(M²ω² + b²); the sampling error is O(T/τ),
    1 %.  Reference 2 (exact): the closed-loop poles of the sampled loop with the
    delay as n extra states straddle the unit circle at Ku(1 ∓ 1 %), the critical
    pair at the angle 2πT/Tu.  And the simulated linear loop oscillates at 1.02 Ku
    but not at 0.98 Ku."""
    import control
    from scipy.optimize import brentq

    sc = load_scenario("paper_exp2_pid")
    zn = ultimate_cycle(sc)
    assert zn is not None
    op = sc.operator
    M = sc.device.joint_inertia + op.mass * op.radius**2
    b, T, tau = sc.device.viscous_friction, sc.sim.period, sc.delay.feedback
    w = brentq(lambda w: math.atan(w * M / b) + w * (tau + T / 2) - math.pi / 2, 1e-3, 1e2)
    assert zn.ultimate_gain == pytest.approx(w * math.hypot(M * w, b), rel=0.01)
    assert zn.ultimate_period == pytest.approx(2 * math.pi / w, rel=0.01)

    from fuzzycoupling.models import discretize

    Phi, Gam = discretize(sc.device.plant(extra_inertia=op.mass * op.radius**2), T)
    G = control.ss(Phi, Gam, [[1.0, 0.0]], [[0.0]], dt=T)
    n = round(tau / T)  # z⁻ⁿ as a shift register: well conditioned, unlike its tf
    delay = control.ss(np.eye(n, k=-1), np.eye(n, 1), np.eye(1, n, n - 1), [[0.0]], dt=T)
    for f, inside in ((0.99, True), (1.01, False)):
        poles = control.feedback(f * zn.ultimate_gain * delay * G, 1).poles()
        assert bool(np.abs(poles).max() < 1.0) is inside
    crit = control.feedback(zn.ultimate_gain * delay * G, 1).poles()
    top = crit[np.argmax(np.abs(crit))]
    assert abs(np.angle(top)) == pytest.approx(2 * math.pi * T / zn.ultimate_period,
                                               rel=1e-3)
    lin = sc.with_values(coupling__B=0.0, coupling__Ki=0.0, device__coulomb_friction=0.0,
                         device__torque_limit=float("inf"), sensors__encoder_ppr=0,
                         sensors__force_resolution=0.0, sim__duration=40.0)
    crit_sim = StabilityCriterion()
    assert crit_sim.assess(simulate(lin.with_values(coupling__K=0.98 * zn.ultimate_gain))).stable
    assert not crit_sim.assess(simulate(lin.with_values(
        coupling__K=1.02 * zn.ultimate_gain))).stable


def test_tune_improves_iae_and_stays_stable() -> None:
    s = load_scenario("paper_exp1_pid").with_values(sim__duration=1.0)
    r = tune(s, starts=1, screen=16, max_evaluations=40)
    assert r.verdict.stable
    assert r.iae <= r.initial_iae
    assert r.zn is not None
    # linearised proportional loop: Ku = 2b/T (b = 0.01 N·m·s/rad, T = 1 ms)
    assert r.zn.ultimate_gain == pytest.approx(2 * 0.01 / 1e-3, rel=0.02)


def test_tune_reports_zn_for_delayed_experiment() -> None:
    s = load_scenario("paper_exp2_pid").with_values(sim__duration=1.0)
    r = tune(s, starts=0, screen=8, max_evaluations=10)
    assert r.zn is not None and math.isfinite(r.zn_iae)
    assert r.zn.ultimate_gain == pytest.approx(0.1, rel=0.05)


def test_sweep_map_overlay() -> None:
    """The (K, B) map carries Colgate's line K = 2(b − |B|)/T: exact for a direct
    wall (pid, Ki = 0, no delay, no Coulomb friction), a reference otherwise; other
    key pairs get none."""
    kb = parse_sweep({"scenario": "paper_exp1_pid", "parameters": {
        "coupling.B": [0.0, 0.005], "coupling.K": [1.0, 30.0]}})
    edge = analytic_boundary(kb)
    assert edge is not None and not edge.exact
    np.testing.assert_allclose(edge.y, np.maximum(0, 2 * (0.01 - np.abs(edge.x)) / 1e-3))
    direct = fa.SweepSpec(scenario=kb.scenario.with_values(coupling__Ki=0.0,
                                                           device__coulomb_friction=0.0),
                          method="grid", keys=kb.keys, points=kb.points)
    assert analytic_boundary(direct).exact  # type: ignore[union-attr]
    assert analytic_boundary(parse_sweep(SWEEP)) is None


def test_cli_tune_and_sweep(tmp_path: Path) -> None:
    sc = tmp_path / "s.toml"
    sc.write_text(dumps_scenario(load_scenario("paper_exp1_pid")
                                   .with_values(sim__duration=0.5)))
    out = tmp_path / "tuned.toml"
    res = CliRunner().invoke(app, ["tune", str(sc), "--out", str(out), "--starts", "1"])
    assert res.exit_code == 0, res.output
    assert "Ziegler" in res.output and load_scenario(out).coupling.type == "pid"
    sw = tmp_path / "sw.toml"
    sw.write_text('scenario = "s.toml"\nchunk_size = 2\n[parameters]\n'
                  '"coupling.K" = [1.0, 2.0, 4.0]\n"coupling.B" = [0.1, 0.2]\n')
    res = CliRunner().invoke(app, ["sweep", str(sw), "--out", str(tmp_path / "o"),
                                   "--scheduler", "sync", "--no-progress"])
    assert res.exit_code == 0, res.output
    assert len(read_results(tmp_path / "o" / "results.csv")) == 6
    res = CliRunner().invoke(app, ["sweep", str(tmp_path / "missing.toml"), "--out",
                                   str(tmp_path / "o2")])
    assert res.exit_code == 2


def test_sweep_killed_and_restarted_matches_uninterrupted(tmp_path: Path) -> None:
    """SIGKILL a sweep subprocess once a chunk file exists, restart it on the same
    folder: results.csv equals an uninterrupted run byte for byte and the finished
    chunks are reused, not rewritten (mtimes unchanged).  Bounded: every wait has a
    deadline."""
    (tmp_path / "s.toml").write_text(dumps_scenario(
        load_scenario("paper_exp2_fuzzy").with_values(sim__duration=20.0)))
    sw = tmp_path / "sw.toml"
    sw.write_text('scenario = "s.toml"\nchunk_size = 4\n[parameters]\n'
                  '"coupling.K" = { start = 0.2, stop = 3.0, num = 120 }\n')
    ref = run_sweep(fa.load_sweep(sw), tmp_path / "ref", scheduler="sync", progress=False,
                    maps=False)
    out = tmp_path / "run"
    cmd = [sys.executable, "-c", "import sys; from fuzzycoupling.cli import app; "
           "app(sys.argv[1:])", "sweep", str(sw), "--out", str(out), "--scheduler",
           "sync", "--no-progress"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    deadline = time.monotonic() + 30.0
    chunks = out / "chunks"
    try:
        while not any(chunks.glob("chunk_*.csv")):
            assert time.monotonic() < deadline, "no chunk written within 30 s"
            try:
                proc.wait(timeout=0.005)  # the bounded poll
            except subprocess.TimeoutExpired:
                continue
            pytest.fail(f"sweep ended before it could be killed (exit {proc.returncode})")
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(timeout=10) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        assert proc.stdout is not None and proc.stderr is not None
        proc.stdout.close()
        proc.stderr.close()
    done = {p.name: p.stat().st_mtime_ns for p in chunks.glob("chunk_*.csv")}
    n_chunks = 30
    assert 1 <= len(done) < n_chunks
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=env,
                         check=False)
    assert res.returncode == 0, res.stderr
    assert f"({len(done)} resumed)" in res.stdout
    assert (out / "results.csv").read_bytes() == ref.results.read_bytes()
    assert {n: (chunks / n).stat().st_mtime_ns for n in done} == done
    assert len(list(chunks.glob("chunk_*.csv"))) == n_chunks


@pytest.mark.parametrize("kw, start", [
    ({"starts": -1}, "tune starts = -1: must be >= 0"),
    ({"screen": 0}, "tune screen = 0: must be >= 1"),
    ({"max_evaluations": 0}, "tune max_evaluations = 0: must be >= 1"),
])
def test_tune_refuses_bad_search_sizes(kw: dict[str, int], start: str) -> None:
    # a negative starts once sliced the screen's ranking from the end (ranked[:-1])
    from fuzzycoupling.analysis import tune

    with pytest.raises(ValueError) as info:
        tune(load_scenario("paper_exp1_pid"), **kw)  # type: ignore[arg-type]
    assert str(info.value).startswith(start)


def test_cli_tune_negative_starts_exits_2() -> None:
    res = CliRunner().invoke(app, ["tune", "paper_exp1_pid", "--starts", "-1"])
    assert res.exit_code == 2 and "tune starts = -1: must be >= 0" in res.output

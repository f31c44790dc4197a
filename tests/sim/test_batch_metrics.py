"""Batch runs equal single runs; determinism; metrics on known signals."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzycoupling.sim import (
    SUMMARY_METRICS,
    Metrics,
    Trace,
    compute_metrics,
    iae,
    ise,
    itae,
    load_scenario,
    simulate,
    simulate_batch,
)
from fuzzycoupling.sim.loop import SIGNALS


def _variants() -> list:  # type: ignore[type-arg]
    base = load_scenario("paper_exp1_fuzzy").with_values(sim__duration=1.0)
    out = []
    for i, K in enumerate((0.5, 2.0, 3.5)):
        out.append(base.with_values(coupling__K=K, coupling__dead_zone=0.05 * (i + 1)))
        out.append(base.with_values(coupling__type="pid", coupling__K=K,
                                    delay__feedback=0.01 * i, sensors__force_noise=0.01,
                                    sim__seed=i))
    return out


def test_signals_match_trace_fields() -> None:
    assert Trace.signal_names() == SIGNALS


def test_batch_equals_singles() -> None:
    scen = _variants()
    batch = simulate_batch(scen)
    for s, b in zip(scen, batch, strict=True):
        single = simulate(s)
        for name in Trace.signal_names():
            np.testing.assert_allclose(getattr(b, name), getattr(single, name), rtol=1e-12,
                                       atol=1e-12)


def test_seeded_noise_is_deterministic() -> None:
    s = load_scenario("paper_exp1_pid").with_values(sim__duration=0.5, sensors__force_noise=0.05)
    a, b = simulate(s), simulate(s)
    np.testing.assert_array_equal(a.f_h, b.f_h)
    c = simulate(s.with_values(sim__seed=1))
    assert not np.array_equal(a.f_h, c.f_h)


def test_trace_arrays_are_read_only() -> None:
    tr = simulate(load_scenario("paper_exp1_pid").with_values(sim__duration=0.1))
    with pytest.raises(ValueError):
        tr.x_i[0] = 1.0


def test_metrics_on_a_known_error() -> None:
    tr = simulate(load_scenario("paper_exp1_pid").with_values(sim__duration=2.0))
    e = tr.x_r[:-1] - tr.x_i[:-1]
    T = tr.period
    assert iae(tr) == pytest.approx(np.sum(np.abs(e)) * T, rel=1e-12)
    assert ise(tr) == pytest.approx(np.sum(e * e) * T, rel=1e-12)
    assert itae(tr) == pytest.approx(np.sum(tr.t[:-1] * np.abs(e)) * T, rel=1e-12)
    m = compute_metrics(tr)
    assert m.overshoot == pytest.approx(np.max(tr.x_i) / 1.744 - 1.0, rel=1e-12)
    assert m.peak_force == pytest.approx(2.8)  # the torque limit clamps the step's kick
    assert 0.0 < m.rise_time < m.settling_time < 2.0
    assert iae(tr, window=(0.0, 1.0)) < iae(tr)


def test_fuzzy_beats_pid_on_iae_in_both_experiments() -> None:
    # the paper's Table 2 ordering, with the placeholder parameters
    for exp in (1, 2):
        f = iae(simulate(load_scenario(f"paper_exp{exp}_fuzzy")))
        p = iae(simulate(load_scenario(f"paper_exp{exp}_pid")))
        assert f < p


def test_summary_metrics_are_metrics_fields() -> None:
    import dataclasses

    names = [f.name for f in dataclasses.fields(Metrics)]
    assert len(set(SUMMARY_METRICS)) == len(SUMMARY_METRICS)
    assert set(SUMMARY_METRICS) <= set(names)

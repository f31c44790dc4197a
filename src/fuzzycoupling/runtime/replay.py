"""A recording as a :class:`~fuzzycoupling.sim.Trace`, so the simulator's metrics apply
unchanged, and its plot.

The recording holds what the host saw: the *measured* position stands in for the true
angle ``x_i`` (the encoder's half-count error, 2e-5 rad on the test bed, is the
difference), velocities are backward differences, and ticks missing from the file
(skipped deadlines, records dropped by a stalled disk) are filled by holding the
previous row (zero-order hold), counted in ``filled``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from fuzzycoupling.models import Delays
from fuzzycoupling.runtime.config import parse_servo_scenario
from fuzzycoupling.runtime.recording import Recording, RecordingError
from fuzzycoupling.sim import Scenario, SimSettings, Trace, memory_budget, run_bytes

__all__ = ["plot_recording", "recording_scenario", "recording_to_trace"]


def recording_scenario(rec: Recording) -> Scenario:
    """The scenario stored in the recording's header, at the recorded rate."""
    text = rec.header.get("scenario_toml")
    if not isinstance(text, str):
        raise ValueError("recording header has no scenario_toml; not a servo recording")
    sc = parse_servo_scenario(text, name=str(rec.header.get("scenario", "scenario"))).scenario
    rate = float(rec.header.get("rate", 1.0 / sc.sim.period))
    n = max(1, int(rec["tick"].max()) if len(rec) else 1)
    sim = SimSettings(period=1.0 / rate, duration=n / rate, seed=sc.sim.seed)
    try:
        return sc.replace(sim=sim)
    except ValueError:  # the file's delays are not whole periods of the recorded rate
        return sc.replace(sim=sim, delay=Delays())


def recording_to_trace(rec: Recording) -> tuple[Trace, int]:
    """``(trace, filled)``: the recording on the uniform grid t_k = k/rate, k = 0..max
    tick, and how many ticks were filled by holding the previous row."""
    if len(rec) == 0:
        raise ValueError("recording has no rows")
    n = int(rec["tick"].max()) + 1
    if run_bytes(n, 1) > memory_budget():
        raise RecordingError(f"recording's last tick is {n - 1}: its trace needs "
                             f"{run_bytes(n, 1) / 1024**3:.3g} GiB, more than the memory "
                             f"budget of {memory_budget() / 1024**3:.3g} GiB")
    sc = recording_scenario(rec)
    T = sc.sim.period
    ticks = rec["tick"].astype(np.int64)
    idx = np.full(n, -1, dtype=np.int64)
    idx[ticks] = np.arange(ticks.size)
    have = idx >= 0
    filled = int(np.count_nonzero(~have))
    # forward fill; ticks before the first row take the first row
    pos = np.where(have, np.arange(n), 0)
    np.maximum.accumulate(pos, out=pos)
    idx = idx[pos]
    idx[idx < 0] = idx[have][0]

    def col(name: str) -> np.ndarray:
        return rec[name][idx]

    t = np.arange(n) * T
    x_r, x_i, f_h, f_i, tau = col("x_r"), col("x_i"), col("f_h"), col("f_i"), col("torque")
    v_i = np.concatenate([[0.0], np.diff(x_i) / T])
    v_r = np.concatenate([[0.0], np.diff(x_r) / T])
    impedance = sc.environment.causality == "impedance"
    f_r = -f_i if impedance else f_h
    p_op = f_h * v_i
    e_op = np.concatenate([[0.0], np.cumsum(0.5 * T * (p_op[1:] + p_op[:-1]))])
    e_act = np.concatenate([[0.0], np.cumsum(tau[:-1] * np.diff(x_i))])
    e_env = np.concatenate([[0.0], np.cumsum(f_r[:-1] * np.diff(x_r))])
    arrays = {"t": t, "x_r": x_r, "v_r": v_r, "x_i": x_i, "v_i": v_i, "x_i_measured": x_i,
              "v_i_estimated": v_i, "f_h": f_h, "f_h_true": f_h, "f_r": f_r, "f_i": f_i,
              "torque": tau, "proportional": col("p"), "integral": col("i"),
              "derivative": col("d"), "set_point_weight": col("delta"),
              "energy_operator": e_op, "energy_actuator": e_act, "energy_environment": e_env}
    for a in arrays.values():
        a.flags.writeable = False
    names = {f.name for f in dataclasses.fields(Trace)} - {"scenario"}
    if set(arrays) != names:
        raise RuntimeError(f"Trace signals changed: {sorted(names ^ set(arrays))}")
    return Trace(**arrays, scenario=sc), filled


def plot_recording(rec: Recording, out: str | Path) -> Path:
    """Position, torque and timing of a recording as a PNG (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trace, _ = recording_to_trace(rec)
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax = axes[0]
    ax.plot(trace.t, trace.x_r, "k--", label="x_r (VE)")
    ax.plot(trace.t, trace.x_i, label="x_i (device)")
    ax.set_ylabel("angle (rad)")
    ax.legend(loc="best")
    ax.set_title(f"{trace.scenario.name}: {trace.scenario.coupling.type} coupling, "
                 f"{1 / trace.period:g} Hz")
    ax = axes[1]
    ax.plot(trace.t, trace.f_i, alpha=0.6, label="f_i (coupling)")
    ax.plot(trace.t, trace.torque, label="torque sent")
    ax.set_ylabel("torque (N·m)")
    ax.legend(loc="best")
    ax = axes[2]
    t = rec["tick"] * trace.period
    ax.plot(t, (rec["wall_t"] - t) * 1e6 - np.median((rec["wall_t"] - t) * 1e6),
            ".", ms=1, label="tick start − schedule (µs, median removed)")
    ax.plot(t, rec["sample_age"] * 1e6, ".", ms=1, label="sample age (µs)")
    ax.set_ylabel("µs")
    ax.set_xlabel("t (s)")
    ax.legend(loc="best")
    fig.tight_layout()
    path = Path(out)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path

"""``simulate`` and ``simulate_batch``: pack scenarios into flat arrays and run the one
compiled loop of :mod:`fuzzycoupling.sim.loop`.  ``simulate(s)`` is
``simulate_batch([s])[0]``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.coupling import (
    Coupling,
    FuzzyCoupling,
    PassivityController,
)
from fuzzycoupling.coupling import kernels as ck
from fuzzycoupling.coupling.base import KernelCoupling
from fuzzycoupling.coupling.safety import SAFETY_NPARAMS, SAFETY_STATE_SIZE
from fuzzycoupling.models import DelayedWall, FreeMass, Step, Wall, delay_samples, discretize
from fuzzycoupling.sim import loop as L
from fuzzycoupling.sim.controller import build_coupling, build_safety, paper_engines
from fuzzycoupling.sim.scenario import Scenario
from fuzzycoupling.sim.trace import Trace

__all__ = ["SignalBatch", "simulate", "simulate_batch", "simulate_signals"]

_ENV_CODES = {Step: L.E_STEP, Wall: L.E_WALL, FreeMass: L.E_FREE_MASS,
              DelayedWall: L.E_DELAYED_WALL}


def _stack(rows: list[NDArray[Any]]) -> NDArray[Any]:
    """Rows of different lengths, zero-padded (a spec's header holds its offsets)."""
    out = np.zeros((len(rows), max(r.size for r in rows)), dtype=rows[0].dtype)
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


#: the loop's code of each coupling kernel (``Coupling.kernel_name``)
_KERNEL_CODES = {"fuzzy": L.C_FUZZY, "pid": L.C_PID, "spring_damper": L.C_SPRING_DAMPER,
                 "none": L.C_NONE}


def _kernel_code(coupling: Coupling) -> int:
    code = _KERNEL_CODES.get(getattr(coupling, "kernel_name", ""))
    if code is None:
        raise TypeError(f"coupling: the simulator's loop has no kernel for {coupling!r}")
    return code


class _Engines:
    """The distinct rule-table pairs of a batch, stacked for the loop."""

    def __init__(self) -> None:
        self._index: dict[bytes, int] = {}
        self._arrays: list[tuple[NDArray[Any], ...]] = []

    def add(self, coupling: FuzzyCoupling) -> int:
        arrays = coupling.engine_arrays
        key = b"".join(a.tobytes() for a in arrays)
        if key not in self._index:
            self._index[key] = len(self._arrays)
            self._arrays.append(arrays)
        return self._index[key]

    def pack(self) -> tuple[list[NDArray[Any]], tuple[NDArray[Any], ...]]:
        """``[pos_fspec, pos_ispec, neg_fspec, neg_ispec]`` (stacked) and the scratch
        ``(X, Y, fwork, iwork)`` big enough for every pair."""
        if not self._arrays:  # the loop needs well-formed arrays even when no fuzzy runs
            upper, lower = paper_engines(0.1)
            self.add(FuzzyCoupling(1.0, 0.0, 0.0, 1e-3, engine=upper, negative_engine=lower))
        stacked = [_stack([a[i] for a in self._arrays]) for i in range(4)]
        works = [ck.make_fuzzy_work(a[1], a[3]) for a in self._arrays]
        X, Y = works[0][0], works[0][1]
        fwork = max((w[2] for w in works), key=lambda a: a.size)
        iwork = max((w[3] for w in works), key=lambda a: a.size)
        return stacked, (X, Y, fwork, iwork)


def _selection(signals: Sequence[str]) -> NDArray[np.int64]:
    names = Trace.signal_names()
    sel = np.full(L.N_SIGNALS, -1, dtype=np.int64)
    for row, name in enumerate(signals):
        if name not in names:
            raise ValueError(f"signals: unknown signal {name!r}; allowed: {list(names)}")
        if sel[names.index(name)] >= 0:
            raise ValueError(f"signals: {name!r} is listed twice")
        sel[names.index(name)] = row
    return sel


def device_rows(s: Scenario, h: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The compiled loop's device row (``L.D_*``: plant with the operator's mass,
    damping and stiffness, Coulomb friction, torque limit, exact ZOH matrices over
    ``h`` seconds) and sensor/operator row (``L.Q_*``, ``L.O_*``) of a scenario.

    Shared with the real-time runtime, which steps the same device at a finer ``h``.
    """
    op = s.operator
    r = op.radius
    plant = s.device.plant(extra_inertia=op.mass * r * r, extra_damping=op.damping * r * r,
                           stiffness=op.stiffness * r * r)
    Phi, Gam = discretize(plant, h)
    D = np.empty(L.D_SIZE)
    D[:L.D_PHI00] = (plant.inertia, plant.damping, plant.stiffness,
                     s.device.coulomb_friction, s.device.torque_limit)
    D[L.D_PHI00:] = (Phi[0, 0], Phi[0, 1], Phi[1, 0], Phi[1, 1], Gam[0, 0], Gam[1, 0])
    sen = s.sensors
    f = op.force
    SO = np.array([sen.encoder_resolution, sen.force_resolution, sen.force_noise,
                   sen.velocity_pole(h), op.mass, op.damping, op.stiffness, r, f.code,
                   f.amplitude, f.start, f.duration, f.frequency], dtype=np.float64)
    return D, SO


def _pack(scenarios: Sequence[Scenario], signals: Sequence[str]
          ) -> tuple[tuple[Any, ...], NDArray[np.float64]]:
    N = len(scenarios)
    n_steps = scenarios[0].sim.n_steps
    for s in scenarios:
        if s.sim.n_steps != n_steps:
            raise ValueError("simulate_batch: every scenario needs the same number of steps "
                             f"({scenarios[0].name!r}: {n_steps}, {s.name!r}: "
                             f"{s.sim.n_steps}); simulate them in separate batches")
    T = np.empty(N)
    DEV = np.empty((N, L.D_SIZE))
    SO = np.zeros((N, L.SO_SIZE))
    ENV = np.zeros((N, L.V_SIZE))
    CFG = np.zeros((N, L.I_SIZE), dtype=np.int64)
    CP = np.zeros((N, max(ck.FUZZY_NPARAMS, ck.SD_NPARAMS)))
    CS = np.zeros((N, max(ck.STATE_SIZE, ck.SD_STATE_SIZE)))
    SFP = np.zeros((N, SAFETY_NPARAMS))
    SFS = np.zeros((N, SAFETY_STATE_SIZE))
    PCP = np.zeros((N, ck.PC_NPARAMS))
    PCS = np.zeros((N, ck.PC_STATE_SIZE))
    engines = _Engines()
    ring_len = 1
    for j, s in enumerate(scenarios):
        Tj = s.sim.period
        T[j] = Tj
        DEV[j], SO[j] = device_rows(s, Tj)
        _pack_environment(s, ENV[j], CFG[j])
        fb, comp = s.delay.samples(Tj)
        CFG[j, L.I_FB] = fb
        CFG[j, L.I_COMP] = comp
        CFG[j, L.I_SEED] = s.sim.seed
        ring_len = max(ring_len, fb, comp, int(CFG[j, L.I_ENVDELAY]))
        # the scenario's controller, built where the runtime builds it; its arrays go in
        coupling = build_coupling(s)
        if isinstance(coupling, PassivityController):
            CFG[j, L.I_PASSIVITY] = 1
            PCP[j] = coupling.params
            PCS[j] = coupling.state
            coupling = coupling.coupling
        CFG[j, L.I_COUPLING] = _kernel_code(coupling)
        if isinstance(coupling, KernelCoupling):
            CP[j, :coupling.params.size] = coupling.params
            CS[j, :coupling.state.size] = coupling.state
        if isinstance(coupling, FuzzyCoupling):
            CFG[j, L.I_ENGINE] = engines.add(coupling)
        limits = build_safety(s)
        if limits is not None:
            CFG[j, L.I_SAFETY] = 1
            SFP[j] = limits.kernel_params()
    fuzzy, work = engines.pack()
    ring = np.zeros((N, 3, ring_len))
    sel = _selection(signals)
    out = np.empty((N, len(signals), n_steps + 1))
    return (n_steps, T, DEV, SO, ENV, CFG, CP, CS, SFP, SFS, PCP, PCS, *fuzzy, *work, ring,
            out, sel), out


def _pack_environment(s: Scenario, V: NDArray[np.float64], cfg: NDArray[np.int64]) -> None:
    """The VE's row (``L.V_*``) and its config slots."""
    env = s.environment
    Tj = s.sim.period
    cfg[L.I_ENV] = _ENV_CODES[type(env)]
    if isinstance(env, Step):
        V[L.V_AMP] = env.amplitude
        V[L.V_STEP_K] = math.floor(env.step_time / Tj + 0.5)
    else:
        V[L.V_POS] = getattr(env, "position", math.inf)
        V[L.V_STIFF] = getattr(env, "stiffness", 0.0)
        V[L.V_DAMP] = env.damping
        V[L.V_MASS] = env.mass
        V[L.V_V0] = env.initial_velocity
    if isinstance(env, DelayedWall):
        cfg[L.I_ENVDELAY] = delay_samples("environment.delay", env.delay, Tj)
    cfg[L.I_IMPEDANCE] = 1 if env.causality == "impedance" else 0


def simulate_batch(scenarios: Sequence[Scenario]) -> list[Trace]:
    """Simulate scenarios that share a number of steps, in one compiled loop.

    Each result equals ``simulate`` of the same scenario bit for bit (the single run
    is this loop with N = 1).
    """
    if len(scenarios) == 0:
        return []
    args, out = _pack(scenarios, Trace.signal_names())
    L.run_batch(*args)
    out.flags.writeable = False
    names = Trace.signal_names()
    return [Trace(**{n: out[j, i] for i, n in enumerate(names)},
                  scenario=s) for j, s in enumerate(scenarios)]


@dataclass(frozen=True, eq=False)
class SignalBatch:
    """Selected signals of a batch of runs: ``batch["x_i"]`` is an (N, n + 1) array.

    Attributes
    ----------
    signals : names of the recorded signals, in ``data``'s order
    data : (N, len(signals), n + 1) read-only array
    scenarios : the N scenarios, in order
    """

    signals: tuple[str, ...]
    data: NDArray[np.float64]
    scenarios: tuple[Scenario, ...]

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        if name not in self.signals:
            raise KeyError(f"signal {name!r} was not recorded; recorded: {list(self.signals)}")
        return self.data[:, self.signals.index(name)]

    def __len__(self) -> int:
        return len(self.scenarios)


def simulate_signals(scenarios: Sequence[Scenario], signals: Sequence[str]) -> SignalBatch:
    """Simulate a batch recording only ``signals`` (names of :class:`Trace` arrays).

    The same compiled loop as :func:`simulate_batch`, so each recorded signal equals
    the full trace's bit for bit; recording fewer signals is what makes large sweeps
    fast and small.
    """
    signals = tuple(signals)
    if not signals:
        raise ValueError("signals: name at least one signal to record, e.g. ('x_r', 'x_i')")
    if len(scenarios) == 0:
        raise ValueError("scenarios: the batch is empty")
    args, out = _pack(scenarios, signals)
    L.run_batch(*args)
    out.flags.writeable = False
    return SignalBatch(signals, out, tuple(scenarios))


def simulate(scenario: Scenario) -> Trace:
    """Simulate one scenario; deterministic for its seed."""
    return simulate_batch([scenario])[0]

"""``simulate`` and ``simulate_batch``: pack scenarios into flat arrays and run the one
compiled loop of :mod:`fuzzycoupling.sim.loop`.  ``simulate(s)`` is
``simulate_batch([s])[0]``."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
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
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.models import EnvironmentParam, discretize, environment_row
from fuzzycoupling.sim.controller import build_coupling, build_safety
from fuzzycoupling.sim.loop import (
    N_SIGNALS,
    DeviceParam,
    KernelCode,
    LoopConfig,
    SensingParam,
    run_batch,
)
from fuzzycoupling.sim.scenario import Scenario
from fuzzycoupling.sim.trace import Trace
from fuzzycoupling.validate import invalid

__all__ = ["SignalBatch", "device_rows", "load_simulator", "simulate", "simulate_batch",
           "simulate_signals"]


def _stack(rows: list[NDArray[Any]]) -> NDArray[Any]:
    """Rows of different lengths, zero-padded (a spec's header holds its offsets)."""
    out = np.zeros((len(rows), max(r.size for r in rows)), dtype=rows[0].dtype)
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


#: the loop's code of each coupling kernel (``Coupling.kernel_name``)
_KERNEL_CODES = {"fuzzy": KernelCode.FUZZY, "pid": KernelCode.PID,
                 "spring_damper": KernelCode.SPRING_DAMPER, "none": KernelCode.NONE}


def _kernel_code(coupling: Coupling) -> int:
    code = _KERNEL_CODES.get(getattr(coupling, "kernel_name", ""))
    if code is None:
        raise invalid("coupling", coupling, "one the simulator's loop has a kernel for",
                      TypeError)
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

    def all_paths(self) -> bool | None:
        """None when every pair runs on the grid and Ruspini paths alone (the loop then
        compiles only those; vacuously so when no fuzzy coupling runs), else ``True``."""
        if all(k.ruspini_grid(a[1]) and k.ruspini_grid(a[3]) for a in self._arrays):
            return None
        return True

    def pack(self) -> tuple[NDArray[Any], ...]:
        """``(pos_fspec, pos_ispec, neg_fspec, neg_ispec)`` (stacked) and the scratch
        ``(X, Y, fwork, iwork)`` big enough for every pair."""
        if not self._arrays:
            # no fuzzy coupling runs: the loop needs arrays of the right types only
            f, i = np.zeros((1, 1)), np.zeros((1, 1), dtype=np.int64)
            return (f, i, f, i, np.zeros((1, 2)), np.zeros((1, 1)), np.zeros(1),
                    np.zeros(1, dtype=np.int64))
        stacked = tuple(_stack([a[i] for a in self._arrays]) for i in range(4))
        works = [ck.make_fuzzy_work(a[1], a[3]) for a in self._arrays]
        X, Y = works[0][0], works[0][1]
        fwork = max((w[2] for w in works), key=lambda a: a.size)
        iwork = max((w[3] for w in works), key=lambda a: a.size)
        return (*stacked, X, Y, fwork, iwork)


def _selection(signals: Sequence[str]) -> NDArray[np.int64]:
    names = Trace.signal_names()
    sel = np.full(N_SIGNALS, -1, dtype=np.int64)
    for row, name in enumerate(signals):
        if name not in names:
            raise invalid("signals entry", name, f"one of {list(names)}")
        if sel[names.index(name)] >= 0:
            raise invalid("signals entry", name, "listed once")
        sel[names.index(name)] = row
    return sel


def device_rows(s: Scenario, h: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The compiled loop's device row (:class:`~fuzzycoupling.sim.loop.DeviceParam`:
    plant with the operator's mass, damping and stiffness, Coulomb friction, torque
    limit, exact ZOH matrices over ``h`` seconds) and sensor/operator row
    (:class:`~fuzzycoupling.sim.loop.SensingParam`) of a scenario.

    Shared with the real-time runtime, which steps the same device at a finer ``h``.
    """
    op = s.operator
    r = op.radius
    plant = s.device.plant(extra_inertia=op.mass * r * r, extra_damping=op.damping * r * r,
                           stiffness=op.stiffness * r * r)
    Phi, Gam = discretize(plant, h)
    D = DeviceParam.pack(
        inertia=plant.inertia, damping=plant.damping, stiffness=plant.stiffness,
        coulomb_friction=s.device.coulomb_friction, torque_limit=s.device.torque_limit,
        phi00=Phi[0, 0], phi01=Phi[0, 1], phi10=Phi[1, 0], phi11=Phi[1, 1],
        gamma0=Gam[0, 0], gamma1=Gam[1, 0])
    sen = s.sensors
    f = op.force
    SO = SensingParam.pack(
        encoder_resolution=sen.encoder_resolution, force_resolution=sen.force_resolution,
        force_noise=sen.force_noise, velocity_pole=sen.velocity_pole(h),
        operator_mass=op.mass, operator_damping=op.damping,
        operator_stiffness=op.stiffness, radius=r, force_shape=f.code,
        force_amplitude=f.amplitude, force_start=f.start, force_duration=f.duration,
        force_frequency=f.frequency)
    return D, SO


def _pack(scenarios: Sequence[Scenario], signals: Sequence[str]
          ) -> tuple[tuple[Any, ...], NDArray[np.float64]]:
    """``run_batch``'s arguments for ``scenarios`` recording ``signals``, and the
    output array they fill."""
    N = len(scenarios)
    n_steps = scenarios[0].sim.n_steps
    for s in scenarios:
        if s.sim.n_steps != n_steps:
            raise invalid(f"simulate_batch: scenario {s.name!r} steps", s.sim.n_steps,
                          f"{n_steps}, those of {scenarios[0].name!r} (simulate them in "
                          "separate batches)")
    T = np.empty(N)
    DEV = np.empty((N, DeviceParam.size()))
    SEN = np.zeros((N, SensingParam.size()))
    ENV = np.zeros((N, len(EnvironmentParam)))
    CFG = np.zeros((N, len(LoopConfig)), dtype=np.int64)
    CP = np.zeros((N, max(ck.FuzzyParam.size(), ck.SpringDamperParam.size())))
    CS = np.zeros((N, max(ck.PIDState.size(), ck.SpringDamperState.size())))
    SFP = np.zeros((N, SAFETY_NPARAMS))
    SFS = np.zeros((N, SAFETY_STATE_SIZE))
    PCP = np.zeros((N, ck.PassivityParam.size()))
    PCS = np.zeros((N, ck.PassivityState.size()))
    engines = _Engines()
    ring_len = 1
    for j, s in enumerate(scenarios):
        Tj = s.sim.period
        T[j] = Tj
        DEV[j], SEN[j] = device_rows(s, Tj)
        env = environment_row(s.environment, Tj)
        ENV[j] = env.params
        cfg = CFG[j]
        cfg[LoopConfig.ENVIRONMENT] = env.kind
        cfg[LoopConfig.ENVIRONMENT_DELAY] = env.delay
        cfg[LoopConfig.IMPEDANCE] = 1 if env.impedance else 0
        fb, comp = s.delay.samples(Tj)
        cfg[LoopConfig.FEEDBACK_DELAY] = fb
        cfg[LoopConfig.COMPUTATION_DELAY] = comp
        cfg[LoopConfig.SEED] = s.sim.seed
        ring_len = max(ring_len, fb, comp, env.delay)
        # the scenario's controller, built where the runtime builds it; its arrays go in
        coupling = build_coupling(s)
        if isinstance(coupling, PassivityController):
            cfg[LoopConfig.PASSIVITY] = 1
            PCP[j] = coupling.params
            PCS[j] = coupling.state
            coupling = coupling.coupling
        cfg[LoopConfig.COUPLING] = _kernel_code(coupling)
        if isinstance(coupling, KernelCoupling):
            CP[j, :coupling.params.size] = coupling.params
            CS[j, :coupling.state.size] = coupling.state
        if isinstance(coupling, FuzzyCoupling):
            cfg[LoopConfig.ENGINE] = engines.add(coupling)
        limits = build_safety(s)
        if limits is not None:
            cfg[LoopConfig.SAFETY] = 1
            SFP[j] = limits.kernel_params()
    scratch = (np.zeros((N, 3, ring_len)), np.zeros(3, dtype=np.int64),
               np.zeros(1, dtype=np.uint64))
    out = np.empty((N, len(signals), n_steps + 1))
    return (n_steps, (T, DEV, SEN, ENV, CFG), (CP, CS, PCP, PCS, SFP, SFS), engines.pack(),
            scratch, out, _selection(signals), engines.all_paths(),
            True if CFG[:, LoopConfig.SAFETY].any() else None), out


def simulate_batch(scenarios: Sequence[Scenario]) -> list[Trace]:
    """Simulate scenarios that share a number of steps, in one compiled loop.

    Each result equals ``simulate`` of the same scenario bit for bit (the single run
    is this loop with N = 1).
    """
    if len(scenarios) == 0:
        return []
    args, out = _pack(scenarios, Trace.signal_names())
    run_batch(*args)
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
            raise KeyError(f"signal = {name!r}: must be one recorded, {list(self.signals)}")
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
        raise invalid("signals", signals, "at least one signal to record, e.g. ('x_r', 'x_i')")
    if len(scenarios) == 0:
        raise invalid("scenarios", scenarios, "a non-empty batch")
    args, out = _pack(scenarios, signals)
    run_batch(*args)
    out.flags.writeable = False
    return SignalBatch(signals, out, tuple(scenarios))


def simulate(scenario: Scenario) -> Trace:
    """Simulate one scenario; deterministic for its seed."""
    return simulate_batch([scenario])[0]


def load_simulator(*scenarios: Scenario) -> None:
    """Load the compiled simulator in this process (from numba's cache, or compile it)
    by simulating one period; a pool calls it before it forks its workers, so that
    they inherit the loaded kernels instead of each loading them again.

    The loop is compiled in two variants (:func:`run_batch`'s ``all_paths``): give the
    scenarios a pool will run, and the variants they need are loaded; without any, the
    one that PID, spring-damper and the paper's fuzzy couplings use."""
    if not scenarios:
        scenarios = (Scenario(),)
    for s in scenarios:
        simulate(replace(s, sim=replace(s.sim, duration=s.sim.period)))

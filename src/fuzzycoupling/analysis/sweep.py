"""Parameter sweeps over any scenario values, chunked, resumable, run on every core
(local worker processes) or a Dask cluster.

Sweep file (TOML)::

    scenario = "paper_exp2_fuzzy"     # shipped name, or a path relative to this file
    method = "grid"                   # or "monte_carlo"
    chunk_size = 64                   # points per chunk (one batch simulation)
    samples = 200                     # monte_carlo only
    seed = 0                          # monte_carlo only
    [parameters]                      # dotted scenario keys
    "coupling.K" = [0.5, 1.0, 2.0]                      # grid: values
    "coupling.dead_zone" = { start = 0.0, stop = 0.5, num = 6 }   # grid: linspace
    "operator.mass" = { low = 0.05, high = 0.2 }        # monte_carlo: uniform
    "coupling.B" = { low = 0.01, high = 1.0, log = true }  # monte_carlo: log-uniform
    [criterion]                       # optional StabilityCriterion thresholds

``run_sweep`` writes ``OUT/sweep.json`` (the manifest: the sweep's fingerprint, keys,
points, chunk size and columns) and ``OUT/chunks/chunk_NNNNN.csv`` as each chunk
finishes, each written to a temporary name, ``fsync``-ed and renamed.  A chunk file
ends in a footer line ``# chunk N of sweep F: R rows, sha256 H`` (its number, the
sweep's fingerprint, its row count and the SHA-256 of the bytes before the footer).
An interrupted sweep restarted on the same ``OUT`` reuses only the chunks that
validate against the manifest (footer, checksum, columns, row count, indices, every
value parses) and recomputes the others (missing, emptied, cut short, half-written,
edited).  Then ``OUT/results.csv`` (one tidy row per point, values written with
``repr`` so they read back exactly; a metric that does not exist, such as the
settling time of a run that never settles (``not settled``), is an empty cell, read
back as nan) and maps of the first two parameters: stability
``OUT/map_<x>__<y>.png`` and IAE ``OUT/map_iae_<x>__<y>.png``.

Budget, checked when the file is read, before anything is allocated: at most
:data:`MAX_POINTS` points (the product of the grid's axis lengths, or ``samples``),
and a chunk's batch (``chunk_size`` full traces of the scenario) within the memory
budget of :mod:`fuzzycoupling.sim.budget`.  Every value must be finite, and each
grid value (each Monte Carlo bound) must make a valid scenario on its own.

Analytic overlay (:func:`analytic_boundary`): when the two mapped keys are
``coupling.K`` and ``coupling.B``, the map carries Colgate & Schenkel's passivity
boundary ``K = 2(b − g|B|)/(g T)`` (b the device's viscous damping plus the
operator's, g the actuator gain), which is the renderable edge of a direct sampled
wall (Ki = 0, no delay, linear device); otherwise it is drawn as a reference (a
delay, an integral term, Coulomb friction or a fuzzy weighting all move the real
edge).  Other pairs of keys get no overlay: an edge in, e.g., (K, dead zone) or
(K, delay) with the derivative term on has no closed form; the linear
proportional-only edge in (K, delay) is :func:`fuzzycoupling.analysis.ultimate_cycle`.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import hashlib
import io
import itertools
import json
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fuzzycoupling import sim
from fuzzycoupling.analysis._evaluate import Row, evaluate_points
from fuzzycoupling.analysis._execute import Scheduler, check_scheduler, execute
from fuzzycoupling.analysis.criterion import STATUSES, StabilityCriterion
from fuzzycoupling.analysis.parallel import WorkerPool
from fuzzycoupling.analysis.wall import device_damping_of, passivity_boundary_stiffness
from fuzzycoupling.files import atomic_write, read_text, read_toml, write_json
from fuzzycoupling.sim import Scenario
from fuzzycoupling.validate import invalid

__all__ = ["AnalyticBoundary", "SweepError", "SweepResult", "SweepSpec", "analytic_boundary",
           "load_sweep", "parse_sweep", "plot_iae_map", "plot_sweep_map", "read_results",
           "run_sweep"]

METHODS = ("grid", "monte_carlo")
#: Largest number of points a sweep may have (grid product or Monte Carlo samples).
MAX_POINTS = 1_000_000


class SweepError(ValueError):
    """A sweep file that does not fit the schema, or an output folder of another sweep."""


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base scenario and the points to evaluate."""

    scenario: Scenario
    method: str
    keys: tuple[str, ...]
    points: tuple[tuple[float, ...], ...]
    chunk_size: int = 64
    criterion: StabilityCriterion = field(default_factory=StabilityCriterion)

    @property
    def n_chunks(self) -> int:
        """Number of chunks."""
        return math.ceil(len(self.points) / self.chunk_size)

    def chunk(self, i: int) -> list[dict[str, float]]:
        """The points of chunk ``i`` as dicts."""
        sl = self.points[i * self.chunk_size:(i + 1) * self.chunk_size]
        return [dict(zip(self.keys, p, strict=True)) for p in sl]

    def fingerprint(self) -> str:
        """A hash of everything that decides the results (resumes must match it)."""
        text = repr((self.scenario, self.keys, self.points, self.chunk_size,
                     self.criterion))
        return hashlib.sha256(text.encode()).hexdigest()


def _number(key: str, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise invalid(f"[parameters] {key!r} {name}", value, "a number", SweepError)
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        raise invalid(f"[parameters] {key!r} {name}", value, "finite", SweepError)
    return v


def _axis_length(key: str, spec: Any, max_points: int) -> int:
    """The number of values of a grid axis, checked before any is made."""
    if isinstance(spec, list) and spec:
        return len(spec)
    if isinstance(spec, Mapping) and "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise invalid(f"[parameters] {key!r} num", num, "an integer >= 1", SweepError)
        if num > max_points:
            raise invalid(f"[parameters] {key!r} num", num,
                          f"<= {max_points}, the points a sweep may have", SweepError)
        return num
    return 1  # _grid_values gives the error


def _grid_values(key: str, spec: Any) -> list[float]:
    if isinstance(spec, list) and spec:
        return [_number(key, f"value {i}", v) for i, v in enumerate(spec)]
    if isinstance(spec, Mapping) and set(spec) <= {"start", "stop", "num", "log"} and \
            {"start", "stop", "num"} <= set(spec):
        num = spec["num"]
        start = _number(key, "start", spec["start"])
        stop = _number(key, "stop", spec["stop"])
        if not math.isfinite(stop - start):
            raise invalid(f"[parameters] {key!r} (start, stop)", (start, stop),
                          "a finite stop - start (the spacing overflows)", SweepError)
        if spec.get("log", False):
            if start <= 0 or stop <= 0:
                raise invalid(f"[parameters] {key!r} (start, stop)", (start, stop),
                              "> 0 for log spacing", SweepError)
            values = np.geomspace(start, stop, num)
        else:
            values = np.linspace(start, stop, num)
        if not np.isfinite(values).all():
            raise invalid(f"[parameters] {key!r} (start, stop, num)", (start, stop, num),
                          "a spacing whose values are all finite", SweepError)
        return [float(v) for v in values]
    raise invalid(f"[parameters] {key!r}", spec, "a grid parameter: a list of numbers or "
                  "{start, stop, num[, log]}", SweepError)


def _mc_bounds(key: str, spec: Any) -> tuple[float, float, bool]:
    if not (isinstance(spec, Mapping) and {"low", "high"} <= set(spec) <= {"low", "high",
                                                                            "log"}):
        raise invalid(f"[parameters] {key!r}", spec, "a monte_carlo parameter: "
                      "{low, high[, log]}", SweepError)
    lo, hi = _number(key, "low", spec["low"]), _number(key, "high", spec["high"])
    if not lo <= hi:
        raise invalid(f"[parameters] {key!r} (low, high)", (lo, hi), "low <= high",
                      SweepError)
    log = bool(spec.get("log", False))
    if log and lo <= 0:
        raise invalid(f"[parameters] {key!r} low", lo, "> 0 for log sampling", SweepError)
    if not math.isfinite(hi - lo):
        raise invalid(f"[parameters] {key!r} (low, high)", (lo, hi),
                      "a finite range (high - low overflows)", SweepError)
    return lo, hi, log


def _mc_values(key: str, spec: Any, rng: np.random.Generator, n: int) -> np.ndarray:
    lo, hi, log = _mc_bounds(key, spec)
    u = rng.random(n)
    if log:
        out: np.ndarray = np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo)))
        return out
    return lo + u * (hi - lo)


def _check_budget(scenario: Scenario, n_points: int, chunk: int, max_points: int) -> None:
    """Refuse a sweep above :data:`MAX_POINTS` or whose chunk batch exceeds the
    memory budget, before any point is made."""
    if n_points > max_points:
        raise invalid("number of sweep points", n_points, f"<= {max_points} (split the "
                      "sweep into several sweep files)", SweepError)
    n_batch = min(chunk, n_points)
    need = n_batch * sim.run_bytes(scenario.sim.n_steps, 1)
    budget = sim.memory_budget()
    if need > budget:
        raise invalid("chunk_size", chunk, f"smaller: a batch of {n_batch} runs of "
                      f"{scenario.sim.n_steps} steps needs {need / 1024**3:.3g} GiB, more "
                      f"than the memory budget of {budget / 1024**3:.3g} GiB", SweepError)


def _check_values(scenario: Scenario, keys: tuple[str, ...],
                  axes: list[list[float]]) -> None:
    """Each value on its own must make a valid scenario (ScenarioError naming it)."""
    from fuzzycoupling.analysis._evaluate import apply_values

    for key, values in zip(keys, axes, strict=True):
        for v in dict.fromkeys(values):
            apply_values(scenario, {key: v})


def _points(data: Mapping[str, Any], scenario: Scenario, method: str,
            params: Mapping[str, Any], chunk: int,
            max_points: int) -> tuple[tuple[float, ...], ...]:
    keys = tuple(params)
    if method == "grid":
        n_points = math.prod(_axis_length(k, params[k], max_points) for k in keys)
        _check_budget(scenario, n_points, chunk, max_points)
        axes = [_grid_values(k, params[k]) for k in keys]
        # a {start, stop, num} axis is checked at its ends: limits are intervals
        _check_values(scenario, keys, [a if isinstance(params[k], list) else [a[0], a[-1]]
                                       for k, a in zip(keys, axes, strict=True)])
        return tuple(tuple(p) for p in itertools.product(*axes))
    n = data.get("samples")
    seed = data.get("seed", 0)
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise invalid("samples", n, "an integer >= 1 for monte_carlo", SweepError)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise invalid("seed", seed, "an integer >= 0", SweepError)
    _check_budget(scenario, n, chunk, max_points)
    _check_values(scenario, keys, [list(_mc_bounds(k, params[k])[:2]) for k in keys])
    rng = np.random.default_rng(seed)
    cols = [_mc_values(k, params[k], rng, n) for k in keys]
    return tuple(tuple(float(c[i]) for c in cols) for i in range(n))


def parse_sweep(data: Mapping[str, Any], *, base_dir: Path | None = None,
                max_points: int = MAX_POINTS) -> SweepSpec:
    """Validate a sweep table (as ``tomllib`` returns it); at most ``max_points``
    points."""
    allowed = ("scenario", "method", "chunk_size", "samples", "seed", "parameters",
               "criterion")
    for k in data:
        if k not in allowed:
            raise invalid(f"unknown key {k!r}", data[k], f"left out; allowed: "
                          f"{', '.join(allowed)}", SweepError)
    src = data.get("scenario")
    if not isinstance(src, str):
        raise invalid("scenario", src, "a shipped name or a .toml path", SweepError)
    scenario = sim.load_scenario(sim.scenario_source(src, base_dir=base_dir))
    method = data.get("method", "grid")
    if method not in METHODS:
        raise invalid("method", method, f"one of {list(METHODS)}", SweepError)
    chunk = data.get("chunk_size", 64)
    if not isinstance(chunk, int) or isinstance(chunk, bool) or chunk < 1:
        raise invalid("chunk_size", chunk, "an integer >= 1", SweepError)
    params = data.get("parameters")
    if not isinstance(params, Mapping) or not params:
        raise invalid("[parameters]", params, "a table of at least one dotted key",
                      SweepError)
    crit_t = data.get("criterion", {})
    if not isinstance(crit_t, Mapping):
        raise invalid("criterion", crit_t, "a table [criterion]", SweepError)
    try:
        criterion = StabilityCriterion(**crit_t)
    except (TypeError, ValueError) as exc:
        raise SweepError(f"[criterion] {exc}") from None
    points = _points(data, scenario, method, params, chunk, max_points)
    return SweepSpec(scenario=scenario, method=method, keys=tuple(params), points=points,
                     chunk_size=chunk, criterion=criterion)


def load_sweep(path: str | Path, *, max_points: int = MAX_POINTS) -> SweepSpec:
    """Load and validate a sweep file (read within the input-file cap of
    :mod:`fuzzycoupling.files`); raises :class:`SweepError` (naming the file, and the
    line for a decoding or TOML error) or ``ScenarioError``."""
    p = Path(path)
    data = read_toml(p, SweepError, what="sweep file")
    return parse_sweep(data, base_dir=p.parent, max_points=max_points)


@dataclass(frozen=True)
class SweepResult:
    """Where the results went and how much was reused from an earlier run
    (``recomputed_chunks``: chunk files found damaged and computed again)."""

    results: Path
    maps: tuple[Path, ...]
    n_points: int
    n_chunks: int
    resumed_chunks: int
    recomputed_chunks: int = 0


def _columns(spec: SweepSpec) -> list[str]:
    return ["index", *spec.keys, "status", "stable", "growth", "late_amplitude",
            *sim.SUMMARY_METRICS]


def _csv_text(columns: list[str], rows: list[Row]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(c, r[c]) for c in columns])
    return buf.getvalue()


def _cell(column: str, value: object) -> object:
    """A value as its CSV cell: a float by ``repr``; a metric that does not exist
    (nan) empty."""
    if not isinstance(value, float):
        return value
    if column in sim.SUMMARY_METRICS and math.isnan(value):
        return ""
    return repr(value)


_FOOTER = re.compile(r"# chunk (\d+) of sweep ([0-9a-f]{16}): (\d+) rows, sha256 "
                     r"([0-9a-f]{64})\n\Z")


def _write_chunk(path: Path, i: int, fp: str, columns: list[str], rows: list[Row]) -> None:
    """Chunk ``i``'s rows with the footer that lets a resume validate it; written to a
    temporary name, ``fsync``-ed and renamed (a chunk file is whole or absent)."""
    body = _csv_text(columns, rows)
    digest = hashlib.sha256(body.encode("utf-8")).hexdigest()
    with atomic_write(path) as fh:
        fh.write(body + f"# chunk {i} of sweep {fp[:16]}: {len(rows)} rows, sha256 {digest}\n")


def _parse_rows(text: str, name: str, columns: list[str] | None = None) -> list[Row]:
    """Rows of a results or chunk CSV (``#`` lines skipped); SweepError naming the
    file and line of the first malformed one."""
    rows: list[Row] = []
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
    table = list(csv.reader(lines))
    if not table:
        raise SweepError(f"{name}: empty; expected a header row")
    header = table[0]
    if columns is not None and header != columns:
        raise SweepError(f"{name}, line 1: columns {header} are not the sweep's {columns}")
    for line_no, rec in enumerate(table[1:], start=2):
        if len(rec) != len(header):
            raise SweepError(f"{name}, line {line_no}: {len(rec)} cells, expected "
                             f"{len(header)}")
        row: Row = {}
        for k, v in zip(header, rec, strict=True):
            try:
                if k == "index":
                    row[k] = int(v)
                elif k == "stable":
                    row[k] = {"True": True, "False": False}[v]
                elif k == "status":
                    if v not in STATUSES:
                        raise ValueError(v)
                    row[k] = v
                elif v == "" and k in sim.SUMMARY_METRICS:
                    row[k] = math.nan  # a metric that does not exist (_cell)
                else:
                    row[k] = float(v)
            except (KeyError, ValueError):
                raise SweepError(f"{name}, line {line_no}, column {k!r}: {v!r} is not a "
                                 "valid value") from None
        rows.append(row)
    return rows


def read_results(path: str | Path) -> list[Row]:
    """Read a results or chunk CSV back into rows (numbers as float, ``stable`` bool);
    raises :class:`SweepError` naming the file and line of a malformed row."""
    return _parse_rows(read_text(path, SweepError, what="results file"), str(path))


def _read_chunk(path: Path, spec: SweepSpec, i: int, columns: list[str],
                fp: str) -> list[Row] | None:
    """Chunk ``i``'s rows if its file validates against the sweep, else None."""
    try:
        text = read_text(path, SweepError, what="chunk file")
    except SweepError:  # absent, unreadable, larger than the cap or not UTF-8
        return None
    cut = text.rfind("\n", 0, len(text) - 1) + 1
    m = _FOOTER.match(text, cut)
    expected = [i * spec.chunk_size + j for j in range(len(spec.chunk(i)))]
    if m is None or (int(m[1]), m[2], int(m[3])) != (i, fp[:16], len(expected)):
        return None
    if hashlib.sha256(text[:cut].encode("utf-8")).hexdigest() != m[4]:
        return None
    try:
        rows = _parse_rows(text[:cut], str(path), columns)
    except SweepError:
        return None
    return rows if [r["index"] for r in rows] == expected else None


def _open_manifest(out: Path, spec: SweepSpec, fp: str, columns: list[str]) -> None:
    """Check ``OUT/sweep.json`` is this sweep's, or write it (atomically, fsync-ed)."""
    manifest = out / "sweep.json"
    if manifest.exists():
        try:
            old = json.loads(read_text(manifest, SweepError, what="sweep manifest"))
            old_fp = old.get("fingerprint") if isinstance(old, dict) else None
        except (SweepError, json.JSONDecodeError, RecursionError):
            raise SweepError(f"{manifest} is damaged (not the JSON a sweep writes); use a "
                             "new --out folder or delete it") from None
        if old_fp != fp:
            raise SweepError(f"{out} holds results of another sweep (fingerprint {old_fp}); "
                             "use a new --out folder or delete it")
        return
    write_json(manifest, {"fingerprint": fp, "keys": list(spec.keys),
                          "n_points": len(spec.points), "chunk_size": spec.chunk_size,
                          "columns": columns})


def _merge(spec: SweepSpec, columns: list[str], chunk_path: Callable[[int], Path],
           fp: str, results: Path) -> list[Row]:
    """Write ``results.csv`` chunk by chunk; returns the map's columns of every row."""
    keep = [*spec.keys[:2], "stable", "iae"]
    map_rows: list[Row] = []
    with atomic_write(results) as fh:
        fh.write(_csv_text(columns, []))
        for i in range(spec.n_chunks):
            rows = _read_chunk(chunk_path(i), spec, i, columns, fp)
            if rows is None:
                raise SweepError(f"{chunk_path(i)} changed while the sweep ran; run it "
                                 "again to recompute it")
            fh.write(_csv_text(columns, rows).partition("\n")[2])
            map_rows.extend({k: r[k] for k in keep} for r in rows)
    return map_rows


def _run_chunk(scenario: Scenario, points: list[dict[str, float]],
               criterion: StabilityCriterion, offset: int) -> list[Row]:
    return evaluate_points(scenario, points, criterion, offset=offset)


def run_sweep(spec: SweepSpec, out: str | Path, *, scheduler: Scheduler = None,
              workers: int | None = None, progress: bool = True, maps: bool = True,
              on_chunk: Callable[[int], None] | None = None) -> SweepResult:
    """Run ``spec`` into the folder ``out`` (created), resuming the chunks that
    validate and recomputing the rest (see the module docstring).

    The chunks are shared among ``workers`` local processes (default every core;
    ``1`` runs them in this process; see :mod:`fuzzycoupling.analysis.parallel`);
    this process writes each chunk file as its chunk finishes, so the files, their
    checksums and ``results.csv`` are the same byte for byte whatever ``workers`` is.
    ``scheduler``: ``"sync"`` runs in this thread; a Dask address ``"tcp://HOST:PORT"``
    or ``distributed.Client`` sends the chunks to that cluster (then ``workers`` must
    be None: the cluster has its own).

    ``on_chunk(i)`` is called after chunk ``i`` is written (a hook for progress and
    tests).  Raises :class:`SweepError` if ``out`` holds another sweep's chunks.
    """
    check_scheduler(scheduler, workers)
    out = Path(out)
    chunks_dir = out / "chunks"
    chunks_dir.mkdir(parents=True, exist_ok=True)
    fp = spec.fingerprint()
    columns = _columns(spec)
    _open_manifest(out, spec, fp, columns)

    def chunk_path(i: int) -> Path:
        return chunks_dir / f"chunk_{i:05d}.csv"

    todo = [i for i in range(spec.n_chunks)
            if _read_chunk(chunk_path(i), spec, i, columns, fp) is None]
    damaged = sum(1 for i in todo if chunk_path(i).exists())
    resumed = spec.n_chunks - len(todo)
    tasks = [(i, (spec.scenario, spec.chunk(i), spec.criterion, i * spec.chunk_size))
             for i in todo]
    from rich.progress import Progress

    # the local workers start before the progress bar's thread does
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            scheduler = stack.enter_context(WorkerPool(1 if len(tasks) <= 1 else workers,
                                                        prepare=functools.partial(
                                                            sim.load_simulator,
                                                            spec.scenario)))
        bar = stack.enter_context(Progress(disable=not progress, transient=False))
        task = bar.add_task("sweep", total=spec.n_chunks, completed=resumed)
        for i, rows in execute(_run_chunk, tasks, scheduler, name=f"sweep-{fp[:8]}"):
            _write_chunk(chunk_path(i), i, fp, columns, rows)
            bar.advance(task)
            if on_chunk is not None:
                on_chunk(i)
    results = out / "results.csv"
    map_rows = _merge(spec, columns, chunk_path, fp, results)
    paths: tuple[Path, ...] = ()
    if maps and len(spec.keys) >= 2:
        paths = (plot_sweep_map(spec, map_rows, out), plot_iae_map(spec, map_rows, out))
    return SweepResult(results=results, maps=paths, n_points=len(map_rows),
                       n_chunks=spec.n_chunks, resumed_chunks=resumed,
                       recomputed_chunks=damaged)


@dataclass(frozen=True, eq=False)
class AnalyticBoundary:
    """A curve to draw on a stability map: ``x``, ``y`` in the map's keys; ``exact``
    says whether it is the true edge for the swept scenario or a reference."""

    x: np.ndarray
    y: np.ndarray
    label: str
    exact: bool


def analytic_boundary(spec: SweepSpec, n: int = 200) -> AnalyticBoundary | None:
    """The analytic edge over the map's first two keys (see the module docstring), or
    None if those keys admit none."""
    if len(spec.keys) < 2 or {spec.keys[0], spec.keys[1]} != {"coupling.K", "coupling.B"}:
        return None
    s = spec.scenario
    b, g, T = device_damping_of(s), s.device.actuator_gain, s.sim.period
    iB = spec.keys.index("coupling.B")
    Bs = np.array([p[iB] for p in spec.points])
    B = np.linspace(float(Bs.min()), float(Bs.max()), n)
    K = np.array([passivity_boundary_stiffness(float(Bj), T, b, g) for Bj in B])
    direct = (s.coupling.type == "spring_damper" or (s.coupling.type == "pid" and
                                                     s.coupling.Ki == 0.0)) and \
        s.delay.feedback == 0.0 and s.delay.computation == 0.0 and \
        s.device.coulomb_friction == 0.0
    label = "Colgate–Schenkel: b = gKT/2 + g|B|" + ("" if direct else " (reference)")
    x, y = (K, B) if spec.keys[0] == "coupling.K" else (B, K)
    return AnalyticBoundary(x=x, y=y, label=label, exact=direct)


#: colour-blind-safe colours of the maps: the fraction stable on cividis, the IAE on
#: viridis (both perceptually uniform and readable with any colour-vision deficiency);
#: two-valued maps (unstable, renderable) in Okabe & Ito's orange and sky blue
FRACTION_CMAP = "cividis"
IAE_CMAP = "viridis"
STABILITY_COLORS = ("#E69F00", "#56B4E9")


def _cell_grid(x: np.ndarray, y: np.ndarray, v: np.ndarray, *, median: bool
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per grid cell (unique x, unique y) the mean of ``v`` (or the median of its
    finite values; NaN where none), over the other swept parameters."""
    xs, ys = np.unique(x), np.unique(y)
    flat = np.searchsorted(ys, y) * xs.size + np.searchsorted(xs, x)
    out = np.full(ys.size * xs.size, np.nan)
    if not median:
        count = np.bincount(flat, minlength=out.size)
        total = np.bincount(flat, weights=v, minlength=out.size)
        np.divide(total, count, out=out, where=count > 0)
    else:
        fin = np.isfinite(v)
        order = np.lexsort((v[fin], flat[fin]))
        f, vv = flat[fin][order], v[fin][order]
        cells, start, n = np.unique(f, return_index=True, return_counts=True)
        out[cells] = 0.5 * (vv[start + (n - 1) // 2] + vv[start + n // 2])
    return xs, ys, out.reshape(ys.size, xs.size)


def _finish_map(ax: Any, spec: SweepSpec, x: np.ndarray, y: np.ndarray, title: str,
                handles: list[Any]) -> None:
    """The analytic edge (where the keys admit one), labels, the legend below."""
    edge = analytic_boundary(spec)
    if edge is not None:
        (line,) = ax.plot(edge.x, edge.y, "k-" if edge.exact else "k--", lw=1.5,
                          label=edge.label)
        handles.append(line)
        ax.set_xlim(float(x.min()), float(x.max()))
        ax.set_ylim(float(y.min()), float(y.max()))
    ax.set_xlabel(spec.keys[0])
    ax.set_ylabel(spec.keys[1])
    ax.set_title(title)
    if handles:
        ax.figure.legend(handles=handles, loc="outside lower center", ncol=2,
                         fontsize=8, frameon=False)


def plot_sweep_map(spec: SweepSpec, rows: list[Row], out: Path) -> Path:
    """Stability map over the first two parameters: for a grid, the fraction of stable
    runs over the other parameters per cell; for Monte Carlo, a scatter; with
    :func:`analytic_boundary` drawn where the keys admit one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    kx, ky = spec.keys[0], spec.keys[1]
    x = np.array([r[kx] for r in rows])
    y = np.array([r[ky] for r in rows])
    ok = np.array([r["stable"] for r in rows], dtype=float)
    fig, ax = plt.subplots(figsize=(7.5, 6.0), layout="constrained")
    handles: list[Any] = []
    if spec.method == "grid":
        xs, ys, frac = _cell_grid(x, y, ok, median=False)
        mesh = ax.pcolormesh(xs, ys, frac, shading="nearest", vmin=0, vmax=1,
                             cmap=FRACTION_CMAP)
        fig.colorbar(mesh, ax=ax, label="fraction of runs stable (over the other "
                     "parameters)" if len(spec.keys) > 2 else "stable (1) or not (0)")
    else:
        ax.scatter(x, y, c=ok, cmap=ListedColormap(STABILITY_COLORS), vmin=0, vmax=1,
                   s=14)
        handles += [Patch(color=STABILITY_COLORS[1], label="stable run"),
                    Patch(color=STABILITY_COLORS[0], label="unstable run")]
    _finish_map(ax, spec, x, y, f"{spec.scenario.name}: stability ({len(rows)} runs)",
                handles)
    path = out / f"map_{kx}__{ky}.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_iae_map(spec: SweepSpec, rows: list[Row], out: Path) -> Path:
    """IAE map over the first two parameters (rad·s, the stable runs only: an unstable
    run's IAE measures its growth, not its tracking): for a grid, the median over the
    other parameters per cell, grey where no run is stable; for Monte Carlo, a
    scatter with the unstable runs as grey crosses.  Log colours when the IAE spans
    more than a decade."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.patches import Patch
    from matplotlib.ticker import FuncFormatter, NullFormatter

    kx, ky = spec.keys[0], spec.keys[1]
    x = np.array([r[kx] for r in rows])
    y = np.array([r[ky] for r in rows])
    ok = np.array([r["stable"] for r in rows], dtype=bool)
    v = np.where(ok, np.array([r["iae"] for r in rows], dtype=float), np.nan)
    good = v[np.isfinite(v) & (v > 0)]
    lo, hi = (float(good.min()), float(good.max())) if good.size else (1.0, 1.0)
    norm = LogNorm(lo, hi) if hi > 10.0 * lo else Normalize(lo, hi)
    cmap = matplotlib.colormaps[IAE_CMAP].with_extremes(bad="0.8")
    fig, ax = plt.subplots(figsize=(7.5, 6.0), layout="constrained")
    if spec.method == "grid":
        xs, ys, z = _cell_grid(x, y, v, median=True)
        im: Any = ax.pcolormesh(xs, ys, np.ma.masked_invalid(z), shading="nearest",
                                norm=norm, cmap=cmap)
    else:
        im = ax.scatter(x[ok], y[ok], c=v[ok], cmap=cmap, norm=norm, s=14)
        ax.scatter(x[~ok], y[~ok], c="0.6", marker="x", s=14)
    label = "IAE (rad·s)" + (", median over the other parameters"
                             if spec.method == "grid" and len(spec.keys) > 2 else "")
    cb = fig.colorbar(im, ax=ax, label=label)
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    cb.ax.yaxis.set_major_formatter(plain)
    cb.ax.yaxis.set_minor_formatter(plain if isinstance(norm, LogNorm) else NullFormatter())
    handles: list[Any] = []
    if not ok.all():
        handles.append(Patch(color="0.8" if spec.method == "grid" else "0.6",
                             label="no stable run (IAE not shown)"))
    _finish_map(ax, spec, x, y, f"{spec.scenario.name}: IAE of the stable runs "
                f"({int(ok.sum())} of {len(rows)})", handles)
    path = out / f"map_iae_{kx}__{ky}.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path

"""Local worker processes for sweeps, z-width maps, tuning and calibration.

``workers`` is the number of processes (default: every core this process may run on,
``len(os.sched_getaffinity(0))``); ``workers = 1`` runs in this process, with no pool.
Each task is a batch of scenarios (a chunk), so the split of the work, and hence every
result, is the same whatever the number of workers.

Why processes, and why ``fork`` (measured on the 2-core development machine, see
``python -m benchmarks zwidth``): the batch kernel releases the GIL, but building the
scenarios of a chunk and packing them is Python and holds it, so threads over chunks
gained nothing (slower than one thread); a process-based Dask ``LocalCluster`` or a
``spawn`` pool costs seconds to start (each worker imports the package and loads the
compiled kernels), more than a 40 × 40 z-width map takes.  A ``fork``-ed worker starts
in milliseconds with the parent's modules and kernels (given ``prepare``, e.g.
:func:`fuzzycoupling.sim.load_simulator`, the pool calls it in this process first, so
the workers neither load nor compile the simulator again).  ``fork`` is
used on Linux, and ``spawn`` where the platform has no safe ``fork`` (macOS, Windows).

The BLAS library (OpenBLAS) is held to one thread while the work runs, in every
worker and in this process: the simulator's BLAS calls are 3 × 3 (the matrix
exponential of the device's discretisation), and a second BLAS thread per process only
contends for the cores the workers use (under load it made each run up to a hundred
times slower).  Only the thread count changes, never a result.
"""

from __future__ import annotations

import itertools
import multiprocessing
import numbers
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from types import TracebackType
from typing import Any

from fuzzycoupling.validate import invalid

__all__ = ["WorkerPool", "check_workers", "default_workers"]


def default_workers() -> int:
    """Every core this process may run on (its CPU affinity where the platform
    reports one, else ``os.cpu_count()``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def check_workers(workers: object, name: str = "workers") -> int:
    """``workers`` as a number of processes: ``None`` is :func:`default_workers`;
    otherwise an integer >= 1 (``ValueError`` naming ``name`` and the value)."""
    if workers is None:
        return default_workers()
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise invalid(name, workers, "an integer >= 1 (the number of worker processes; 1 "
                      "runs in this process) or None for every core")
    return int(workers)


def _limit_blas() -> Any:
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


_WORKER_LIMITS: list[Any] = []


def _init_worker(limit: bool) -> None:
    # Ctrl-C goes to the whole process group: the parent stops the pool, workers ignore it
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # the parent stops the pool with SIGTERM: a handler inherited by fork (a caller's,
    # or the servo's) would swallow it and leave the pool's join waiting for ever
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if limit:  # a fork-ed worker inherits the parent's limit
        _WORKER_LIMITS.append(_limit_blas())


def _call(job: tuple[Callable[..., Any], Any, tuple[Any, ...]]) -> tuple[Any, Any]:
    fn, tid, args = job
    return tid, fn(*args)


def _start_method() -> str:
    return "fork" if sys.platform.startswith("linux") else "spawn"


class WorkerPool:
    """``with WorkerPool(workers) as pool:`` a pool of ``workers`` processes (module
    docstring), or this process alone for ``workers = 1``.

    ``pool.map(fn, args)`` returns ``[fn(*a) for a in args]`` in order;
    ``pool.unordered(fn, tasks)`` yields ``(task_id, fn(*args))`` as tasks finish.
    ``fn`` and its arguments must pickle (a module-level function).  This process is
    one of the ``workers``: it starts ``workers - 1`` processes and runs its own share
    of the tasks (the first ``len(tasks) // workers``) while they run the rest, which
    saves one process's start-up and one stream of results to unpickle (on a 40 × 40
    z-width map, 1.41× became 1.6×+ on 2 cores).  The processes are started on entry
    (before any other thread of this call, e.g. a progress bar) and stopped on exit,
    pending tasks dropped.  Inside a daemonic worker process (which may not start
    processes) the pool runs the work in that process.

    ``prepare()``, if given, is called in this process just before ``fork``-ed
    workers start, so that they inherit what it loads (the compiled simulator:
    :func:`fuzzycoupling.sim.load_simulator`); the pool knows nothing of its tasks.
    """

    def __init__(self, workers: int | None = None, *,
                 prepare: Callable[[], object] | None = None) -> None:
        self.workers = check_workers(workers)
        self._prepare = prepare
        self._pool: Any = None
        self._limits: Any = None

    def __enter__(self) -> WorkerPool:
        self._limits = _limit_blas()
        # a worker process (ours, or a daemonic one of another pool) may not start
        # processes of its own: it runs the work itself
        if self.workers > 1 and not multiprocessing.current_process().daemon:
            method = _start_method()
            if method == "fork" and self._prepare is not None:
                self._prepare()
            self._pool = multiprocessing.get_context(method).Pool(
                self.workers - 1, initializer=_init_worker, initargs=(method != "fork",))
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        try:
            if self._pool is not None:
                self._pool.terminate()
                self._pool.join()
                self._pool = None
        finally:
            if self._limits is not None:
                self._limits.restore_original_limits()
                self._limits = None

    def map(self, fn: Callable[..., Any], args: Sequence[tuple[Any, ...]]) -> list[Any]:
        """``[fn(*a) for a in args]``, the calls shared among the workers."""
        if self._pool is None or len(args) <= 1:
            return [fn(*a) for a in args]
        jobs = [(fn, i, tuple(a)) for i, a in enumerate(args)]
        own = self._own_share(len(jobs))
        pending = self._pool.map_async(_call, jobs[own:], chunksize=1)
        mine = [_call(j)[1] for j in jobs[:own]]
        return mine + [r for _, r in pending.get()]

    def unordered(self, fn: Callable[..., Any], tasks: Sequence[tuple[Any, tuple[Any, ...]]]
                  ) -> Iterator[tuple[Any, Any]]:
        """``(task_id, fn(*args))`` for every ``(task_id, args)``, as they finish."""
        if self._pool is None:
            for tid, a in tasks:
                yield tid, fn(*a)
            return
        jobs = [(fn, tid, tuple(a)) for tid, a in tasks]
        own = self._own_share(len(jobs))
        theirs = self._pool.imap_unordered(_call, jobs[own:])
        for job in jobs[:own]:
            yield _call(job)
        yield from theirs

    def _own_share(self, n: int) -> int:
        """How many of ``n`` tasks this process runs itself (its 1/workers share)."""
        return n // self.workers

    def split(self, n: int) -> list[tuple[int, int]]:
        """``[(start, stop), ...]``: ``n`` items in one slice per worker (fewer if
        ``n`` is small), for splitting one batch among the workers."""
        k = max(1, min(self.workers, n))
        bounds = [round(i * n / k) for i in range(k + 1)]
        return [(a, b) for a, b in itertools.pairwise(bounds) if b > a]

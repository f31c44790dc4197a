"""Run chunks of work: in this thread (``"sync"``), on local worker processes
(``None``, the default: :class:`~fuzzycoupling.analysis.parallel.WorkerPool` of
``workers``), or on a running Dask cluster (``"tcp://HOST:PORT"`` or a
``distributed.Client``).  Results are yielded as chunks finish."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from fuzzycoupling.analysis.parallel import WorkerPool, check_workers
from fuzzycoupling.sim import load_simulator
from fuzzycoupling.validate import invalid

__all__ = ["Scheduler", "check_scheduler", "execute"]

Scheduler = Any  # None | "sync" | WorkerPool | "tcp://..." | distributed.Client


def check_scheduler(scheduler: Scheduler, workers: int | None) -> None:
    """``workers`` is the size of the local pool: refuse it beside a scheduler that is
    not the local one (a Dask cluster has its own workers; ``"sync"`` is one thread)."""
    if workers is not None:
        check_workers(workers)
        if scheduler is not None:
            raise invalid("workers", workers, f"None with scheduler = {scheduler!r}: workers "
                          "sizes the local pool; a Dask cluster brings its own workers and "
                          "'sync' runs in this thread, so give one or the other")


def execute(fn: Callable[..., Any], tasks: Sequence[tuple[int, tuple[Any, ...]]],
            scheduler: Scheduler = None, *, name: str = "chunk",
            workers: int | None = None) -> Iterator[tuple[int, Any]]:
    """Yield ``(task_id, fn(*args))`` for every task, in order of completion.

    ``scheduler``: ``None`` shares the tasks among ``workers`` local processes
    (default every core; ``1`` runs them in this process); ``"sync"`` runs in this
    thread; an open :class:`WorkerPool` is used as it is; a string is a Dask scheduler
    address; a ``distributed.Client`` is used as it is.  Pending work is cancelled if
    the consumer stops early (an interrupt).
    """
    check_scheduler(scheduler, workers)
    if scheduler == "sync":
        for tid, args in tasks:
            yield tid, fn(*args)
        return
    if isinstance(scheduler, WorkerPool):
        yield from scheduler.unordered(fn, tasks)
        return
    if scheduler is None:
        with WorkerPool(workers, prepare=load_simulator) as pool:
            yield from pool.unordered(fn, tasks)
        return
    from distributed import Client, as_completed

    own: list[Any] = []
    if isinstance(scheduler, str):
        # dask.distributed has no annotations on these calls: a stub gap
        client = Client(scheduler)  # type: ignore[no-untyped-call]
        own = [client]
    else:
        client = scheduler
    futures = []
    try:
        ids = {}
        for tid, args in tasks:
            fut = client.submit(fn, *args, pure=False, key=f"{name}-{tid}-{os.getpid()}")
            ids[fut.key] = tid
            futures.append(fut)
        for fut in as_completed(futures):  # type: ignore[no-untyped-call]
            yield ids[fut.key], fut.result()
    finally:
        for fut in futures:
            if not fut.done():  # type: ignore[no-untyped-call]
                fut.cancel()  # type: ignore[no-untyped-call]
        for obj in own:
            obj.close()

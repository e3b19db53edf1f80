"""Where cases run: in-process, a local process pool, or a Dask distributed cluster.

Each backend takes the pending cases as (index, case) pairs and yields (index, result) as cases finish, in any
order; the runner stores and reorders them. An exception inside a case is raised from the iterator.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import ExitStack
from typing import Any

from railnet.sweep.errors import CaseFailed, SweepError

Pending = Sequence[tuple[int, Any]]


def default_workers() -> int:
    """CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def run_inprocess(fn: Callable, pending: Pending) -> Iterator[tuple[int, Any]]:
    for i, case in pending:
        try:
            result = fn(case)
        except Exception as exc:
            raise CaseFailed(i, case, exc) from exc
        yield i, result


def run_pool(fn: Callable, pending: Pending, workers: int) -> Iterator[tuple[int, Any]]:
    """A ProcessPoolExecutor of ``workers`` processes started by a fork server that has imported railnet once
    (so a worker starts in milliseconds, and the parent, which may run threads, is never forked).

    At most ``2 * workers`` cases are in flight, so an interrupted run has submitted little beyond what it
    finished, and on an exception the queued rest is cancelled."""
    ctx = _context()
    todo = iter(pending)
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        running: dict[Any, tuple[int, Any]] = {}

        def fill() -> None:
            while len(running) < 2 * workers:
                nxt = next(todo, None)
                if nxt is None:
                    return
                running[pool.submit(fn, nxt[1])] = nxt

        fill()
        try:
            while running:
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in done:
                    i, case = running.pop(fut)
                    yield i, _result(fut, i, case)
                fill()
        finally:
            for fut in running:
                fut.cancel()


def _context() -> multiprocessing.context.BaseContext:
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")  # Windows
    ctx = multiprocessing.get_context("forkserver")
    # heeded when the fork server starts (first pool of this process); the engine because most cases simulate
    ctx.set_forkserver_preload(["railnet.sweep", "railnet.engine.simulate"])
    return ctx


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise SweepError("running on a Dask cluster needs dask.distributed, which is not installed: "
                         "pip install 'railnet[cluster]'") from exc
    return distributed


def run_dask(fn: Callable, pending: Pending, keys: Sequence[str], *, scheduler: str | None, local: bool,
             workers: int | None) -> Iterator[tuple[int, Any]]:
    """Submit every pending case to a Dask cluster: the scheduler at ``scheduler`` (tcp://HOST:PORT), or a
    LocalCluster started for this run (``workers`` processes, one thread each, no dashboard).

    Task names are the case keys, so the cluster never merges two different cases; the function and its cases
    must be importable / picklable on the workers, and files the cases name must be readable there."""
    distributed = _import_distributed()
    with ExitStack() as stack:
        if local:
            cluster = stack.enter_context(distributed.LocalCluster(
                n_workers=workers or default_workers(), threads_per_worker=1, processes=True,
                dashboard_address=None))
            client = stack.enter_context(distributed.Client(cluster))
        else:
            try:
                client = stack.enter_context(distributed.Client(scheduler, timeout="30s"))
            except OSError as exc:
                raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc
        futures = {client.submit(fn, case, key=f"railnet-case-{key}", pure=False): (i, case)
                   for (i, case), key in zip(pending, keys, strict=True)}
        try:
            for fut in distributed.as_completed(futures):
                i, case = futures[fut]
                yield i, _result(fut, i, case)
        finally:
            client.cancel(list(futures))


def _result(fut: Any, index: int, case: Any) -> Any:
    try:
        return fut.result()
    except BrokenProcessPool as exc:
        raise SweepError(f"a worker process died ({exc}); finished cases are cached, rerun to resume") from exc
    except Exception as exc:
        raise CaseFailed(index, case, exc) from exc

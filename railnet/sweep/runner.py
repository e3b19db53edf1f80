"""``run_cases``: compute every case once, cache each result as it finishes, return results in case order."""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from railnet.errors import InputError, Problem
from railnet.sweep import backends
from railnet.sweep.cache import ResultCache
from railnet.sweep.errors import CaseFailed, SweepError
from railnet.sweep.keys import CASE_SOURCE, Case, case_key, split_case

__all__ = ["CaseFailed", "SweepError", "run_cases"]

_ABSENT = object()


def run_cases(fn: Callable[[Any], Any], cases: Sequence[Case | dict[str, Any]], *, workers: int | None = None,
              scheduler: str | None = None, dask_local: bool = False, cache_dir: str | Path | None = None,
              progress: bool = True, description: str = "cases") -> list[Any]:
    """``[fn(case) for case in cases]``, computed in parallel and cached per case; results in case order.

    fn: a module-level (picklable) function of one case, pure in the case's parameters and files (put any seed
        in the parameters). Mark its version with :func:`railnet.sweep.case_function`.
    cases: :class:`Case` objects or dicts (optional ``files`` list of input files the case reads).
    workers: local processes (default: CPUs available; 1 runs in this process). With ``dask_local`` the number
        of LocalCluster workers.
    scheduler: ``tcp://HOST:PORT`` of a Dask scheduler to run on instead of the local pool.
    dask_local: start a Dask LocalCluster for this run.
    cache_dir: directory of cached results: cases found there are not recomputed, each new result is written
        (atomically) as soon as it arrives, so an interrupted run loses nothing it finished.
    progress: a progress bar of cases done (shown only on a terminal).

    Identical cases (same key) are computed once. The results do not depend on the backend or the number of
    workers: each case is computed on its own from its own inputs.
    """
    if scheduler is not None and dask_local:
        raise SweepError("give either scheduler= (an existing Dask cluster) or dask_local=True, not both")
    if workers is not None and workers < 1:
        raise SweepError(f"workers must be at least 1, got {workers}")
    cases = list(cases)
    digests: dict[str, str] = {}
    keys = [_key(fn, i, c, digests) for i, c in enumerate(cases)]
    copies = Counter(keys)
    cache = ResultCache(cache_dir) if cache_dir is not None else None

    by_key: dict[str, Any] = {}
    pending: list[tuple[int, Any]] = []
    first_index: dict[str, int] = {}
    for i, (case, key) in enumerate(zip(cases, keys, strict=True)):
        if key in first_index or key in by_key:
            continue
        hit = cache.get(key, _ABSENT) if cache is not None else _ABSENT
        if hit is not _ABSENT:
            by_key[key] = hit
        else:
            first_index[key] = i
            pending.append((i, case))

    n_pending = sum(copies[k] for k in first_index)
    with _Progress(len(cases), len(cases) - n_pending, progress, description) as bar:
        for i, result in _backend(fn, pending, [keys[i] for i, _ in pending], workers, scheduler, dask_local):
            key = keys[i]
            if cache is not None:
                cache.put(key, result)
            by_key[key] = result
            bar.advance(copies[key])
    return [by_key[k] for k in keys]


def _key(fn: Callable, index: int, case: Any, digests: dict[str, str]) -> str:
    """The case's key; a bad parameter is reported at ``cases[index].params...``."""
    try:
        return case_key(fn, *split_case(case), _digests=digests)
    except InputError as exc:
        raise InputError([Problem(p.file, f"cases[{index}].{p.path}" if p.file == CASE_SOURCE else p.path,
                                  p.message) for p in exc.problems]) from None


def _backend(fn: Callable, pending: list[tuple[int, Any]], keys: list[str], workers: int | None,
             scheduler: str | None, dask_local: bool) -> Iterator[tuple[int, Any]]:
    if not pending:
        return iter(())
    if scheduler is not None or dask_local:
        return backends.run_dask(fn, pending, keys, scheduler=scheduler, local=dask_local, workers=workers)
    n = min(workers or backends.default_workers(), len(pending))
    if n == 1:
        return backends.run_inprocess(fn, pending)
    return backends.run_pool(fn, pending, n)


class _Progress:
    """A rich progress bar of cases done, silent when disabled or not on a terminal."""

    def __init__(self, total: int, done: int, enabled: bool, description: str):
        self.total, self.done, self.enabled, self.description = total, done, enabled, description
        self._p = None

    def __enter__(self) -> _Progress:
        if self.enabled and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self._p = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                               TimeRemainingColumn(), console=Console(stderr=True), transient=False)
            self._p.__enter__()
            self._task = self._p.add_task(self.description, total=self.total, completed=self.done)
        return self

    def advance(self, n: int = 1) -> None:
        if self._p is not None:
            self._p.advance(self._task, n)

    def __exit__(self, *exc: Any) -> None:
        if self._p is not None:
            self._p.__exit__(*exc)

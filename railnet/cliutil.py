"""Small helpers for the command line: input problems and exit code 2, a rich progress bar that stays quiet for
short runs."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

from railnet.errors import Problem


def exit_with_problems(problems: Iterable[Problem]) -> NoReturn:
    """Print each problem once (``FILE: field: message``, a problem found by two checks only once) to stderr and
    exit with code 2."""
    import typer

    for line in dict.fromkeys(str(p) for p in problems):
        typer.echo(line, err=True)
    raise typer.Exit(2)


def writes_output_dir(command: str, param: str = "out", option: str = "--out", create: bool = True
                      ) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate the typer command ``railnet COMMAND`` that writes into the directory given as its parameter
    ``param``: it runs holding that directory's lock (:func:`railnet.io.rundir.output_lock`, the lock of
    ``railnet run``), and a directory another railnet process is writing, or one that cannot be a directory, is
    exit 2 with a message at ``option`` before the command starts. ``param`` None (an optional ``--out`` not
    given) takes no lock; ``create`` False leaves a missing directory to the command to report."""
    import contextlib
    import functools

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            target = kwargs.get(param)
            if target is None:
                return fn(*args, **kwargs)
            from pathlib import Path

            from railnet.errors import InputError
            from railnet.io.rundir import output_lock

            lock = output_lock(Path(target), f"railnet {command}", option, create)
            try:
                lock.__enter__()
            except InputError as exc:
                exit_with_problems(exc.problems)
            with contextlib.ExitStack() as stack:
                stack.push(lock)  # released (and an empty directory made for the command removed) on any exit
                return fn(*args, **kwargs)
        return wrapper
    return deco


LONG_RUN_S = 10.0  # a run estimated to take longer states its size first
PROGRESS_EVERY_S = 30.0  # without a terminal: a progress line this often (wall time)


def _progress_lines(total_s: float | None) -> Callable[[float], None]:
    """A ``progress(simulated_s)`` printing ``simulated X s of Y s (P %), W s elapsed`` every ``PROGRESS_EVERY_S``."""
    import typer

    start = last = time.perf_counter()
    every_s = PROGRESS_EVERY_S

    def update(t_s: float) -> None:
        nonlocal last
        now = time.perf_counter()
        if now - last < every_s:
            return
        last = now
        of = f" of {total_s:,.0f} s ({100.0 * t_s / total_s:.0f} %)" if total_s else ""
        typer.echo(f"simulated {t_s:,.0f} s{of}, {now - start:,.0f} s elapsed", err=True)
    return update


@contextmanager
def progress_bar(total_s: float | None) -> Iterator[Callable[[float], None]]:
    """Yield a callback ``progress(simulated_s)``: a bar on a terminal once a run exceeds ~2 s, else a line on
    stderr every ``PROGRESS_EVERY_S`` of a long run (a log file shows that it advances)."""
    if not sys.stderr.isatty():
        yield _progress_lines(total_s)
        return
    from rich.progress import Progress, TextColumn, TimeElapsedColumn

    start = time.perf_counter()
    prog = Progress(TextColumn("simulated {task.completed:.0f} s"), TimeElapsedColumn(), transient=True)
    task = None

    def update(t_s: float) -> None:
        nonlocal task
        if task is None:
            if time.perf_counter() - start < 2.0:
                return
            prog.start()
            task = prog.add_task("run", total=total_s)
        prog.update(task, completed=t_s)

    try:
        yield update
    finally:
        if task is not None:
            prog.stop()

"""Small helpers for the command line: input problems and exit code 2, a rich progress bar that stays quiet for
short runs."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import NoReturn

from railnet.errors import Problem


def exit_with_problems(problems: Iterable[Problem]) -> NoReturn:
    """Print each problem once (``FILE: field: message``, a problem found by two checks only once) to stderr and
    exit with code 2."""
    import typer

    for line in dict.fromkeys(str(p) for p in problems):
        typer.echo(line, err=True)
    raise typer.Exit(2)


@contextmanager
def progress_bar(total_s: float | None) -> Iterator[Callable[[float], None]]:
    """Yield a callback ``progress(simulated_s)``; shows a bar on a terminal once a run exceeds ~2 s."""
    if not sys.stderr.isatty():
        yield lambda _t: None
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

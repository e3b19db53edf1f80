"""Sweep failures: the sweep could not run, or one case raised."""

from __future__ import annotations

from typing import Any

from railnet.sweep.keys import split_case


class SweepError(RuntimeError):
    """The sweep could not run (missing optional dependency, unreachable scheduler, bad options)."""


class CaseFailed(RuntimeError):
    """A case function raised; names the case. Results finished before it are cached."""

    def __init__(self, index: int, case: Any, cause: BaseException):
        self.index, self.case = index, case
        super().__init__(f"case {index} ({describe(case)}) failed: {type(cause).__name__}: {cause}")


def describe(case: Any, limit: int = 200) -> str:
    """Short text of a case's parameters and files."""
    params, files = split_case(case)
    text = ", ".join(f"{k}={v!r}" for k, v in params.items())
    if files:
        text += f", files={list(files)}"
    return text if len(text) <= limit else text[:limit - 3] + "..."

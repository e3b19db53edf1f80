"""SIGINT and SIGTERM as an exception the program can clean up after: :class:`Interrupted` (exit 130 / 143),
raised where Python can propagate it, held inside native callbacks (numba, llvmlite, an import) and inside
:func:`deferred_signals` blocks, and raised again right after them."""

from __future__ import annotations

import atexit
import contextlib
import os
import signal
import sys
from collections.abc import Iterator
from typing import Any


class Interrupted(BaseException):  # noqa: N818 - like KeyboardInterrupt, not an error of the program
    """SIGINT or SIGTERM arrived; ``exit_code`` is 128 + the signal number (130, 143)."""

    def __init__(self, signum: int):
        super().__init__(signum)  # args (signum,): libraries that re-create exceptions from args (simpy) keep it
        self.signum = int(signum)
        self.exit_code = 128 + self.signum

    def __str__(self) -> str:
        return signal.Signals(self.signum).name


_deferring = 0
_pending: list[int] = []


RETRY_S = 0.05  # how soon a signal that arrived inside a native callback is raised again


_NATIVE_PARTS = ("llvmlite", f"{os.sep}numba{os.sep}")


def _in_native_callback(frame: Any) -> bool:
    """True when ``frame`` runs inside numba or llvmlite, which call back into Python from native code (saving or
    loading compiled code, unpickling a kernel's constants): an exception raised there is printed and swallowed
    ("Exception ignored on calling ctypes callback") or turned into a SystemError; or inside an import, where a
    C extension's initialisation running Python code (matplotlib's ft2font creating an enum) turns it into
    "ImportError: initialization failed" and leaves the interpreter unable to shut down cleanly."""
    while frame is not None:
        name = frame.f_code.co_filename
        if any(part in name for part in _NATIVE_PARTS) or name.startswith("<frozen importlib._bootstrap"):
            return True
        frame = frame.f_back
    return False


def _handler(signum: int, frame: Any) -> None:
    if _deferring:
        _pending.append(signum)
        return
    if _in_native_callback(frame):
        _hold(signum)
        return
    raise Interrupted(signum)


def _retry(_signum: int, frame: Any) -> None:
    """Raise the signal held back by :func:`_handler` once the native callback has returned."""
    if not _pending or _deferring:
        return
    if _in_native_callback(frame):
        signal.setitimer(signal.ITIMER_REAL, RETRY_S)
        return
    signum = _pending[0]
    _pending.clear()
    raise Interrupted(signum)


def _cancel_retry() -> None:
    """Stop a pending retry timer: at interpreter shutdown Python restores SIGALRM's default action, and a timer
    still running then would kill the exiting process with SIGALRM instead of letting it exit 130/143."""
    signal.setitimer(signal.ITIMER_REAL, 0)
    signal.signal(signal.SIGALRM, signal.SIG_IGN)


def _hold(signum: int) -> None:
    """Keep ``signum`` pending and raise it :data:`RETRY_S` from now, wherever the program is then."""
    if signum not in _pending:
        _pending.append(signum)
    signal.signal(signal.SIGALRM, _retry)
    signal.setitimer(signal.ITIMER_REAL, RETRY_S)


_previous_unraisablehook = sys.unraisablehook


def _unraisablehook(unraisable: Any) -> None:
    """An :class:`Interrupted` raised where Python cannot propagate it (a weakref callback or finaliser run by the
    garbage collector, a ``__del__``, a ctypes callback) is held and raised again shortly instead of being printed
    as "Exception ignored" and lost."""
    if isinstance(unraisable.exc_value, Interrupted):
        _hold(unraisable.exc_value.signum)
        return
    _previous_unraisablehook(unraisable)


def install_signal_handlers() -> None:
    """SIGINT and SIGTERM raise :class:`Interrupted` (deferred inside :func:`deferred_signals`)."""
    signal.signal(signal.SIGINT, _handler)
    signal.signal(signal.SIGTERM, _handler)
    sys.unraisablehook = _unraisablehook
    atexit.register(_cancel_retry)


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT/SIGTERM until the block is done (then raise :class:`Interrupted` for the first one)."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1
        if not _deferring and _pending:
            signum = _pending[0]
            _pending.clear()
            raise Interrupted(signum)

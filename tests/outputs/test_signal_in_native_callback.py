"""A SIGINT/SIGTERM arriving while numba saves or loads compiled code runs the handler inside a ctypes callback of
llvmlite, where a raised exception is printed as a traceback and swallowed: the handler holds it back and raises it
as soon as the callback has returned."""

from __future__ import annotations

import signal
import sys
import time

import pytest

from railnet.io import signals as rundir  # the signal handling (railnet.io.signals)


def test_signal_inside_native_callback_is_raised_after_it(monkeypatch):
    monkeypatch.setattr(rundir, "_pending", [])
    old_alarm = signal.getsignal(signal.SIGALRM)
    code = compile("def callback(handler):\n    handler(15, sys._getframe())\n",
                   "/site-packages/llvmlite/binding/executionengine.py", "exec")
    ns: dict = {"sys": sys}
    exec(code, ns)  # a frame that looks like llvmlite's ctypes callback
    try:
        ns["callback"](rundir._handler)  # must not raise here
        assert rundir._pending == [signal.SIGTERM]
        with pytest.raises(rundir.Interrupted) as exc:
            time.sleep(2.0)
        assert exc.value.exit_code == 143 and rundir._pending == []
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_alarm)


def test_signal_inside_numba_python_code_is_held(monkeypatch):
    monkeypatch.setattr(rundir, "_pending", [])
    code = compile("def unpickle(handler):\n    handler(2, sys._getframe())\n",
                   "/site-packages/numba/core/serialize.py", "exec")
    ns: dict = {"sys": sys}
    exec(code, ns)  # numba's _numba_unpickle, called from compiled code
    try:
        ns["unpickle"](rundir._handler)
        assert rundir._pending == [signal.SIGINT]
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        rundir._pending.clear()


def test_signal_elsewhere_raises_at_once(monkeypatch):
    monkeypatch.setattr(rundir, "_pending", [])
    with pytest.raises(rundir.Interrupted):
        rundir._handler(signal.SIGINT, sys._getframe())


def test_signal_inside_a_weakref_callback_is_raised_after_it(monkeypatch, capfd):
    """The garbage collector runs weakref callbacks (a WeakKeyDictionary's ``remove``) wherever it is triggered; an
    exception raised there is "ignored" with a printed traceback. The unraisable hook holds it and raises it again
    in the program's own code."""
    import gc
    import weakref

    monkeypatch.setattr(rundir, "_pending", [])
    monkeypatch.setattr(sys, "unraisablehook", rundir._unraisablehook)
    old_alarm = signal.getsignal(signal.SIGALRM)

    class Key:
        pass

    key = Key()
    ref = weakref.ref(key, lambda _r: rundir._handler(signal.SIGTERM, sys._getframe()))
    try:
        with pytest.raises(rundir.Interrupted) as exc:
            del key
            gc.collect()
            time.sleep(2.0)
        assert exc.value.exit_code == 143 and rundir._pending == []
        assert ref() is None
        assert "Traceback" not in capfd.readouterr().err
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_alarm)


def test_exit_with_a_retry_timer_armed_is_not_killed_by_sigalrm(tmp_path):
    """A held signal arms a 50 ms retry timer; when the run then exits at once (the signal was raised by another
    path), Python restores SIGALRM's default action at shutdown and the timer used to kill the process (exit -14,
    seen once in CI) instead of letting it exit 143."""
    import subprocess

    script = tmp_path / "exit_armed.py"
    script.write_text("import sys\nfrom railnet.io import signals as rundir\nrundir.install_signal_handlers()\n"
                      "rundir._hold(15)\nrundir._pending.clear()\nsys.exit(143)\n")
    for _ in range(3):
        proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 143, (proc.returncode, proc.stderr)

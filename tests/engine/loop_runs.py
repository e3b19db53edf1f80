"""A scenario run with the compiled loop (counting the ticks it ran) or with every tick in the Python step, for the
tests that compare the two bit for bit."""

from __future__ import annotations

import railnet
import railnet.engine.core as core
from railnet.engine import stretch


def run(monkeypatch, scenario, compiled: bool, **kw):
    """(Results, ticks the compiled loop ran) of ``railnet.simulate(scenario, **kw)``; ``compiled`` False: the loop
    refused (``compiled_loop_applies`` patched), so every tick runs in the Python step."""
    ticks = [0]
    if compiled:
        call = stretch.StretchRunner.__call__

        def counting(self, tick, limit):
            done, python_next = call(self, tick, limit)
            ticks[0] += done
            return done, python_next

        monkeypatch.setattr(stretch.StretchRunner, "__call__", counting)
    else:
        monkeypatch.setattr(core, "compiled_loop_applies", lambda eng: False)
    res = railnet.simulate(scenario, **kw)
    monkeypatch.undo()
    return res, ticks[0]

"""Scheduled substation outages as simpy events: the network's availability mask changes at each start and end.

An outage is ``(substation id, from [s], to [s] or inf)``; at each change time the supply's network gets the mask
of substations in service (``PowerNetwork.set_available``), effective from the step that starts at that tick.
"""

from __future__ import annotations

import math
from collections.abc import Generator, Sequence

import numpy as np
import simpy

from railnet.engine.clock import tick_of


def availability(sub_ids: Sequence[str], outages: Sequence[tuple[str, float, float]], t_s: float) -> np.ndarray:
    """Substations in service at ``t_s`` [s] (bool per ``sub_ids``)."""
    out = {sid for sid, a, b in outages if a <= t_s < b}
    return np.array([s not in out for s in sub_ids], dtype=bool)


def start_outages(env: simpy.Environment, net, outages: Sequence[tuple[str, float, float]], dt_s: float) -> None:
    """Apply the availability at t = 0 now (before the first step) and start the process of later changes."""
    net.set_available(availability(net.sub_ids, outages, 0.0))
    times = sorted({t for _, a, b in outages for t in (a, b) if math.isfinite(t) and tick_of(t, dt_s) > 0})
    if times:
        env.process(_changes(env, net, outages, times, dt_s))


def _changes(env: simpy.Environment, net, outages: Sequence[tuple[str, float, float]], times: list[float],
             dt_s: float) -> Generator:
    """simpy process: set ``net``'s availability at every outage start and end (times [s], ticks of ``dt_s``)."""
    for t in times:
        yield env.timeout(max(0, tick_of(t, dt_s) - env.now))
        net.set_available(availability(net.sub_ids, outages, t))

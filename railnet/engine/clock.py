"""The engine's clock: integer ticks of ``dt_s`` on a simpy environment, and the run's time and step budget.

simpy holds what happens at a moment (departures, dwell ends); the clock process runs one step per tick after
every ordinary event of that tick. The run ends when every train has arrived or stalled (nothing else can
happen), at ``until_s``, or at the time bound.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import simpy

from railnet.errors import InputError

CLOCK_PRIORITY = 2  # after simpy's NORMAL (1): every event due at a tick is handled before the step
MAX_SIMULATED_S = 7 * 86400.0  # time bound of a run [s]
MAX_STEPS = 50_000_000  # step bound of a run
STALL_TIME_S = 600.0  # a RUNNING train that advances less than 1 m in this time is stalled


class ClockTick(simpy.events.Event):
    """A timeout processed after all ordinary events of the same tick (as simpy's Timeout, lower priority)."""

    def __init__(self, env: simpy.Environment, delay: int):
        super().__init__(env)
        self._ok = True
        self._value = None
        env.schedule(self, CLOCK_PRIORITY, delay)


def tick_of(t_s: float, dt_s: float) -> int:
    """The tick whose step contains time ``t_s`` [s]."""
    return int(math.floor(t_s / dt_s + 1e-9))


def check_budget(file: str, dt_s: float, until_s: float | None, earliest_end_s: Sequence[float],
                 max_time_s: float = MAX_SIMULATED_S, max_steps: int = MAX_STEPS) -> float:
    """The run's horizon [s], or an :class:`InputError` stating the bound it would break (before any work).

    ``earliest_end_s``: per run, a lower bound of when it can end (departure + dwells + length / top speed);
    without ``until_s`` the run must fit in ``max_time_s`` and ``max_steps`` by that bound.
    """
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise InputError.single(file, "dt_s", f"must be a finite time step > 0 s, got {dt_s}")
    if until_s is not None:
        if not math.isfinite(until_s) or until_s > max_time_s:
            raise InputError.single(file, "until_s", f"must be <= {max_time_s:.0f} s (the time bound of a run, "
                                                     f"{max_time_s / 86400:g} days), got {until_s}")
        need, where = until_s, "until_s"
    else:
        need, where = max(earliest_end_s, default=0.0), "runs"
        if earliest_end_s:
            k = max(range(len(earliest_end_s)), key=lambda j: earliest_end_s[j])
            where = f"runs[{k}]"
        if not math.isfinite(need) or need > max_time_s:
            raise InputError.single(file, where, f"cannot end before t = {need:.6g} s (departure, dwells and "
                                                 f"running at top speed), beyond the time bound of a run, "
                                                 f"{max_time_s:.0f} s ({max_time_s / 86400:g} days); set until_s "
                                                 f"or move the departure")
    steps = need / dt_s
    if steps > max_steps:
        raise InputError.single(file, "dt_s", f"{dt_s:g} s over {need:.6g} s ({where}) is {steps:.3g} steps, more "
                                              f"than the step bound of a run, {max_steps:,}; use dt_s >= "
                                              f"{need / max_steps:.3g} s or a shorter until_s")
    return until_s if until_s is not None else max_time_s


def end_tick(horizon_s: float, dt_s: float) -> int:
    """The first tick the clock does not run: the first k with k * dt_s >= horizon_s - 1e-9."""
    k = max(0, int(math.ceil((horizon_s - 1e-9) / dt_s)))
    while k > 0 and not (k - 1) * dt_s < horizon_s - 1e-9:
        k -= 1
    while k * dt_s < horizon_s - 1e-9:
        k += 1
    return k


def clock_process(env: simpy.Environment, dt_s: float, horizon_s: float, busy: Callable[[], bool],
                  step: Callable[[float], None], progress: Callable[[float], None] | None,
                  counter: list[int], stretch: Callable[[int, int], tuple[int, bool]] | None = None,
                  idle: Callable[[], bool] | None = None, rest: Callable[[int, int], None] | None = None):
    """simpy process: one ``step(t0)`` per tick while ``busy()`` and before the horizon; counts steps.

    With ``stretch``, the ticks up to the next simpy event go to ``stretch(tick, limit_tick)`` (the compiled
    multi-step loop, railnet.engine.stretch), which returns how many it ran and whether the tick after them
    needs ``step``; the clock then moves by that many ticks at once. While ``idle()`` (no train on the network
    and no status change due: a step would do nothing) the clock jumps to the next simpy event, counting the
    ticks it passes as steps; ``rest(tick, ticks)`` is told of them (storage devices self-discharge over them).
    """
    yield ClockTick(env, 0)
    python_next = False
    while busy() and env.now * dt_s < horizon_s - 1e-9:
        done = 0
        nxt = env.peek()  # the next simpy event (a departure or dwell end): it must run before its tick
        limit = env.now + 1 if nxt <= env.now else (int(math.ceil(nxt - 1e-9)) if math.isfinite(nxt)
                                                    else MAX_STEPS + env.now)
        if idle is not None and not python_next and idle():
            done = max(1, min(limit, end_tick(horizon_s, dt_s)) - env.now)
            if rest is not None:
                rest(env.now, done)
        elif stretch is not None and not python_next:
            done, python_next = stretch(env.now, limit)
        if done == 0:
            step(env.now * dt_s)
            done, python_next = 1, False
        before = counter[0]
        counter[0] += done
        if progress is not None and counter[0] // 200 != before // 200:
            progress((env.now + done) * dt_s)
        yield ClockTick(env, done)

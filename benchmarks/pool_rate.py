"""The 1-worker against 2-worker measurement shared by the sweep and optimiser benchmarks.

Each worker count runs N and then 2N cases through ``railnet.sweep.run_cases`` with the cache off: the steady rate is
N / (wall(2N) - wall(N)), which leaves out the pool's start; the wall ratio at 2N includes it, as a user pays it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from railnet.sweep import run_cases


def warm_up(fn: Callable, todo: list) -> None:
    """One case in this process (numba kernels loaded or compiled) and two on a 2-worker pool (the fork server)."""
    fn(todo[0])
    run_cases(fn, todo[:2], workers=2, progress=False)


def worker_rates(fn: Callable, todo: list, n: int, unit: str = "evals") -> tuple[dict[str, Any], dict[int, list]]:
    """Figures (``wall_s_W_workers_2n``, ``UNIT_per_s_W_workers`` for W = 1, 2, the steady and wall speed-ups) and
    the results per worker count, from ``todo[:n]`` and ``todo[:2n]``."""
    out: dict[str, Any] = {}
    results: dict[int, list] = {}
    for workers in (1, 2):
        walls = []
        for k in (n, 2 * n):
            t0 = time.perf_counter()
            results[workers] = run_cases(fn, todo[:k], workers=workers, progress=False)
            walls.append(time.perf_counter() - t0)
        out[f"wall_s_{workers}_workers_2n"] = round(walls[1], 2)
        out[f"{unit}_per_s_{workers}_workers"] = round(n / (walls[1] - walls[0]), 3)
    out["speedup_2_over_1"] = round(out[f"{unit}_per_s_2_workers"] / out[f"{unit}_per_s_1_workers"], 2)
    out["speedup_2_over_1_wall"] = round(out["wall_s_1_workers_2n"] / out["wall_s_2_workers_2n"], 2)
    return out, results

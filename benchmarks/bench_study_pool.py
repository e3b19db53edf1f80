"""Benchmark: a feasibility sweep on 1 worker against N workers (railnet.sweep's local process pool).

Runs the same 24 cases (E464 + 5 Vivalto on Rimini-Bologna, span SSE06-SSE07, batteries at both substations) with
``--workers 1`` (in this process) and ``--workers N`` and prints wall times, the speed-up and the machine's load
average before each, which matters: on a shared machine the speed-up is bounded by the cores actually free. The
kernels' cache and the pool's fork server are warmed first (a user pays those once per machine / per command).
Run from the repository root: ``python benchmarks/bench_study_pool.py [N]``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path


def main(workers: int = 2) -> None:
    from railnet.studies.common import Runner
    from railnet.studies.feasibility import feasibility_sweep, mission_scenario

    span = (78.2, 94.3)
    with tempfile.TemporaryDirectory() as tmp:
        scn = mission_scenario("e464_5vivalto", "rimini_bologna", span, Path(tmp) / "s.yaml",
                               target_kmh=160.0, blending="electric_request")
        req, pos = [0.25, 0.5, 0.75, 1.0], [0.2, 0.4, 0.5, 0.6, 0.8, 1.0]
        feasibility_sweep(scn, req[:1], pos[:1], span, False, Runner(1, progress=False))  # compiled kernels
        feasibility_sweep(scn, req[:1], pos[:workers], span, False, Runner(workers, progress=False))  # fork server
        times, rows = {}, {}
        for w in (1, workers):
            load = os.getloadavg()
            t0 = time.perf_counter()
            df = feasibility_sweep(scn, req, pos, span, False, Runner(w, progress=False))
            times[w] = time.perf_counter() - t0
            rows[w] = df.drop(columns=["warning"]).round(9)
            print(f"{len(df)} cases on {w} worker(s): {times[w]:.1f} s wall (load average before: "
                  f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} over 1 / 5 / 15 min, {os.cpu_count()} cores)")
        same = rows[1].equals(rows[workers])
        print(f"speed-up {workers} workers / 1: {times[1] / times[workers]:.2f}x (bounded by the free cores); "
              f"results identical: {same}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)

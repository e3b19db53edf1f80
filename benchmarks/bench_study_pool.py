"""Benchmark: a feasibility sweep on 1 worker against N workers (local process pool).

Runs the same cases (E464 + 5 Vivalto on Rimini-Bologna, span SSE06-SSE07, batteries at both substations) with
``--workers 1`` and ``--workers N`` and prints wall times, the speed-up, and the machine's load average, which
matters: on a shared machine the speed-up is bounded by the cores actually free. Run from the repository root:
``python benchmarks/bench_study_pool.py [N]``.
"""

from __future__ import annotations

import os
import resource
import sys
import tempfile
import time
from pathlib import Path


def main(workers: int = 2) -> None:
    from railnet.studies.common import Runner
    from railnet.studies.feasibility import feasibility_sweep, mission_scenario

    with tempfile.TemporaryDirectory() as tmp:
        scn = mission_scenario("e464_5vivalto", "rimini_bologna", (78.2, 94.3), Path(tmp) / "s.yaml",
                               target_kmh=160.0, blending="electric_request")
        req, pos = [0.25, 0.5, 0.75, 1.0], [0.2, 0.5, 0.8]
        feasibility_sweep(scn, req[:1], pos[:1], (78.2, 94.3), False, Runner(1, progress=False))  # warm the kernels
        times = {}
        for w in (1, workers):
            load = os.getloadavg()[0]
            cpu0 = time.process_time() + resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
            t0 = time.perf_counter()
            df = feasibility_sweep(scn, req, pos, (78.2, 94.3), False, Runner(w, progress=False))
            times[w] = time.perf_counter() - t0
            cpu = time.process_time() + resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - cpu0
            print(f"{len(df)} cases on {w} worker(s): {times[w]:.1f} s wall, {cpu:.1f} s CPU (load average "
                  f"before: {load:.1f}, {os.cpu_count()} cores)")
        print(f"speed-up {workers} workers / 1: {times[1] / times[workers]:.2f}x (bounded by the free cores)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)

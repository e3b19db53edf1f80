"""Benchmark: the bundled hour through the Firenze station area (timetables/firenze_station_hour.yaml).

32 services (through, terminating, turning back) with the interlocking, ETCS supervision and the station's DC
network (or the ideal supply). Prints one JSON line per case: wall time of the simulation (loading and numba
compilation excluded by a warm-up run) and its CPU time (the process's: less disturbed by other work on a shared
machine), and the real-time factor over the busy span (first entry to the last
train out) and over the whole simulated time (the engine's clock runs from 00:00, so the idle hours before the
first entry add cheap steps), with how many ticks the Python step ran (``python_ticks``: entries, stops,
interlocking work; the others ran in the compiled loop) and why the loop handed ticks back (``exits``):

    python benchmarks/bench_station.py
    python benchmarks/bench_station.py --dt 1.0 --supply ideal
    python benchmarks/bench_station.py --profile prof.txt

No timing is asserted anywhere.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import time

import railnet
from railnet.engine import stretch
from railnet.engine.step import Stepper
from railnet.paths import timetables_dir

# StretchRunner.exits: EXIT_DUE, EXIT_MOVED, then X_BASE + railnet.signalling.compiled.X_*, then EXIT_AUTHORITY
EXIT_NAMES = ("status_due", "stopped_or_stalled", "", "tsr", "curve_table", "rounding", "stop_table", "interlocking")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, action="append", help="time step [s] (default 0.5; repeatable)")
    ap.add_argument("--supply", action="append", choices=["auto", "ideal"], help="default: both")
    ap.add_argument("--profile", help="write a cProfile (top 40 by cumulative time) of the first case here")
    a = ap.parse_args()
    scn = railnet.load_scenario(timetables_dir() / "firenze_station_hour.yaml")
    first = min(r.depart_s for r in scn.spec.runs)
    railnet.simulate(scn, until_s=first + 60.0)  # warm-up: numba caches, imports
    python_ticks, runners = [0], []
    step, init = Stepper.step, stretch.StretchRunner.__init__

    def counted_step(self, t0):
        python_ticks[0] += 1
        return step(self, t0)

    def kept_init(self, eng):
        init(self, eng)
        runners.append(self)

    Stepper.step, stretch.StretchRunner.__init__ = counted_step, kept_init
    for k, (dt, sup) in enumerate((d, s) for d in (a.dt or [0.5]) for s in (a.supply or ["auto", "ideal"])):
        prof = cProfile.Profile() if (a.profile and k == 0) else None
        python_ticks[0] = 0
        runners.clear()
        t0, c0 = time.perf_counter(), time.process_time()
        if prof is not None:
            prof.enable()
        res = railnet.simulate(scn, dt_s=dt, supply=sup)
        if prof is not None:
            prof.disable()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        s = res.summary
        busy = s["simulated_s"] - first
        print(json.dumps({"case": "firenze_station_hour", "dt_s": dt, "supply": s["supply"], "services": len(
            scn.spec.runs), "steps": s["steps"], "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
            "busy_s": busy, "rtf_busy": round(busy / wall), "rtf_busy_cpu": round(busy / cpu),
            "rtf_all": round(s["simulated_s"] / wall),
            "routes_locked": s["station"]["routes_locked"], "deadlock": s["station"]["deadlock"],
            "residual_kwh": s["energy_kwh"]["residual"], "python_ticks": python_ticks[0],
            "compiled_calls": runners[-1].calls if runners else 0,
            "exits": {k: x for k, x in zip(EXIT_NAMES, runners[-1].exits.tolist(), strict=True) if k} if runners
            else {}}))
        if prof is not None:
            out = io.StringIO()
            pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(40)
            with open(a.profile, "w", encoding="utf-8") as f:
                f.write(out.getvalue())


if __name__ == "__main__":
    main()

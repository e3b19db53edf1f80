"""Benchmark: the engine on a Direttissima peak built in code (ETR 1000 every few minutes each way).

The default case is the issue-8 peak: services every 5 min each way from t = 0 for 3 h (72 runs, about 25 on the
line at once), dt 1 s, DC network on, the trains table recorded, simulated to 3 h. Denser headways give the
step-cost scaling (trains on the line vs cost per step). Prints one JSON line per case:

    python benchmarks/bench_engine.py                      # the peak, no signalling
    python benchmarks/bench_engine.py --signalling         # with the topology's signalling
    python benchmarks/bench_engine.py --headway-min 1 --headway-min 0.5   # scaling
    python benchmarks/bench_engine.py --profile prof.txt   # cProfile of the run, top 40 by cumulative time

Wall times exclude loading and numba compilation (a short warm-up run first); ``engine_s`` is the engine's run alone
(``Engine.run``: the clock and its steps, without results assembly), ``cpu_s`` and ``engine_cpu_s`` the process CPU
time of the run and of the engine alone (less sensitive than wall times to other jobs on a shared machine).
``python_ticks`` counts the ticks the Python step ran (the others ran in the compiled loop: ``compiled_calls``
calls of it, ``table_reruns`` ticks run again in it after building the curve tables they needed).
``PYTHONPATH=DIR python benchmarks/bench_engine.py`` times the railnet package in DIR (an older commit, for a
before/after ratio). No timing is asserted anywhere.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import sys
import tempfile
import time
from pathlib import Path

import yaml

import railnet


def peak_scenario(headway_min: float = 5.0, hours: float = 3.0, dt_s: float = 1.0, signalling: bool = False) -> dict:
    """Scenario document: ETR 1000 Firenze -> Roma (track 1) and Roma -> Firenze (track 2) every ``headway_min``;
    ``signalling``: the topology's signalling enabled (``signalling: {enabled: true}``)."""
    n = int(round(hours * 60.0 / headway_min))
    runs = []
    for k in range(n):
        t = round(k * headway_min * 60.0, 3)
        for track, a, b, tag in (("1", "Firenze SMN", "Roma Termini", "FR"),
                                 ("2", "Roma Termini", "Firenze SMN", "RF")):
            runs.append({"id": f"{tag}{k:03d}", "vehicle": "etr1000", "track": track, "depart_s": t,
                         "profile": {"kind": "timetable", "from": a, "to": b, "stops": [], "supplement_percent": 0}})
    doc = {"name": f"direttissima_peak_{headway_min:g}min", "topology": "direttissima", "dt_s": dt_s,
           "until_s": hours * 3600.0,
           "vehicles": {"etr1000": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800}},
           "runs": runs}
    if signalling:
        doc["signalling"] = {"enabled": True}  # simulate(signalling=True) only keeps what the scenario asks for
    return doc


def load(doc: dict):
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "peak.yaml"
        p.write_text(yaml.safe_dump(doc, sort_keys=False))
        return railnet.load_scenario(p)


def bench(headway_min: float, hours: float, dt_s: float, signalling: bool, record: bool,
          profile: str | None = None) -> dict:
    scn = load(peak_scenario(headway_min, hours, dt_s, signalling))
    railnet.simulate(scn, until_s=60.0, signalling=signalling)  # warm-up: numba caches, imports
    prof = cProfile.Profile() if profile else None
    from railnet.engine.core import Engine

    engine_s = [0.0, 0.0]
    loop: dict = {}
    run = Engine.run

    def timed_run(self, *a, **k):
        t, c = time.perf_counter(), time.process_time()
        try:
            return run(self, *a, **k)
        finally:
            engine_s[0] += time.perf_counter() - t
            engine_s[1] += time.process_time() - c
            r = self.stretch
            if r is not None:  # the compiled loop: its calls, ticks re-run in it after building curve tables
                loop.update(compiled_calls=r.calls, table_reruns=r.rebuilt)

    from railnet.engine.step import Stepper

    py_step = Stepper.step
    python_ticks = [0]

    def counted_step(self, t0):
        python_ticks[0] += 1
        return py_step(self, t0)

    Engine.run = timed_run
    Stepper.step = counted_step
    c0 = time.process_time()
    t0 = time.perf_counter()
    if prof:
        prof.enable()
    res = railnet.simulate(scn, signalling=signalling, record=record)
    if prof:
        prof.disable()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    Engine.run = run
    Stepper.step = py_step
    s = res.summary
    tr = res.trains
    on_line = tr.groupby("t_s").size() if len(tr) else None
    out = {"case": scn.spec.name, "signalling": signalling, "record": record, "runs": len(scn.spec.runs),
           "dt_s": dt_s, "simulated_s": s["simulated_s"], "steps": s["steps"], "wall_s": round(wall, 3),
           "real_time_factor": round(s["simulated_s"] / wall, 1),
           "step_ms": round(1e3 * wall / max(s["steps"], 1), 4), "cpu_s": round(cpu, 3),
           "engine_s": round(engine_s[0], 3), "engine_cpu_s": round(engine_s[1], 3),
           "engine_step_ms": round(1e3 * engine_s[0] / max(s["steps"], 1), 4),
           "mean_trains_on_line": None if on_line is None else round(float(on_line.mean()), 1),
           "max_trains_on_line": None if on_line is None else int(on_line.max()),
           "snapshots": s["solver"]["snapshots"], "python_ticks": python_ticks[0], **loop}
    if prof:
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("cumulative").print_stats(40)
        Path(profile).write_text(json.dumps(out) + "\n" + buf.getvalue())
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--headway-min", type=float, action="append", help="minutes between services (repeatable)")
    ap.add_argument("--hours", type=float, default=3.0)
    ap.add_argument("--dt", type=float, default=1.0)
    ap.add_argument("--signalling", action="store_true")
    ap.add_argument("--no-record", action="store_true")
    ap.add_argument("--profile", default=None, help="write a cProfile report of the (first) case to this file")
    a = ap.parse_args(argv)
    for k, h in enumerate(a.headway_min or [5.0]):
        r = bench(h, a.hours, a.dt, a.signalling, not a.no_record, a.profile if k == 0 else None)
        print(json.dumps(r), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

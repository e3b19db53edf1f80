"""Benchmark: network solve cost per snapshot against the number of trains on the line.

Two networks: the bundled Direttissima (topologies/direttissima.yaml, double track, 18 substations) and a synthetic
200 km four-track line (substations every 15 km, paralleling posts every 5 km, built here from a dict). Trains are
spread evenly over the tracks, each moving 40-80 m per step (dt about 1 s) with a demand that drifts between steps:
40 % cruising (0.5-2.5 MW), 20 % accelerating (3-6 MW), 25 % regenerating (0.5-3 MW), 15 % coasting (idle).
Each figure is the mean over a sequence of steps of the wall time of a warm-started ``PowerNetwork.solve``, each
step timed five times from the same warm start and the best kept. Run: ``python benchmarks/bench_scaling.py``
(``--profile`` adds a cProfile of the 200-train run;
``--against DIR`` also times the railnet package found in DIR, e.g. an older commit unpacked with
``git archive 7bb989f | tar -x -C DIR``, in a subprocess on the same inputs, and prints both; ``--engine``
adds the whole engine step with 25 and 200 trains, ``engine_step_ms``; its "ms/solve" column is then ms per step).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
COUNTS = (25, 50, 100, 200, 450)


def synthetic_4track(length_km: float = 200.0, sub_every_km: float = 15.0, post_every_km: float = 5.0):
    """A 200 km four-track line: substations (3700 V, 0.06 ohm) every 15 km feeding all four tracks, paralleling
    posts every 5 km between them, 0.03 ohm/km loop resistance per track."""
    from railnet.model.line import Line, Topology

    tracks = ["1", "2", "3", "4"]
    sub_km = np.arange(0.0, length_km + 1e-9, sub_every_km)
    if sub_km[-1] < length_km:
        sub_km = np.append(sub_km, length_km)
    subs = [{"id": f"SS{i + 1}", "km": float(k), "voltage_v": 3700, "resistance_ohm": 0.06}
            for i, k in enumerate(sub_km)]
    posts = [{"km": float(k), "resistance_ohm": 0.001} for k in np.arange(post_every_km, length_km, post_every_km)
             if np.min(np.abs(sub_km - k)) > 1e-6]
    data = {"name": "synthetic-4track", "length_km": length_km, "tracks": [{"id": t} for t in tracks],
            "electrical": {"contact_line_ohm_per_km": 0.03, "substations": subs, "paralleling_posts": posts}}
    return Topology(Line.model_validate(data), "bench_scaling")


def direttissima():
    from railnet.io.loader import load_topology

    return load_topology(ROOT / "topologies" / "direttissima.yaml")


def sequence(topology, n_trains: int, n_steps: int, seed: int = 3) -> list[tuple[np.ndarray, ...]]:
    """``n_steps`` snapshots (track index, position [m], demand [W]) of ``n_trains`` moving trains."""
    rng = np.random.default_rng(seed)
    n_tr = len(topology.track_ids)
    ti = np.arange(n_trains) % n_tr
    x = np.sort(rng.uniform(0.0, topology.length_m, n_trains))
    speed = rng.uniform(40.0, 80.0, n_trains) * np.where(ti % 2 == 0, 1.0, -1.0)
    mode = rng.choice(4, n_trains, p=[0.4, 0.2, 0.25, 0.15])
    lo = np.array([0.5e6, 3e6, -3e6, 0.0])[mode]
    hi = np.array([2.5e6, 6e6, -0.5e6, 0.0])[mode]
    p = rng.uniform(lo, hi)
    out = []
    for _ in range(n_steps):
        x = np.mod(x + speed, topology.length_m)
        p = np.clip(p * rng.uniform(0.97, 1.03, n_trains), np.minimum(lo, hi), np.maximum(lo, hi))
        out.append((ti, x.copy(), p.copy()))
    return out


def time_solves(topology, n_trains: int, n_steps: int = 40, repeat: int = 5) -> dict[str, Any]:
    from railnet.power import PowerNetwork

    net = PowerNetwork(topology)
    seq = sequence(topology, n_trains, n_steps)
    net.solve(*seq[0])  # compile / load the cache
    net.reset()
    its = curtailed = 0
    vmin = np.inf
    times = []
    for ti, x, p in seq:  # each step timed from the same warm start, best of `repeat` (robust on a busy machine)
        v_prev = net._V.copy()
        best = np.inf
        for _ in range(repeat):
            net._V = v_prev.copy()
            t0 = time.perf_counter()
            st = net.solve(ti, x, p)
            best = min(best, time.perf_counter() - t0)
        times.append(best)
        its += st.iterations
        curtailed += st.curtailed
        vmin = min(vmin, float(st.voltage_v[st.connected].min()))
    best = float(np.mean(times))
    return {"ms_per_solve": best * 1e3, "newton_iterations_per_solve": its / len(seq),
            "curtailed_snapshots": curtailed, "min_train_v": vmin, "fixed_nodes": net.n_nodes}


def run_bench(counts: tuple[int, ...] = COUNTS, engine: bool = False) -> dict[str, dict[int, dict[str, Any]]]:
    """Per network and train count: ms per solve, Newton iterations, curtailed snapshots, lowest voltage; with
    ``engine`` also the whole engine step (``engine_step_ms``) for 25 and 200 trains."""
    out = {name: {n: time_solves(t, n) for n in counts}
           for name, t in (("direttissima", direttissima()), ("synthetic_4track", synthetic_4track()))}
    if engine:
        for name, topo, kw in ENGINE_CASES:
            out[name] = {}
            for n in (25, 200):
                ms, curt, vmin = engine_step_ms(n, topology=topo, power_kw=kw)
                out[name][n] = {"ms_per_solve": ms, "newton_iterations_per_solve": 0.0, "curtailed_snapshots": curt,
                                "min_train_v": vmin, "fixed_nodes": 0}
    return out


# whole-step cases: (name, bundled topology, traction power of every train [kW]). The synthetic network
# at 600 kW a train (200 trains: 120 MW on 14 substations, the lowest pantograph voltage about 2,900 V, nothing
# curtailed) and at 2 MW (the 200-train line overloaded: nearly every step curtailed, down to about 2,300 V, where
# the solve's curtailment search dominates); the Direttissima at 2 MW (not overloaded on two tracks).
ENGINE_CASES = (("engine_direttissima_2MW", "direttissima", 2000),
                ("engine_synthetic_4track_600kW", "synthetic_4track", 600),
                ("engine_synthetic_4track_2MW", "synthetic_4track", 2000))


def engine_scenario(n_trains: int, until_s: float, dt_s: float = 1.0, topology: str = "direttissima",
                    power_kw: float = 2000.0) -> dict:
    """The scenario (a dict) of :func:`engine_step_ms`: ``n_trains`` ETR 1000 at ``power_kw`` starting at once,
    spread evenly over every track of a bundled topology."""
    from railnet.io.loader import load_topology

    topo = load_topology(ROOT / "topologies" / f"{topology}.yaml")
    length_km = topo.line.length_km
    tracks = [t.id for t in topo.line.tracks]
    k = len(tracks)
    runs = []
    for i in range(n_trains):
        tr = topo.line.tracks[i % k]
        up = tr.direction == "increasing"
        km = (i // k + 0.5) * (length_km - 20.0) / ((n_trains + k - 1) // k) + (5.0 if up else 15.0)
        brake = min(km + 150.0, length_km - 2.0) if up else max(km - 150.0, 2.0)
        runs.append({"id": f"T{i}", "vehicle": "t", "track": tr.id,
                     "profile": {"kind": "mission", "start_km": round(km, 3),
                                 "target_speed_kmh": 200.0 if i % k < 2 else 150.0,
                                 "direction": "increasing" if up else "decreasing", "brake_at_km": round(brake, 3)}})
    return {"name": f"bench-{n_trains}", "topology": topology, "dt_s": dt_s, "until_s": until_s,
            "vehicles": {"t": {"file": "etr1000", "traction_power_kw": power_kw}}, "runs": runs}


def engine_step_ms(n_trains: int, until_s: float = 600.0, dt_s: float = 1.0, topology: str = "direttissima",
                   power_kw: float = 2000.0, repeats: int = 5) -> tuple[float, int, float]:
    """Whole engine step [ms] on a bundled topology with the network on: ``n_trains`` ETR 1000 at ``power_kw``
    start at once spread evenly over every track (a quarter each on four tracks) and run to 200 km/h (150 on
    tracks 3 and 4). The marginal cost: (best time to ``until_s`` - best time to half of it, of ``repeats`` runs
    each, alternated) / steps in between, so set-up does not count (results assembly and output per row do).
    Process CPU time, not wall time: on a shared machine waiting for a core would count. Returns (ms per step,
    curtailed steps, lowest pantograph voltage [V])."""
    import tempfile

    import yaml

    import railnet
    from railnet.scenario import load_scenario

    walls: dict[float, float] = {}
    summary: dict = {}
    with tempfile.TemporaryDirectory() as d:
        for end_s in (until_s / 2,) + (until_s / 2, until_s) * repeats:  # the first fills the caches
            path = Path(d) / "s.yaml"
            path.write_text(yaml.safe_dump(engine_scenario(n_trains, end_s, dt_s, topology, power_kw)))
            sc = load_scenario(path)
            t0 = time.process_time()
            summary = railnet.simulate(sc).summary
            walls[end_s] = min(walls.get(end_s, np.inf), time.process_time() - t0)
    ms = (walls[until_s] - walls[until_s / 2]) / (until_s / 2 / dt_s) * 1e3
    return ms, int(summary["solver"]["curtailed_steps"]), float(summary["min_pantograph_voltage_v"] or 0.0)


def _against(path: str) -> dict:
    """run_bench() with the railnet package of ``path`` (a subprocess, so both versions can be compared)."""
    env = {**os.environ, "PYTHONPATH": path}
    args = [sys.executable, __file__, "--json"] + (["--engine"] if "--engine" in sys.argv else [])
    proc = subprocess.run(args, env=env, capture_output=True, text=True, check=False, cwd=path)
    if proc.returncode != 0:
        raise SystemExit(f"--against {path} failed:\n{proc.stderr[-2000:]}")
    return {name: {int(n): r for n, r in rows.items()} for name, rows in json.loads(proc.stdout).items()}


def main() -> None:
    if "--json" in sys.argv:
        print(json.dumps(run_bench(engine="--engine" in sys.argv)))
        return
    other = _against(sys.argv[sys.argv.index("--against") + 1]) if "--against" in sys.argv else None
    res = run_bench(engine="--engine" in sys.argv)
    for name, rows in res.items():
        base = rows[COUNTS[0]]["ms_per_solve"]
        print(f"{name} ({rows[COUNTS[0]]['fixed_nodes']} fixed nodes)")
        print(f"  {'trains':>6s} {'ms/solve':>9s} {'x 25':>6s} {'iter':>5s} {'curt':>4s} {'min V':>7s}"
              + (f" {'other ms':>9s} {'x 25':>6s} {'other/this':>10s}" if other else ""))
        for n, r in rows.items():
            line = (f"  {n:6d} {r['ms_per_solve']:9.3f} {r['ms_per_solve'] / base:6.2f} "
                    f"{r['newton_iterations_per_solve']:5.1f} {r['curtailed_snapshots']:4d} {r['min_train_v']:7.0f}")
            if other:
                o = other[name][n]["ms_per_solve"]
                line += f" {o:9.3f} {o / other[name][COUNTS[0]]['ms_per_solve']:6.2f} {o / r['ms_per_solve']:10.2f}"
            print(line)
    if "--profile" in sys.argv:
        import cProfile
        import pstats

        from railnet.power import PowerNetwork

        t = synthetic_4track()
        net = PowerNetwork(t)
        seq = sequence(t, 200, 40)
        net.solve(*seq[0])
        pr = cProfile.Profile()
        pr.enable()
        for s in seq:
            net.solve(*s)
        pr.disable()
        pstats.Stats(pr).sort_stats("tottime").print_stats(8)


if __name__ == "__main__":
    main()

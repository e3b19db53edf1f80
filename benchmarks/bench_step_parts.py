"""Benchmark: what one compiled step costs, part by part, on the Direttissima peak (cProfile sees the compiled
multi-step loop as one call, so its inside is timed here).

The peak of bench_engine.py is run to ``--at`` seconds (default 3000 s, about 25 trains on the line), or with
``--synthetic N`` the whole-step scaling case of bench_scaling.py (N trains on the synthetic 4-track line at 600 kW;
``--at`` 300 s there is a good choice); from that state each part of a step is called ``--repeat`` times from compiled
loops (no Python between calls; 7 interleaved rounds, the best kept), the state restored before each call: ``plan``
(commands, forces, pantograph demand), the network solve (``solve_core``, from each train's warm start as in the loop),
``move`` (supply limits, phase durations, exact advance, ledger) and the rollback save. Prints one JSON line, in
microseconds per call. No timing is asserted anywhere.

    python benchmarks/bench_step_parts.py
    python benchmarks/bench_step_parts.py --synthetic 200 --at 300
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).parent))

import bench_engine  # noqa: E402
import bench_scaling  # noqa: E402

import railnet  # noqa: E402
import railnet.engine.core as core  # noqa: E402
from railnet.engine import stretch as S  # noqa: E402
from railnet.engine.kernels import move, plan  # noqa: E402
from railnet.engine.netsolve import supply_solve  # noqa: E402
from railnet.power.nodal import solve_core  # noqa: E402


@njit
def _plan_n(fl, rt, ln, st, w, mut, bak, n, dt):  # pragma: no cover - compiled
    for _ in range(n):
        S._restore(mut, bak)
        plan(fl, rt, ln, st, w, True, dt)


@njit
def _move_n(fl, rt, st, w, J, sup, mut, bak, n):  # pragma: no cover - compiled
    for _ in range(n):
        S._restore(mut, bak)
        move(fl, rt, st, w, J, sup, True, True, 600.0)


@njit
def _save_n(mut, bak, n):  # pragma: no cover - compiled
    for _ in range(n):
        S._restore(mut, bak)


@njit
def _solve_n(na, V, ti, x, p, s0, n):  # pragma: no cover - compiled
    for _ in range(n):
        solve_core(na.seg_f, na.seg_i, na.sub_f, na.sub_node, na.fe_a, na.fe_b, na.fe_g, na.fix_order, na.fix_pos,
                   na.b, na.opt_f, V, ti, x, p, na.vmax, na.inj, na.ci, na.cf, s0)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--at", type=float, default=3000.0, help="simulated time of the state timed [s]")
    ap.add_argument("--repeat", type=int, default=2000)
    ap.add_argument("--synthetic", type=int, default=0, help="trains on the synthetic 4-track line (0: the peak)")
    a = ap.parse_args(argv)
    if a.synthetic:
        scn = bench_engine.load(bench_scaling.engine_scenario(a.synthetic, 2.0 * a.at, 1.0, "synthetic_4track", 600.0))
    else:
        scn = bench_engine.load(bench_engine.peak_scenario())
    grab = {}
    run = core.Engine.run

    def keep(self, *args, **kw):
        grab["e"] = self
        return run(self, *args, **kw)

    core.Engine.run = keep
    railnet.simulate(scn, until_s=a.at)
    core.Engine.run = run
    e = grab["e"]
    st, w, fl, rt, ln, sp = e.state, e.work, e.fleet_arrays, e.route_arrays, e.line_arrays, e.stepper
    t0, dt = float(a.at), float(e.cfg.dt_s)
    runner = S.StretchRunner(e)
    mut, bak = runner.mut, runner.bak
    n_on, _ = sp.begin_step(st, w, t0, dt)
    sp.next_phase(st, w, t0)
    sp.plan(fl, rt, ln, st, w, True, dt)
    present = w.active & (st.status != 0) & (st.status != 3)
    idx = np.flatnonzero(present)
    ti = np.ascontiguousarray(e.supply.track_index[idx])
    x, p = np.ascontiguousarray(w.head[idx]), np.ascontiguousarray(w.demand[idx])
    V = e.supply.net._V
    s0 = np.ascontiguousarray(e.supply.port_s[idx])  # before the solve below moves it on
    sto = runner.sto
    supply_solve(runner.na, V, present, w.head, w.demand, st.v, rt.direction, dt, runner.sup1, runner.subo,
                 sto.K, sto.sp, sto.lim)  # the warm start and port parameters as the step leaves them
    S._save(mut, bak)
    parts = {
        "plan": lambda n: _plan_n(fl, rt, ln, st, w, mut, bak, n, dt),
        "move": lambda n: _move_n(fl, rt, st, w, e.ledger.J, runner.sup1, mut, bak, n),
        "solve_core": lambda n: _solve_n(runner.na, V, ti, x, p, s0, n),
        "save_or_restore": lambda n: _save_n(mut, bak, n),
    }
    out = {"trains_on_line": int(n_on), "t_s": t0}
    for f in parts.values():
        f(1)  # compile
    best = dict.fromkeys(parts, np.inf)
    for _ in range(7):  # interleaved rounds, the best of each: other jobs on the machine only add time
        for name, f in parts.items():
            t = time.perf_counter()
            f(a.repeat // 7 + 1)
            best[name] = min(best[name], (time.perf_counter() - t) / (a.repeat // 7 + 1))
    for name in parts:
        out[f"{name}_us"] = round(best[name] * 1e6, 2)
    for name in ("plan", "move"):  # the timed loops restore the state before each call
        out[f"{name}_us"] = round(out[f"{name}_us"] - out["save_or_restore_us"], 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])

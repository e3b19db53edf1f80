"""The search: candidates -> repaired timetables -> one batch of sweep cases per generation -> objective.

Objective [kWh] = substation energy net of the storage change + ``weight_kwh_per_min`` x lateness [min], where
lateness is the sum over every scheduled arrival of how much later the train actually arrived than the *base*
timetable promised (early counts 0). A candidate whose repair leaves a bound, in which a train does not reach a
scheduled stop, or in which a train arrives more than ``max_delay_s`` later than its own new timetable (beyond the
base run's delay there) is rejected (never returned). Two methods, both seeded and deterministic:

- ``de``: scipy.optimize.differential_evolution, vectorised: each generation is one ``run_cases`` batch; the
  base timetable is a member of the first population, so the result is never worse than the base;
- ``pattern``: a batched compass search from the base: every variable +-step in one batch, move to the best
  improvement, halve the steps when none improves.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from railnet.optimise.robust import RobustSpec
from railnet.optimise.timetable_eval import evaluate_case
from railnet.optimise.timetable_vars import (
    Change,
    TimetableProblem,
    changes_to_params,
    decode,
    repair,
    service_times,
)
from railnet.sweep import run_cases

NOT_REACHED_MIN = 60.0  # lateness counted for a stop a train did not reach (the candidate is rejected anyway)


@dataclass
class RunOptions:
    """Where the cases run (railnet.sweep.run_cases)."""

    workers: int | None = 1
    scheduler: str | None = None
    dask_local: bool = False
    cache_dir: str | None = None
    progress: bool = False


@dataclass
class Evaluation:
    """One candidate: its repaired changes, result (None: rejected before simulation), objective [kWh]."""

    index: int
    generation: int
    changes: dict[str, Change]
    result: dict[str, Any] | None
    energy_kwh: float
    lateness_min: float
    objective: float
    feasible: bool
    why: str = ""


@dataclass
class Evaluator:
    """Turns candidate points into sweep cases, runs each batch through ``run_cases``, keeps the history."""

    prob: TimetableProblem
    scenario: str
    files: list[str]
    weight_kwh_per_min: float
    options: RunOptions
    history: list[Evaluation] = field(default_factory=list)
    memo: dict[str, dict[str, Any]] = field(default_factory=dict)
    simulated: int = 0
    generation: int = 0
    reject_value: float = math.inf
    max_delay_s: float = 60.0
    base_delay_s: dict[str, list[float]] = field(default_factory=dict)  # per service, at each scheduled arrival
    robust: RobustSpec | None = None  # score the energy on K runs with delays (common random numbers)

    def base_arrivals(self) -> dict[str, np.ndarray]:
        return {s.id: np.array(s.arrival_s[1:]) for s in self.prob.services}

    def case(self, changes: dict[str, Change]) -> dict[str, Any]:
        return {"scenario": self.scenario, "changes": changes_to_params(changes), "files": self.files}

    def score(self, result: dict[str, Any], changes: dict[str, Change]) -> tuple[float, float, bool, str]:
        """(energy [kWh], lateness [min] against the base timetable, feasible, why not).

        Feasible: every scheduled stop reached, no train stalled, and no arrival later than its own (candidate)
        timetable by more than ``max_delay_s`` beyond the delay the base run had at that stop: the optimised
        timetable must be drivable as written."""
        base = self.base_arrivals()
        late_s = 0.0
        missing = 0
        worst = (0.0, "", "")
        for s in self.prob.services:
            sched = base[s.id]
            own = service_times(s, changes.get(s.id))[0][1:]
            act = result["arrivals"].get(s.id, [None] * len(sched))
            ref = self.base_delay_s.get(s.id)
            for j, (a, t) in enumerate(zip(act, sched, strict=False)):
                if a is None:
                    missing += 1
                    late_s += NOT_REACHED_MIN * 60.0
                    continue
                late_s += max(0.0, a - t)
                allowed = max(0.0, ref[j] if ref is not None and math.isfinite(ref[j]) else 0.0)
                excess = (a - own[j]) - allowed
                if excess > worst[0]:
                    worst = (excess, s.id, s.stations[j + 1])
        ok = missing == 0 and not result.get("stalled") and worst[0] <= self.max_delay_s
        why = ""
        if missing or result.get("stalled"):
            why = f"{missing} scheduled stops not reached, {result.get('stalled', 0)} trains stalled"
        elif not ok:
            why = (f"{worst[1]} arrives at {worst[2]!r} {worst[0]:.0f} s later than its timetable allows "
                   f"(max {self.max_delay_s:.0f} s beyond the base run's delay)")
        return float(result.get("robust_net_kwh", result["substations_net_kwh"])), late_s / 60.0, ok, why

    def run(self, batch: list[dict[str, Change]]) -> list[dict[str, Any]]:
        """Simulate a batch of repaired timetables as one ``run_cases`` call (a timetable already simulated in
        this search is taken from memory and not counted again)."""
        o = self.options
        cases = [self.case(c) for c in batch]
        keys = [json.dumps(c["changes"], sort_keys=True) for c in cases]
        new = list(dict.fromkeys(k for k in keys if k not in self.memo))
        if new:
            first = [cases[keys.index(k)] for k in new]
            k_runs = self.robust.runs if self.robust is not None else 0
            todo = [c if k is None else {**c, **self.robust.case_params(k)}  # type: ignore[union-attr]
                    for c in first for k in [None, *range(k_runs)]]
            out = run_cases(evaluate_case, todo, workers=o.workers, scheduler=o.scheduler,
                            dask_local=o.dask_local, cache_dir=o.cache_dir, progress=o.progress,
                            description="timetables")
            step = 1 + k_runs
            for i, key in enumerate(new):
                r = out[i * step]
                if k_runs:
                    per = [x["substations_net_kwh"] for x in out[i * step + 1:(i + 1) * step]]
                    r = {**r, "delayed_net_kwh": per, "robust_net_kwh": self.robust.aggregate(per)}  # type: ignore
                self.memo[key] = r
            self.simulated += len(new)
        return [self.memo[k] for k in keys]

    def evaluate_base(self) -> Evaluation:
        """The base timetable, evaluated first (generation 0)."""
        r = self.run([{}])[0]
        for sv in self.prob.services:
            act = r["arrivals"].get(sv.id) or []
            self.base_delay_s[sv.id] = [math.nan if a is None else a - t for a, t in zip(act, sv.arrival_s[1:],
                                                                                         strict=False)]
        e, late, ok, why = self.score(r, {})
        h = Evaluation(len(self.history), self.generation, {}, r, e, late, e + self.weight_kwh_per_min * late, ok,
                       why)
        self.history.append(h)
        self.generation += 1
        return h

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """Objective of each row of ``points`` (rejected: ``reject_value``), one batch for the feasible ones."""
        repaired: list[dict[str, Change] | None] = [repair(self.prob, decode(self.prob, x)) for x in points]
        todo = [c for c in repaired if c is not None]
        results = iter(self.run(todo)) if todo else iter(())
        values = np.empty(len(points))
        for k, c in enumerate(repaired):
            if c is None:
                self.history.append(Evaluation(len(self.history), self.generation, decode(self.prob, points[k]),
                                               None, math.nan, math.nan, self.reject_value, False,
                                               "a pushed follower leaves its offset bounds"))
                values[k] = self.reject_value
                continue
            r = next(results)
            e, late, ok, why = self.score(r, c)
            obj = e + self.weight_kwh_per_min * late if ok else self.reject_value
            self.history.append(Evaluation(len(self.history), self.generation, c, r, e, late, obj, ok, why))
            values[k] = obj
        self.generation += 1
        return values

    def best(self) -> Evaluation:
        ok = [h for h in self.history if h.feasible]
        if not ok:
            raise RuntimeError("no feasible timetable was evaluated")
        return min(ok, key=lambda h: (h.objective, h.index))


def _finite(values: np.ndarray, base_value: float) -> np.ndarray:
    """DE needs finite values: a rejected candidate counts as twice the base objective."""
    return np.where(np.isfinite(values), values, 2.0 * abs(base_value) + 1.0)


def search_de(ev: Evaluator, budget: int, seed: int, on_generation: Callable[[int], None] | None = None) -> None:
    """Differential evolution with about ``budget`` candidate evaluations, the base timetable in the first
    population (the base is evaluated first, as generation 0)."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    prob = ev.prob
    d = len(prob.variables)
    lo = np.array([v.lo for v in prob.variables])
    hi = np.array([v.hi for v in prob.variables])
    x0 = prob.x0()
    base_value = ev.history[0].objective if ev.history else 1.0
    left = max(budget - ev.simulated, 5)
    size = int(min(max(5, 2 * d + 3), max(5, left // 3)))
    gens = max(1, left // size)
    rng = np.random.default_rng(seed)
    init = qmc.LatinHypercube(d=d, rng=rng).random(size) * (hi - lo) + lo if d else np.zeros((size, 0))
    if x0 is not None:
        init[0] = x0
    same = hi <= lo  # a fixed variable (LO == HI): DE wants a range, keep it by a tiny one
    hi_de = np.where(same, lo + 1e-9, hi)

    def f(xt: np.ndarray) -> np.ndarray:  # (d, S) -> (S,)
        v = _finite(ev.evaluate(np.clip(xt.T, lo, hi)), base_value)
        if on_generation is not None:
            on_generation(ev.generation)
        return v

    integrality = prob.integrality() & ~same
    differential_evolution(f, list(zip(lo, hi_de, strict=True)), maxiter=gens - 1, popsize=1, init=init,
                           rng=np.random.default_rng(seed + 1), polish=False, vectorized=True, updating="deferred",
                           integrality=integrality, tol=0.0, atol=0.0, mutation=(0.5, 1.0), recombination=0.7)


def search_pattern(ev: Evaluator, budget: int, seed: int,
                   on_generation: Callable[[int], None] | None = None) -> None:
    """Batched compass search from the base (``seed`` orders ties only; the search is deterministic)."""
    prob = ev.prob
    lo = np.array([v.lo for v in prob.variables])
    hi = np.array([v.hi for v in prob.variables])
    x = prob.x0()
    if x is None:
        x = (lo + hi) / 2.0
    fx = float(ev.evaluate(np.array([x]))[0])  # the base point: from memory when the base was evaluated
    step = np.maximum((hi - lo) / 4.0, np.where(prob.integrality(), 1.0, 1e-3))
    floor = np.where(prob.integrality(), 1.0, (hi - lo) / 64.0)
    while ev.simulated < budget:
        pts = []
        for k in range(len(x)):
            for sgn in (1.0, -1.0):
                y = x.copy()
                y[k] = min(max(y[k] + sgn * step[k], lo[k]), hi[k])
                if y[k] != x[k]:
                    pts.append(y)
        room = budget - ev.simulated
        if not pts or room <= 0:
            break
        pts = pts[:room]
        vals = ev.evaluate(np.array(pts))
        if on_generation is not None:
            on_generation(ev.generation)
        k = int(np.argmin(vals))
        if vals[k] < fx - 1e-9:
            x, fx = pts[k], float(vals[k])
        elif np.all(step <= floor):
            break
        else:
            step = np.maximum(step / 2.0, floor)

"""``optimise_timetable``: departure offsets, dwells and driving style that minimise substation energy.

Orchestration only: the variables and headways are :mod:`railnet.optimise.timetable_vars` (and ``_headway``),
one evaluation is :func:`railnet.optimise.timetable_eval.evaluate_case` (a sweep case: cached, resumable, on a
process pool or Dask), the search :mod:`railnet.optimise.timetable_search`, the files written
:mod:`railnet.optimise.timetable_output` and ``_report``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from railnet.errors import InputError, Problem
from railnet.optimise.robust import RobustSpec
from railnet.optimise.timetable_headway import min_headways
from railnet.optimise.timetable_search import Evaluation, Evaluator, RunOptions, search_de, search_pattern
from railnet.optimise.timetable_vars import (
    DEFAULT_BOUNDS,
    TimetableProblem,
    base_problems,
    build_problem,
    check_feasible,
    decode,
    repair,
)
from railnet.sweep import scenario_files

METHODS = ("de", "pattern")


@dataclass
class Settings:
    """What to optimise and how (the command's options)."""

    kinds: tuple[str, ...] = ("offsets",)
    bounds: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_BOUNDS))
    per: str = "service"
    budget_evals: int = 40
    seed: int = 1
    method: str = "pattern"
    weight_kwh_per_min: float = 0.0
    min_headway_s: float | None = None
    max_delay_s: float = 60.0
    services: tuple[str, ...] = ()
    options: RunOptions = field(default_factory=RunOptions)
    robust: RobustSpec | None = None  # --delays-runs: the energy scored on K runs with delays


@dataclass
class Outcome:
    """The optimisation's result: problem, history, the base and best evaluations with detail, timings."""

    prob: TimetableProblem
    scenario: Any
    settings: Settings
    history: list[Evaluation]
    base: Evaluation
    best: Evaluation
    base_detail: dict[str, Any]
    best_detail: dict[str, Any]
    wall_s: float
    search_wall_s: float
    simulated: int


def check_settings(st: Settings) -> None:
    """Bad options as InputError (exit 2)."""
    probs = []
    if st.per not in ("service", "pattern"):
        probs.append(Problem("--per", "", f"must be service or pattern, got {st.per!r}"))
    if st.method not in METHODS:
        probs.append(Problem("--method", "", f"must be one of {', '.join(METHODS)}, got {st.method!r}"))
    if st.budget_evals < 2:
        probs.append(Problem("--budget-evals", "", f"must be at least 2 (the base and one candidate), got "
                                                   f"{st.budget_evals}"))
    if not math.isfinite(st.weight_kwh_per_min) or st.weight_kwh_per_min < 0:
        probs.append(Problem("--punctuality-kwh-per-min", "", f"must be finite and >= 0, got {st.weight_kwh_per_min}"))
    if st.min_headway_s is not None and not (math.isfinite(st.min_headway_s) and 0 < st.min_headway_s <= 3600):
        probs.append(Problem("--min-headway-s", "", f"must be in (0, 3600] s, got {st.min_headway_s}"))
    if not (math.isfinite(st.max_delay_s) and st.max_delay_s >= 0):
        probs.append(Problem("--max-delay-s", "", f"must be finite and >= 0 s, got {st.max_delay_s}"))
    if probs:
        raise InputError(probs)


def setup(scenario_path: str | Path, st: Settings) -> tuple[Any, TimetableProblem]:
    """Load the scenario and build the problem; the base timetable must keep the headways."""
    from railnet import load_scenario

    check_settings(st)
    scn = load_scenario(scenario_path)
    src = str(scenario_path)
    base_braking = {r.id: _braking(scn, r) for r in scn.spec.runs}
    bounds = {**DEFAULT_BOUNDS, **st.bounds}
    lowest = bounds["braking"][0] if "braking" in st.kinds else None
    prob = build_problem(scn.spec.runs, st.kinds, bounds, st.per, {}, {}, base_braking, st.services, src)
    heads, how = min_headways(scn.topology, prob.services, scn.vehicles, lowest, st.min_headway_s,
                              _reaction_s(scn))
    prob.headway_s, prob.headway_source = heads, how
    probs = base_problems(prob, src)
    if probs:
        raise InputError(probs[:5])
    _check_some_feasible(prob, st.seed)
    return scn, prob


def _braking(scn: Any, run: Any) -> float:
    from railnet.driving.plan import braking_deceleration, styled_vehicle

    veh = styled_vehicle(scn.vehicles[run.vehicle], run.style)
    eco = braking_deceleration(veh, run.style)
    return float(veh.service_deceleration_mps2 if eco is None else eco)


def _reaction_s(scn: Any) -> float:
    sig = scn.spec.signalling
    drv = getattr(sig, "driver", None) if sig is not None else None
    return float(getattr(drv, "reaction_s", 1.0) or 1.0)


def _check_some_feasible(prob: TimetableProblem, seed: int, tries: int = 200) -> None:
    """Bounds that leave no feasible timetable (the base excluded and none of ``tries`` seeded points
    repairable) are bad input."""
    lo = np.array([v.lo for v in prob.variables])
    hi = np.array([v.hi for v in prob.variables])
    x0 = prob.x0()
    pts = [x0] if x0 is not None else []
    rng = np.random.default_rng(seed)
    pts += list(rng.uniform(lo, hi, size=(tries, len(lo))))
    for x in pts:
        c = repair(prob, decode(prob, x))
        if c is not None and not check_feasible(prob, c):
            return
    raise InputError.single("--bounds", "", f"every candidate is infeasible: no timetable within these bounds keeps "
                                            f"the minimum headways {prob.headway_s} s (widen the offset bounds)")


def optimise_timetable(scenario_path: str | Path, st: Settings) -> Outcome:
    """Run the search; the result is feasible (checked again) and never worse than the base timetable."""
    t0 = time.perf_counter()
    scn, prob = setup(scenario_path, st)
    path = str(Path(scenario_path).resolve())
    files = [str(f) for f in scenario_files(path)]
    if st.robust is not None:
        from railnet.studies.delays.draw import sampler

        sampler(scn)  # the delay model checked before any case
        files += [f for f in sampler(scn).files if f not in files]
    ev = Evaluator(prob, path, files, st.weight_kwh_per_min, st.options, max_delay_s=st.max_delay_s,
                   robust=st.robust)
    t1 = time.perf_counter()
    base = ev.evaluate_base()
    if not base.feasible:
        raise InputError.single(str(scenario_path), "timetable", f"the base timetable does not run through: {base.why}")
    (search_de if st.method == "de" else search_pattern)(ev, st.budget_evals, st.seed)
    search_wall = time.perf_counter() - t1
    best = ev.best()
    if best.objective > base.objective:
        best = base
    bad = check_feasible(prob, best.changes)
    if bad:  # never returned: a bug, not bad input
        raise RuntimeError("the optimiser's result breaks a constraint: " + "; ".join(bad[:3]))
    assert base.result is not None and best.result is not None
    return Outcome(prob, scn, st, ev.history, base, best, base.result, best.result, time.perf_counter() - t0,
                   search_wall, ev.simulated)



def robust_summary(out: Outcome) -> dict[str, Any] | None:
    """With ``--delays-runs``: the deterministic and the robust answer side by side, each with its saving against
    the base timetable [kWh] deterministic (no delays) and with delays (the objective over the K runs)."""
    rb = out.settings.robust
    if rb is None:
        return None
    feas = [h for h in out.history if h.feasible and h.result is not None and "robust_net_kwh" in h.result]
    w = out.settings.weight_kwh_per_min
    det = min(feas, key=lambda h: (h.result["substations_net_kwh"] + w * h.lateness_min, h.index))  # type: ignore
    b = out.base.result or {}

    def row(h: Evaluation) -> dict[str, Any]:
        r = h.result or {}
        return {"evaluation": h.index, "substations_net_kwh": r["substations_net_kwh"],
                "robust_net_kwh": r["robust_net_kwh"],
                "deterministic_saving_kwh": b["substations_net_kwh"] - r["substations_net_kwh"],
                "robust_saving_kwh": b["robust_net_kwh"] - r["robust_net_kwh"],
                "delayed_net_kwh": list(r["delayed_net_kwh"])}
    return {"runs": rb.runs, "seed": rb.seed, "objective": rb.objective_text, "robust": row(out.best),
            "deterministic": row(det), "same": det.index == out.best.index}

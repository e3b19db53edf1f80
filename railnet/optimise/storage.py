"""Storage placement and sizing with the simulator in the loop.

A **configuration** puts at most one device option (railnet.optimise.storage_model) at each candidate site. Its
value is measured by simulating the scenario with those devices (every evaluation one case of
:func:`railnet.sweep.run_cases`: cached, resumable, on local workers or Dask): the energy saving is the drop of
the substations' energy **net of the change of stored energy** (``energy_kwh_net.substations_net``) against the
scenario without them, priced by railnet.optimise.storage_value (NPV) or counted as lifetime energy.

Search (``method``):

- ``exhaustive``: every configuration within the budget is simulated; the best is the answer.
- ``milp``: each option is simulated alone at each site; a MILP (scipy.optimize.milp: at most one option per
  site, total investment within the budget) picks the set that maximises the sum of these single values; the
  set is then simulated together (the single values ignore the devices' interaction). Greedy with re-evaluation
  runs beside it: from no device, add the option whose addition, simulated with the devices already chosen,
  gives the best value, until nothing fits the budget or ``max_devices`` is reached. The answer is the best
  simulated configuration of either path (and never worse than no device).
- ``auto``: exhaustive when the configurations number at most ``max_exhaustive``, else ``milp``.

The greedy path gives the **marginal value table**: the value each added device brings on top of those before it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from railnet.errors import InputError, Problem
from railnet.optimise.robust import RobustSpec
from railnet.optimise.storage_model import Option, Site, device_doc, device_id
from railnet.optimise.storage_value import Economics, cash_flows, investment_eur, life_years
from railnet.sweep import case_function, run_cases, scenario_files

Placement = tuple[int, int]  # (site index, option index)
Config = tuple[Placement, ...]  # sorted by site


@case_function(version="2")
def storage_case(case: dict[str, Any]) -> dict[str, Any]:
    """One simulation of ``case["scenario"]`` with the lineside devices ``case["devices"]`` (storage entries);
    ``keep_storage`` keeps the scenario's and topology's own devices too; ``dt_s`` overrides the step [s].

    Returns energies [kWh] of the run (``substations_net_kwh`` = substations - grid return - change of stored
    energy), per device its throughput and equivalent full cycles, and the voltage extremes [V]."""
    from railnet import load_scenario, simulate
    from railnet.model.storage import StorageDevice

    scn = load_scenario(case["scenario"])
    devs = [StorageDevice.model_validate(d) for d in case["devices"]]
    spec = scn.spec
    own = list(spec.storage) if case.get("keep_storage") else []
    spec = spec.model_copy(update={"storage": own + devs,
                                   "replace_storage": spec.replace_storage or not case.get("keep_storage")})
    from railnet.optimise.robust import perturbed

    res = simulate(perturbed(replace(scn, spec=spec), case), dt_s=case.get("dt_s"), record=True, adequacy=False)
    s = res.summary
    e, net = s["energy_kwh"], s["energy_kwh_net"]
    per = (s.get("storage") or {}).get("devices", {})
    return {
        "substations_kwh": float(e["substations"]), "grid_return_kwh": float(e["grid_return"]),
        "stored_change_kwh": float(net["storage_stored_change"]), "substations_net_kwh": float(net["substations_net"]),
        "line_losses_kwh": float(e["line_losses"]), "rheostat_kwh": float(e["rheostat"]),
        "curtailed_kwh": float(e.get("curtailed", 0.0)), "residual_kwh": float(e["residual"]),
        "min_pantograph_voltage_v": s.get("min_pantograph_voltage_v"),
        "max_pantograph_voltage_v": s.get("max_pantograph_voltage_v"),
        "non_converged_steps": int(s["solver"].get("non_converged_steps", 0)),
        "devices": {d.id: {"charge_kwh": float(per.get(d.id, {}).get("charge_kwh", 0.0)),
                           "discharge_kwh": float(per.get(d.id, {}).get("discharge_kwh", 0.0)),
                           "stored_change_kwh": float(per.get(d.id, {}).get("stored_change_kwh", 0.0)),
                           "efc": float(per.get(d.id, {}).get("equivalent_full_cycles", 0.0))} for d in devs},
    }


@dataclass
class PlacementProblem:
    """The placement problem: sites x options, budget [EUR], economics, objective ``npv`` or ``energy``."""

    scenario: str
    sites: list[Site]
    options: list[Option]
    budget_eur: float
    econ: Economics
    objective: str = "npv"
    keep_storage: bool = False
    dt_s: float | None = None
    inverter_efficiency: float = 0.97
    files: list[str] = field(default_factory=list)
    robust: RobustSpec | None = None  # score each configuration on K runs with delays (common random numbers)

    def cost(self, p: Placement) -> float:
        o = self.options[p[1]]
        return investment_eur(o.kind, o.energy_kwh, o.power_w, self.econ)

    def config_cost(self, c: Config) -> float:
        return sum(self.cost(p) for p in c)

    def devices(self, c: Config) -> list[dict[str, Any]]:
        return [device_doc(device_id(self.sites[s], self.options[o]), self.sites[s], self.options[o],
                           self.inverter_efficiency) for s, o in c]

    def case(self, c: Config, k: int | None = None) -> dict[str, Any]:
        """The case of configuration ``c``; ``k``: its run ``k`` with delays (``robust``)."""
        out = {"scenario": self.scenario, "devices": self.devices(c), "keep_storage": self.keep_storage,
               "dt_s": self.dt_s, "files": self.files}
        if k is not None and self.robust is not None:
            out.update(self.robust.case_params(k))
        return out


class Evaluator:
    """Simulates configurations in batches through run_cases and keeps their values (in memory and on disk)."""

    def __init__(self, prob: PlacementProblem, *, workers: int | None = 1, scheduler: str | None = None,
                 dask_local: bool = False, cache_dir: str | Path | None = None, progress: bool = True):
        self.prob = prob
        self.kw = {"workers": workers, "scheduler": scheduler, "dask_local": dask_local, "cache_dir": cache_dir,
                   "progress": progress}
        self.runs: dict[Config, dict[str, Any]] = {}
        self.delayed: dict[Config, list[dict[str, Any]]] = {}  # robust: the K runs with delays
        self.simulations = 0  # cases asked of run_cases (cached ones included)

    def evaluate(self, configs: list[Config]) -> list[dict[str, Any]]:
        """The value record of each configuration (see :meth:`record`), simulating those not seen yet."""
        todo = [c for c in dict.fromkeys([(), *configs]) if c not in self.runs]
        if todo:
            k_runs = self.prob.robust.runs if self.prob.robust is not None else 0
            cases = [self.prob.case(c, k) for c in todo for k in [None, *range(k_runs)]]
            res = run_cases(storage_case, cases, description="storage cases", **self.kw)
            self.simulations += len(cases)
            step = 1 + k_runs
            for i, c in enumerate(todo):
                self.runs[c] = res[i * step]
                if k_runs:
                    self.delayed[c] = res[i * step + 1:(i + 1) * step]
        return [self.record(c) for c in configs]

    def record(self, c: Config, deterministic: bool = False) -> dict[str, Any]:
        """Value of a simulated configuration: saving [kWh per run] against no device, NPV [EUR], energy. With
        ``prob.robust`` (and not ``deterministic``) the saving is the objective (mean or quantile) of the K paired
        savings with delays and the cycles the mean of the K runs'; ``deterministic_saving_kwh_per_run`` and the
        P5/P50/P95 of the savings with delays are given beside it."""
        p = self.prob
        base, run = self.runs[()], self.runs[c]
        det_saving = base["substations_net_kwh"] - run["substations_net_kwh"]
        saving, extra = det_saving, {}
        runs = [run]
        if p.robust is not None and c in self.delayed:
            per = [b["substations_net_kwh"] - r["substations_net_kwh"]
                   for b, r in zip(self.delayed[()], self.delayed[c], strict=True)]
            q = np.percentile(per, [5, 50, 95])
            extra = {"deterministic_saving_kwh_per_run": det_saving,
                     "robust_saving_kwh_per_run": p.robust.aggregate(per),
                     "delayed_saving_mean_kwh": float(np.mean(per)), "delayed_saving_p5_kwh": float(q[0]),
                     "delayed_saving_p50_kwh": float(q[1]), "delayed_saving_p95_kwh": float(q[2])}
            if not deterministic:
                saving, runs = extra["robust_saving_kwh_per_run"], self.delayed[c]
        devs = []
        for s, o in c:
            opt = p.options[o]
            efc = float(np.mean([r["devices"][device_id(p.sites[s], opt)]["efc"] for r in runs]))
            devs.append((p.cost((s, o)), life_years(opt.kind, efc, p.econ)))
        cf = cash_flows(saving, devs, p.econ)
        spent = cf["investment_eur"] + cf["replacement_cost_eur"]
        return {"config": c, "label": label(p, c), "saving_kwh_per_run": saving,
                "saving_pct": 100.0 * saving / base["substations_net_kwh"] if base["substations_net_kwh"] else None,
                **cf, "kwh_per_eur": cf["lifetime_saving_mwh"] * 1000.0 / spent if spent > 0 else None,
                "value": cf["npv_eur"] if p.objective == "npv" else cf["lifetime_saving_mwh"],
                "run": run, **extra}


def label(p: PlacementProblem, c: Config) -> str:
    return " + ".join(f"{p.options[o].label} at {p.sites[s].label}" for s, o in c) or "no device"


def all_configs(p: PlacementProblem) -> list[Config]:
    """Every configuration (at most one option per site) within the budget, the empty one first."""
    out: list[Config] = []
    choices = [[None, *range(len(p.options))] for _ in p.sites]
    for pick in itertools.product(*choices):
        c = tuple((s, o) for s, o in enumerate(pick) if o is not None)
        if p.config_cost(c) <= p.budget_eur * (1 + 1e-12):
            out.append(c)
    return out


def count_configs(p: PlacementProblem, limit: int) -> int:
    """Number of configurations within the budget, counting stops above ``limit`` (returns limit + 1)."""
    n = 0
    choices = [[None, *range(len(p.options))] for _ in p.sites]
    for pick in itertools.product(*choices):
        if p.config_cost(tuple((s, o) for s, o in enumerate(pick) if o is not None)) <= p.budget_eur * (1 + 1e-12):
            n += 1
            if n > limit:
                break
    return n


def milp_pick(p: PlacementProblem, singles: dict[Placement, float]) -> Config:
    """The set maximising the sum of single values: at most one option per site, investment within the budget."""
    from scipy.optimize import Bounds, LinearConstraint, milp

    items = sorted(singles)
    if not items:
        return ()
    n = len(items)
    c = -np.array([singles[i] for i in items])
    rows = [np.array([p.cost(i) for i in items])]
    ub = [p.budget_eur]
    for s in range(len(p.sites)):
        rows.append(np.array([1.0 if i[0] == s else 0.0 for i in items]))
        ub.append(1.0)
    res = milp(c, constraints=LinearConstraint(np.vstack(rows), -np.inf, np.array(ub)),
               integrality=np.ones(n), bounds=Bounds(0, 1))
    if res.x is None:  # pragma: no cover - the empty set is always feasible
        return ()
    return tuple(sorted(i for i, x in zip(items, res.x, strict=True) if x > 0.5))


@dataclass
class Outcome:
    """The optimiser's answer and how it was found."""

    method: str
    best: dict[str, Any]
    base: dict[str, Any]
    marginal: list[dict[str, Any]]
    evaluated: list[dict[str, Any]]
    simulations: int
    milp: dict[str, Any] | None = None
    deterministic_best: dict[str, Any] | None = None  # robust: the best by the deterministic runs alone


def greedy_path(ev: Evaluator, max_devices: int) -> list[dict[str, Any]]:
    """Greedy with re-evaluation: the marginal value table (one row per added device, in order)."""
    p = ev.prob
    cur: Config = ()
    rows = []
    prev = ev.evaluate([()])[0]
    while len(cur) < max_devices:
        used = {s for s, _ in cur}
        cands = [tuple(sorted((*cur, (s, o)))) for s in range(len(p.sites)) if s not in used
                 for o in range(len(p.options)) if p.config_cost(cur) + p.cost((s, o)) <= p.budget_eur * (1 + 1e-12)]
        if not cands:
            break
        recs = ev.evaluate(cands)
        best = max(recs, key=lambda r: (r["value"], -len(r["label"])))
        added = next(x for x in best["config"] if x not in cur)
        rows.append({"step": len(cur) + 1, "added": f"{p.options[added[1]].label} at {p.sites[added[0]].label}",
                     "site": p.sites[added[0]].label, "kind": p.options[added[1]].kind,
                     "energy_kwh": p.options[added[1]].energy_kwh, "power_mw": p.options[added[1]].power_w / 1e6,
                     "investment_eur": p.cost(added), "configuration": best["label"],
                     "saving_kwh_per_run": best["saving_kwh_per_run"],
                     "marginal_saving_kwh_per_run": best["saving_kwh_per_run"] - prev["saving_kwh_per_run"],
                     "npv_eur": best["npv_eur"], "marginal_npv_eur": best["npv_eur"] - prev["npv_eur"],
                     "lifetime_saving_mwh": best["lifetime_saving_mwh"],
                     "marginal_kwh_per_eur": ((best["lifetime_saving_mwh"] - prev["lifetime_saving_mwh"]) * 1000.0
                                              / p.cost(added) if p.cost(added) > 0 else None),
                     "candidates_evaluated": len(cands), "_config": best["config"]})
        cur, prev = best["config"], best
    return rows


def optimise(p: PlacementProblem, *, method: str = "auto", max_exhaustive: int = 64, max_devices: int | None = None,
             workers: int | None = 1, scheduler: str | None = None, dask_local: bool = False,
             cache_dir: str | Path | None = None, progress: bool = True) -> Outcome:
    """Best configuration under the budget; see the module doc for the methods."""
    if method not in ("auto", "exhaustive", "milp"):
        raise InputError(Problem("--method", "", f"expected auto, exhaustive or milp, got {method!r}"))
    cheapest = min(p.cost((0, o)) for o in range(len(p.options)))
    if not (math.isfinite(p.budget_eur) and p.budget_eur >= 0):
        raise InputError(Problem("--budget-eur", "", f"must be a finite amount >= 0 EUR, got {p.budget_eur!r}"))
    if p.budget_eur < cheapest:
        raise InputError(Problem("--budget-eur", "", f"{p.budget_eur:,.0f} EUR buys no device: the cheapest option "
                                                     f"costs {cheapest:,.0f} EUR"))
    p.files = scenario_files(p.scenario)
    ev = Evaluator(p, workers=workers, scheduler=scheduler, dask_local=dask_local, cache_dir=cache_dir,
                   progress=progress)
    kmax = max_devices if max_devices is not None else len(p.sites)
    if method == "auto":
        method = "exhaustive" if count_configs(p, max_exhaustive) <= max_exhaustive else "milp"
    milp_info = None
    if method == "exhaustive":
        configs = [c for c in all_configs(p) if len(c) <= kmax]
        recs = ev.evaluate(configs)
        best = max(recs, key=lambda r: (r["value"], -len(r["config"])))
    else:
        singles = [((s, o),) for s in range(len(p.sites)) for o in range(len(p.options))
                   if p.cost((s, o)) <= p.budget_eur * (1 + 1e-12)]
        srecs = ev.evaluate(singles)
        pick = milp_pick(p, {r["config"][0]: r["value"] for r in srecs})
        if kmax < len(pick):  # keep the most valuable singles
            vals = {r["config"][0]: r["value"] for r in srecs}
            pick = tuple(sorted(sorted(pick, key=lambda x: -vals[x])[:kmax]))
        mrec = ev.evaluate([pick])[0]
        predicted = sum(r["value"] for r in srecs if r["config"][0] in pick)
        milp_info = {"configuration": mrec["label"], "predicted_value": predicted, "simulated_value": mrec["value"]}
        recs = None
    marginal = greedy_path(ev, kmax)
    every = [ev.record(c) for c in ev.runs]
    if recs is None:
        best = max(every, key=lambda r: (r["value"], -len(r["config"])))
    det_best = None
    if p.robust is not None:
        det = max((ev.record(c, deterministic=True) for c in ev.runs), key=lambda r: (r["value"], -len(r["config"])))
        det_best = next(r for r in every if r["config"] == det["config"])
        det_best = {**det_best, "deterministic_value": det["value"]}
    return Outcome(method, best, ev.record(()), marginal, every, ev.simulations, milp_info, det_best)

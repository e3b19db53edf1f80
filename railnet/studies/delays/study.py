"""The delays study: N seeded Monte-Carlo runs of a scenario (and its deterministic run) through the sweep runner,
reduced to the distributions of energy, supply quality and punctuality."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from railnet.errors import InputError, Problem
from railnet.model.delays import DelayModel
from railnet.studies.common import Runner, run_study_cases
from railnet.studies.delays.case import METRICS, delays_case
from railnet.studies.delays.draw import DRAW_COLUMNS, sampler
from railnet.studies.delays.stats import describe
from railnet.sweep import scenario_files

MAX_RUNS = 100_000
MAX_SEED = 2**63 - 1


@dataclass
class DelaysStudy:
    """What the study found: one row per run (``runs``), the draws (``drawn``), per service and run
    (``services``), the distribution of every figure (``summary``), the deterministic run's figures and the
    substation power per minute of every run (``fan_t_s``, ``fan_mw``: runs x bins, NaN-padded)."""

    scenario: str
    seed: int
    model: DelayModel
    runs: pd.DataFrame
    drawn: pd.DataFrame
    services: pd.DataFrame
    summary: pd.DataFrame
    deterministic: dict[str, Any]
    fan_t_s: np.ndarray
    fan_mw: np.ndarray
    deterministic_fan_mw: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        """The ``--json`` / delays.json form: scenario, seed, runs, the delay model, per figure its
        distribution and the deterministic value."""
        figures = {}
        for _, r in self.summary.iterrows():
            figures[r["metric"]] = {k: _clean(r[k]) for k in self.summary.columns if k not in ("metric",)}
        return {"scenario": self.scenario, "seed": self.seed, "runs": int(len(self.runs)),
                "delay_model": self.model.model_dump(mode="json"), "figures": figures}


def _clean(x: Any) -> Any:
    if isinstance(x, float | np.floating):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    return x


def check_options(runs: int, seed: int) -> None:
    """``--runs`` >= 1 and ``--seed`` a non-negative integer (InputError naming the option)."""
    if isinstance(runs, bool) or not isinstance(runs, int | np.integer) or not 1 <= runs <= MAX_RUNS:
        raise InputError(Problem("--runs", "", f"must be an integer within 1..{MAX_RUNS:,}, got {runs!r}"))
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= seed <= MAX_SEED:
        raise InputError(Problem("--seed", "", f"must be an integer within 0..2**63-1, got {seed!r}"))


def study_cases(scenario: str | Path, runs: int, seed: int, model: DelayModel | None = None,
                without_storage: bool = False, dt_s: float | None = None) -> tuple[list[dict], DelayModel]:
    """The sweep cases of the study (the deterministic run first, then runs 0..N-1 of ``seed``) and the delay
    model they use; validates the scenario and the model before any case runs."""
    from railnet import load_scenario

    check_options(runs, seed)
    scn = load_scenario(scenario)
    smp = sampler(scn, model)
    if without_storage and not (scn.spec.storage or (scn.topology.line.storage and not scn.spec.replace_storage)):
        raise InputError(Problem("--saving", "", "the scenario has no lineside storage to compare against"))
    files = [*scenario_files(scenario), *smp.files]
    doc = None if model is None else model.model_dump(mode="json")
    common = {"scenario": str(scenario), "delays": doc, "without_storage": bool(without_storage), "dt_s": dt_s,
              "files": files}
    cases = [{**common, "seed": None, "run": None}]
    cases += [{**common, "seed": int(seed), "run": k} for k in range(runs)]
    return cases, smp.model


def delays_study(scenario: str | Path, runs: int, seed: int, runner: Runner | None = None,
                 model: DelayModel | None = None, without_storage: bool = False,
                 dt_s: float | None = None) -> DelaysStudy:
    """Run the study (see :func:`study_cases`) as ``runner`` says and reduce it."""
    cases, m = study_cases(scenario, runs, seed, model, without_storage, dt_s)
    results = run_study_cases(delays_case, cases, runner, "delays runs")
    return reduce(str(scenario), seed, m, results[0], results[1:])


def reduce(scenario: str, seed: int, model: DelayModel, det: dict[str, Any], res: list[dict[str, Any]]
           ) -> DelaysStudy:
    """The study's tables from the deterministic run's figures ``det`` and each run's ``res``."""
    keys = [k for k in METRICS if k in det]
    rows = [{"run": k, "seed": seed, **{m: r.get(m, math.nan) for m in keys}, "not_arrived": r["not_arrived"]}
            for k, r in enumerate(res)]
    runs_df = pd.DataFrame(rows)
    drawn = pd.DataFrame([d for r in res for d in r["drawn"]], columns=DRAW_COLUMNS)
    services = pd.DataFrame([{"run": k, **s} for k, r in enumerate(res) for s in r["services"]],
                            columns=["run", "service_id", "injected_s", "terminus_delay_s", "knock_on_s"])
    summ = []
    for m in keys:
        d = describe(runs_df[m].to_numpy(dtype=float))
        summ.append({"metric": m, "label": METRICS[m], "deterministic": _clean(det.get(m, math.nan)), **d})
    summary = pd.DataFrame(summ)
    t_all = sorted({t for r in [det, *res] for t in r["fan_t_s"]})
    idx = {t: i for i, t in enumerate(t_all)}
    fan = np.full((len(res), len(t_all)), np.nan)
    for k, r in enumerate(res):
        for t, p in zip(r["fan_t_s"], r["fan_mw"], strict=True):
            fan[k, idx[t]] = p
    det_fan = np.full(len(t_all), np.nan)
    for t, p in zip(det["fan_t_s"], det["fan_mw"], strict=True):
        det_fan[idx[t]] = p
    det_out = {m: _clean(det.get(m)) for m in keys}
    return DelaysStudy(scenario, seed, model, runs_df, drawn, services, summary, det_out,
                       np.asarray(t_all, dtype=float), fan, det_fan)

"""Robust optimisation under delays (issue 24): every candidate is scored on K seeded runs of the scenario's delay
model (railnet.studies.delays), the same seeds for every candidate (common random numbers), and the objective is
the mean of the K paired values or a chosen quantile of them."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from railnet.errors import InputError, Problem


@dataclass(frozen=True)
class RobustSpec:
    """K runs (``runs``) of seed ``seed``; ``quantile`` None: the objective is the mean over the runs, else that
    quantile (0-1) of the per-run values (of the saving: 0.1 scores a candidate by what it saves on 9 days in 10)."""

    runs: int
    seed: int = 0
    quantile: float | None = None

    def check(self) -> RobustSpec:
        if not 1 <= self.runs <= 10_000:
            raise InputError(Problem("--delays-runs", "", f"must be an integer within 1..10,000, got {self.runs}"))
        if not 0 <= self.seed <= 2**63 - 1:
            raise InputError(Problem("--delays-seed", "", f"must be an integer >= 0, got {self.seed}"))
        if self.quantile is not None and not (math.isfinite(self.quantile) and 0.0 <= self.quantile <= 1.0):
            raise InputError(Problem("--delays-quantile", "", f"must be within 0..1, got {self.quantile}"))
        return self

    def case_params(self, k: int) -> dict[str, Any]:
        """What a case function needs to draw run ``k`` (added to the candidate's case)."""
        return {"delays_seed": int(self.seed), "delays_run": int(k)}

    def aggregate(self, values: Sequence[float]) -> float:
        """The objective over the runs' values: their mean, or the quantile (linear interpolation)."""
        v = np.asarray(values, dtype=float)
        return float(v.mean()) if self.quantile is None else float(np.quantile(v, self.quantile))

    @property
    def objective_text(self) -> str:
        return "mean" if self.quantile is None else f"quantile {self.quantile:g}"


def perturbed(scn: Any, case: Any) -> Any:
    """``scn`` with the draws of ``case["delays_run"]`` of ``case["delays_seed"]`` applied (its delays: block,
    else the default model); ``scn`` itself when the case asks for no delays."""
    if case.get("delays_run") is None:
        return scn
    from railnet.studies.delays.draw import apply, sampler

    smp = sampler(scn)
    return apply(scn, smp.draw(scn, int(case["delays_seed"]), int(case["delays_run"])), smp.model)

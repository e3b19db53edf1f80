"""Distribution figures of a Monte-Carlo sample: mean with its confidence interval, percentiles."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

CONFIDENCE = 0.95
PERCENTILES = (5.0, 50.0, 95.0)


def mean_ci(x: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """(mean, low, high) of the mean of the finite values of ``x``: Student's t interval of the sample mean
    (NaN bounds with fewer than two values; both bounds the mean when the values are all equal)."""
    from scipy import stats

    v = np.asarray(x, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return math.nan, math.nan, math.nan
    m = float(v.mean())
    if len(v) < 2:
        return m, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + confidence / 2.0, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
    return m, m - half, m + half


def describe(x: Sequence[float]) -> dict[str, float]:
    """``n``, ``mean``, ``ci_low``, ``ci_high`` (95 % of the mean), ``std``, ``p5``, ``p50``, ``p95``, ``min``,
    ``max`` of the finite values of ``x`` (NaN where undefined)."""
    v = np.asarray(x, dtype=float)
    v = v[np.isfinite(v)]
    m, lo, hi = mean_ci(v)
    out = {"n": int(len(v)), "mean": m, "ci_low": lo, "ci_high": hi,
           "std": float(v.std(ddof=1)) if len(v) > 1 else math.nan}
    for p, q in zip(PERCENTILES, np.percentile(v, PERCENTILES) if len(v) else [math.nan] * 3, strict=True):
        out[f"p{p:g}"] = float(q)
    out["min"] = float(v.min()) if len(v) else math.nan
    out["max"] = float(v.max()) if len(v) else math.nan
    return out

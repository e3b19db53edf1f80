"""Fixed-step series helpers: samples on the step grid, sliding and trailing window means, stretches."""

from __future__ import annotations

import numpy as np


def on_grid(t: np.ndarray, x: np.ndarray, t0: float, steps: int, dt_s: float) -> np.ndarray:
    """Samples at times ``t`` [s] on the grid t0 + k dt (k < steps); steps without a finite sample are 0."""
    k = np.rint((np.asarray(t, dtype=float) - t0) / dt_s).astype(np.int64)
    x = np.asarray(x, dtype=float)
    ok = (k >= 0) & (k < steps) & np.isfinite(x)
    out = np.zeros(steps)
    out[k[ok]] = x[ok]
    return out


def window_steps(window_s: float, dt_s: float, steps: int) -> int:
    """Samples of a window [s] on a grid of ``dt_s``, at least 1 and at most the series' ``steps``."""
    return max(1, min(int(round(window_s / dt_s)), max(steps, 1)))


def sliding_max_mean(x: np.ndarray, n: int) -> tuple[float, int]:
    """Largest mean over all windows of ``n`` consecutive samples, and the window's first index."""
    c = np.concatenate(([0.0], np.cumsum(x)))
    n = max(1, min(n, len(x)))
    m = (c[n:] - c[:-n]) / n
    i = int(np.argmax(m))
    return float(m[i]), i


def trailing_rms(x: np.ndarray, n: int) -> np.ndarray:
    """RMS of the last ``n`` samples ending at each sample; the first ``n - 1`` use the samples there are."""
    c = np.concatenate(([0.0], np.cumsum(np.asarray(x, dtype=float) ** 2)))
    k = np.arange(1, len(x) + 1)
    lo = np.maximum(k - n, 0)
    return np.sqrt(np.maximum((c[k] - c[lo]) / np.minimum(k, n), 0.0))


def stretches(flag: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(start, end) indices (end exclusive) of the runs of consecutive True samples."""
    f = np.concatenate(([False], np.asarray(flag, dtype=bool), [False]))
    d = np.diff(f.astype(np.int8))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def beyond(flag: np.ndarray, n_allowed: int, t: np.ndarray | None = None, dt_s: float = 1.0) -> np.ndarray:
    """Samples of ``flag`` lying more than ``n_allowed`` samples into a stretch of consecutive flagged samples
    (a gap in ``t`` longer than 1.5 dt breaks a stretch)."""
    f = np.asarray(flag, dtype=bool).copy()
    out = np.zeros(len(f), dtype=bool)
    if t is not None and len(t) > 1:
        brk = np.flatnonzero(np.diff(t) > 1.5 * dt_s) + 1
    else:
        brk = np.zeros(0, dtype=np.int64)
    bounds = np.concatenate(([0], brk, [len(f)]))
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        s, e = stretches(f[a:b])
        for i, j in zip(s, e, strict=True):
            if j - i > n_allowed:
                out[a + i + n_allowed:a + j] = True
    return out

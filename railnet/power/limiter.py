"""First-order filter K / (1 + tau s) of the on-board voltage limiter (thesis Eq. 3.12)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def filter_step(y, x, dt_s, tau_s, gain):  # pragma: no cover - compiled
    """One exact step of dy/dt = (K x - y) / tau with x held over dt (zero-order hold); tau <= 0 passes K x."""
    if tau_s <= 0.0:
        return gain * x
    a = 1.0 - np.exp(-dt_s / tau_s)
    return y + a * (gain * x - y)


def first_order_step(y: np.ndarray, x: np.ndarray, dt_s: float, tau_s: float, gain: float = 1.0) -> np.ndarray:
    """:func:`filter_step` element by element (arrays of equal length)."""
    x = np.asarray(x, dtype=float)
    y = np.broadcast_to(np.asarray(y, dtype=float), x.shape)
    return np.array([filter_step(float(a), float(b), float(dt_s), float(tau_s), float(gain))
                     for a, b in zip(y.ravel(), x.ravel(), strict=True)]).reshape(x.shape)


class LimiterFilter:
    """Filtered power returned to the line by each regenerating train [W], one state per train.

    ``update(x, dt_s)`` feeds the clamp's target (the power the line accepts at Vmax) and returns the filtered
    value; in steady state it equals ``gain * x`` (gain defaults to 1, so the filter settles on the clamp).
    """

    def __init__(self, tau_s: float = 0.1, gain: float = 1.0, n: int = 0):
        self.tau_s = float(tau_s)
        self.gain = float(gain)
        self.state = np.zeros(n)

    def reset(self, values: np.ndarray | None = None, n: int | None = None) -> None:
        """Set the state (default: zeros of length n, or of the current length)."""
        if values is not None:
            self.state = np.asarray(values, dtype=float).copy()
        else:
            self.state = np.zeros(len(self.state) if n is None else n)

    def update(self, x: np.ndarray, dt_s: float) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if self.state.shape != x.shape:
            self.state = self.gain * x.copy()  # new trains start settled
        self.state = first_order_step(self.state, x, dt_s, self.tau_s, self.gain)
        return self.state.copy()

"""Effort curves (force at the wheels against speed).

The parametric form is thesis Fig 3.3: isotorque (constant or linearly falling force) up to the base
speed, isopower (F = P / v, Eq 3.6) up to ``v2``, then power falling as 1/v (F = P v2 / v^2).
Every curve is also packed as a parameter row (``CURVE_*`` columns) plus an optional table, which the
compiled kernels evaluate per train with :func:`effort_n`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

# columns of a packed curve row
CURVE_KIND, CURVE_F0, CURVE_FB, CURVE_P, CURVE_V2, CURVE_VMAX = range(6)
N_CURVE = 6


@njit(cache=True, error_model="numpy", inline="always")
def effort_n(row: np.ndarray, tab_v: np.ndarray, tab_f: np.ndarray, tab_n: int, v_mps: float) -> float:
    """Force [N] of one packed curve at speed ``v_mps`` (kind 0 parametric, 1 tabulated, -1 none)."""
    v = abs(v_mps)
    kind = row[CURVE_KIND]
    if kind < 0 or v > row[CURVE_VMAX]:
        return 0.0
    if kind == 1:
        return np.interp(v, tab_v[:tab_n], tab_f[:tab_n])
    f0, fb, p = row[CURVE_F0], row[CURVE_FB], row[CURVE_P]
    f = f0
    if p > 0.0:
        vb = p / (fb if fb > 0.0 else f0)
        if fb > 0.0:
            f = f0 + (fb - f0) * min(v, vb) / vb
        vs = max(v, 1e-9)
        hyper = p / vs if v <= row[CURVE_V2] else p * row[CURVE_V2] / (vs * vs)
        f = min(f, hyper)
    return f


@njit(cache=True, error_model="numpy")
def _effort_many(row: np.ndarray, tab_v: np.ndarray, tab_f: np.ndarray, tab_n: int, v_mps: np.ndarray) -> np.ndarray:
    out = np.empty(v_mps.shape[0])
    for k in range(v_mps.shape[0]):
        out[k] = effort_n(row, tab_v, tab_f, tab_n, v_mps[k])
    return out


@dataclass(frozen=True)
class EffortModel:
    """Force [N] available at the wheels as a function of speed [m/s].

    ``table_mps`` / ``table_n``: tabulated curve (linear interpolation, flat beyond the last point).
    Otherwise parametric: ``max_force_n`` at standstill, ``base_force_n`` at the base speed
    ``power_w / base_force_n``; ``power_w`` (None: force-limited only); ``v2_mps`` end of isopower.
    Above ``max_speed_mps`` the force is zero.
    """

    max_force_n: float = 0.0
    base_force_n: float | None = None
    power_w: float | None = None
    v2_mps: float = np.inf
    max_speed_mps: float = np.inf
    table_mps: np.ndarray | None = None
    table_n: np.ndarray | None = None

    @property
    def base_speed_mps(self) -> float:
        """Speed where the isotorque region meets the power hyperbola."""
        if self.power_w is None:
            return np.inf
        return self.power_w / (self.base_force_n if self.base_force_n is not None else self.max_force_n)

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(parameter row, table speeds, table forces) for the compiled kernels."""
        row = np.zeros(N_CURVE)
        row[CURVE_VMAX] = self.max_speed_mps
        if self.table_mps is not None:
            row[CURVE_KIND] = 1.0
            return row, np.asarray(self.table_mps, float), np.asarray(self.table_n, float)
        row[CURVE_F0] = self.max_force_n
        row[CURVE_FB] = self.base_force_n or 0.0
        row[CURVE_P] = self.power_w or 0.0
        row[CURVE_V2] = self.v2_mps
        return row, np.zeros(1), np.zeros(1)

    def force_n(self, v_mps: np.ndarray) -> np.ndarray:
        """Available force [N] at speeds ``v_mps``."""
        row, tv, tf = self.packed()
        v = np.atleast_1d(np.asarray(v_mps, dtype=float))
        out = _effort_many(row, tv, tf, len(tv), v.ravel()).reshape(v.shape)
        return out if np.ndim(v_mps) else out[0]

    def power_w_at(self, v_mps: np.ndarray) -> np.ndarray:
        """Available wheel power [W] = F(v) v."""
        v = np.asarray(v_mps, dtype=float)
        return self.force_n(v) * np.abs(v)

"""Power chain from wheel to pantograph (thesis Eq 3.8-3.11, 3.17-3.18).

Traction draws W_wheel / eta (Eq 3.17) plus auxiliaries (Eq 3.8); electric braking recovers
W_wheel * eta (Eq 3.18), which first serves the auxiliaries (Eq 3.11), the rest is offered to the
line; a train whose regeneration is disabled sends the recovered power to its rheostat. The engine's
compiled kernels (railnet.engine.kernels) apply these per phase; the energy of a phase is integrated
exactly with :func:`positive_part`.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def pantograph_power_w(tractive_n: float, brake_electric_n: float, v_mps: float, eta: float, aux_w: float,
                       regenerative: bool) -> float:
    """Power [W] drawn at the pantograph (negative: returned to the line), Eq 3.8 with 3.17 and 3.18.

    Traction draws F_t v / eta; a regenerative electric brake returns F_eb v eta; auxiliaries add ``aux_w``.
    """
    p = tractive_n * v_mps / eta + aux_w
    if regenerative:
        p -= brake_electric_n * v_mps * eta
    return p


@njit(cache=True, error_model="numpy", inline="always")
def chain_efficiency(eta_const: float, grid_f: np.ndarray, grid_v: np.ndarray, table: np.ndarray, nf: int, nv: int,
                     force_n: float, v_mps: float) -> float:
    """Wheel-to-pantograph efficiency: ``eta_const``, or bilinear in the map over (|F| [N], |v| [m/s]) when
    ``nf > 0`` (inputs clipped to the map, as scipy's linear RegularGridInterpolator on a clipped point)."""
    if nf == 0:
        return eta_const
    f = min(max(abs(force_n), grid_f[0]), grid_f[nf - 1])
    v = min(max(abs(v_mps), grid_v[0]), grid_v[nv - 1])
    i = 0
    while i < nf - 2 and f > grid_f[i + 1]:
        i += 1
    j = 0
    while j < nv - 2 and v > grid_v[j + 1]:
        j += 1
    if nf == 1:
        tf, i1 = 0.0, i
    else:
        tf, i1 = (f - grid_f[i]) / (grid_f[i + 1] - grid_f[i]), i + 1
    if nv == 1:
        tv, j1 = 0.0, j
    else:
        tv, j1 = (v - grid_v[j]) / (grid_v[j + 1] - grid_v[j]), j + 1
    return ((1 - tf) * (1 - tv) * table[i, j] + tf * (1 - tv) * table[i1, j] + (1 - tf) * tv * table[i, j1]
            + tf * tv * table[i1, j1])


@njit(cache=True, error_model="numpy")
def positive_part(p0: float, p1: float, dt_s: float) -> float:
    """Integral over ``dt_s`` of max(p, 0) for p varying linearly from p0 to p1 (exact)."""
    if p0 >= 0.0 and p1 >= 0.0:
        return 0.5 * (p0 + p1) * dt_s
    if p0 <= 0.0 and p1 <= 0.0:
        return 0.0
    top = p0 if p0 > 0.0 else p1
    return top * top / (2.0 * abs(p1 - p0)) * dt_s

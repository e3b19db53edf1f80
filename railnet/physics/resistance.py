"""Running resistance, curve resistance (Eq 3.4) and gradient force (Eq 3.3) over the train length."""

from __future__ import annotations

import numpy as np
from numba import njit

from railnet.units import G_MPS2

__all__ = ["G_MPS2", "davis_n", "curve_resistance_per_mille"]


@njit(cache=True, error_model="numpy")
def davis_n(v_mps, a_n, b_n_per_mps, c_n_per_mps2):  # scalars or arrays
    """Running resistance [N] = A + B v + C v^2 (absolute Davis form), opposing the motion."""
    v = abs(v_mps)
    return a_n + b_n_per_mps * v + c_n_per_mps2 * v * v


def curve_resistance_per_mille(radius_m: np.ndarray, formula: str = "thesis") -> np.ndarray:
    """Curve resistance as equivalent gradient [per mille = N/kN] for curve radius [m] (inf = straight).

    ``thesis``: Eq 3.4 as printed: 650/(r-55) for r > 400 m, 750/r for 150 < r <= 400 m, 5 below 150 m
    (the thesis prints "%", the result is in N/kN, see reference/standards.md).
    ``roeckl``: 650/(r-55) for r >= 300 m and 500/(r-30) below.
    """
    r = np.asarray(radius_m, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if formula == "thesis":
            out = np.where(r > 400.0, 650.0 / (r - 55.0), np.where(r > 150.0, 750.0 / r, 5.0))
        elif formula == "roeckl":
            out = np.where(r >= 300.0, 650.0 / (r - 55.0), 500.0 / (r - 30.0))
        else:
            raise ValueError(f"unknown curve resistance formula {formula!r}")
    return np.where(np.isfinite(r), out, 0.0)

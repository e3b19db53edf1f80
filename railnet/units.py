"""Unit factors and physical constants of railnet (SI inside; file units converted at the edges).

One definition each: the speed factors, the energy factor and standard gravity. SUBSET-026's fixed 9.81 m/s2 is
the standard's own constant and lives with it (railnet.signalling.subset026.G_SUBSET026_MPS2).
"""

from __future__ import annotations

KMH = 1.0 / 3.6  # 1 km/h in m/s
MPS_TO_KMH = 3.6  # km/h per m/s
J_PER_KWH = 3.6e6
G_MPS2 = 9.80665  # standard gravity (CGPM 1901, ISO 80000-3)


def kmh(v_mps: float) -> float:
    """Speed [m/s] in km/h."""
    return v_mps * MPS_TO_KMH


def kwh(energy_j: float) -> float:
    """Energy [J] in kWh."""
    return energy_j / J_PER_KWH

"""Wheel-rail adhesion limits (thesis 3.1.2)."""

from __future__ import annotations

from numba import njit

from railnet.units import G_MPS2, MPS_TO_KMH


@njit(cache=True, error_model="numpy")
def mueller_mu(v_mps, f0, k_mueller):  # scalars or arrays
    """Adhesion coefficient by Mueller, Eq 3.7: mu = f0 / (1 + k v_kmh)."""
    return f0 / (1.0 + k_mueller * abs(v_mps) * MPS_TO_KMH)


@njit(cache=True, error_model="numpy")
def adhesion_force_n(mu, adhesive_mass_kg):  # scalars or arrays
    """Largest longitudinal force [N] the axles carrying ``adhesive_mass_kg`` can transmit."""
    return mu * adhesive_mass_kg * G_MPS2

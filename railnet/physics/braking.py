"""Braking capability of a vehicle: the deceleration its electric brake alone sustains (``eco`` braking).

A driver who brakes no harder than the electric brake can (thesis Fig 3.3 curve, adhesion-limited on the motored
axles, helped by the running resistance) returns the braking energy through the motors instead of the pads; the
pneumatic brake then only stops the train below the speed where the electric brake fades.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from railnet.physics.forces import resolve
from railnet.physics.vehicle import Fleet, VehicleParams
from railnet.units import KMH

#: below this speed the electric brake of a drive fades and the brake control blends the pneumatic brake in; the
#: kinetic energy left there is (30 / v)^2 of that at v, 1.4 % from 250 km/h, 3.5 % from 160 km/h
ECO_FADE_SPEED_MPS = 30.0 * KMH


def electric_deceleration_mps2(veh: VehicleParams, v_mps: np.ndarray) -> np.ndarray:
    """Deceleration [m/s2] on level track with the electric brake alone at its full effort, at speeds ``v_mps``:
    (electric brake force, adhesion-limited, + running resistance) / inertial mass. Zero without an electric
    brake, or with pneumatic-only blending."""
    v = np.asarray(v_mps, dtype=float)
    if veh.electric_brake is None or veh.blending == "pneumatic_only" or not (veh.regenerative or veh.rheostat):
        return np.zeros_like(v)
    # electric_first: at a full brake command the electric brake applies all it can
    fleet = Fleet([replace(veh, blending="electric_first")] * len(v))
    n = len(v)
    fs = resolve(fleet, v, np.zeros(n), np.zeros(n), np.full(n, -np.inf), np.full(n, np.nan), np.zeros(n, bool),
                 np.zeros(n, bool))
    return (fs.brake_electric_n + fs.resistance_n) / veh.inertial_mass_kg


def eco_deceleration_mps2(veh: VehicleParams, points: int = 200) -> float:
    """The constant deceleration [m/s2] of ``eco`` braking: the lowest that the electric brake alone sustains
    between :data:`ECO_FADE_SPEED_MPS` and the vehicle's top speed, at most its service deceleration. A vehicle
    without an electric brake brakes at its service deceleration."""
    hi = max(veh.max_speed_mps, ECO_FADE_SPEED_MPS)
    d = float(electric_deceleration_mps2(veh, np.linspace(ECO_FADE_SPEED_MPS, hi, points)).min())
    return min(d, veh.service_deceleration_mps2) if d > 0 else veh.service_deceleration_mps2

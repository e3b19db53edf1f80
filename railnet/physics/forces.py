"""Longitudinal forces of a fleet for one integration phase (Eq 3.1 with adhesion and blending).

Commands are per train: a desired acceleration (``a_cmd``; +inf = full traction, -inf = full brake), or
a fixed braking request (Eq 4.1, fraction of the available braking effort, or of the electric brake curve with
the ``electric_request`` blending; NaN when not used; :data:`SERVICE_BRAKE_REQUEST`: the ETCS service brake,
:func:`service_brake_n`), or
coasting, or holding at standstill. The result is the force set that acts, constant over the phase.
Compiled with numba: :func:`forces_one` is the scalar law, :func:`resolve` the vectorised entry point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from railnet.physics.adhesion import adhesion_force_n, mueller_mu
from railnet.physics.effort import effort_n
from railnet.physics.resistance import davis_n
from railnet.physics.vehicle import (
    P_ADH,
    P_AMAX,
    P_DA,
    P_DB,
    P_DC,
    P_DECEL,
    P_EPK,
    P_EREQ,
    P_F0,
    P_HASEB,
    P_KM,
    P_MASS,
    P_MI,
    P_MUELLER,
    P_NOADH,
    P_PNMAX,
    P_PNONLY,
    P_PROP,
    P_REGEN,
    P_RHEO,
    P_TSI,
    P_VPK,
    Fleet,
)
from railnet.units import G_MPS2

# columns of a force row: tractive, electric brake, pneumatic brake, resistance, gradient [N], accel [m/s2],
# available brake [N]
F_T, F_EB, F_PB, F_R, F_G, F_A, F_BAV = range(7)
N_FORCE = 7

#: the brake request of an ETCS service brake intervention: the vehicle's full service brake (:func:`service_brake_n`)
SERVICE_BRAKE_REQUEST = np.inf


@njit(cache=True, error_model="numpy", inline="always")
def service_brake_n(P: np.ndarray, available_n: float) -> float:
    """The vehicle's full service brake [N]: its service deceleration over its inertial mass (what the ETCS train
    data's service brake assumes), within the available braking effort ``available_n`` [N]. It is blended as the
    vehicle's brakes are (electric first or proportional, pneumatic only) whatever rule the driver's braking
    requests follow (``electric_request``)."""
    return min(P[P_MI] * P[P_DECEL], available_n)


@njit(cache=True, error_model="numpy")
def acceleration_mps2(tractive_n: float, brake_electric_n: float, brake_pneumatic_n: float, resistance_n: float,
                      gradient_n: float, inertial_mass_kg: float) -> float:
    """Eq 3.1: m_i a = F_t - F_eb - F_pb - R - m g i (gradient force positive uphill)."""
    return (tractive_n - brake_electric_n - brake_pneumatic_n - resistance_n - gradient_n) / inertial_mass_kg


@njit(cache=True, error_model="numpy")
def phase_mean_speed_mps(v_mps: float, accel_mps2: float, duration_s: float) -> float:
    """Mean speed [m/s] while moving over a phase of constant acceleration starting at ``v_mps``.

    v + a T / 2 when the train is still moving at the end; v / 2 when it stops inside the phase (speed falls
    linearly to zero, then it stands). The second case is exactly when v + a T / 2 < v / 2, hence the max.
    """
    return max(v_mps + 0.5 * accel_mps2 * duration_s, 0.5 * v_mps)


@njit(cache=True, error_model="numpy", inline="always")
def forces_one(P: np.ndarray, trac_row: np.ndarray, trac_tv: np.ndarray, trac_tf: np.ndarray, trac_tn: int,
               eb_row: np.ndarray, eb_tv: np.ndarray, eb_tf: np.ndarray, eb_tn: int, v: float, gradient: float,
               curve_pm: float, a_cmd: float, request: float, coast: bool, hold: bool, cap_n: float,
               out: np.ndarray, emergency: bool = False) -> None:
    """Forces on one train (parameter row ``P``) written into ``out`` (``F_*`` columns).

    ``emergency``: the pneumatic emergency brake at its full (adhesion-limited) force, no electric brake, no
    traction (an ETCS emergency intervention).
    """
    m, mi = P[P_MASS], P[P_MI]
    moving = v > 0.0
    resist = davis_n(v, P[P_DA], P[P_DB], P[P_DC]) + m * G_MPS2 * curve_pm / 1e3
    grav = m * G_MPS2 * gradient
    mu_m = mueller_mu(v, P[P_F0], P[P_KM])
    mu_b = mu_m if P[P_MUELLER] > 0 else P[P_TSI]
    no_adh = P[P_NOADH] > 0
    lim_all = np.inf if no_adh else adhesion_force_n(mu_b, m)
    lim_mot = np.inf if no_adh else adhesion_force_n(mu_b, P[P_ADH])
    e_av = 0.0
    if P[P_HASEB] > 0 and P[P_PNONLY] == 0 and (P[P_REGEN] > 0 or P[P_RHEO] > 0):
        e_av = min(effort_n(eb_row, eb_tv, eb_tf, eb_tn, v), lim_mot)
    b_av = min(e_av + P[P_PNMAX], lim_all)
    e_av = min(e_av, b_av)
    t_av = effort_n(trac_row, trac_tv, trac_tf, trac_tn, v)
    if not no_adh:
        t_av = min(t_av, adhesion_force_n(mu_m, P[P_ADH]))
    t_av = min(t_av, cap_n)
    need = mi * min(a_cmd, P[P_AMAX]) + resist + grav
    if np.isnan(need):
        need = 0.0
    ft = min(max(need, 0.0), t_av)
    brake = min(max(-need, 0.0), b_av)
    if request == SERVICE_BRAKE_REQUEST:
        brake = service_brake_n(P, b_av)
        ft = 0.0
    elif not np.isnan(request):
        brake = min(max(request, 0.0), 1.0) * b_av
        ft = 0.0
        if P[P_EREQ] > 0:
            # thesis percen_fren: the request is a fraction of the electric brake curve (Fig 3.3), held at its
            # peak below the speed of the peak, where the pneumatic brake fills in for the electric fade
            curve = max(e_av, min(P[P_EPK], lim_mot)) if v < P[P_VPK] else e_av
            brake = min(min(max(request, 0.0), 1.0) * curve, b_av)
    if coast or hold:
        ft = 0.0
        brake = 0.0
    eb = min(brake, e_av)
    if P[P_PROP] > 0:
        eb = brake * (e_av / b_av if b_av > 0 else 0.0)
    pb = brake - eb
    if emergency:
        ft = 0.0
        eb = 0.0
        pb = min(P[P_PNMAX], lim_all)
    acc = acceleration_mps2(ft, eb, pb, resist, grav, mi)
    if hold or ((not moving) and acc <= 1e-9):
        # at standstill the brakes hold the train; resistance and brakes never push it backwards (nor does a
        # traction force that only balances them, to rounding, move it)
        acc = ft = eb = pb = resist = grav = 0.0
    out[F_T], out[F_EB], out[F_PB], out[F_R], out[F_G], out[F_A], out[F_BAV] = ft, eb, pb, resist, grav, acc, b_av


@njit(cache=True, error_model="numpy")
def _resolve(P, trac_row, trac_tv, trac_tf, trac_tn, eb_row, eb_tv, eb_tf, eb_tn, v, gradient, curve_pm, a_cmd,
             request, coast, hold, cap_n, out):  # pragma: no cover - compiled
    for i in range(v.shape[0]):
        forces_one(P[i], trac_row[i], trac_tv[i], trac_tf[i], trac_tn[i], eb_row[i], eb_tv[i], eb_tf[i], eb_tn[i],
                   v[i], gradient[i], curve_pm[i], a_cmd[i], request[i], coast[i], hold[i], cap_n[i], out[i])


@dataclass
class ForceSet:
    """Forces [N] per train (all >= 0 except the gradient force) and the resulting acceleration [m/s2]."""

    tractive_n: np.ndarray
    brake_electric_n: np.ndarray
    brake_pneumatic_n: np.ndarray
    resistance_n: np.ndarray
    gradient_n: np.ndarray
    accel_mps2: np.ndarray
    brake_available_n: np.ndarray


def resolve(fleet: Fleet, v_mps: np.ndarray, gradient: np.ndarray, curve_per_mille: np.ndarray,
            a_cmd_mps2: np.ndarray, brake_request: np.ndarray, coast: np.ndarray, hold: np.ndarray,
            traction_cap_n: np.ndarray | None = None) -> ForceSet:
    """Forces acting on each train for the given commands (arrays over the fleet)."""
    n = fleet.n
    f = lambda x: np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (n,)))  # noqa: E731
    b = lambda x: np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=bool), (n,)))  # noqa: E731
    out = np.zeros((n, N_FORCE))
    cap = np.full(n, np.inf) if traction_cap_n is None else f(traction_cap_n)
    _resolve(fleet.P, fleet.trac_row, fleet.trac_tv, fleet.trac_tf, fleet.trac_tn, fleet.eb_row, fleet.eb_tv,
             fleet.eb_tf, fleet.eb_tn, f(v_mps), f(gradient), f(curve_per_mille), f(a_cmd_mps2), f(brake_request),
             b(coast), b(hold), cap, out)
    return ForceSet(*(out[:, k].copy() for k in range(N_FORCE)))


def available_brake_n(fleet: Fleet, v_mps: np.ndarray) -> np.ndarray:
    """Total braking effort [N] available at speed (adhesion included): a full-request brake's force."""
    n = fleet.n
    fs = resolve(fleet, v_mps, np.zeros(n), np.zeros(n), np.full(n, -np.inf), np.ones(n), np.zeros(n, bool),
                 np.zeros(n, bool))
    return fs.brake_available_n

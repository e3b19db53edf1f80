"""A vehicle's parameters in SI units, compiled from the input model, and fleets of them as arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from railnet.model.rollingstock import EffortCurve, Vehicle
from railnet.physics.effort import CURVE_KIND, N_CURVE, EffortModel
from railnet.physics.power_chain import chain_efficiency
from railnet.units import G_MPS2, KMH


def effort_model(curve: EffortCurve, supply: str, power_override_w: float | None = None) -> EffortModel:
    """Compile an effort curve for a supply system; ``power_override_w`` replaces its power figure."""
    vmax = curve.max_speed_kmh * KMH if curve.max_speed_kmh else np.inf
    if curve.table_kmh_kn is not None:
        t = np.array(curve.table_kmh_kn, dtype=float)
        if power_override_w is not None:
            raise ValueError("a power override needs a parametric effort curve")
        return EffortModel(table_mps=t[:, 0] * KMH, table_n=t[:, 1] * 1e3, max_speed_mps=vmax,
                           max_force_n=float(t[:, 1].max() * 1e3))
    power = curve.power_kw
    if isinstance(power, dict):
        if supply not in power:
            raise KeyError(f"no power figure for supply system {supply!r}, available: {sorted(power)}")
        power = power[supply]
    power_w = power_override_w if power_override_w is not None else (None if power is None else power * 1e3)
    return EffortModel(
        max_force_n=float(curve.max_force_kn) * 1e3,  # type: ignore[arg-type]
        base_force_n=None if curve.force_at_base_kn is None else curve.force_at_base_kn * 1e3,
        power_w=power_w,
        v2_mps=curve.isopower_end_kmh * KMH if curve.isopower_end_kmh else np.inf,
        max_speed_mps=vmax,
    )


@dataclass(frozen=True)
class VehicleParams:
    """Everything the dynamics needs about one train, in SI units."""

    name: str
    mass_kg: float
    inertial_mass_kg: float
    length_m: float
    max_speed_mps: float
    adhesive_fraction: float
    davis_a_n: float
    davis_b_n_per_mps: float
    davis_c_n_per_mps2: float
    traction: EffortModel
    electric_brake: EffortModel | None
    regenerative: bool
    rheostat: bool
    pneumatic_max_n: float
    blending: str
    adhesion_model: str
    f0: float
    k_mueller: float
    tsi_braking_mu: float
    eta_const: float
    eta_map: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    aux_power_w: float
    max_acceleration_mps2: float
    service_deceleration_mps2: float
    pad_wear_cm3_per_mj: float
    onboard_storage: object | None = None  # railnet.model.storage.OnBoardStorage (stepped by the power room)
    braked_mass_percent: float | None = None

    @classmethod
    def from_model(cls, veh: Vehicle, supply: str = "3kV_DC", power_override_w: float | None = None,
                   aux_power_w: float | None = None) -> VehicleParams:
        """Compile a validated :class:`Vehicle` for the given supply system."""
        m = veh.total_mass_kg
        r = veh.resistance
        if r.form == "davis":
            a, b, c = r.a_n, r.b_n_per_mps, r.c_n_per_mps2
        elif r.form == "specific":
            a, b, c = m * r.c_specific, m * r.b_specific, m * r.a_specific  # type: ignore[operator]
        else:  # italian: r = r0 + k (3.6 v / 10)^2 [N/kN]
            a, b, c = r.r0_n_per_kn * m * G_MPS2 / 1e3, 0.0, r.k_n_per_kn * 0.1296 * m * G_MPS2 / 1e3  # type: ignore
        pb = veh.pneumatic_brake
        pn_max = pb.max_force_kn * 1e3 if pb.max_force_kn else pb.max_deceleration_mps2 * m  # type: ignore[operator]
        eff = veh.efficiency
        emap = None
        if eff.map_eta is not None:
            emap = (np.array(eff.map_forces_kn) * 1e3, np.array(eff.map_speeds_kmh) * KMH, np.array(eff.map_eta))
        eb = veh.electric_brake
        return cls(
            name=veh.name,
            mass_kg=m,
            inertial_mass_kg=m * (1.0 + veh.rotating_mass_percent / 100.0),
            length_m=veh.length_m,
            max_speed_mps=veh.max_speed_kmh * KMH,
            adhesive_fraction=veh.adhesive_fraction,
            davis_a_n=float(a), davis_b_n_per_mps=float(b), davis_c_n_per_mps2=float(c),
            traction=effort_model(veh.traction, supply, power_override_w),
            electric_brake=None if eb is None else effort_model(eb.effort, supply),
            regenerative=bool(eb and eb.regenerative),
            rheostat=bool(eb and eb.rheostat),
            pneumatic_max_n=float(pn_max),
            blending=veh.blending.strategy,
            adhesion_model=veh.adhesion.model,
            f0=veh.adhesion.f0, k_mueller=veh.adhesion.k_mueller, tsi_braking_mu=veh.adhesion.tsi_braking_mu,
            eta_const=eff.gearbox * eff.motor * eff.drive,
            eta_map=emap,
            aux_power_w=veh.auxiliary_power_kw * 1e3 if aux_power_w is None else aux_power_w,
            max_acceleration_mps2=veh.max_acceleration_mps2 or np.inf,
            service_deceleration_mps2=veh.service_deceleration_mps2,
            pad_wear_cm3_per_mj=pb.pad_wear_cm3_per_mj,
            onboard_storage=veh.storage,
            braked_mass_percent=veh.braked_mass_percent,
        )


# columns of the packed fleet parameter matrix ``Fleet.P`` (SI units)
(P_MASS, P_MI, P_LEN, P_ADH, P_DA, P_DB, P_DC, P_PNMAX, P_F0, P_KM, P_TSI, P_MUELLER, P_NOADH, P_ETA, P_AUX,
 P_AMAX, P_DECEL, P_REGEN, P_RHEO, P_HASEB, P_PNONLY, P_PROP, P_EREQ, P_EPK, P_VPK) = range(25)
N_PARAM = 25


def _pack_curves(models: list[EffortModel | None]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rows, tvs, tfs = [], [], []
    for m in models:
        if m is None:
            row = np.zeros(N_CURVE)
            row[CURVE_KIND] = -1.0
            rows.append(row)
            tvs.append(np.zeros(1))
            tfs.append(np.zeros(1))
        else:
            r, tv, tf = m.packed()
            rows.append(r)
            tvs.append(tv)
            tfs.append(tf)
    k = max(len(t) for t in tvs)
    tab_v = np.zeros((len(models), k))
    tab_f = np.zeros((len(models), k))
    for i, (tv, tf) in enumerate(zip(tvs, tfs, strict=True)):
        tab_v[i, : len(tv)] = tv
        tab_f[i, : len(tf)] = tf
    return np.array(rows), tab_v, tab_f, np.array([len(t) for t in tvs], dtype=np.int64)


def _electric_peak(model: EffortModel | None) -> tuple[float, float]:
    """(highest force [N], lowest speed [m/s] where the curve has it) of an electric brake curve; (0, 0) if none."""
    if model is None:
        return 0.0, 0.0
    if model.table_mps is not None:
        k = int(np.argmax(model.table_n))
        return float(model.table_n[k]), float(model.table_mps[k])
    return float(model.max_force_n), 0.0


@dataclass
class Fleet:
    """N trains' parameters packed for the compiled kernels: matrix ``P`` (``P_*`` columns) and effort curves."""

    params: list[VehicleParams]

    def __post_init__(self) -> None:
        p = self.params
        self.n = len(p)
        P = np.zeros((self.n, N_PARAM))
        for i, q in enumerate(p):
            P[i, P_MASS] = q.mass_kg
            P[i, P_MI] = q.inertial_mass_kg
            P[i, P_LEN] = q.length_m
            P[i, P_ADH] = q.adhesive_fraction * q.mass_kg
            P[i, P_DA], P[i, P_DB], P[i, P_DC] = q.davis_a_n, q.davis_b_n_per_mps, q.davis_c_n_per_mps2
            P[i, P_PNMAX] = q.pneumatic_max_n
            P[i, P_F0], P[i, P_KM], P[i, P_TSI] = q.f0, q.k_mueller, q.tsi_braking_mu
            P[i, P_MUELLER] = float(q.adhesion_model == "mueller")
            P[i, P_NOADH] = float(q.adhesion_model == "none")
            P[i, P_ETA] = q.eta_const
            P[i, P_AUX] = q.aux_power_w
            P[i, P_AMAX] = q.max_acceleration_mps2
            P[i, P_DECEL] = q.service_deceleration_mps2
            P[i, P_REGEN] = float(q.regenerative)
            P[i, P_RHEO] = float(q.rheostat)
            P[i, P_HASEB] = float(q.electric_brake is not None)
            P[i, P_PNONLY] = float(q.blending == "pneumatic_only")
            P[i, P_PROP] = float(q.blending == "proportional")
            P[i, P_EREQ] = float(q.blending == "electric_request")
            P[i, P_EPK], P[i, P_VPK] = _electric_peak(q.electric_brake)
        self.P = P
        self.trac_row, self.trac_tv, self.trac_tf, self.trac_tn = _pack_curves([q.traction for q in p])
        self.eb_row, self.eb_tv, self.eb_tf, self.eb_tn = _pack_curves([q.electric_brake for q in p])
        self.mass_kg = P[:, P_MASS].copy()
        self.inertial_mass_kg = P[:, P_MI].copy()
        self.length_m = P[:, P_LEN].copy()
        self.aux_power_w = P[:, P_AUX].copy()
        self.service_decel = P[:, P_DECEL].copy()
        self.eta_const = P[:, P_ETA].copy()
        self.regenerative = P[:, P_REGEN] > 0
        self.rheostat = P[:, P_RHEO] > 0
        self.pad_wear = np.array([q.pad_wear_cm3_per_mj for q in p])
        self.has_eta_map = any(q.eta_map is not None for q in p)
        self.eta_f, self.eta_v, self.eta_tab, self.eta_nf, self.eta_nv = _pack_eta_maps(p)

    def arrays(self) -> FleetArrays:
        """The fleet as the compiled kernels take it (a named record of arrays)."""
        return FleetArrays(self.P, self.trac_row, self.trac_tv, self.trac_tf, self.trac_tn, self.eb_row, self.eb_tv,
                           self.eb_tf, self.eb_tn, self.eta_f, self.eta_v, self.eta_tab, self.eta_nf, self.eta_nv)

    def efficiency(self, force_n: np.ndarray, v_mps: np.ndarray) -> np.ndarray:
        """Wheel-to-pantograph chain efficiency per train (constant, or bilinear map over |F| and v)."""
        if not self.has_eta_map:
            return self.eta_const
        return _efficiency_many(self.arrays(), np.asarray(force_n, float), np.asarray(v_mps, float))


class FleetArrays(NamedTuple):
    """Per-train vehicle data for the kernels: parameters ``P`` (``P_*`` columns), traction and electric-brake
    curves (packed rows, tables, table lengths), efficiency maps (force grid [N], speed grid [m/s], table,
    grid sizes; size 0: constant ``P_ETA``)."""

    P: np.ndarray
    trac_row: np.ndarray
    trac_tv: np.ndarray
    trac_tf: np.ndarray
    trac_tn: np.ndarray
    eb_row: np.ndarray
    eb_tv: np.ndarray
    eb_tf: np.ndarray
    eb_tn: np.ndarray
    eta_f: np.ndarray
    eta_v: np.ndarray
    eta_tab: np.ndarray
    eta_nf: np.ndarray
    eta_nv: np.ndarray


def _pack_eta_maps(params: list[VehicleParams]) -> tuple[np.ndarray, ...]:
    maps = [q.eta_map for q in params]
    kf = max([1] + [len(m[0]) for m in maps if m is not None])
    kv = max([1] + [len(m[1]) for m in maps if m is not None])
    n = len(params)
    gf, gv, tab = np.zeros((n, kf)), np.zeros((n, kv)), np.ones((n, kf, kv))
    nf, nv = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    for i, m in enumerate(maps):
        if m is not None:
            f, v, eta = (np.asarray(x, float) for x in m)
            gf[i, : len(f)], gv[i, : len(v)], tab[i, : len(f), : len(v)] = f, v, eta
            nf[i], nv[i] = len(f), len(v)
    return gf, gv, tab, nf, nv


@njit(cache=True, error_model="numpy")
def _efficiency_many(fl, force_n, v_mps):  # pragma: no cover - compiled
    out = np.empty(v_mps.shape[0])
    for i in range(v_mps.shape[0]):
        out[i] = chain_efficiency(fl.P[i, P_ETA], fl.eta_f[i], fl.eta_v[i], fl.eta_tab[i], fl.eta_nf[i],
                                  fl.eta_nv[i], force_n[i], v_mps[i])
    return out

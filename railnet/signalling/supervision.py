"""ETCS supervision of simulated trains (SUBSET-026 3.13.10 on top of the braking curves of :mod:`.subset026`).

Pure numpy, SI units, every position in the train's own *running coordinate* ``s`` [m] (increasing ahead, as the
engine's routes use it). Per train and per call of :meth:`Supervisor.update`:

- the most restrictive speed profile (MRSP) from the static limits, the active temporary speed restrictions and the
  train's maximum speed, with the train-length rule (a restriction holds until the tail has left it);
- the targets ahead: every MRSP decrease, the next station stop (optional) and the end of authority (EOA, with its
  supervised location SvL and release speed);
- the supervision limits Indication <= Permitted <= Warning <= SBI <= EBI at the train front (ceiling limits of the
  MRSP and the target curves, most restrictive over the targets), also the Permitted speed a look-ahead further on;
- the zone (CSM, PIM, TSM, RSM), the status (Normal, Indication, Overspeed, Warning, Intervention) and the
  interventions: a *service* brake intervention (the blended service brake, regenerative where possible) or an
  *emergency* brake intervention (pneumatic emergency brake only, no regeneration; thesis Fig 4.46), revoked at
  standstill or, with ``eb_release="permitted"`` (Q_NVEMRRLS = 1), once the speed is back at or below Permitted;
- an event record for every zone change, status change and intervention (time, train, position, speed, curve).

Curve evaluation: each (train, target) pair tabulates its distance-before-target curves once on a speed grid (a
:class:`CurveTable`); the inverse (speed at a distance) is a linear interpolation between grid nodes. The curves are
convex in speed, so the chord lies above them and the interpolated speed limits are never above the exact ones
(conservative, error < 0.01 m/s at the default grid of 0.25 m/s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit

from railnet.signalling.rfi import RfiCurves, RfiParameters
from railnet.signalling.subset026 import (
    BrakingCurves,
    Conditions,
    FixedValues,
    GradientProfile,
    NationalValues,
    Target,
    TrainData,
)

# zones
CSM, PIM, TSM, RSM = 0, 1, 2, 3
ZONE_NAMES = ("CSM", "PIM", "TSM", "RSM")
# statuses
NORMAL, INDICATION, OVERSPEED, WARNING, INTERVENTION = 0, 1, 2, 3, 4
STATUS_NAMES = ("Normal", "Indication", "Overspeed", "Warning", "Intervention")
# interventions
NO_BRAKE, SERVICE_BRAKE, EMERGENCY_BRAKE = 0, 1, 2

NationalModel = Literal["subset026", "rfi_a1", "rfi_a2"]
# rows of a curve table, in order of increasing distance before the target (decreasing speed at a location)
_ROWS = ("EBI", "SBI", "Warning", "Permitted", "Indication", "Preindication")
_EBI, _SBI, _WARN, _PERM, _IND, _PRE = range(6)
_SHIFT_M = 1.0e5  # curves are built in s + shift so that every target location is > 0 (BrakingCurves requires it)

TABLE_CACHE_MAX = 4096  # curve tables cached by a Supervisor before the cache is cleared


class SupervisionError(ValueError):
    """Inconsistent supervision data (e.g. a target behind the train, a deceleration <= 0)."""


@dataclass(frozen=True)
class SupervisionConfig:
    """Supervision options.

    - ``eb_release``: ``standstill`` (Q_NVEMRRLS = 0) or ``permitted`` (revoke the EB once v <= Permitted);
    - ``release_speed_mps``: fixed release speed at every EOA; None computes it (the highest speed at which an EB
      triggered at the EOA stops before the SvL) capped by ``max_release_speed_mps``;
    - ``supervise_stops``: supervise the next station stop as a target with speed 0 (SvL ``stop_overrun_m`` beyond);
    - ``ebd_foot``: EBD foot for EOA targets (``zero``: the EBD reaches 0 at the SvL; ``dv_ebi`` as the ERA frames);
    - ``grid_step_mps``: speed grid of the curve tables; ``eoa_trip``: passing the EOA (front beyond it by more than
      ``trip_tolerance_m``) is a train trip (EB until standstill).
    """

    eb_release: Literal["standstill", "permitted"] = "standstill"
    release_speed_mps: float | None = None
    max_release_speed_mps: float = 40.0 / 3.6
    supervise_stops: bool = False
    stop_overrun_m: float = 50.0
    ebd_foot: Literal["zero", "dv_ebi"] = "zero"
    grid_step_mps: float = 0.25
    eoa_trip: bool = True
    trip_tolerance_m: float = 0.5

    def __post_init__(self) -> None:
        if self.grid_step_mps <= 0:
            raise SupervisionError("grid_step_mps must be > 0")
        if self.release_speed_mps is not None and self.release_speed_mps < 0:
            raise SupervisionError("release_speed_mps must be >= 0")


@dataclass(frozen=True)
class SupervisedTrain:
    """Static supervision data of one train, positions in its running coordinate ``s`` [m].

    ``limits_*`` are the static speed-limit segments [lo, hi) with their speed (m/s), as the route gives them for the
    head (the train-length rule is applied here); ``stops_s_m`` the station stops in order; ``gradients`` the track
    gradient profile in ``s`` (positive uphill, per mille). ``rfi`` / ``rfi_brake_percentage`` are used by the RFI
    national models.
    """

    train: TrainData
    limits_lo_m: np.ndarray
    limits_hi_m: np.ndarray
    limits_v_mps: np.ndarray
    stops_s_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gradients: GradientProfile = field(default_factory=GradientProfile.flat)
    national: NationalValues = field(default_factory=NationalValues)
    fixed: FixedValues = field(default_factory=FixedValues)
    national_model: NationalModel = "subset026"
    rfi: RfiParameters = field(default_factory=RfiParameters)
    rfi_ep: float = 1.0

    def __post_init__(self) -> None:
        t = self.train
        if t.max_speed_mps <= 0:
            raise SupervisionError("train.max_speed_mps: must be > 0")
        if t.length_m <= 0:
            raise SupervisionError("train.length_m: must be > 0")
        if min(t.emergency_decel.values) <= 0:
            raise SupervisionError("train.emergency_decel: every deceleration must be > 0")
        if min(t.service_decel.values) <= 0:
            raise SupervisionError("train.service_decel: every deceleration must be > 0")
        lo, hi, v = (np.asarray(a, dtype=float) for a in (self.limits_lo_m, self.limits_hi_m, self.limits_v_mps))
        if not (len(lo) == len(hi) == len(v)) or len(v) == 0:
            raise SupervisionError("limits: lo, hi and v need the same non-zero length")
        if np.any(v <= 0):
            raise SupervisionError("limits: every speed limit must be > 0")
        if np.any(hi <= lo):
            raise SupervisionError("limits: every segment needs hi > lo")
        if np.any(np.diff(np.asarray(self.stops_s_m, dtype=float)) <= 0):
            raise SupervisionError("stops_s_m: stops must be in increasing order")
        if self.national_model != "subset026" and t.brake_percentage is None:
            raise SupervisionError("the RFI national models need train.brake_percentage")


def mrsp_profile(lo: np.ndarray, hi: np.ndarray, v: np.ndarray, length_m: float, vmax_mps: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Most restrictive speed profile for the train front: limits [lo, hi) restrict the head on [lo, hi + L).

    Returns (breakpoints with -inf first, speed from each breakpoint on) [m, m/s], capped by ``vmax_mps``.
    """
    lo, hi, v = (np.asarray(a, dtype=float) for a in (lo, hi, v))
    hi_l = hi + length_m
    bps = np.unique(np.concatenate([lo, hi_l]))
    bps = bps[np.isfinite(bps)]
    edges = np.concatenate([[-np.inf], bps])
    nxt = np.concatenate([bps, [np.inf]])
    fin = np.isfinite(edges) & np.isfinite(nxt)
    probe = np.where(np.isfinite(nxt), nxt - 1.0, edges + 1.0)
    probe[fin] = 0.5 * (edges[fin] + nxt[fin])
    cover = (lo[None, :] <= probe[:, None]) & (probe[:, None] < hi_l[None, :])
    vals = np.minimum(np.where(cover, v[None, :], np.inf).min(axis=1), vmax_mps)
    keep = np.concatenate([[True], vals[1:] != vals[:-1]])
    return edges[keep], vals[keep]


def _speed_at(bps: np.ndarray, vals: np.ndarray, s: float) -> float:
    return float(vals[max(int(np.searchsorted(bps, s, side="right")) - 1, 0)])


class CurveTable:
    """Tabulated supervision curves of one train towards one target (distances before the target, m).

    ``dist[r, j]`` is the distance of curve ``_ROWS[r]`` at speed ``v_grid[j]``; rows are made non-decreasing in
    speed so that the inverse is well defined.
    """

    def __init__(self, st: SupervisedTrain, target: Target, v_grid: np.ndarray):
        self.target = target
        self.location_m = target.location_m - _SHIFT_M
        self.speed_mps = target.speed_mps
        self.v_grid = v_grid
        if st.national_model == "subset026":
            grads = GradientProfile(tuple(x + _SHIFT_M for x in st.gradients.from_m), st.gradients.gradient_permille)
            bc = BrakingCurves(st.train, st.national, grads, target, st.fixed, Conditions(),
                               v_cap_mps=float(v_grid[-1]) + 30.0)
            rows = list(bc.supervision_distances(v_grid))
            self.ebd_m = bc.ebd_distance(v_grid)
            self.release_mps = bc.release_speed_mps() if target.kind == "eoa_svl" else 0.0
        else:
            # RFI A1/A2: slope = the lowest gradient over the 5 km before the target (our reading, docs/signalling.md)
            x = np.asarray(st.gradients.from_m) + _SHIFT_M
            g = np.asarray(st.gradients.gradient_permille)
            k0 = max(int(np.searchsorted(x, target.location_m - 5000.0, side="right")) - 1, 0)
            k1 = max(int(np.searchsorted(x, target.location_m, side="right")) - 1, 0)
            rc = RfiCurves("a1" if st.national_model == "rfi_a1" else "a2", float(st.train.brake_percentage),
                           st.train.length_m, st.rfi_ep, float(g[k0:k1 + 1].min()) / 1000.0, target.speed_mps, st.rfi)
            if float(np.min(rc.a_safe(v_grid))) <= 0:
                raise SupervisionError("rfi: guaranteed deceleration d_p + d_i <= 0 on this slope")
            ebi, sbi = rc.s_ebi(v_grid), rc.s_sbi(v_grid)
            worst = np.maximum(ebi, sbi)  # S_SBI lies beyond S_P with Table 3.2 values: keep Warning/P after it
            warn = np.maximum(rc.s_w(v_grid), worst + st.rfi.t_w_s * v_grid)
            perm = warn + st.rfi.t_p_s * v_grid
            ind = perm + 5.0 * v_grid
            rows = [ebi, sbi, warn, perm, ind, ind + st.fixed.t_preindication_s * v_grid]
            self.ebd_m = rc.s_ebd(v_grid)
            self.release_mps = 0.0
        d = np.maximum.accumulate(np.vstack(rows), axis=1)
        # curves must also be ordered between themselves at every speed
        self.dist = np.maximum.accumulate(d, axis=0)

    def speeds(self, distance_m: float) -> np.ndarray:
        """Speed limit (m/s) of every row at ``distance_m`` before the target (linear between grid nodes)."""
        return _table_speeds(self.dist, self.v_grid, float(distance_m))

    def distances(self, speed_mps: float) -> np.ndarray:
        """Distance before the target of every row at ``speed_mps``."""
        return _table_distances(self.dist, self.v_grid, float(speed_mps))


@njit(cache=True, error_model="numpy")
def _table_speeds(d: np.ndarray, v: np.ndarray, distance_m: float) -> np.ndarray:  # pragma: no cover - compiled
    """Inverse of each (non-decreasing) row of ``d`` at ``distance_m``: the speed on grid ``v`` (linear)."""
    nr, nv = d.shape
    out = np.zeros(nr)
    for r in range(nr):
        j = -1
        for k in range(nv):
            if d[r, k] <= distance_m:
                j = k
            else:
                break
        if j < 0:
            out[r] = 0.0
        elif j >= nv - 1:
            out[r] = v[nv - 1]
        else:
            d0, d1 = d[r, j], d[r, j + 1]
            w = (distance_m - d0) / (d1 - d0) if d1 > d0 else 0.0
            w = min(max(w, 0.0), 1.0)
            out[r] = v[j] + w * (v[j + 1] - v[j])
    return out


@njit(cache=True, error_model="numpy")
def _table_distances(d: np.ndarray, v: np.ndarray, speed_mps: float) -> np.ndarray:  # pragma: no cover - compiled
    out = np.empty(d.shape[0])
    for r in range(d.shape[0]):
        out[r] = np.interp(speed_mps, v, d[r])
    return out


@dataclass
class SupervisionEvent:
    """One supervision event: a zone or status change, an intervention start or its revocation."""

    t_s: float
    train_id: str
    event: str          # "zone", "status", "service_brake", "emergency_brake", "release", "trip"
    position_m: float
    speed_mps: float
    curve: str          # the supervising curve or limit involved (e.g. "EBI", "SBI", "Warning", "ceiling EBI")
    detail: str = ""


@dataclass
class SupervisionState:
    """Supervision outputs per train (arrays over trains, m/s where speeds)."""

    mrsp_mps: np.ndarray
    indication_mps: np.ndarray
    permitted_mps: np.ndarray
    warning_mps: np.ndarray
    sbi_mps: np.ndarray
    ebi_mps: np.ndarray
    permitted_ahead_mps: np.ndarray   # permitted speed at the look-ahead position s + v * lookahead_s
    zone: np.ndarray                  # CSM / PIM / TSM / RSM
    status: np.ndarray                # NORMAL .. INTERVENTION
    intervention: np.ndarray          # NO_BRAKE / SERVICE_BRAKE / EMERGENCY_BRAKE
    target_s_m: np.ndarray            # location of the most restrictive target (inf: none)
    target_v_mps: np.ndarray
    active: np.ndarray                # supervision active (ETCS section)


def _train_key(st: SupervisedTrain, grid_step: float, top: float) -> tuple:
    """What a train's curve tables depend on (trains with the same key share tables)."""
    return (st.train, st.gradients, st.national, st.fixed, st.national_model, st.rfi, st.rfi_ep, grid_step, top)


def _fixed_row(f: FixedValues) -> list[float]:
    return [f.dv_ebi_min_mps, f.dv_ebi_max_mps, f.v_ebi_min_mps, f.v_ebi_max_mps,
            f.dv_sbi_min_mps, f.dv_sbi_max_mps, f.v_sbi_min_mps, f.v_sbi_max_mps,
            f.dv_warning_min_mps, f.dv_warning_max_mps, f.v_warning_min_mps, f.v_warning_max_mps]


# kinds of a target in the compiled supervision (TSM memory)
_K_NONE, _K_SR, _K_EOA = 0, 1, 2
# intervention reasons (event texts)
_R_NONE, _R_ESTOP, _R_EOA, _R_EBI, _R_SBI = range(5)


class Supervisor:
    """Supervision of N trains; call :meth:`update` once per step (or phase) with the trains' state.

    Curve tables are built only when a target appears or changes (a new EOA/SvL, the next stop, an MRSP change)
    and are shared between trains with the same train data and route; each step is one compiled call over all
    trains (limits, zones, interventions, statuses), events are then written for the trains whose state changed.
    """

    def __init__(self, trains: Sequence[SupervisedTrain], ids: Sequence[str],
                 config: SupervisionConfig | None = None):
        if len(trains) != len(ids):
            raise SupervisionError("one id per supervised train is required")
        self.cfg = config or SupervisionConfig()
        self.trains = list(trains)
        self.ids = [str(i) for i in ids]
        self.n = n = len(self.trains)
        self._grid = []
        self._mrsp: list[tuple[np.ndarray, np.ndarray]] = []
        self._tsr: list[tuple[tuple[float, float, float], ...]] = [() for _ in range(n)]
        self._static_targets: list[list[tuple[float, float]]] = []
        keys: dict[tuple, int] = {}
        self._tkey = np.zeros(n, dtype=np.int64)
        for i, st in enumerate(self.trains):
            top = max(st.train.max_speed_mps, float(np.max(st.limits_v_mps[np.isfinite(st.limits_v_mps)],
                                                           initial=0.0))) + 20.0
            step = self.cfg.grid_step_mps
            self._grid.append(np.arange(0.0, top + step, step))
            self._tkey[i] = keys.setdefault(_train_key(st, step, top), len(keys))
        self._nv = max((len(g) for g in self._grid), default=1)
        self._tables: dict[tuple, CurveTable] = {}
        self.intervention = np.zeros(n, dtype=np.int64)
        self.trip = np.zeros(n, dtype=np.bool_)
        self.status = np.full(n, -1, dtype=np.int64)
        self.zone = np.full(n, -1, dtype=np.int64)
        self.events: list[SupervisionEvent] = []
        self._tsm_kind = np.zeros(n, dtype=np.int64)
        self._tsm_x = np.zeros(n)
        self._fixed = np.array([_fixed_row(st.fixed) for st in self.trains], dtype=float).reshape(n, 12)
        self._sbc = np.array([st.train.service_brake_command for st in self.trains], dtype=np.bool_)
        ns = max((len(st.stops_s_m) for st in self.trains), default=0)
        self._stops = np.full((n, max(ns, 1)), np.inf)
        for i, st in enumerate(self.trains):
            self._stops[i, :len(st.stops_s_m)] = st.stops_s_m
        self._n_stops = np.array([len(st.stops_s_m) for st in self.trains], dtype=np.int64)
        # per-train slots of the EOA and next-stop tables (rewritten when the target changes)
        nv = self._nv
        self._eoa_d, self._eoa_v = np.full((n, 6, nv), np.inf), np.zeros((n, nv))
        self._eoa_nv, self._eoa_rel = np.ones(n, dtype=np.int64), np.zeros(n)
        self._eoa_key = np.full((n, 2), np.nan)
        self._stop_d, self._stop_v = np.full((n, 6, nv), np.inf), np.zeros((n, nv))
        self._stop_nv, self._stop_rel = np.ones(n, dtype=np.int64), np.zeros(n)
        self._stop_key = np.full(n, -1, dtype=np.int64)
        # the EOA/SvL tables of the cache as arrays (key: table key of the train, EOA and SvL rounded to the mm),
        # for the compiled multi-step loop (railnet.signalling.compiled); cleared with the cache
        self._store_n = 0
        self._store_key = np.zeros((16, 3))
        self._store_d, self._store_v = np.full((16, 6, nv), np.inf), np.zeros((16, nv))
        self._store_nv, self._store_rel = np.ones(16, dtype=np.int64), np.zeros(16)
        for i in range(n):
            self._rebuild_mrsp(i, pack=False)
        self._pack()

    # ---- dynamic restrictions ---------------------------------------------------------------------------------------
    def set_speed_restrictions(self, i: int, restrictions: Sequence[tuple[float, float, float]],
                               pack: bool = True) -> None:
        """Temporary speed restrictions of train ``i``: (from_s, to_s, speed_mps) in its running coordinate.

        ``pack=False`` defers re-packing the compiled arrays (call :meth:`repack` after a batch of changes)."""
        r = tuple(sorted((float(a), float(b), float(v)) for a, b, v in restrictions))
        for a, b, v in r:
            if not b > a:
                raise SupervisionError(f"speed restriction [{a}, {b}): to must be > from")
            if v <= 0:
                raise SupervisionError(f"speed restriction at {a} m: speed must be > 0")
        if r != self._tsr[i]:
            self._tsr[i] = r
            self._rebuild_mrsp(i, pack)

    def repack(self) -> None:
        """Re-pack the MRSPs and targets after ``set_speed_restrictions(..., pack=False)`` calls."""
        self._pack()

    def _rebuild_mrsp(self, i: int, pack: bool = True) -> None:
        st = self.trains[i]
        lo = np.concatenate([st.limits_lo_m, [r[0] for r in self._tsr[i]]])
        hi = np.concatenate([st.limits_hi_m, [r[1] for r in self._tsr[i]]])
        v = np.concatenate([st.limits_v_mps, [r[2] for r in self._tsr[i]]])
        bps, vals = mrsp_profile(lo, hi, v, st.train.length_m, st.train.max_speed_mps)
        if len(self._mrsp) > i:
            self._mrsp[i] = (bps, vals)
        else:
            self._mrsp.append((bps, vals))
        dec = np.nonzero(vals[1:] < vals[:-1])[0] + 1
        targets = [(float(bps[k]), float(vals[k])) for k in dec]
        if len(self._static_targets) > i:
            self._static_targets[i] = targets
        else:
            self._static_targets.append(targets)
        if pack:
            self._pack()

    def _pack(self) -> None:
        """Padded arrays of every train's MRSP and speed-decrease targets with their (shared) tables."""
        n, nv = self.n, self._nv
        m = max((len(b) for b, _ in self._mrsp), default=1)
        self._mb, self._mv = np.full((n, m), np.inf), np.full((n, m), np.inf)
        for i, (b, v) in enumerate(self._mrsp):
            self._mb[i, :len(b)], self._mv[i, :len(v)] = b, v
        t = max((len(x) for x in self._static_targets), default=0)
        self._sx, self._sv = np.full((n, max(t, 1)), np.inf), np.zeros((n, max(t, 1)))
        self._stab = np.zeros((n, max(t, 1)), dtype=np.int64)
        tabs: dict[int, int] = {}
        rows: list[CurveTable] = []
        for i, tg in enumerate(self._static_targets):
            for k, (x, tv) in enumerate(tg):
                tab = self.table(i, "speed_restriction", x, tv)
                self._sx[i, k], self._sv[i, k] = x, tv
                self._stab[i, k] = tabs.setdefault(id(tab), len(rows))
                if self._stab[i, k] == len(rows):
                    rows.append(tab)
        k_t = max(len(rows), 1)
        self._sd, self._svg = np.full((k_t, 6, nv), np.inf), np.zeros((k_t, nv))
        self._snv = np.ones(k_t, dtype=np.int64)
        for k, tab in enumerate(rows):
            w = len(tab.v_grid)
            self._sd[k, :, :w], self._svg[k, :w], self._snv[k] = tab.dist, tab.v_grid, w

    def mrsp(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(breakpoints [m], speeds [m/s]) of train ``i``'s current MRSP."""
        return self._mrsp[i]

    # ---- curve tables -----------------------------------------------------------------------------------------------
    def table(self, i: int, kind: str, location_m: float, speed_mps: float = 0.0, svl_m: float | None = None
              ) -> CurveTable:
        """The (cached, shared between trains of the same data and route) curve table of train ``i`` towards a
        target; ``kind`` eoa_svl | speed_restriction."""
        key = (int(self._tkey[i]), kind, round(location_m, 3), round(speed_mps, 6),
               None if svl_m is None else round(svl_m, 3))
        tab = self._tables.get(key)
        if tab is None:
            if len(self._tables) > TABLE_CACHE_MAX:
                self._tables.clear()
                self._store_n = 0
            cfg = self.cfg
            rel = cfg.release_speed_mps if kind == "eoa_svl" else None
            tgt = Target(location_m=location_m + _SHIFT_M, speed_mps=speed_mps,
                         kind="eoa_svl" if kind == "eoa_svl" else "speed_restriction",
                         release_speed_mps=rel,
                         svl_location_m=None if svl_m is None else svl_m + _SHIFT_M,
                         ebd_foot=cfg.ebd_foot if kind == "eoa_svl" else "dv_ebi")
            try:
                tab = CurveTable(self.trains[i], tgt, self._grid[i])
            except ValueError as exc:  # CurveError: braking cannot overcome the gradient
                raise SupervisionError(f"train {self.ids[i]}: {exc}") from None
            if kind == "eoa_svl":
                tab.release_mps = min(tab.release_mps, cfg.max_release_speed_mps) if rel is None else rel
                self._store_add(key, location_m, svl_m, tab)
            self._tables[key] = tab
        return tab

    def _store_add(self, key: tuple, location_m: float, svl_m: float | None, tab: CurveTable) -> None:
        """Keep an EOA/SvL table in the store where numpy's rounding to the mm gives the cache's key (Python's
        exact rounding): the compiled look-up rounds with numpy."""
        if svl_m is None:
            return
        e, s = float(np.round(location_m, 3)), float(np.round(svl_m, 3))
        if (e, s) != (key[2], key[4]):
            return
        k = self._store_n
        if k == len(self._store_key):
            grow = lambda a: np.concatenate([a, np.zeros_like(a)])  # noqa: E731
            self._store_key, self._store_d, self._store_v = (grow(a) for a in
                                                             (self._store_key, self._store_d, self._store_v))
            self._store_nv, self._store_rel = grow(self._store_nv), grow(self._store_rel)
        self._store_key[k] = (key[0], e, s)
        self._slot(k, tab, self._store_d, self._store_v, self._store_nv, self._store_rel)
        self._store_n = k + 1

    def _slot(self, i: int, tab: CurveTable, d: np.ndarray, vg: np.ndarray, nvs: np.ndarray, rel: np.ndarray
              ) -> None:
        w = len(tab.v_grid)
        d[i, :, :w], d[i, :, w:] = tab.dist, np.inf
        vg[i, :w], vg[i, w:], nvs[i], rel[i] = tab.v_grid, tab.v_grid[-1], w, tab.release_mps

    def _refresh_targets(self, s: np.ndarray, eoa: np.ndarray, svl: np.ndarray, nxt: np.ndarray,
                         act: np.ndarray) -> None:
        """Load the tables of EOAs and next stops that changed since the last step (Python only for those)."""
        need = _changed_eoa(s, eoa, svl, act, self._eoa_key)
        if need.any():
            for i in np.flatnonzero(need):
                self._slot(i, self.table(i, "eoa_svl", float(eoa[i]), 0.0, float(svl[i])), self._eoa_d,
                           self._eoa_v, self._eoa_nv, self._eoa_rel)
                self._eoa_key[i] = (np.round(eoa[i], 3), np.round(svl[i], 3))
        if self.cfg.supervise_stops:
            need = act & (nxt < self._n_stops) & (nxt != self._stop_key)
            for i in np.flatnonzero(need):
                x = float(self._stops[i, nxt[i]])
                self._slot(i, self.table(i, "eoa_svl", x, 0.0, x + self.cfg.stop_overrun_m), self._stop_d,
                           self._stop_v, self._stop_nv, self._stop_rel)
                self._stop_key[i] = nxt[i]

    # ---- one update -------------------------------------------------------------------------------------------------
    def update(self, t_s: float, s_m: np.ndarray, v_mps: np.ndarray, eoa_m: np.ndarray | None = None,
               svl_m: np.ndarray | None = None, next_stop: np.ndarray | None = None,
               active: np.ndarray | None = None, emergency: np.ndarray | None = None,
               lookahead_s: float = 0.5, report_position_m: np.ndarray | None = None) -> SupervisionState:
        """Supervise every train at time ``t_s`` [s] with fronts ``s_m`` [m] and speeds ``v_mps`` [m/s].

        ``eoa_m``/``svl_m``: end of authority and supervised location (inf: none; SvL defaults to the EOA);
        ``next_stop``: index of each train's next station stop; ``active``: ETCS supervises (else only a pending
        emergency brake is kept until standstill); ``emergency``: an emergency stop applies to the train (EB);
        ``report_position_m``: positions written into the events (default ``s_m``).
        """
        n = self.n
        s = np.asarray(s_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        eoa = np.full(n, np.inf) if eoa_m is None else np.asarray(eoa_m, dtype=float)
        svl = eoa if svl_m is None else np.maximum(np.asarray(svl_m, dtype=float), eoa)
        nxt = np.zeros(n, dtype=np.int64) if next_stop is None else np.asarray(next_stop, dtype=np.int64)
        act = np.ones(n, dtype=bool) if active is None else np.asarray(active, dtype=bool)
        emg = np.zeros(n, dtype=bool) if emergency is None else np.asarray(emergency, dtype=bool)
        self._refresh_targets(s, eoa, svl, nxt, act)
        old = self.intervention
        lim, zone, new, status, reason, trip_ev, changed = _supervision_step(
            s, v, eoa, nxt, act, emg, self.cfg.supervise_stops, self._stops, self._n_stops, float(lookahead_s),
            self._mb, self._mv, self._fixed, self._sx, self._sv, self._stab, self._sd, self._svg, self._snv,
            self._eoa_d, self._eoa_v, self._eoa_nv, self._eoa_rel, self._stop_d, self._stop_v, self._stop_nv,
            self._stop_rel, self._tsm_kind, self._tsm_x, self._sbc, self.cfg.eoa_trip, self.cfg.trip_tolerance_m,
            self.cfg.eb_release == "permitted", self.trip, old, self.zone, self.status)
        if changed:
            self._emit_changes(t_s, s if report_position_m is None else np.asarray(report_position_m, dtype=float),
                               v, old, new, reason, trip_ev, zone, status)
        self.intervention = new
        self.status = status
        self.zone = zone
        return SupervisionState(lim[:, 0], lim[:, 5], lim[:, 4], lim[:, 3], lim[:, 2], lim[:, 1], lim[:, 6],
                                zone, status, new, lim[:, 7], lim[:, 8], act.copy())

    def _emit_changes(self, t_s, pos, v, old, new, reason, trip_ev, zone, status) -> None:
        """Events of the trains whose trip, intervention, zone or status changed (Python only for those)."""
        for i in np.flatnonzero(trip_ev):
            self._emit(t_s, i, "trip", pos[i], v[i], "EOA", "front passed the end of authority")
        for i in np.flatnonzero(new != old):
            if new[i] == NO_BRAKE:
                kind = "emergency_brake" if old[i] == EMERGENCY_BRAKE else "service_brake"
                self._emit(t_s, i, "release", pos[i], v[i], kind, "intervention revoked")
            else:
                name = "emergency_brake" if new[i] == EMERGENCY_BRAKE else "service_brake"
                r = reason[i]
                txt = {_R_ESTOP: "emergency stop", _R_EOA: "EOA", _R_EBI: self._curve(zone[i], "EBI"),
                       _R_SBI: self._curve(zone[i], "SBI")}.get(int(r), "-")
                self._emit(t_s, i, name, pos[i], v[i], txt, "intervention")
        for i in np.flatnonzero((zone != self.zone) | (status != self.status)):
            st = status[i]
            if self.zone[i] != zone[i]:
                self._emit(t_s, i, "zone", pos[i], v[i], ZONE_NAMES[zone[i]],
                           f"{ZONE_NAMES[self.zone[i]] if self.zone[i] >= 0 else '-'} -> {ZONE_NAMES[zone[i]]}")
            if self.status[i] != st:
                curve = {WARNING: "Warning", OVERSPEED: "Permitted", INDICATION: "Indication",
                         INTERVENTION: "SBI" if new[i] == SERVICE_BRAKE else "EBI"}.get(int(st), "-")
                self._emit(t_s, i, "status", pos[i], v[i], self._curve(zone[i], curve) if st != NORMAL else "-",
                           f"{STATUS_NAMES[self.status[i]] if self.status[i] >= 0 else '-'} -> {STATUS_NAMES[st]}")

    @staticmethod
    def _curve(zone: int, curve: str) -> str:
        return f"ceiling {curve}" if zone in (CSM, PIM) else curve

    def _emit(self, t: float, i: int, event: str, pos: float, v: float, curve: str, detail: str) -> None:
        self.events.append(SupervisionEvent(float(t), self.ids[i], event, float(pos), float(v), curve, detail))


# ---- compiled per-step supervision ---------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _changed_eoa(s, eoa, svl, act, key):  # pragma: no cover - compiled
    """Trains whose EOA/SvL (to the mm, as the table cache keys them) differs from the one their slot holds."""
    n = s.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        e = eoa[i]
        if act[i] and np.isfinite(e) and e > s[i]:
            out[i] = np.round(e, 3) != key[i, 0] or np.round(svl[i], 3) != key[i, 1]
    return out


@njit(cache=True, error_model="numpy")
def _ramp1(v, dv_min, dv_max, v_min, v_max):  # pragma: no cover - compiled
    if v <= v_min:
        return dv_min
    c = (dv_max - dv_min) / (v_max - v_min) if v_max > v_min else 0.0
    return min(dv_min + c * (v - v_min), dv_max)


@njit(cache=True, error_model="numpy")
def _speeds_into(d, vg, nv, distance, out):  # pragma: no cover - compiled
    """Inverse of each (non-decreasing) row of a padded table at ``distance`` (as :func:`_table_speeds`, by
    bisection)."""
    for r in range(6):
        j = np.searchsorted(d[r, :nv], distance, side="right") - 1
        if j < 0:
            out[r] = 0.0
        elif j >= nv - 1:
            out[r] = vg[nv - 1]
        else:
            d0, d1 = d[r, j], d[r, j + 1]
            w = (distance - d0) / (d1 - d0) if d1 > d0 else 0.0
            w = min(max(w, 0.0), 1.0)
            out[r] = vg[j] + w * (vg[j + 1] - vg[j])


@njit(cache=True, error_model="numpy", inline="always")
def _interp1(x, xp, fp, n):  # pragma: no cover - compiled
    """``np.interp(x, xp[:n], fp[:n])`` for a scalar ``x`` and strictly increasing ``xp`` (the same arithmetic as
    numpy's and numba's, without their array allocations)."""
    if x != x:
        return x
    j = np.searchsorted(xp[:n], x, side="right") - 1
    if j < 0:
        return fp[0]
    if j >= n - 1:
        return fp[n - 1]
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if r != r:
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if r != r and fp[j] == fp[j + 1]:
            r = fp[j]
    return r


@njit(cache=True, error_model="numpy")
def _target(kind, x, tv, d, vg, nv, rel, s, v, la, fx, lim, st, sp, floor):  # pragma: no cover - compiled
    """Fold one target into the limits ``lim`` and the zone state ``st`` = [zone, best_perm, ts, tv, tsm_kind,
    tsm_x, ahead, tsm_prev_kind, tsm_prev_x] of one train (SUBSET-026 3.13.10, as ``Supervisor`` documents)."""
    dist = x - s
    _speeds_into(d, vg, nv, dist, sp)
    if kind == _K_EOA:
        for r in range(6):
            floor[r] = rel
    else:
        floor[0] = tv + _ramp1(tv, fx[0], fx[1], fx[2], fx[3])
        floor[1] = tv + _ramp1(tv, fx[4], fx[5], fx[6], fx[7])
        floor[2] = tv + _ramp1(tv, fx[8], fx[9], fx[10], fx[11])
        floor[3] = tv
        floor[4] = tv
        floor[5] = tv
    fmax = floor[0]
    for r in range(6):
        sp[r] = max(sp[r], floor[r])
        fmax = max(fmax, floor[r])
    for r in range(5):
        lim[r] = min(lim[r], sp[r])
    da = dist - v * la
    sp_a = 0.0
    if da > 0:
        _speeds_into(d, vg, nv, da, floor)  # floor is free now: reuse it as scratch
        sp_a = floor[_PERM]
    st[6] = min(st[6], max(sp_a, fmax) if kind == _K_EOA else max(sp_a, tv))
    if v > tv or kind == _K_EOA:
        d_ind = _interp1(v, vg, d[_IND], nv)
        d_pre = _interp1(v, vg, d[_PRE], nv)
        z = int(st[0])
        if dist <= d_ind or (st[7] == kind and st[8] == x):
            zk = RSM if kind == _K_EOA and sp[_PERM] <= fmax + 1e-9 else TSM
            if sp[_PERM] < st[1]:
                st[1], st[2], st[3], st[4], st[5] = sp[_PERM], x, tv, kind, x
            st[0] = max(z, zk) if z != PIM else zk
        elif dist <= d_pre and z == CSM:
            st[0] = PIM
            st[2], st[3] = x, tv


@njit(cache=True, error_model="numpy")
def _supervise_all(s, v, eoa, act, has_stop, stop_x, la, mb, mv, fixed, sx, sv, stab, sd, svg, snv,
                   ed, ev, env, erel, pd, pv, pnv, prel, tsm_kind, tsm_x, out, zone):  # pragma: no cover - compiled
    """Limits at the front of every train: out[i] = [mrsp, ebi, sbi, warning, permitted, indication, permitted
    ahead, target location, target speed]; ``zone`` and the TSM memory are updated in place."""
    n = s.shape[0]
    lim = np.empty(5)
    st = np.empty(9)
    sp = np.empty(6)
    floor = np.empty(6)
    for i in range(n):
        if not act[i]:
            for c in range(9):
                out[i, c] = np.inf
            zone[i] = CSM
            continue
        si, vi = s[i], v[i]
        fx = fixed[i]
        k = np.searchsorted(mb[i], si, side="right") - 1
        vm = mv[i, max(k, 0)]
        k = np.searchsorted(mb[i], si + vi * la, side="right") - 1
        ahead = mv[i, max(k, 0)]
        lim[0] = vm + _ramp1(vm, fx[0], fx[1], fx[2], fx[3])
        lim[1] = vm + _ramp1(vm, fx[4], fx[5], fx[6], fx[7])
        lim[2] = vm + _ramp1(vm, fx[8], fx[9], fx[10], fx[11])
        lim[3] = vm
        lim[4] = vm
        st[0], st[1], st[2], st[3], st[4], st[5], st[6] = CSM, np.inf, np.inf, np.inf, _K_NONE, 0.0, ahead
        st[7], st[8] = tsm_kind[i], tsm_x[i]
        for j in range(np.searchsorted(sx[i], si, side="right"), sx.shape[1]):
            x = sx[i, j]
            if not np.isfinite(x):
                break
            t = stab[i, j]
            if x - si - vi * la > sd[t, _PRE, snv[t] - 1]:
                break  # beyond every curve of its table (and so are the targets after it): not binding, no zone
            _target(_K_SR, x, sv[i, j], sd[t], svg[t], snv[t], 0.0, si, vi, la, fx, lim, st, sp, floor)
        e = eoa[i]
        if np.isfinite(e):
            if e <= si:  # at or past the EOA: permitted speed 0 (the trip is handled by the interventions)
                for c in range(5):
                    lim[c] = min(lim[c], 0.0)
                st[6] = 0.0
                st[0], st[2], st[3] = RSM, e, 0.0
            else:
                _target(_K_EOA, e, 0.0, ed[i], ev[i], env[i], erel[i], si, vi, la, fx, lim, st, sp, floor)
        if has_stop[i] and stop_x[i] > si:
            _target(_K_EOA, stop_x[i], 0.0, pd[i], pv[i], pnv[i], prel[i], si, vi, la, fx, lim, st, sp, floor)
        z = int(st[0])
        zone[i] = z
        if z == TSM or z == RSM:
            tsm_kind[i], tsm_x[i] = int(st[4]), st[5]
        else:
            tsm_kind[i], tsm_x[i] = _K_NONE, 0.0
        out[i, 0] = vm
        for c in range(5):
            out[i, 1 + c] = lim[c]
        out[i, 6] = st[6]
        out[i, 7], out[i, 8] = st[2], st[3]


@njit(cache=True, error_model="numpy")
def _supervision_step(s, v, eoa, nxt, act, emg, supervise_stops, stops, n_stops, la, mb, mv, fixed, sx, sv, stab, sd,
                      svg, snv, ed, ev, env, erel, pd, pv, pnv, prel, tsm_kind, tsm_x, sbc, eoa_trip, trip_tol,
                      eb_release_permitted, trip, old, zone_old, status_old):  # pragma: no cover - compiled
    """One supervision step of every train: limits, zones, interventions, statuses, and whether any trip,
    intervention, zone or status changed (then events are due)."""
    n = s.shape[0]
    has_stop = np.zeros(n, dtype=np.bool_)
    stop_x = np.full(n, np.inf)
    if supervise_stops:
        for i in range(n):
            if act[i] and nxt[i] < n_stops[i]:
                has_stop[i] = True
                stop_x[i] = stops[i, nxt[i]]
    lim = np.empty((n, 9))
    zone = np.empty(n, dtype=np.int64)
    _supervise_all(s, v, eoa, act, has_stop, stop_x, la, mb, mv, fixed, sx, sv, stab, sd, svg, snv, ed, ev, env, erel,
                   pd, pv, pnv, prel, tsm_kind, tsm_x, lim, zone)
    new = old.copy()
    status = np.empty(n, dtype=np.int64)
    reason = np.zeros(n, dtype=np.int64)
    trip_ev = np.zeros(n, dtype=np.bool_)
    _interventions(s, v, eoa, act, emg, lim, zone, sbc, eoa_trip, trip_tol, eb_release_permitted, trip, old, new,
                   reason, trip_ev, status)
    changed = False
    for i in range(n):
        if trip_ev[i] or new[i] != old[i] or zone[i] != zone_old[i] or status[i] != status_old[i]:
            changed = True
            break
    return lim, zone, new, status, reason, trip_ev, changed


@njit(cache=True, error_model="numpy")
def _interventions(s, v, eoa, act, emg, lim, zone, sbc, eoa_trip, trip_tol, eb_release_permitted, trip, old, new,
                   reason, trip_ev, status):  # pragma: no cover - compiled
    """Service/emergency interventions, their revocation and the statuses of every train (in place)."""
    for i in range(s.shape[0]):
        vi = v[i]
        ebi, sbi, warn, perm = lim[i, 1], lim[i, 2], lim[i, 3], lim[i, 4]
        if not act[i]:
            # outside ETCS: only an emergency brake already commanded stays until standstill
            new[i] = EMERGENCY_BRAKE if (old[i] == EMERGENCY_BRAKE and vi > 0) or emg[i] else NO_BRAKE
            if emg[i] and old[i] != EMERGENCY_BRAKE:
                reason[i] = _R_ESTOP
            if new[i] == NO_BRAKE:
                trip[i] = False
        else:
            trip_now = eoa_trip and s[i] > eoa[i] + trip_tol and vi > 0
            if trip_now and not trip[i]:
                trip[i] = True
                trip_ev[i] = True
            if emg[i] or trip[i] or vi > ebi + 1e-9:
                if old[i] != EMERGENCY_BRAKE:
                    reason[i] = _R_ESTOP if emg[i] else (_R_EOA if trip[i] else _R_EBI)
                new[i] = EMERGENCY_BRAKE
            elif old[i] == EMERGENCY_BRAKE:
                release = vi <= 1e-9 or (eb_release_permitted and vi <= perm)
                new[i] = NO_BRAKE if release else EMERGENCY_BRAKE
                if release:
                    trip[i] = False
            elif vi > sbi + 1e-9:
                new[i] = SERVICE_BRAKE if sbc[i] else EMERGENCY_BRAKE
                if old[i] != new[i]:
                    reason[i] = _R_SBI
            elif old[i] == SERVICE_BRAKE:
                new[i] = NO_BRAKE if vi <= perm else SERVICE_BRAKE
            if vi <= 1e-9 and new[i] == EMERGENCY_BRAKE and not emg[i] and not (vi > ebi):
                new[i] = NO_BRAKE  # at standstill the EB is revoked (3.13.10.2.x); a trip is reset by the release
                trip[i] = False
        if new[i] != NO_BRAKE:
            status[i] = INTERVENTION
        elif not act[i]:
            status[i] = NORMAL
        elif vi > warn + 1e-9:
            status[i] = WARNING
        elif vi > perm + 1e-9:
            status[i] = OVERSPEED
        elif zone[i] == TSM or zone[i] == RSM:
            status[i] = INDICATION
        else:
            status[i] = NORMAL

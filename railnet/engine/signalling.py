"""ETCS in the engine step: blocks and movement authorities, supervision, the driver, interventions.

Each step, before the forces are final: the block system gives every train its end of authority (EOA) and
supervised location, active constraints (red signals, temporary speed restrictions, emergency stops); the
supervisor computes the braking-curve limits and statuses; the driver follows the lower of the mission command and
the permitted speed; interventions override him (service: the vehicle's full service brake; emergency: pneumatic
only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railnet.driving.route import Route, limits_in_running_direction
from railnet.errors import InputError
from railnet.model.line import Topology
from railnet.model.signalling import ScenarioSignalling
from railnet.physics.resistance import G_MPS2
from railnet.physics.vehicle import VehicleParams
from railnet.signalling.blocks import BlockSystem
from railnet.signalling.driver_model import DriverModel, brake_commands
from railnet.signalling.frame import fixed_values, national_values, rfi_parameters
from railnet.signalling.inputs import (
    build_constraints,
    build_layouts,
    build_moving_block,
    driver_spec,
    supervision_config,
)
from railnet.signalling.subset026 import GradientProfile, SpeedSteps, TrainData
from railnet.signalling.supervision import SupervisedTrain, Supervisor

# ETCS train data not in the rolling-stock files (assumed, typical of passenger trains; see docs/signalling.md)
T_BRAKE_EMERGENCY_S = 3.0
T_BRAKE_SERVICE_S = 3.0


@dataclass
class SignalCommand:
    """Per train: acceleration command [m/s2], full service brake (NaN or SERVICE_BRAKE_REQUEST), emergency brake
    (bool)."""

    a_cmd_mps2: np.ndarray
    brake_request: np.ndarray
    emergency: np.ndarray
    changed: np.ndarray


def _gradients_in_s(topo: Topology, route: Route) -> GradientProfile:
    """The line's gradient profile in a route's running coordinate (per mille, positive uphill)."""
    x, g = topo.gradient_profile
    ends = np.concatenate([x[1:], [topo.length_m]])
    if route.direction > 0:
        starts = x - route.start_chainage_m
        vals = g * 1000.0
    else:
        starts = (route.start_chainage_m - ends)[::-1]
        vals = -(g * 1000.0)[::-1]
    keep = np.concatenate([[True], np.diff(starts) > 0])
    return GradientProfile(tuple(float(v) for v in starts[keep]), tuple(float(v) for v in vals[keep]))


def train_data(q: VehicleParams, service_brake_command: bool = True) -> TrainData:
    """ETCS gamma-model train data of a vehicle: emergency brake = its pneumatic brake alone (adhesion-limited at
    the TSI braking adhesion), service brake = its service deceleration; its brake percentage where known (the RFI
    national models need it)."""
    eb_n = min(q.pneumatic_max_n, q.tsi_braking_mu * q.mass_kg * G_MPS2)
    return TrainData(max_speed_mps=q.max_speed_mps, length_m=q.length_m,
                     emergency_decel=SpeedSteps.constant(eb_n / q.inertial_mass_kg),
                     t_brake_emergency_s=T_BRAKE_EMERGENCY_S,
                     service_decel=SpeedSteps.constant(q.service_deceleration_mps2),
                     t_brake_service_s=T_BRAKE_SERVICE_S, service_brake_command=service_brake_command,
                     brake_percentage=q.braked_mass_percent)


class SignallingControl:
    """Blocks, supervision and drivers of all trains of a run."""

    def __init__(self, topo: Topology, routes: list[Route], vehicles: list[VehicleParams], ids: list[str],
                 spec: ScenarioSignalling, file: str = "<scenario>"):
        sig = topo.line.signalling
        self.ids = list(ids)
        self.tracks = [r.track for r in routes]
        self.length_m = np.array([q.length_m for q in vehicles])
        self.eb_decel = np.array([train_data(q).emergency_decel.values[0] for q in vehicles])
        self.blocks = None
        if sig is not None and sig.tracks:
            self.blocks = BlockSystem(build_layouts(sig, topo.line.length_km), build_moving_block(sig),
                                      build_constraints(spec))
        nat = national_values(sig.national_values) if sig is not None else None
        fix = fixed_values(sig.ceiling, sig.national_values) if sig is not None else None
        model = spec.national_model or (sig.national_model if sig is not None else "subset026")
        if model != "subset026":
            missing = [i for i, q in zip(ids, vehicles, strict=True) if q.braked_mass_percent is None]
            if missing:
                raise InputError.single(file, "signalling.national_model",
                                        f"{model} needs the braked mass percentage of every vehicle "
                                        f"(rolling stock field braked_mass_percent); missing for runs {missing}")
        trains = []
        try:
            for r, q in zip(routes, vehicles, strict=True):
                lo, hi, v = limits_in_running_direction(topo, r.track, r.direction, r.start_chainage_m)
                v = np.minimum(v, q.max_speed_mps)
                kw = {} if nat is None else {"national": nat, "fixed": fix}
                if model != "subset026":
                    kw["national_model"] = model
                    if sig is not None:
                        kw["rfi"] = rfi_parameters(sig.rfi)
                        kw["rfi_ep"] = sig.rfi.ep
                trains.append(SupervisedTrain(train_data(q, spec.service_brake_command), lo, hi, v,
                                              stops_s_m=np.asarray(r.stop_s_m), gradients=_gradients_in_s(topo, r),
                                              **kw))
            self.sup = Supervisor(trains, ids, supervision_config(spec.supervision))
            self.drv = DriverModel([driver_spec(spec.driver, i, q.service_deceleration_mps2)
                                    for i, q in zip(ids, vehicles, strict=True)])
        except ValueError as exc:
            raise InputError.single(file, "signalling", str(exc)) from None
        self.last: SignalCommand | None = None
        # station interlocking (railnet.stations.engine_hook): callable (t_s, s_m, v_mps, on_track) -> (eoa, svl)
        # in each train's running coordinate [m] (inf: no limit); entry_gate(i, t_s) -> whether train i may enter
        self.authority = None
        self.entry_gate = None
        # with the hooks: hold() -> the authorities of the last call and when they expire
        # (railnet.signalling.authority.AuthorityHold), or None while the interlocking must run in Python
        self.hold = None
        self._tsr_version = -1
        self._off = np.array([r.direction * r.start_chainage_m for r in routes], dtype=float)  # u - s per train

    def apply(self, t_s: float, s_m: np.ndarray, v_mps: np.ndarray, head_m: np.ndarray, direction: np.ndarray,
              present: np.ndarray, on_track: np.ndarray, next_stop: np.ndarray, a_mission: np.ndarray, dt_s: float
              ) -> SignalCommand:
        """Supervise and drive every train for the step starting at ``t_s``.

        ``present``: trains being driven (supervised); ``on_track``: every train occupying track (dwelling too).
        """
        n = len(s_m)
        if self.blocks is None:
            eoa = svl = np.full(n, np.inf)
            etcs, emergency, info = np.ones(n, dtype=bool), np.zeros(n, dtype=bool), None
        else:
            st = self.blocks.update(t_s, self.ids, self.tracks, direction, head_m, self.length_m, v_mps,
                                    self.eb_decel, on_track)
            eoa = np.where(present, s_m + st.eoa_ahead_m, np.inf)
            svl = np.where(present, s_m + st.svl_ahead_m, np.inf)
            etcs, emergency, info = st.etcs, st.emergency, st.info_ahead_m
            if st.tsr_version != self._tsr_version:  # only when the active restrictions change
                self._tsr_version = st.tsr_version
                for i in range(n):
                    off = self._off[i]
                    self.sup.set_speed_restrictions(i, [(a - off, b - off, v) for a, b, v in st.speed_restrictions[i]],
                                                    pack=False)
                self.sup.repack()
        if self.authority is not None:  # red start signals of routes not yet locked
            a_eoa, a_svl = self.authority(t_s, s_m, v_mps, on_track)
            eoa, svl = np.minimum(eoa, np.where(present, a_eoa, np.inf)), np.minimum(svl, np.where(present, a_svl,
                                                                                                    np.inf))
        state = self.sup.update(t_s, s_m, v_mps, eoa, svl, next_stop, active=etcs & present,
                                emergency=emergency & present, lookahead_s=dt_s, report_position_m=head_m)
        drv = self.drv.command(t_s, s_m, v_mps, a_mission, dt_s, state, eoa, info)
        a, req, emg = brake_commands(drv.a_cmd_mps2, state)
        changed = present & ((a < a_mission - 1e-9) | ~np.isnan(req) | emg)
        self.last = SignalCommand(a, req, emg, changed)
        return self.last

    def events(self) -> list[tuple[float, str, str, float, float, str]]:
        """(t_s, train_id, event, position_m, speed_mps, detail) of supervision and block events."""
        out = [(e.t_s, e.train_id, e.event, e.position_m, e.speed_mps, f"{e.curve} {e.detail}".strip())
               for e in self.sup.events]
        if self.blocks is not None:
            for e in self.blocks.events:  # aspects name the signal, SPADs and emergency stops the train
                who = e.subject if e.subject in self.ids else ""
                out.append((e.t_s, who, f"signal_{e.event}", e.position_m, float("nan"),
                            f"{e.subject} {e.detail}".strip()))
        return out

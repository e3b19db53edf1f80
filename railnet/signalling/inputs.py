"""The signalling input model (:mod:`railnet.model.signalling`, file units km and km/h) as the SI objects of this
package: block layouts per track, the moving block, injected constraints, supervision and driver settings."""

from __future__ import annotations

from railnet.model.signalling import (
    DriverOptions,
    RedSignalSpec,
    ScenarioSignalling,
    Signalling,
    SpeedRestrictionSpec,
    SupervisionSpec,
)
from railnet.signalling.blocks import EmergencyStop, MovingBlock, RedSignal, Section, SpeedRestriction, TrackLayout
from railnet.signalling.driver_model import DriverSpec
from railnet.signalling.supervision import SupervisionConfig
from railnet.units import KMH


def build_layouts(sig: Signalling, length_km: float) -> list[TrackLayout]:
    """SI track layouts of every track entry (chainage in m)."""
    out = []
    for t in sig.tracks:
        sigs = t.signal_list()
        out.append(TrackLayout(
            track=t.track, direction=1 if t.direction == "increasing" else -1,
            signal_ids=tuple(i for i, _ in sigs), signal_m=tuple(km * 1000.0 for _, km in sigs),
            start_m=0.0, end_m=length_km * 1000.0,
            sections=tuple(Section(s.from_km * 1000.0, s.to_km * 1000.0, s.system) for s in t.sections),
            track_circuit_m=tuple(km * 1000.0 for km in t.track_circuits_km),
            overlap_m=t.overlap_m, sighting_m=t.sighting_m))
    return out


def build_moving_block(sig: Signalling) -> MovingBlock:
    return MovingBlock(sig.moving_block.wall, sig.moving_block.margin_m)


def supervision_config(spec: SupervisionSpec) -> SupervisionConfig:
    """SI supervision settings of a scenario's ``signalling.supervision``."""
    return SupervisionConfig(
        eb_release=spec.eb_release,
        release_speed_mps=None if spec.release_speed_kmh is None else spec.release_speed_kmh * KMH,
        max_release_speed_mps=spec.max_release_speed_kmh * KMH, supervise_stops=spec.supervise_stops,
        stop_overrun_m=spec.stop_overrun_m, ebd_foot=spec.ebd_foot)


def driver_spec(opts: DriverOptions, run_id: str, service_deceleration_mps2: float = 0.5) -> DriverSpec:
    """The driver of run ``run_id``; ``service_deceleration_mps2`` is his vehicle's (the default braking)."""
    d = opts.stop_deceleration_mps2 if opts.stop_deceleration_mps2 is not None else service_deceleration_mps2
    return DriverSpec(reaction_s=opts.reaction_s, late=opts.late or run_id in opts.late_trains,
                      stop_deceleration_mps2=d, margin_mps=opts.margin_kmh * KMH, stop_margin_m=opts.stop_margin_m,
                      release_margin_mps=opts.release_margin_kmh * KMH, traction_ramp_mps3=opts.traction_ramp_mps3)


def build_constraints(sc: ScenarioSignalling) -> list[RedSignal | SpeedRestriction | EmergencyStop]:
    """SI constraint objects (chainage in m, speeds in m/s)."""
    out: list[RedSignal | SpeedRestriction | EmergencyStop] = []
    for c in sc.constraints:
        if isinstance(c, RedSignalSpec):
            out.append(RedSignal(c.signal, c.from_s, c.until))
        elif isinstance(c, SpeedRestrictionSpec):
            d = None if c.direction == "both" else (1 if c.direction == "increasing" else -1)
            out.append(SpeedRestriction(c.track, c.from_km * 1000.0, c.to_km * 1000.0, c.speed_kmh * KMH, c.from_s,
                                        c.until, d))
        else:
            out.append(EmergencyStop(c.from_s, c.until, c.track, None if c.km is None else c.km * 1000.0,
                                     None if c.trains is None else tuple(c.trains)))
    return out

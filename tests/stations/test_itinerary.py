"""Itineraries compiled to the 1-D Route: running coordinate, (section, offset) map, limits with diverging
switches, gradients; and a run of the unchanged engine on the virtual line."""

from __future__ import annotations

import numpy as np
import pytest

from railnet.engine.core import Engine, EngineConfig
from railnet.io.loader import load_vehicle
from railnet.model.base import validate
from railnet.model.line import Line, Topology
from railnet.model.stationgraph import PathError
from railnet.paths import rollingstock_dir
from railnet.physics.vehicle import VehicleParams
from railnet.stations.itinerary import ItineraryStop, compile_itinerary
from railnet.stations.virtual import virtual_line
from railnet.units import KMH

from .helpers import line_with


@pytest.fixture(scope="module")
def g():
    return Topology(validate(Line, line_with(), "t.yaml"), "t.yaml").station_graph


def test_coordinate_and_locate(g):
    steps = g.path_by_sections(["B", "P2", "A"])
    it = compile_itinerary(g, steps, [ItineraryStop("2", dwell_s=60.0)], train_length_m=200.0, vmax_mps=50.0)
    assert it.length_m == pytest.approx(1400.0)
    assert list(it.piece_s0_m) == [0.0, 500.0, 900.0]
    assert it.locate(0.0) == ("B", 500.0)         # entering B at its end, running down
    assert it.locate(620.0) == ("P2", 280.0)
    assert it.locate(1399.0) == ("A", 1.0)
    assert it.electrical_section(700.0) == "S2"
    # platform 2 running down: default stopping point 10 m beyond the platform's start (20 m) -> offset 30
    assert it.route.stop_s_m[0] == pytest.approx(500.0 + (400.0 - 30.0))
    assert it.route.stop_names == ["2", "A:exit"]


def test_limits_and_gradient(g):
    steps = g.path_by_sections(["A", "P1", "B"])  # straight through: no diverging limit
    it = compile_itinerary(g, steps, [], train_length_m=100.0, vmax_mps=60.0)
    r = it.route
    assert r.mrsp_at(10.0) == pytest.approx(100 * KMH)
    assert r.mrsp_at(550.0) == pytest.approx(80 * KMH)  # P1's 80 km/h from 500 m, held 100 m after (tail)
    assert r.mrsp_at(950.0) == pytest.approx(80 * KMH)
    assert r.mrsp_at(1050.0) == pytest.approx(100 * KMH)
    # P1 rises 2 per mille running up: +0.8 m over its 400 m
    assert np.interp(900.0, it.elev_s_m, it.elev_z_m) == pytest.approx(0.8)
    back = compile_itinerary(g, g.path_by_sections(["B", "P1", "A"]), [], 100.0, 60.0)
    assert np.interp(900.0, back.elev_s_m, back.elev_z_m) == pytest.approx(-0.8)
    dv = compile_itinerary(g, g.path_by_sections(["A", "P2", "B"]), [], 100.0, 60.0).route
    # diverging at W1 (s 500) and E1 (s 900): 30 km/h over 40 m each side, then the tail (100 m)
    assert dv.mrsp_at(470.0) == pytest.approx(30 * KMH) and dv.mrsp_at(630.0) == pytest.approx(30 * KMH)
    assert dv.mrsp_at(700.0) == pytest.approx(60 * KMH)
    assert dv.mrsp_at(1030.0) == pytest.approx(30 * KMH) and dv.mrsp_at(1050.0) == pytest.approx(100 * KMH)


def test_platform_errors(g):
    steps = g.path_by_sections(["A", "P1", "B"])
    with pytest.raises(PathError) as e:
        compile_itinerary(g, steps, [ItineraryStop("2")], 100.0, 60.0)
    assert e.value.index == 0 and "not on the itinerary" in str(e.value)
    with pytest.raises(PathError):
        compile_itinerary(g, steps, [], 100.0, 60.0, start_platform="2")


def test_engine_runs_the_itinerary(g):
    veh = VehicleParams.from_model(load_vehicle(rollingstock_dir() / "e464_5vivalto.yaml"), "3kV_DC")
    its = [compile_itinerary(g, g.path_by_sections(["B", "P2", "A"]), [ItineraryStop("2", 30.0)], veh.length_m,
                             veh.max_speed_mps),
           compile_itinerary(g, g.path_by_sections(["P1", "B"]), [], veh.length_m, veh.max_speed_mps,
                             start_platform="1")]
    vl = virtual_line(its)
    out = Engine(vl.topology, [veh, veh], vl.routes, [0.0, 10.0], ["a", "b"],
                 EngineConfig(dt_s=0.5, supply="ideal")).run()
    assert np.all(np.isfinite(out.arrival_s))
    tr = out.trains.read()
    a = tr[tr.train_id == "a"]
    s = a.position_m.to_numpy() - vl.offsets_m[0]
    # at most the diverging speed (+ the driver's tolerance) over the switch zones
    zone = ((s > 500 - 40) & (s < 500 + 40 + veh.length_m)) | ((s > 900 - 40) & (s < 900 + 40 + veh.length_m))
    assert a.speed_mps.to_numpy()[zone].max() <= 30 * KMH + 0.5
    stop = [x for x in out.stop_times[0] if x[0] == "2"]
    assert stop, out.stop_times[0]
    sec, off = vl.locate(0, float(a.position_m.to_numpy()[np.argmin(np.abs(a.t_s.to_numpy() - stop[0][1]))]))
    assert sec == "P2" and off == pytest.approx(30.0, abs=1.0)


def test_line_prefix_profiles():
    """A run from km 6 of the Direttissima's track 2 to the station boundary at km 0: the line's limits and
    elevation in the running coordinate, then the graph from s = 6000 m."""
    from railnet.io.loader import load_topology
    from railnet.paths import topologies_dir
    from railnet.stations.itinerary import line_prefix

    t = load_topology(topologies_dir() / "firenze_station.yaml")
    g = t.station_graph
    pre = line_prefix(t, "2", 6.0, 0.0)
    assert pre.length_m == 6000.0 and pre.sign == -1.0
    xs, zs = t.elevation_profile
    assert pre.elev_z_m[-1] == pytest.approx(np.interp(0.0, xs, zs) - np.interp(6000.0, xs, zs))
    it = compile_itinerary(g, g.path_by_signals(["EE", "X3W"]), [], 200.0, 40.0, end_platform="3", prefix=pre)
    assert it.piece_s0_m[0] == 6000.0 and it.route.length_m == pytest.approx(6000.0 + compile_itinerary(
        g, g.path_by_signals(["EE", "X3W"]), [], 200.0, 40.0, end_platform="3").route.length_m)
    x, v = t.speed_limit_profile("2")
    for s_m in (500.0, 3000.0, 5500.0):  # the route's limit there is the line's at that km (train length aside)
        k = np.searchsorted(it.route.mrsp_s_m, s_m, side="right") - 1
        line_v = v[np.searchsorted(x, 6000.0 - s_m, side="right") - 1]
        assert it.route.mrsp_v_mps[k] <= min(line_v, 40.0) + 1e-9

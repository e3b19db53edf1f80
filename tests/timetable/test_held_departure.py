"""A train held at its start (the train before it still occupies it) plans its first section for the time left
from its actual departure, as it does at every later stop."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from tt_helpers import service, tt  # noqa: F401

from railnet import load_scenario
from railnet.driving.coasting import section_entries
from railnet.engine.core import Engine, EngineConfig
from railnet.engine.planning import plan_routes
from railnet.model.timetable import parse_clock

sys.path.insert(0, str(Path(__file__).parents[1] / "engine"))
from test_signalling_engine import signalled_line  # noqa: E402

T7 = parse_clock("07:00")
T_MIN_S = 1054.0  # the simple vehicle A -> C at minimum time on the signalled level line (160 km/h)


def test_a_held_first_departure_is_retimed(tt):  # noqa: F811
    # S2 is due 5 s after S1 from the same platform: it is held until S1 has cleared its start
    arrive = float(T7 + 5.0 + np.ceil(1.10 * T_MIN_S))
    services = [service("S1", stops=[{"stop": "A", "departure": "07:00"}, {"stop": "C", "arrival": "07:01"}]),
                service("S2", stops=[{"stop": "A", "departure": T7 + 5.0}, {"stop": "C", "arrival": arrive}])]
    path = tt.scenario({"services": services}, signalling={"enabled": True})
    tt.write("line.yaml", signalled_line())
    scn = load_scenario(path)
    routes = plan_routes(scn, 1.0)
    planned = (routes[1].coast_s_m[0], routes[1].mrsp_v_mps.copy())
    eng = Engine(scn.topology, [scn.vehicles["v"]] * 2, routes, [r.depart_s for r in scn.spec.runs], ["S1", "S2"],
                 EngineConfig(dt_s=1.0, signalling=scn.spec.signalling, source=scn.source))
    out = eng.run()
    held = [e.t_s for e in out.events if e.train_id == "S2" and e.event == "departure_held"]
    dep = [e.t_s for e in out.events if e.train_id == "S2" and e.event == "depart"]
    assert held == [T7 + 5.0] and dep[0] > T7 + 5.0 + 10.0  # held for a while
    x, cap = routes[1].coast_tables[0].for_time(arrive - dep[0])  # the plan for the time actually left
    idx = section_entries(routes[1].mrsp_s_m, routes[1].stop_s_m, 0)
    assert eng.pack.coast_s[1, 0] == x
    assert np.array_equal(eng.pack.mrsp_v[1, idx], np.minimum(routes[1].line_mrsp_v_mps[idx], cap))
    # the plan made for the scheduled departure would spend more of the supplement than is left
    assert x > planned[0] or np.any(eng.pack.mrsp_v[1, idx] > planned[1][idx])
    assert np.isfinite(out.arrival_s).all()

"""Section plans made once per distinct section (in a run and, on disk, across runs), keyed by their content."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from tt_helpers import service, tt  # noqa: F401

from railnet import load_scenario
from railnet.driving.plan_cache import PlanCache, content_digest
from railnet.engine.planning import Planner, plan_routes


def _routes_equal(a, b) -> bool:
    for x, y in zip(a, b, strict=True):
        if not (np.array_equal(x.coast_s_m, y.coast_s_m) and np.array_equal(x.mrsp_v_mps, y.mrsp_v_mps)):
            return False
        for p, q in zip(x.coast_tables, y.coast_tables, strict=True):
            if not all(np.array_equal(getattr(p, f), getattr(q, f)) for f in ("time_s", "coast_s_m", "cap_mps",
                                                                               "family")):
                return False
    return True


def test_content_digest_is_exact():
    a = np.array([1.0, 2.0])
    assert content_digest("x", a, 1.5) == content_digest("x", a.copy(), 1.5)
    assert content_digest("x", a, 1.5) != content_digest("x", a, np.nextafter(1.5, 2.0))  # no rounding
    assert content_digest("x", a) != content_digest("x", a.astype(np.float32))
    assert content_digest(np.inf) != content_digest(-np.inf) != content_digest(np.nan)
    assert content_digest([1, 2]) != content_digest([[1, 2]])
    with pytest.raises(TypeError):
        content_digest(object())


def test_each_distinct_section_is_planned_once_and_read_back_from_disk(tt, tmp_path):  # noqa: F811
    # S1, S2 and S3 share both sections and their times (only the clock differs); S4 gives B -> C 20 s more
    stops = lambda dep, arr_c: [{"stop": "A", "departure": dep},  # noqa: E731
                                {"stop": "B", "arrival": f"{dep[:2]}:07", "departure": f"{dep[:2]}:08"},
                                {"stop": "C", "arrival": arr_c}]
    services = [service("S1", stops=stops("07:00", "07:16:30")), service("S2", stops=stops("08:00", "08:16:30")),
                service("S3", stops=stops("09:00", "09:16:30")), service("S4", stops=stops("10:00", "10:16:50"))]
    scn = load_scenario(tt.scenario({"services": services}))
    cold = Planner(scn, 1.0, PlanCache(tmp_path / "plans"))
    first = plan_routes(scn, 1.0, cold)
    assert cold.cache.made == 3  # A -> B, B -> C, B -> C with 20 s more
    assert cold.cache.hits_memory == 5
    runs = cold.section_runs()
    assert runs > 3  # each plan runs its section several times (minimum time, coasting points, root finding)
    # memory only: the same routes, planned the same way
    fresh = Planner(scn, 1.0, PlanCache())
    assert _routes_equal(first, plan_routes(scn, 1.0, fresh)) and fresh.section_runs() == runs
    # a second run on this machine reads every plan back, runs no section and gets the same routes bit for bit
    warm = Planner(scn, 1.0, PlanCache(tmp_path / "plans"))
    again = plan_routes(scn, 1.0, warm)
    assert warm.cache.hits_disk == 3 and warm.cache.made == 0 and warm.section_runs() == 0
    assert _routes_equal(first, again)
    # plain arrays on disk (no pickle); a damaged file is planned again, not trusted
    files = sorted((tmp_path / "plans").glob("??/*.npz"))
    assert len(files) == 3
    files[0].write_bytes(b"not a plan")
    mended = Planner(scn, 1.0, PlanCache(tmp_path / "plans"))
    assert _routes_equal(first, plan_routes(scn, 1.0, mended))
    assert mended.cache.made == 1 and mended.cache.hits_disk == 2


def test_a_different_time_step_or_vehicle_is_a_different_plan(tt, tmp_path):  # noqa: F811
    scn = load_scenario(tt.scenario({"services": [service()]}))
    cache = PlanCache(tmp_path / "plans")
    plan_routes(scn, 1.0, Planner(scn, 1.0, cache))
    made = cache.made
    plan_routes(scn, 0.5, Planner(scn, 0.5, cache))
    assert cache.made == 2 * made
    heavier = replace(scn, vehicles={"v": replace(scn.vehicles["v"], mass_kg=scn.vehicles["v"].mass_kg * 1.01)})
    plan_routes(heavier, 1.0, Planner(heavier, 1.0, cache))
    assert cache.made == 3 * made

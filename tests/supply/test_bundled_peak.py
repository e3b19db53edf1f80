"""The bundled peak with the bundled (estimated) ratings: the adequacy report holds every substation, within its
duty class with both groups; with one group out at SSE01 the substation overloads and the findings say where."""

from __future__ import annotations

import pytest

from railnet.paths import timetables_dir
from railnet.studies.supply import supply_case


@pytest.mark.slow
def test_bundled_peak_adequacy_and_one_group_out():
    scn = str(timetables_dir() / "direttissima_peak.yaml")
    base = supply_case({"scenario": scn, "outage": None, "groups_out": []})
    subs = base["substations"]
    assert len(subs) == 18 and all(f["rated_power_w"] == 10.8e6 for f in subs.values())
    assert all(f["adequate"] for f in subs.values())
    assert base["conductors"]["rated_segments"] > 0 and base["protection"]["sections"]
    assert any("no-load voltage 3700 V is above Umax1" in x for x in base["supply_adequacy"]["findings"])
    one = supply_case({"scenario": scn, "outage": None, "groups_out": ["SSE01"]})
    f = one["substations"]["SSE01"]
    assert f["rated_power_w"] == 5.4e6 and f["groups_in_service"] == 1
    assert not f["adequate"] and f["thermal_limit_s"] > 0
    assert any(x.startswith("SSE01 (km 4.5) overloads") for x in one["supply_adequacy"]["findings"])

"""A tiny line for the outage, contingency, storage-optimiser and compiled-loop tests: 30 km, three substations,
two ETR 1000 crossing."""

from __future__ import annotations

import yaml

LINE = {
    "name": "tiny", "length_km": 30.0, "tracks": [{"id": "1"}, {"id": "2", "direction": "decreasing"}],
    "electrical": {"contact_line_ohm_per_km": 0.05, "paralleling_posts": [{"km": 6.0}, {"km": 18.0}],
                   "substations": [{"id": s, "km": km, "voltage_v": 3700, "resistance_ohm": 0.09}
                                   for s, km in (("SA", 0.0), ("SB", 12.0), ("SC", 24.0))]},
}


def scenario(tmp, outages=None, name="scn.yaml") -> str:
    """Two ETR 1000 (9.8 MW) in opposite directions on a 30 km line with three substations, 1 s steps."""
    (tmp / "line.yaml").write_text(yaml.safe_dump(LINE))
    scn = {"name": "tiny", "topology": "line.yaml", "dt_s": 1.0,
           "vehicles": {"t": {"file": "etr1000", "traction_power_kw": 9800}},
           "runs": [{"id": "A", "vehicle": "t", "track": "1",
                     "profile": {"kind": "mission", "start_km": 1.0, "target_speed_kmh": 200, "brake_at_km": 20.0,
                                 "respect_speed_limits": False}},
                    {"id": "B", "vehicle": "t", "track": "2", "depart_s": 30,
                     "profile": {"kind": "mission", "start_km": 29.0, "direction": "decreasing",
                                 "target_speed_kmh": 200, "brake_at_km": 10.0, "respect_speed_limits": False}}]}
    if outages is not None:
        scn["outages"] = outages
    (tmp / name).write_text(yaml.safe_dump(scn))
    return str(tmp / name)

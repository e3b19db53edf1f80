"""A 20 km single-track line fed at both ends with a rail resistance and rail-to-earth leakage (the rail-potential
model's test line, railnet.power.rail)."""

from __future__ import annotations

RAIL_LINE = {"name": "rail", "length_km": 20.0, "tracks": [{"id": "1"}],
             "stations": [{"name": "A", "km": 1.0}, {"name": "B", "km": 19.0}],
             "electrical": {"contact_line_ohm_per_km": 0.03, "rail_ohm_per_km": 0.02,
                            "rail_earth_siemens_per_km": 0.5, "negative_earth_ohm": 0.5,
                            "substations": [{"id": "S1", "km": 0.0, "voltage_v": 3600, "resistance_ohm": 0.1},
                                            {"id": "S2", "km": 20.0, "voltage_v": 3600, "resistance_ohm": 0.1}]}}

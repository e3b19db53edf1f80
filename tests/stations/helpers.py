"""A small two-platform through station (dicts as in a topology file) for the station tests."""

from __future__ import annotations

import copy

LINE = {"name": "test line", "length_km": 20.0,
        "tracks": [{"id": "1", "direction": "increasing"}, {"id": "2", "direction": "decreasing"}],
        "stations": [{"name": "Far", "km": 20.0}]}

# west boundary - A - W1 - {P1 straight, P2 diverging} - E1 - B - east boundary (joined to the line at km 0)
GRAPH = {
    "sections": [
        {"id": "A", "length_m": 500, "speed_limit_kmh": 100, "electrical_section": "W"},
        {"id": "P1", "length_m": 400, "speed_limit_kmh": 80, "gradient_permille": 2.0, "electrical_section": "S1",
         "curves": [{"from_m": 100, "to_m": 200, "radius_m": 800}]},
        {"id": "P2", "length_m": 400, "speed_limit_kmh": 60, "electrical_section": "S2"},
        {"id": "B", "length_m": 500, "speed_limit_kmh": 100, "electrical_section": "E"},
    ],
    "switches": [
        {"id": "W1", "stem": "A:end", "straight": "P1:start", "diverging": "P2:start", "diverging_speed_kmh": 30},
        {"id": "E1", "stem": "B:start", "straight": "P1:end", "diverging": "P2:end", "diverging_speed_kmh": 30},
    ],
    "buffer_stops": [{"id": "BW", "port": "A:start"}],
    "boundaries": [{"id": "East", "port": "B:end", "track": "1", "km": 0.0, "line_towards": "increasing"}],
    "signals": [
        {"id": "SA", "section": "A", "offset_m": 450, "direction": "up", "kind": "main"},
        {"id": "X1", "section": "P1", "offset_m": 390, "direction": "up", "kind": "exit"},
        {"id": "X2", "section": "P2", "offset_m": 390, "direction": "up", "kind": "exit"},
        {"id": "Y1", "section": "P1", "offset_m": 10, "direction": "down", "kind": "exit"},
        {"id": "Y2", "section": "P2", "offset_m": 10, "direction": "down", "kind": "exit"},
        {"id": "SB", "section": "B", "offset_m": 50, "direction": "down", "kind": "main"},
        {"id": "BB", "section": "B", "offset_m": 480, "direction": "up", "kind": "block"},
    ],
    "platforms": [{"id": "1", "section": "P1", "from_m": 20, "to_m": 380},
                  {"id": "2", "section": "P2", "from_m": 20, "to_m": 380, "stop_up_m": 350}],
}


def line_with(graph: dict | None = None) -> dict:
    """The test line with the station graph (a deep copy, free to edit)."""
    d = copy.deepcopy(LINE)
    d["track_graph"] = copy.deepcopy(GRAPH if graph is None else graph)
    return d

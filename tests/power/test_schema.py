"""The electrical block of a topology file: accepted forms and errors naming the field."""

from __future__ import annotations

import pytest
import yaml

from railnet.errors import InputError
from railnet.model.base import validate
from railnet.model.line import Line, Topology
from railnet.power import build_graph, solve_snapshot

MINIMAL = """
name: test-span
tracks: [{id: "1"}, {id: "2"}]
length_km: 20.0
electrical:
  contact_line_ohm_per_km: 0.045
  substations:
    - {id: SS1, km: 0.0,  voltage_v: 3650, resistance_ohm: 0.1, reversible: false, tracks: ["1", "2"]}
    - {id: SS2, km: 20.0, voltage_v: 3650, resistance_ohm: 0.1, reversible: false, tracks: ["1", "2"]}
  paralleling_posts:
    - {km: 10.0, resistance_ohm: 0.001, tracks: ["1", "2"]}
"""


def _line(text: str) -> Line:
    return validate(Line, yaml.safe_load(text), "span.yaml")


def test_minimal_form_accepted_and_graph():
    line = _line(MINIMAL)
    el = line.electrical
    assert el is not None and el.substations[1].km == 20.0 and el.substations[0].return_efficiency == 1.0
    assert el.substations[0].max_power_w is None
    g = build_graph(Topology(line, "span.yaml"))
    kinds = sorted({d["kind"] for _, _, d in g.edges(data=True)})
    assert kinds == ["bond", "busbar_connection", "contact_line"]
    assert g.nodes[("substation", "SS1")]["voltage_v"] == 3650
    # two tracks x (0, 10, 20 km) line nodes, two busbars, one post
    assert sum(1 for _, d in g.nodes(data=True) if d["kind"] == "line") == 6
    total = sum(d["resistance_ohm"] for _, _, d in g.edges(data=True) if d["kind"] == "contact_line")
    assert total == pytest.approx(2 * 20 * 0.045)


def test_topology_graph():
    from railnet.power.network import build_graph

    assert build_graph(Topology(_line(MINIMAL), "span.yaml")).number_of_nodes() == 9


def test_full_schema_station_area():
    text = MINIMAL.replace("tracks: [{id: \"1\"}, {id: \"2\"}]", "tracks: [{id: \"1\"}, {id: \"2\"}, {id: \"3\"}]")
    text += """
  rail_ohm_per_km: 0.01
  tracks:
    "3": {from_km: 4.0, to_km: 6.0, contact_line_ohm_per_km: 0.08}
  switches:
    - {km: 4.0, tracks: ["1", "3"]}
    - {km: 6.0, tracks: ["3", "1"], resistance_ohm: 0.0001}
  section_insulators:
    - {track: "2", km: 5.0}
    - {track: "1", km: 15.0, length_m: 40}
  feeders:
    - {substation: SS1, track: "2", km: 3.0, resistance_ohm: 0.02}
    - {from_track: "1", from_km: 12.0, track: "2", km: 12.0, resistance_ohm: 0.01}
  substations:
    - {id: SS1, km: 0.0,  voltage_v: 3650, resistance_ohm: 0.1, reversible: true, return_efficiency: 0.95,
       max_power_w: 6.0e6, max_current_a: 3000}
    - {id: SS2, km: 20.0, voltage_v: 3650, resistance_ohm: 0.1}
"""
    text = text.replace("""  substations:
    - {id: SS1, km: 0.0,  voltage_v: 3650, resistance_ohm: 0.1, reversible: false, tracks: ["1", "2"]}
    - {id: SS2, km: 20.0, voltage_v: 3650, resistance_ohm: 0.1, reversible: false, tracks: ["1", "2"]}
""", "", 1)
    t = Topology(_line(text), "area.yaml")
    g = build_graph(t)
    assert ("line", "2", 5000.0, -1) in g and ("line", "2", 5000.0, 1) in g
    assert not g.has_edge(("line", "2", 5000.0, -1), ("line", "2", 5000.0, 1))
    assert ("line", "1", 14980.0, -1) in g and ("line", "1", 15020.0, 1) in g
    seg3 = [d for _, _, d in g.edges(data=True) if d["kind"] == "contact_line" and d["track"] == "3"]
    assert sum(d["resistance_ohm"] for d in seg3) == pytest.approx(2.0 * 0.09)  # (0.08 + 0.01) ohm/km
    import pandas as pd

    snap = solve_snapshot(t, pd.DataFrame({"track": ["3", "1", "2"], "position_m": [5000.0, 15000.0, 5000.0],
                                           "power_w": [2e6, 2e6, 1e6]}))
    assert snap.converged
    assert not snap.loads["connected"].iloc[1]  # inside the neutral section
    assert snap.loads["curtailed_w"].iloc[1] == 2e6
    assert snap.loads["connected"].iloc[0] and snap.loads["connected"].iloc[2]


@pytest.mark.parametrize(("edit", "path", "needle"), [
    (("substations", 1, "km", -1.5), "electrical.substations[1].km", "must be within [0, 10000] km, got -1.5"),
    (("substations", 0, "resistance_ohm", 0), "electrical.substations[0].resistance_ohm",
         "must be within (0, 1000] ohm"),
    (("substations", 0, "return_efficiency", 1.5), "electrical.substations[0].return_efficiency", "(0, 1]"),
    (("paralleling_posts", 0, "resistance_ohm", -1), "electrical.paralleling_posts[0].resistance_ohm",
         "[0, 1000] ohm"),
    (("substations", 0, "colour", "red"), "electrical.substations[0].colour", "unknown field"),
])
def test_field_errors(edit, path, needle):
    data = yaml.safe_load(MINIMAL)
    coll, i, key, val = edit
    data["electrical"][coll][i][key] = val
    with pytest.raises(InputError) as ei:
        validate(Line, data, "span.yaml")
    msgs = [str(p) for p in ei.value.problems]
    assert any(p.path == path and needle in p.message for p in ei.value.problems), msgs
    assert all(m.startswith("span.yaml: ") for m in msgs)


@pytest.mark.parametrize(("edit", "path", "needle"), [
    (("substations", 1, "tracks", ["1", "9"]), "electrical.substations[1].tracks[1]", "unknown track '9'"),
    (("substations", 1, "km", 25.0), "electrical.substations[1].km", "must be <= length_km (20.0), got 25.0"),
    (("paralleling_posts", 0, "tracks", ["1", "x"]), "electrical.paralleling_posts[0].tracks[1]", "unknown track"),
])
def test_line_consistency_errors(edit, path, needle):
    data = yaml.safe_load(MINIMAL)
    coll, i, key, val = edit
    data["electrical"][coll][i][key] = val
    with pytest.raises(InputError) as ei:  # caught when the line is validated, before any graph is built
        validate(Line, data, "span.yaml")
    assert any(p.path == path and needle in p.message for p in ei.value.problems), [str(p) for p in ei.value.problems]


def test_duplicate_substation_and_feeder_reference():
    data = yaml.safe_load(MINIMAL)
    data["electrical"]["substations"][1]["id"] = "SS1"
    with pytest.raises(InputError, match=r"substations\[1\]\.id: duplicate"):
        validate(Line, data, "span.yaml")
    data = yaml.safe_load(MINIMAL)
    data["electrical"]["feeders"] = [{"substation": "SSX", "track": "1", "km": 2.0, "resistance_ohm": 0.1}]
    with pytest.raises(InputError, match=r"feeders\[0\]\.substation: unknown substation"):
        validate(Line, data, "span.yaml")


def test_missing_electrical_and_bad_loads():
    line = validate(Line, {"name": "x", "length_km": 5, "tracks": [{"id": 1}]}, "x.yaml")
    with pytest.raises(InputError, match="electrical"):
        build_graph(Topology(line, "x.yaml"))
    import pandas as pd

    t = Topology(_line(MINIMAL), "span.yaml")
    with pytest.raises(InputError, match=r"track\[1\]: unknown track '7'"):
        solve_snapshot(t, pd.DataFrame({"track": ["1", "7"], "position_m": [1.0, 2.0], "power_w": [1e6, 1e6]}))
    with pytest.raises(InputError, match="power_w: required column"):
        solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [1.0]}))

"""Track graph: model validation with its error paths, the networkx views, paths by sections and by signals."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
import yaml

from railnet.errors import InputError
from railnet.model.base import validate
from railnet.model.line import Line, Topology
from railnet.model.stationgraph import PathError, StationGraph

from .helpers import line_with


def topo(d: dict) -> Topology:
    return Topology(validate(Line, d, "t.yaml"), "t.yaml")


def problems(d: dict) -> list[str]:
    with pytest.raises(InputError) as e:
        validate(Line, d, "t.yaml")
    return [str(p) for p in e.value.problems]


def test_linear_line_unchanged():
    d = line_with()
    del d["track_graph"]
    assert topo(d).station_graph is None


def test_graph_views():
    g = topo(line_with()).station_graph
    assert isinstance(g, StationGraph)
    lay = g.layout
    assert lay.has_edge("A:end", "P2:start") and lay.has_edge("B:end", "boundary:East")
    kinds = sorted(e["kind"] for _, _, e in lay.edges(data=True))
    assert kinds.count("section") == 4 and kinds.count("switch") == 4
    mv = g.moves
    assert mv.edges[("A", "up"), ("P2", "up")]["switch"] == ("W1", "diverging")
    assert mv.edges[("P1", "down"), ("A", "down")]["switch"] == ("W1", "straight")
    assert not mv.has_edge(("P1", "down"), ("P2", "up"))  # never leg -> leg
    assert g.boundary_entries() == [("B", "down")]
    assert g.reachable_sections() == {"A", "B", "P1", "P2"}


def test_paths():
    g = topo(line_with()).station_graph
    steps = g.path_by_sections(["B", "P2", "A"])
    assert [(s.section, s.direction, s.switch) for s in steps] == [
        ("B", "down", None), ("P2", "down", ("E1", "diverging")), ("A", "down", ("W1", "diverging"))]
    by_sig = g.path_by_signals(["SB", "Y1"])
    assert [(s.section, s.direction) for s in by_sig] == [("B", "down"), ("P1", "down")]
    with pytest.raises(PathError) as e:
        g.path_by_sections(["B", "A"])
    assert e.value.index == 1 and "does not follow" in str(e.value)
    with pytest.raises(PathError) as e:
        g.path_by_signals(["SB", "X1"])  # X1 faces up: a train from B running down never passes it
    assert e.value.index == 1


@pytest.mark.parametrize("edit, path, words", [
    (lambda g: g["buffer_stops"].clear(), "track_graph.sections[0]", "dangling end A:start"),
    (lambda g: g["switches"][0].update(stem="Q:end"), "track_graph.switches[0].stem", "unknown section 'Q'"),
    (lambda g: g["switches"][1].update(straight="P1:start"), "track_graph.switches[1].straight", "already attached"),
    (lambda g: g["switches"][0].update(stem="A-end"), "track_graph.switches[0].stem", "SECTION:start"),
    (lambda g: g["signals"][0].update(offset_m=501), "track_graph.signals[0].offset_m", "off its section"),
    (lambda g: g["signals"][0].update(section="Z"), "track_graph.signals[0].section", "unknown section"),
    (lambda g: g["platforms"][0].update(to_m=450), "track_graph.platforms[0].to_m", "beyond its section"),
    (lambda g: g["platforms"][1].update(stop_up_m=10), "track_graph.platforms[1].stop_up_m", "on the platform"),
    (lambda g: g["boundaries"][0].update(track="9"), "track_graph.boundaries[0].track", "unknown track"),
    (lambda g: g["boundaries"][0].update(km=30.0), "track_graph.boundaries[0].km", "beyond the end"),
    (lambda g: g["sections"][1].update(length_m=math.nan), "track_graph.sections[1].length_m", "finite"),
    (lambda g: g["sections"][1].update(gradient_permille=math.inf), "track_graph.sections[1].gradient_permille",
     "finite"),
    (lambda g: g["sections"].append(dict(g["sections"][0])), "track_graph.sections[4].id", "duplicate"),
])
def test_validation_errors(edit, path, words):
    d = line_with()
    edit(d["track_graph"])
    found = problems(d)
    assert any(p.startswith(f"t.yaml: {path}: ") and words in p for p in found), found


def test_unreachable_platform():
    d = line_with()
    g = d["track_graph"]
    # an isolated siding with a platform, closed by buffer stops at both ends
    g["sections"].append({"id": "Z", "length_m": 200, "electrical_section": "S1"})
    g["buffer_stops"] += [{"id": "Z1", "port": "Z:start"}, {"id": "Z2", "port": "Z:end"}]
    g["platforms"].append({"id": "9", "section": "Z", "from_m": 10, "to_m": 190})
    assert any("track_graph.platforms[2].section: " in p and "cannot be reached" in p for p in problems(d))


def test_validate_cli_exit_2(tmp_path):
    d = line_with()
    d["track_graph"]["signals"][2]["offset_m"] = 999.0
    f = tmp_path / "st.yaml"
    f.write_text(yaml.safe_dump(d))
    r = subprocess.run([sys.executable, "-m", "cli", "validate", str(f)], capture_output=True, text=True,
                       cwd=__file__.rsplit("/tests/", 1)[0])
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"{f}: track_graph.signals[2].offset_m: signal off its section" in r.stdout + r.stderr
    assert "Traceback" not in r.stderr

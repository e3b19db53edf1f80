"""The station's contact lines in the DC network: closed form on a one-section station, ngspice on the bundled
station joined to the Direttissima, insulated sections, and the electrical validation."""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np
import pytest
from power.helpers import diode_drop, have_ngspice, kcl_residuals, netlist, run_ngspice

from railnet.errors import InputError
from railnet.io.loader import load_topology
from railnet.model.base import validate
from railnet.model.line import Line, Topology
from railnet.paths import topologies_dir
from railnet.power import PowerNetwork, PowerOptions
from railnet.stations.power import section_bases, station_position

from .helpers import line_with
from .station import station

RHO = 0.05e-3  # ohm/m


def small(one_section: bool = True, **el_extra) -> Topology:
    d = line_with()
    d["electrical"] = {"contact_line_ohm_per_km": 0.05,
                       "substations": [{"id": "L1", "km": 20.0, "voltage_v": 3600.0, "resistance_ohm": 0.1}]}
    g = d["track_graph"]
    if one_section:
        for s in g["sections"]:
            s["electrical_section"] = "X"
    g["electrical"] = {"contact_line_ohm_per_km": 0.05, "insulated_boundaries": ["East"],
                       "substations": [{"id": "S", "voltage_v": 3600.0, "resistance_ohm": 0.1, "reversible": True}],
                       "feeders": [{"id": "F", "substation": "S", "section": "A", "offset_m": 0.0,
                                    "resistance_ohm": 0.0}], **el_extra}
    return Topology(validate(Line, d, "t.yaml"), "t.yaml")


def test_closed_form_one_section():
    t = small()
    net = PowerNetwork(t, PowerOptions())
    bases = section_bases(t.line.track_graph)
    for x, p in ((100.0, 2e6), (450.0, 4e6)):
        trk, pos = station_position(bases, "B", x)
        st = net.solve(net.track_index([trk]), np.array([pos]), np.array([p]), np.array([3900.0]))
        # substation -> A (500 m) -> P1 || P2 (400 m each) -> B (x m)
        r = 0.1 + RHO * (500.0 + 200.0 + x)
        v = (3600.0 + np.sqrt(3600.0**2 - 4 * r * p)) / 2
        assert st.voltage_v[0] == pytest.approx(v, abs=1e-6)


def test_insulated_sections_and_validation():
    t = small(one_section=False, feeders=[
        {"id": f"F{k}", "substation": "S", "section": sec, "offset_m": 0.0, "resistance_ohm": 0.0}
        for k, sec in enumerate(("A", "P1", "P2", "B"))])
    net = PowerNetwork(t, PowerOptions())
    bases = section_bases(t.line.track_graph)
    trk, pos = station_position(bases, "P1", 400.0)  # P1's far end: fed only from its own start
    st = net.solve(net.track_index([trk]), np.array([pos]), np.array([2e6]), np.array([3900.0]))
    r = 0.1 + RHO * 400.0  # not through B's feeder: E1 joins P1 and B only across an insulator
    assert st.voltage_v[0] == pytest.approx((3600.0 + np.sqrt(3600.0**2 - 4 * r * 2e6)) / 2, abs=1e-6)
    with pytest.raises(InputError) as e:
        small(one_section=False)  # only A is fed: P1, P2 and B are dead
    msgs = [str(p) for p in e.value.problems]
    assert any("track_graph.sections[1].electrical_section: the contact line of section 'P1' (electrical "
               "section 'S1') has no feed" in m for m in msgs)
    d = copy.deepcopy(line_with())
    d["track_graph"]["electrical"] = {"contact_line_ohm_per_km": 0.05, "feeders": [
        {"id": "F", "substation": "nope", "section": "A", "offset_m": 0}]}
    with pytest.raises(InputError) as e:
        validate(Line, d, "t.yaml")
    assert any("track_graph.electrical.feeders[0].substation: unknown substation 'nope'" in str(p)
               for p in e.value.problems)


@pytest.mark.skipif(not have_ngspice(), reason="ngspice not installed")
@pytest.mark.parametrize("seed", range(3))
def test_station_network_against_ngspice(seed):
    g = station()
    topo = _bundled_topology()
    net = PowerNetwork(topo, PowerOptions(diode_drop_v=diode_drop(200.0)))
    bases = section_bases(g.tg)
    rng = np.random.default_rng(seed)
    secs = list(g.sections)
    n_st, n_line = int(rng.integers(2, 12)), int(rng.integers(0, 5))
    loads = []
    for _ in range(n_st):
        s = secs[int(rng.integers(len(secs)))]
        trk, pos = station_position(bases, s, float(np.round(rng.uniform(0, g.sections[s].length_m), 1)))
        loads.append((trk, pos))
    for _ in range(n_line):
        loads.append((str(rng.choice(["1", "2"])), float(np.round(rng.uniform(0, 30_000)))))
    p = np.where(rng.random(len(loads)) < 0.3, -rng.uniform(0.5e6, 3e6, len(loads)),
                 rng.uniform(0.5e6, 3e6, len(loads)))
    trk = [x for x, _ in loads]
    pos = np.array([x for _, x in loads])
    ti = net.track_index(trk)
    assert (ti >= 0).all()
    for _ in range(6):
        st = net.solve(ti, pos, p, np.full(len(p), 3900.0))
        if st.voltage_v[st.connected].min() > 2750 and st.converged:
            break
        p = np.where(p > 0, p * 0.6, p)
    assert st.converged and not st.curtailed and st.connected.all()
    ld = [(a, float(x), float(pw), 3900.0) for a, x, pw in zip(trk, pos, p, strict=True)]
    text, names, tnodes = netlist(net.graph, ld)
    sp = run_ngspice(text)
    dv = max(abs(sp[nm] - st.voltage_v[k]) for k, nm in enumerate(tnodes))
    dn = max(abs(sp[nm] - st.node_voltage_v[net.m.node_of[k]]) for k, nm in names.items() if net.m.node_of[k] >= 0)
    assert dv < 0.1 and dn < 0.1, (dv, dn)
    assert np.abs(kcl_residuals(net, st, ld)).max() < 1e-6


def _bundled_topology() -> Topology:
    from railnet.io.loader import load_topology
    from railnet.paths import topologies_dir

    return load_topology(topologies_dir() / "firenze_station.yaml")


def test_rcm_keeps_the_station_banded():
    topo = _bundled_topology()
    net = PowerNetwork(topo, PowerOptions())
    m = net.m
    rank = np.argsort(np.argsort(m.node_position_m, kind="stable"), kind="stable")
    bw = int(np.abs(rank[m.edge_a] - rank[m.edge_b]).max())
    assert bw <= 16, bw  # 14 in RCM order from the line (31 numbering the sections as listed)


def test_node_layout_independent_of_string_hashing():
    """The position keys (hence the network's node order and the run's rounding) are the same in processes with
    different string hashing (networkx's Cuthill-McKee broke degree ties in set order)."""
    import subprocess
    import sys

    code = ("from railnet.stations.power import section_bases; from tests.stations.station import station; "
            "print(sorted(section_bases(station().tg).items()))")
    root = Path(__file__).resolve().parents[2]
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2", "3")}
    assert len(outs) == 1 and "P1" in outs.pop()


def test_clamped_regeneration_on_a_blocked_line():
    """A train braking in the throat while one stands at a platform (500 kW), every substation blocked: the line
    floats at the braking train's Vmax. Solved snapshot after snapshot (warm starts), the standing train gets all
    it asks (no curtailment from a failed solve), the braking train's surplus goes to its rheostat and the power
    balances. (The warm start used to begin the clamped train below its Vmax, from where Newton runs away; the
    solve then fell back to bisecting the traction demand and curtailed the standing train by 30 W.)"""
    t = load_topology(topologies_dir() / "firenze_station.yaml")
    net = PowerNetwork(t, PowerOptions())
    bases = section_bases(t.line.track_graph)
    (a, xa), (b, xb) = station_position(bases, "P4", 35.0), station_position(bases, "CEa", 15.0)
    ti = net.track_index([a, b])
    for k, regen_w in enumerate(np.linspace(1.7e6, 2.5e6, 6)):
        p = np.array([5e5, -regen_w])
        st = net.solve(ti, np.array([xa, xb + 0.5 * k]), p)
        assert st.converged and st.scale == 1.0 and st.curtailed_w[0] < 1e-3
        assert st.clamped[1] and st.voltage_v[1] == pytest.approx(3900.0, abs=1e-3)
        assert not st.sub_conducting.any()
        assert st.accepted_power_w[0] == pytest.approx(5e5, rel=1e-9)
        assert -st.accepted_power_w[1] + st.rheostat_w[1] == pytest.approx(regen_w, rel=1e-9)
        assert -st.accepted_power_w[1] == pytest.approx(5e5 + st.line_losses_w, rel=1e-9)

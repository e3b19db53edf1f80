"""Bundled data files: they validate, and they agree with the thesis and reference/lines.md figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from railnet import paths
from railnet.io.loader import load_topology, load_vehicle
from railnet.physics.vehicle import VehicleParams
from railnet.scenario import load_scenario, validate_file

KMH = 1 / 3.6


def _bundled_yaml() -> list[Path]:
    files = sorted(paths.rollingstock_dir().glob("*.yaml"))
    files += sorted(paths.topologies_dir().glob("*.yaml"))
    files += sorted(paths.timetables_dir().rglob("*.yaml"))
    return files


BUNDLED = _bundled_yaml()

# Independent reference: the km tables of reference/lines.md, copied by hand.
DIRETTISSIMA_KM = {
    "Firenze SMN": 0.00,
    "Firenze Campo di Marte": 3.96,
    "Firenze Rovezzano": 6.95,
    "Valdarno Nord": 26.25,
    "Valdarno Sud": 46.28,
    "Arezzo Nord": 61.44,
    "Arezzo Sud": 71.96,
    "Chiusi Nord": 106.78,
    "Chiusi Sud": 126.64,
    "Orvieto Nord": 146.11,
    "Orvieto Sud": 156.61,
    "Orte Nord": 186.82,
    "Orte Sud": 196.35,
    "Settebagni": 244.81,
    "Fidene": 248.26,
    "Nuovo Salario": 250.70,
    "Roma Nomentana": 253.85,
    "Roma Tiburtina": 256.53,
    "Roma Termini": 261.03,
}

RIMINI_BOLOGNA_KM = {
    "Bologna Centrale": 0.000,
    "Bologna San Vitale": 2.628,
    "San Lazzaro di Savena": 6.545,
    "Ozzano dell'Emilia": 13.013,
    "Varignana": 16.256,
    "Castel San Pietro Terme": 23.034,
    "Imola": 34.056,
    "Castel Bolognese-Riolo Terme": 41.832,
    "Faenza": 49.062,
    "Forli": 64.773,
    "Villa Selva": 69.510,
    "Forlimpopoli-Bertinoro": 71.506,
    "Cesena": 82.624,
    "Gambettola": 89.632,
    "Savignano sul Rubicone": 96.216,
    "Santarcangelo di Romagna": 101.273,
    "Santa Giustina di Romagna": 103.253,
    "Rimini Fiera": 106.969,
    "Rimini": 111.042,
}

ETR1000_POWER_KW = {"25kV_50Hz": 9800, "15kV_16.7Hz": 6900, "3kV_DC": 6900, "1.5kV_DC": 3050}


def test_bundled_files_exist():
    names = {p.name for p in BUNDLED}
    expected = {"e464_5vivalto.yaml", "etr1000.yaml", "metro_emu.yaml", "freight.yaml", "direttissima.yaml",
                "rimini_bologna.yaml", "etr1000_validation.yaml", "etr1000_direttissima.yaml",
                "e464_rimini_bologna.yaml"}
    assert expected <= names


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_bundled_yaml_validates(path: Path):
    assert validate_file(path) in ("scenario", "topology", "rollingstock", "etcs_frame")


def test_e464_consist_adhesive_fraction():
    veh = load_vehicle(paths.rollingstock_dir() / "e464_5vivalto.yaml")
    assert veh.adhesive_fraction == pytest.approx(72 / (72 + 250), rel=1e-9)
    assert veh.total_mass_kg == pytest.approx(350e3)
    assert veh.length_m == pytest.approx(150.0)
    locos = [u for u in veh.units if u.electric_brake]
    assert len(locos) == 1 and locos[0].mass_t == 72


def test_e464_curves_follow_table_4_1():
    veh = load_vehicle(paths.rollingstock_dir() / "e464_5vivalto.yaml")
    p = VehicleParams.from_model(veh, "3kV_DC")
    f = p.traction.force_n(np.array([0.0, 60.0, 80.0, 160.0]) * KMH)
    assert f == pytest.approx([200e3, 180e3, 135e3, 67.5e3], rel=1e-3)
    assert p.electric_brake is not None
    eb = p.electric_brake.force_n(np.array([0.0, 127.0, 100.0]) * KMH)
    assert eb[0] == 0.0  # pneumatic takes over near standstill
    assert eb[1] == pytest.approx(85e3, rel=1e-2)
    assert eb[2] * 100 * KMH == pytest.approx(3.0e6, rel=1e-3)  # 3 MW below 127 km/h


@pytest.mark.parametrize("supply", sorted(ETR1000_POWER_KW))
def test_etr1000_traction_by_supply(supply: str):
    veh = load_vehicle(paths.rollingstock_dir() / "etr1000.yaml")
    assert veh.adhesive_fraction == 0.5
    p = VehicleParams.from_model(veh, supply)
    v = np.array([0.0, 200.0 * KMH])
    f = p.traction.force_n(v)
    assert f[0] == pytest.approx(370e3)
    assert f[1] * v[1] == pytest.approx(ETR1000_POWER_KW[supply] * 1e3, rel=1e-9)


def test_etr1000_thesis_power_override():
    veh = load_vehicle(paths.rollingstock_dir() / "etr1000.yaml")
    p = VehicleParams.from_model(veh, "3kV_DC", 9.8e6)
    v = np.array([0.0, 200.0 * KMH])
    f = p.traction.force_n(v)
    assert f[0] == pytest.approx(370e3)
    assert f[1] * v[1] == pytest.approx(9.8e6, rel=1e-9)


@pytest.mark.parametrize("name, table", [("direttissima", DIRETTISSIMA_KM), ("rimini_bologna", RIMINI_BOLOGNA_KM)])
def test_station_km_match_lines_md(name: str, table: dict[str, float]):
    topo = load_topology(paths.topologies_dir() / f"{name}.yaml")
    got = {s.name: s.km for s in topo.line.stations}
    extra = set(got) - set(table)
    if name == "rimini_bologna":
        assert extra == {"Forli Villanova"}
        assert 61.0 <= got["Forli Villanova"] <= 63.0  # estimated substation site
    else:
        assert not extra
    for station, km in table.items():
        assert station in got, station
        assert got[station] == km, station
    assert topo.line.length_km == max(table.values())
    kms = [s.km for s in topo.line.stations]
    assert kms == sorted(kms)


@pytest.mark.parametrize("name, max_pm", [("direttissima", 8.0), ("rimini_bologna", 3.0)])
def test_synthetic_gradients_within_limits(name: str, max_pm: float):
    topo = load_topology(paths.topologies_dir() / f"{name}.yaml")
    assert topo.line.gradients
    assert max(abs(g) for _, g in topo.line.gradients) <= max_pm
    assert [t.id for t in topo.line.tracks] == ["1", "2"]


def test_direttissima_high_speed_section_for_validation():
    topo = load_topology(paths.topologies_dir() / "direttissima.yaml")
    x, v = topo.speed_limit_profile("1")
    probe = np.arange(20_000.0, 60_000.0, 100.0)
    limit = v[np.searchsorted(x, probe, side="right") - 1]
    fast = probe[limit >= 250 * KMH - 1e-9]
    assert fast.max() - fast.min() >= 15_000.0
    scn = load_scenario(paths.timetables_dir() / "single" / "etr1000_validation.yaml")
    start_km = scn.spec.runs[0].profile.start_km
    # the manoeuvre (about 6 km) runs on level, straight track under a >= 250 km/h limit
    span = np.arange(start_km * 1000.0 - 250.0, start_km * 1000.0 + 8000.0, 50.0)
    assert (v[np.searchsorted(x, span, side="right") - 1] >= 250 * KMH - 1e-9).all()
    cx, cr = topo.curve_profile
    assert np.isinf(cr[np.searchsorted(cx, span, side="right") - 1]).all()
    gx, gi = topo.gradient_profile
    assert (gi[np.searchsorted(gx, span, side="right") - 1] == 0.0).all()


@pytest.mark.parametrize("name", ["etr1000_validation", "etr1000_direttissima", "e464_rimini_bologna"])
def test_runs_state_etr1000_power_figure(name: str):
    scn = load_scenario(paths.timetables_dir() / "single" / f"{name}.yaml")
    assert any("ETR 1000 POWER FIGURE" in n for n in scn.spec.notes)
    for ref in scn.spec.vehicles.values():
        if Path(ref.file).stem == "etr1000":
            assert ref.traction_power_kw == 9800
            assert "6.9 MW" in ref.note


# --- electrical parts (thesis Tables 4.1 / 4.2; positions estimated, see the files' notes) ---------------------------


def _electrical(name: str):
    topo = load_topology(paths.topologies_dir() / f"{name}.yaml")
    assert topo.line.electrical is not None
    return topo, topo.line.electrical


@pytest.mark.parametrize("name, voltage_v, resistance_ohm, ohm_per_km", [
    ("direttissima", 3700.0, 0.09, 0.05), ("rimini_bologna", 3660.0, 0.1, 0.04)])
def test_electrical_parameters_follow_thesis(name: str, voltage_v: float, resistance_ohm: float, ohm_per_km: float):
    topo, el = _electrical(name)
    assert el.contact_line_ohm_per_km == ohm_per_km
    assert el.rail_ohm_per_km is None
    for s in el.substations:
        assert (s.voltage_v, s.resistance_ohm) == (voltage_v, resistance_ohm), s.id
        assert not s.reversible, s.id  # rectifier diodes
        assert s.tracks == ["1", "2"], s.id  # one busbar feeding both tracks
    kms = [s.km for s in el.substations]
    assert kms == sorted(kms)
    assert any("SUBSTATION POSITIONS ARE ESTIMATES" in n for n in topo.line.notes)


def test_direttissima_substation_spacing_table_4_2():
    _, el = _electrical("direttissima")
    gaps = np.diff([s.km for s in el.substations])
    assert gaps.min() >= 12.0 - 1e-9
    assert gaps.max() <= 16.8 + 1e-9
    assert gaps.mean() == pytest.approx(14.7, abs=0.05)
    assert gaps.min() == pytest.approx(12.0) and gaps.max() == pytest.approx(16.8)  # the thesis's extremes occur
    assert all(s.max_power_w is None and s.max_current_a is None for s in el.substations)  # no published rating


@pytest.mark.parametrize("name", ["direttissima", "rimini_bologna"])
def test_paralleling_posts_midway(name: str):
    _, el = _electrical(name)
    kms = [s.km for s in el.substations]
    mids = [(a + b) / 2 for a, b in zip(kms[:-1], kms[1:], strict=True)]
    assert [p.km for p in el.paralleling_posts] == pytest.approx(mids, abs=0.01)
    assert all(p.tracks == ["1", "2"] for p in el.paralleling_posts)


def test_rimini_bologna_forli_villanova_and_assumed_rating():
    topo, el = _electrical("rimini_bologna")
    station = {s.name: s.km for s in topo.line.stations}["Forli Villanova"]
    subs = {s.id: s for s in el.substations}
    assert subs["Forli Villanova"].km == station
    # Table 4.1's 5.4 MW is a mean power: any rating is an assumption, and the file says so
    assert all(s.max_power_w is None or s.max_power_w >= 5.4e6 for s in el.substations)
    assert any("RATING IS ASSUMED" in n for n in topo.line.notes)
    kms = [s.km for s in el.substations if s.km >= station]
    assert kms[-1] >= 110.0  # the thesis's section Forli Villanova - Rimini is fed bilaterally to Rimini


@pytest.mark.parametrize("name", ["direttissima", "rimini_bologna"])
def test_graph_builds(name: str):
    from railnet.power.network import build_graph

    topo, el = _electrical(name)
    g = build_graph(topo)
    subs = [n for n in g.nodes if isinstance(n, tuple) and n[0] == "substation"]
    assert len(subs) == len(el.substations)
    kinds = {d["kind"] for _, _, d in g.edges(data=True)}
    assert {"contact_line", "busbar_connection", "bond"} <= kinds


@pytest.mark.parametrize("track", ["1", "2"])
def test_direttissima_6mw_train_mid_span(track: str):
    import pandas as pd

    from railnet.power import solve_snapshot

    topo, el = _electrical("direttissima")
    a, b = el.substations[2].km, el.substations[3].km  # the span of the validation manoeuvre
    loads = pd.DataFrame({"track": [track], "position_m": [(a + b) / 2 * 1000.0], "power_w": [6e6]})
    snap = solve_snapshot(topo, loads)
    v = float(snap.loads["voltage_v"].iloc[0])
    assert 3000.0 < v < 3700.0
    assert float(snap.loads["accepted_power_w"].iloc[0]) == pytest.approx(6e6, rel=1e-6)
    i_sub = snap.substations["current_a"].to_numpy()
    assert (i_sub >= 0).all()
    assert i_sub.sum() == pytest.approx(float(snap.loads["current_a"].iloc[0]), rel=1e-6)
    # the two substations of the span carry most of the current
    top2 = set(snap.substations.sort_values("current_a").iloc[-2:]["id"])
    assert top2 == {el.substations[2].id, el.substations[3].id}

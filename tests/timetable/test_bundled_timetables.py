"""The bundled timetables: service counts, believable punctuality on short slices (whole runs are slow tests)."""

from __future__ import annotations

import numpy as np
import pytest

from railnet import load_scenario, paths, simulate
from railnet.model.timetable import parse_clock


def _scn(name):
    return load_scenario(paths.timetables_dir() / f"{name}.yaml")


@pytest.mark.parametrize(("name", "count", "first", "last"), [
    ("direttissima_peak", 72, "FR_0700", "FRR_0955"),
    ("direttissima_peak_eco", 72, "FR_0700", "FRR_0955"),
    ("direttissima_day", 64, "FR_0600", "FRR_2130"),
    ("rimini_bologna_day", 32, "R_0600", "RR_2100"),
    ("synthetic_200", 200, "F_0700", "LR_1018"),
])
def test_bundled_timetable_expands(name, count, first, last):
    runs = _scn(name).spec.runs
    assert len(runs) == count
    assert runs[0].id == first and runs[-1].id == last
    assert all(r.profile.scheduled for r in runs)


def test_synthetic_topology_is_four_track_and_labelled():
    from railnet.io.loader import load_topology

    t = load_topology(paths.topologies_dir() / "synthetic_4track.yaml")
    assert t.track_ids == ["1", "2", "3", "4"] and t.line.length_km == 200.0
    el = t.line.electrical
    km = [s.km for s in el.substations]
    assert np.all(np.diff(km) == 15.0) and len(el.paralleling_posts) == len(km) - 1
    assert "SYNTHETIC" in " ".join(t.line.notes)


def _check_slice(res, max_late_s):
    st = res.stops
    arr = st[st.actual_arrival_s.notna()]
    assert len(arr) > 0
    assert (arr.delay_s.abs() < max_late_s).all(), arr.sort_values("delay_s").tail()
    held = st[st.scheduled_departure_s.notna() & st.actual_departure_s.notna()]
    assert (held.actual_departure_s >= held.scheduled_departure_s - 1e-9).all()  # nobody leaves early
    e = res.summary["energy_kwh"]
    assert abs(e["residual"]) < 1e-6 * max(e["substations"], 1.0)


def test_roma_urban_pattern_with_signalling(tmp_path):
    """A small pattern on the Direttissima's Roma end under its signalling: on time, held for departures."""
    import yaml

    pat = {"id": "U", "vehicle": "etr1000", "route": "1", "every": "4 min", "from": "08:00", "until": "08:12",
           "stops": [{"stop": "Settebagni", "departure": 0},
                     {"stop": "Nuovo Salario", "arrival": "0:03:30", "departure": "0:04:30"},
                     {"stop": "Roma Tiburtina", "arrival": "0:08:30", "departure": "0:10:00"},
                     {"stop": "Roma Termini", "arrival": "0:14:00"}],
           "return": {"route": "2"}}
    scn = {"name": "roma_urban", "topology": "direttissima", "dt_s": 1.0, "signalling": {"enabled": True},
           "vehicles": {"etr1000": {"file": "etr1000", "traction_power_kw": 9800}}, "timetable": {"patterns": [pat]}}
    p = tmp_path / "roma.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    res = simulate(load_scenario(p))
    # followers 4 min behind meet the signals of the train dwelling ahead: knock-on delays, within 2 min
    _check_slice(res, 120.0)
    st = res.stops
    first = st[st.service_id.isin(["U_0800", "UR_0800"]) & st.actual_arrival_s.notna()]
    assert (first.delay_s.abs() < 5.0).all()
    assert res.summary["punctuality"]["terminus"]["reached"] == 6


@pytest.mark.slow
def test_rimini_bologna_first_services_on_time():
    """The first hour of the regional day: the 06:00 services call at every station on time."""
    res = simulate(_scn("rimini_bologna_day"), until_s=parse_clock("07:00"))
    _check_slice(res, 30.0)
    st = res.stops
    assert set(st[st.service_id == "R_0600"].stop) >= {"Imola", "Faenza", "Forli", "Cesena"}


def _electric_share(res):
    e = res.energy
    return e.mech_brake_electric_kwh.sum() / (e.mech_brake_electric_kwh.sum() + e.mech_brake_pneumatic_kwh.sum())


def test_eco_peak_is_the_peak_with_eco_braking():
    """timetables/direttissima_peak_eco.yaml differs from the peak only by its name, notes and braking: eco."""
    base, eco = _scn("direttissima_peak").spec, _scn("direttissima_peak_eco").spec
    assert all(r.style is None for r in base.runs) and all(r.style.braking == "eco" for r in eco.runs)
    strip = lambda s: s.model_dump(exclude={"name", "notes", "description", "runs", "timetable"})  # noqa: E731
    assert strip(base) == strip(eco)
    for a, b in zip(base.runs, eco.runs, strict=True):
        assert a.model_dump(exclude={"style"}) == b.model_dump(exclude={"style"})


def test_eco_peak_first_minutes_brake_electrically():
    """The first 20 minutes (the first FRR services braking into Roma Tiburtina and for the speed limits of the
    Roma end): eco braking moves the braking work to the electric brake, on time, the ledger closed."""
    until = parse_clock("07:20")
    share = {}
    for name in ("direttissima_peak", "direttissima_peak_eco"):
        res = simulate(_scn(name), until_s=until)
        share[name] = _electric_share(res)
        _check_slice(res, 60.0)
    assert share["direttissima_peak_eco"] > 0.9 > 0.6 > share["direttissima_peak"]


@pytest.mark.slow
def test_eco_peak_whole_run_electric_brake_does_most_of_the_braking():
    """The whole eco peak: the electric brake does >= 75 % of the braking work (docs/validation.md: 94.9 %, against
    43.9 % with the service deceleration), every service within 1 min of its schedule, the ledger closed."""
    res = simulate(_scn("direttissima_peak_eco"), record=False)
    assert _electric_share(res) > 0.9
    p = res.summary["punctuality"]
    assert p["not_reached"] == 0 and p["terminus"]["within_1_min"] == 1.0
    _check_slice(res, 60.0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["direttissima_peak", "direttissima_day", "rimini_bologna_day", "synthetic_200"])
def test_bundled_timetable_whole_run(name):
    """Every service reaches its terminus within 2 min of its schedule, nobody departs early, ledgers close."""
    res = simulate(_scn(name), record=False)
    p = res.summary["punctuality"]
    assert p["not_reached"] == 0 and p["terminus"]["reached"] == p["terminus"]["services"]
    assert max(abs(v) for v in p["terminus_delay_s"].values()) < 120.0
    _check_slice(res, 120.0)

"""Clock-time parsing and the expansion of periodic patterns into services."""

from __future__ import annotations

import pytest
from tt_helpers import service, tt  # noqa: F401

from railnet.io.yamlio import read_yaml
from railnet.model.timetable import Pattern, expand_pattern, format_clock, parse_clock, parse_duration
from railnet.scenario import load_scenario


@pytest.mark.parametrize(("text", "seconds"), [
    ("07:00", 25200.0), ("7:05", 25500.0), ("07:00:30", 25230.0), ("25:10", 90600.0), ("0:00:00", 0.0),
    (90, 90.0), (12.5, 12.5), ("600", 600.0), ("1:02:03.5", 3723.5)])
def test_parse_clock(text, seconds):
    assert parse_clock(text) == seconds


@pytest.mark.parametrize("bad", ["7h", "07:60", "-5", "", "nan", "inf", True, None, "12:3"])
def test_parse_clock_rejects(bad):
    with pytest.raises(ValueError):
        parse_clock(bad)


@pytest.mark.parametrize(("text", "seconds"), [("5 min", 300.0), ("300 s", 300.0), ("1 h", 3600.0),
                                               ("0:05", 300.0), (45, 45.0), ("2.5 min", 150.0)])
def test_parse_duration(text, seconds):
    assert parse_duration(text) == seconds


def test_format_clock_round_trip():
    for t in (0.0, 25200.0, 25230.0, 90600.0):
        assert parse_clock(format_clock(t)) == t


def test_unquoted_yaml_clock_is_not_base_60(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("a: 10:00\nb: 7:05:30\nc: 1.5\nd: 12\n")
    assert read_yaml(p) == {"a": "10:00", "b": "7:05:30", "c": 1.5, "d": 12}
    assert parse_clock(read_yaml(p)["a"]) == 36000.0


def _pattern(**kw):
    base = {"id": "P", "vehicle": "v", "route": "1", "every": "5 min", "from": "07:00", "until": "10:00",
            "stops": [{"stop": "A", "departure": "0:00"}, {"stop": "B", "arrival": "0:09", "departure": "0:11"},
                      {"stop": "C", "arrival": "0:25"}]}
    base.update(kw)
    return Pattern.model_validate(base)


def test_pattern_counts_and_times():
    s, o = expand_pattern(_pattern(), "f.yaml", "timetable.patterns[0]")
    assert len(s) == 36  # 07:00 ... 09:55: until is exclusive
    assert [x.stops[0].departure for x in s[:3]] == [25200.0, 25500.0, 25800.0]
    assert s[-1].stops[0].departure == parse_clock("09:55")
    assert s[0].id == "P_0700" and s[-1].id == "P_0955"
    assert s[1].stops[1].arrival == parse_clock("07:14") and s[1].stops[2].arrival == parse_clock("07:30")
    assert o[0].stop(2, "arrival") == ("f.yaml", "timetable.patterns[0].stops[2].arrival")


def test_pattern_both_directions_mirrored_with_offset():
    p = _pattern(**{"return": {"route": "2", "offset": "2 min"}})
    s, _ = expand_pattern(p, "f", "w")
    out, back = s[:36], s[36:]
    assert len(back) == 36 and all(x.route == "2" for x in back) and back[0].id == "PR_0702"
    b = back[0].stops
    assert [x.stop for x in b] == ["C", "B", "A"]
    t0 = parse_clock("07:02")
    # mirrored: the outbound 25 min journey backwards, B reached 25 - 11 = 14 min after leaving C
    assert b[0].departure == t0 and b[1].arrival == t0 + 14 * 60 and b[1].departure == t0 + 16 * 60
    assert b[2].arrival == t0 + 25 * 60
    assert out[0].stops[0].departure == parse_clock("07:00")


def test_pattern_offset_and_explicit_return_stops():
    p = _pattern(offset="1 min", every="30 min", **{"return": {"id": "Q", "route": "2", "offset": 600, "stops": [
        {"stop": "C", "departure": "0:00"}, {"stop": "A", "arrival": "0:22"}]}})
    s, o = expand_pattern(p, "f", "timetable.patterns[3]")
    assert [x.id for x in s] == ["P_0701", "P_0731", "P_0801", "P_0831", "P_0901", "P_0931",
                                 "Q_0711", "Q_0741", "Q_0811", "Q_0841", "Q_0911", "Q_0941"]
    assert s[6].stops[1].arrival == parse_clock("07:33")
    assert o[6].stop(1, "arrival")[1] == "timetable.patterns[3].return.stops[1].arrival"


def test_stopping_patterns_and_runs(tt):  # noqa: F811
    """Two patterns with different stops; each service becomes a scheduled run with its stops and times."""
    fast = {"id": "F", "vehicle": "v", "route": "1", "every": "20 min", "from": "07:00", "until": "08:00",
            "stops": [{"stop": "A", "departure": 0}, {"stop": "C", "arrival": "0:20"}]}
    slow = {"id": "L", "vehicle": "v", "route": "1", "every": "30 min", "from": "07:10", "until": "08:00",
            "stops": [{"stop": "A", "departure": 0}, {"stop": "B", "arrival": "0:10", "min_dwell_s": 40},
                      {"stop": "C", "arrival": "0:26"}]}
    scn = load_scenario(tt.scenario({"patterns": [fast, slow], "services": [service("X")]}))
    runs = {r.id: r for r in scn.spec.runs}
    assert list(runs) == ["X", "F_0700", "F_0720", "F_0740", "L_0710", "L_0740"]
    f = runs["F_0720"]
    assert f.depart_s == parse_clock("07:20") and f.profile.stops == [] and f.profile.arrival_s == parse_clock("07:40")
    b = runs["L_0740"].profile.stops[0]
    # only an arrival at B: the scheduled departure is the arrival plus the minimum dwell
    assert (b.station, b.arrival_s, b.departure_s, b.dwell_s) == ("B", parse_clock("07:50"), parse_clock("07:50:40"),
                                                                  40.0)

"""The report's timetable and supply sections, voltage map, station names and train selection, against small
hand-made tables whose answers are known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from railnet.report.plots import select_trains
from railnet.report.sections import per_stop_rows, punctuality_rows, supply_section, timetable_section
from railnet.report.timetable_figures import delay_figure, stop_positions_km
from railnet.report.voltage_figures import voltage_grid, voltage_limits, voltage_map_figure


def _stops() -> pd.DataFrame:
    """Two services A -> B -> C: arrival delays at B -60 s and +100 s, at C 0 s and +400 s."""
    rows = []
    for k, (db, dc) in enumerate(((-60.0, 0.0), (100.0, 400.0))):
        t0 = 1000.0 * k
        rows += [{"service_id": f"S{k}", "stop": "A", "platform": None, "scheduled_arrival_s": np.nan,
                  "actual_arrival_s": np.nan, "scheduled_departure_s": t0, "actual_departure_s": t0 + 5.0},
                 {"service_id": f"S{k}", "stop": "B", "platform": "1", "scheduled_arrival_s": t0 + 300.0,
                  "actual_arrival_s": t0 + 300.0 + db, "scheduled_departure_s": t0 + 360.0,
                  "actual_departure_s": t0 + 360.0 + max(db, 0.0)},
                 {"service_id": f"S{k}", "stop": "C", "platform": None, "scheduled_arrival_s": t0 + 600.0,
                  "actual_arrival_s": t0 + 600.0 + dc, "scheduled_departure_s": np.nan,
                  "actual_departure_s": np.nan}]
    df = pd.DataFrame(rows)
    df["departure_delay_s"] = df["actual_departure_s"] - df["scheduled_departure_s"]
    df["delay_s"] = (df["actual_arrival_s"] - df["scheduled_arrival_s"]).where(df["scheduled_arrival_s"].notna(),
                                                                                df["departure_delay_s"])
    return df


def test_punctuality_counts_early_arrivals_and_delays():
    rows = dict(punctuality_rows(_stops()))
    assert rows["scheduled arrivals"] == "4" and rows["arrivals made"] == "4"
    assert rows["within 1 min of schedule (or early)"] == "50.0 %"  # -60 s and 0 s
    assert rows["within 3 min of schedule (or early)"] == "75.0 %"
    assert rows["early (at least 60 s before schedule)"] == "1 (25.0 %)"
    assert rows["largest delay"] == "+6.67 min" and rows["earliest arrival"] == "-1.00 min"
    assert rows["mean delay (early negative)"] == f"{(-60 + 0 + 100 + 400) / 4 / 60:+.2f} min"
    per = {r[0]: r for r in per_stop_rows(_stops())}
    assert per["B"][1:5] == ["2", "2", f"{20 / 60:+.2f}", f"{100 / 60:+.2f}"]
    assert per["A"][1:3] == ["0", "0"]  # the origin has departures only


def test_timetable_section_and_the_stops_table_at_the_end():
    part, long = timetable_section(_stops())
    assert "Timetable results" in part and "punctuality" in part
    assert len(long) == 1 and long[0].startswith("<details open>") and "+6.7" in long[0]
    assert timetable_section(_stops().iloc[0:0]) == ("", [])


def test_delay_figure_shows_every_arrival_in_minutes():
    ax = delay_figure(_stops()).axes[0]
    pts = {ln.get_label().split(" (")[0]: ln.get_ydata() for ln in ax.lines if ln.get_marker() == "o"}
    np.testing.assert_allclose(pts["B"], [-1.0, 100 / 60])
    np.testing.assert_allclose(pts["C"], [0.0, 400 / 60])


def test_stations_lie_where_the_trains_stood_on_arrival():
    t = np.arange(0.0, 2001.0, 1.0)
    trains = pd.concat([pd.DataFrame({"train_id": f"S{k}", "t_s": t, "position_m": 20.0 * (t - 1000.0 * k)})
                        for k in (0, 1)])
    st = stop_positions_km(trains, _stops())
    names = [n for _, n in st]
    assert names == ["A", "B", "C"]
    km = dict((n, x) for x, n in st)
    assert km["A"] == pytest.approx(0.1)  # 5 s after departure at 20 m/s
    assert km["B"] == pytest.approx(np.median([20 * 240, 20 * 400]) / 1000.0)


def test_voltage_grid_is_the_lowest_voltage_per_cell():
    trains = pd.DataFrame({"t_s": [0.0, 5.0, 5.0, 15.0, 15.0], "position_m": [0.0, 100.0, 600.0, 100.0, 100.0],
                           "pantograph_voltage_v": [3000.0, 2900.0, 3100.0, 2500.0, 2700.0]})
    te, xe, grid = voltage_grid(trains, 10.0, 500.0)
    np.testing.assert_allclose(te, [0.0, 10.0, 20.0])
    np.testing.assert_allclose(xe, [0.0, 500.0, 1000.0])
    np.testing.assert_allclose(grid, [[2900.0, 2500.0], [3100.0, np.nan]])
    limits = voltage_limits({"supply_quality": {"umin1_v": 2000.0, "umax1_v": 3600.0}})
    assert limits == [("Umin1", 2000.0), ("Umax1", 3600.0), ("Umax2", 3900.0)]
    fig = voltage_map_figure(trains.assign(track="1"), limits)
    labels = [t.get_text() for t in fig.axes[-1].get_yticklabels()]
    assert {"Umin1 2,000", "Umax1 3,600", "Umax2 3,900"} <= set(labels)  # the limits on the colour bar


def test_a_selection_of_trains_says_which_and_spans_each_track():
    trains = {f"T{k:02d}": {"track": str(1 + k % 2), "depart_s": 300.0 * k} for k in range(72)}
    ids = list(trains)
    chosen, text = select_trains(trains, ids, 12)
    assert len(chosen) == 12 and text.startswith("12 of 72 trains shown: 6 per track")
    for tr in ("1", "2"):
        mine = [t for t in ids if trains[t]["track"] == tr]
        assert mine[0] in chosen and mine[-1] in chosen
        assert sum(trains[t]["track"] == tr for t in chosen) == 6
    assert select_trains(trains, ids[:5], 12) == (ids[:5], "all 5 trains")


def test_supply_section_names_the_worst_train_and_the_limits():
    sq = {"umin1_v": 2000.0, "umax1_v": 3600.0, "zone": {"u_mean_useful_v": 3300.0, "traction_s": 500.0},
          "trains": {"A": {"u_mean_useful_v": 3400.0, "time_below_umin1_s": 0.0, "time_above_umax1_s": 10.0,
                           "longest_above_umax1_s": 6.0, "min_pantograph_voltage_v": 3100.0},
                     "B": {"u_mean_useful_v": 3200.0, "time_below_umin1_s": 4.0, "time_above_umax1_s": 0.0,
                           "longest_above_umax1_s": 0.0, "min_pantograph_voltage_v": 1900.0}},
          "substations": {}}
    part, long = supply_section({"supply_quality": sq})
    assert "3,300 V" in part and "lowest train mean useful voltage</td><td>3,200 V</td><td>B" in part
    assert "time below Umin1 = 2,000 V (EN 50163)</td><td>4 s</td><td>1 of 2 trains" in part
    assert "longest stretch above Umax1</td><td>6 s</td><td>A" in part
    assert "supplytrains" in long[0]
    assert supply_section({}) == ("", [])


def test_block_occupations_from_signal_events():
    from railnet.report.signal_figures import block_occupations, blocking_figure

    ev = pd.DataFrame({"t_s": [10.0, 50.0, 60.0, 70.0, 90.0, 100.0, 20.0],
                       "event": ["signal_aspect"] * 6 + ["depart"],
                       "position_m": [0.0, 0.0, 0.0, 1000.0, 1000.0, 2000.0, 0.0],
                       "detail": ["1/+/A green -> red", "1/+/A red -> yellow", "1/+/A yellow -> green",
                                  "1/+/B green -> red", "1/+/B red -> green", "1/+/C green -> red", ""]})
    b = block_occupations(ev, end_s=500.0)
    # A: red 10..50 over 0..1000 m; B: red 70..90 over 1000..2000 m; C is the last signal (no next: no block)
    assert b[["signal", "from_m", "to_m", "t_from_s", "t_to_s"]].values.tolist() == [
        ["1/+/A", 0.0, 1000.0, 10.0, 50.0], ["1/+/B", 1000.0, 2000.0, 70.0, 90.0]]
    down = ev.assign(detail=ev["detail"].str.replace("1/+/", "2/-/"), position_m=3000.0 - ev["position_m"])
    b2 = block_occupations(down, end_s=500.0)
    assert b2[["from_m", "to_m"]].values.tolist() == [[3000.0, 2000.0], [2000.0, 1000.0]]  # running down
    still = block_occupations(ev.iloc[[0]], end_s=500.0)
    assert still.empty  # one signal: no next signal, no extent
    trains = pd.DataFrame({"train_id": "T", "track": "1", "t_s": [0.0, 100.0], "position_m": [0.0, 2000.0]})
    ax = blocking_figure(b, trains).axes[0]
    assert len(ax.collections) == 1 and len(ax.collections[0].get_paths()) == 2
    assert block_occupations(ev[ev["event"] == "depart"], 500.0).empty

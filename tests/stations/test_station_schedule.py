"""Station services keep their scheduled running times: each section along the itinerary is planned as a line
timetable's is (railnet.engine.planning), so trains no longer reach their platforms at minimum time, minutes early."""

from __future__ import annotations

from railnet import load_scenario, paths, simulate


def test_station_hour_arrivals_keep_their_schedule():
    """The bundled station hour's first 20 minutes: every arrival used to be early (mean -62 s over the hour); now
    the mean earliness is near 0 and no arrival is a minute early, nor more than a few seconds late."""
    res = simulate(load_scenario(paths.timetables_dir() / "firenze_station_hour.yaml"), until_s=26400.0)
    p = res.summary["punctuality"]
    assert p["arrivals"] >= 5
    assert p["early_arrivals"] == 0 and p["mean_earliness_s"] < 2.0
    st = res.stops.dropna(subset=["scheduled_arrival_s", "actual_arrival_s"])
    assert st["delay_s"].abs().max() < 15.0

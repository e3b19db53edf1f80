"""Supply quality figures (railnet.analysis.supply_quality) against hand-computed values on small synthetic tables."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from railnet.analysis.supply_quality import (
    sliding_mean_rms,
    substation_loading,
    supply_quality,
    train_figures,
    zone_mean_useful_voltage,
)


def _subs(power_w: np.ndarray, dt_s: float, sid: str = "SS1", v: float = 3600.0) -> pd.DataFrame:
    p = np.asarray(power_w, dtype=float)
    t = dt_s * np.arange(1, p.size + 1)
    return pd.DataFrame({"t_s": t, "id": sid, "voltage_v": v, "current_a": p / v, "power_w": p, "conducting": p > 0})


def _trains(rows: dict[str, tuple[list[float], list[float]]], dt_s: float = 1.0) -> pd.DataFrame:
    """{train_id: (pantograph voltages, pantograph powers)}; current = P / V."""
    parts = []
    for tid, (v, p) in rows.items():
        v, p = np.asarray(v, float), np.asarray(p, float)
        parts.append(pd.DataFrame({"train_id": tid, "track": "1", "t_s": dt_s * np.arange(v.size),
                                   "position_m": 1000.0 * np.arange(v.size), "pantograph_voltage_v": v,
                                   "pantograph_current_a": p / v, "power_pantograph_w": p}))
    return pd.concat(parts, ignore_index=True)


# --- substation loading ---------------------------------------------------------------------------------------------

def test_constant_1mw_substation_mean_equals_rms():
    f = substation_loading(_subs(np.full(7200, 1e6), 1.0), 1.0)["SS1"]
    assert f["peak_power_w"] == pytest.approx(1e6)
    assert f["energy_kwh"] == pytest.approx(2000.0)  # 1 MW for 2 h
    for name, w in (("1min", 60.0), ("15min", 900.0), ("1h", 3600.0)):
        win = f["windows"][name]
        assert (win["window_s"], win["used_s"], win["truncated"]) == (w, w, False)
        assert win["max_mean_power_w"] == pytest.approx(1e6, rel=1e-12)
        assert win["max_rms_power_w"] == pytest.approx(1e6, rel=1e-12)
        assert win["max_rms_current_a"] == pytest.approx(1e6 / 3600.0, rel=1e-12)


def test_square_wave_rms_is_sqrt_of_mean_square():
    # 2 MW for 30 s, 0 for 30 s, period 60 s, one hour at dt = 0.5 s: every 1-min and 15-min window holds half of each
    dt = 0.5
    t = dt * np.arange(7200)
    p = np.where((t % 60.0) < 30.0, 2e6, 0.0)
    f = substation_loading(_subs(p, dt), dt)["SS1"]
    assert f["peak_power_w"] == 2e6
    assert f["mean_power_w"] == pytest.approx(1e6)
    assert f["rms_power_w"] == pytest.approx(math.sqrt(0.5 * 4e12))
    for name in ("1min", "15min", "1h"):
        win = f["windows"][name]
        assert win["max_mean_power_w"] == pytest.approx(1e6, rel=1e-9)
        assert win["max_rms_power_w"] == pytest.approx(math.sqrt(2.0) * 1e6, rel=1e-9)


def test_single_pulse_windows():
    # 5 MW for 120 s at t = 1000..1120 s in a 2-h run, dt = 1 s: the worst window holds the whole pulse
    p = np.zeros(7200)
    p[1000:1120] = 5e6
    f = substation_loading(_subs(p, 1.0), 1.0)["SS1"]
    w = f["windows"]
    assert w["1min"]["max_mean_power_w"] == pytest.approx(5e6)
    assert w["1min"]["max_rms_power_w"] == pytest.approx(5e6)
    assert w["15min"]["max_mean_power_w"] == pytest.approx(5e6 * 120 / 900)
    assert w["15min"]["max_rms_power_w"] == pytest.approx(5e6 * math.sqrt(120 / 900))
    assert w["1h"]["max_mean_power_w"] == pytest.approx(5e6 * 120 / 3600)
    assert w["1h"]["max_rms_power_w"] == pytest.approx(5e6 * math.sqrt(120 / 3600))
    # the worst 1-min window starts inside the pulse (samples at t = 1001..1120 s hold 5 MW)
    assert 1001.0 <= w["1min"]["max_mean_power_t_s"] <= 1061.0


def test_window_longer_than_run_uses_run_length_and_flags_it():
    p = np.r_[np.full(300, 3e6), np.zeros(300)]  # 10 min at dt = 1 s
    f = substation_loading(_subs(p, 1.0), 1.0)["SS1"]
    assert f["windows"]["1min"]["truncated"] is False
    for name in ("15min", "1h"):
        win = f["windows"][name]
        assert win["truncated"] is True
        assert win["used_s"] == 600.0
        assert win["max_mean_power_w"] == pytest.approx(1.5e6)
        assert win["max_rms_power_w"] == pytest.approx(math.sqrt(0.5 * 9e12))


def test_several_substations_and_missing_steps():
    a = _subs(np.full(120, 1e6), 1.0, "A")
    b = _subs(np.full(120, 2e6), 1.0, "B").drop(index=[10, 11])  # two steps not recorded: counted, taken as 0
    f = substation_loading(pd.concat([a, b], ignore_index=True), 1.0)
    assert set(f) == {"A", "B"}
    assert f["A"]["missing_steps"] == 0 and f["B"]["missing_steps"] == 2
    assert f["B"]["mean_power_w"] == pytest.approx(2e6 * 118 / 120)
    assert f["B"]["windows"]["1min"]["max_mean_power_w"] == pytest.approx(2e6)


def test_custom_windows_and_names():
    f = substation_loading(_subs(np.full(100, 1e6), 1.0), 1.0, windows_s=(10.0, 7200.0))["SS1"]
    assert set(f["windows"]) == {"10s", "2h"}
    assert f["windows"]["2h"]["truncated"] is True


def test_sliding_mean_rms_matches_brute_force():
    rng = np.random.default_rng(3)
    x = rng.normal(2e6, 1e6, 500)
    for n in (1, 7, 60, 500, 900):
        m, r, im, ir = sliding_mean_rms(x, n)
        k = min(n, x.size)
        win = np.lib.stride_tricks.sliding_window_view(x, k)
        assert m == pytest.approx(win.mean(axis=1).max(), rel=1e-9)
        assert r == pytest.approx(np.sqrt((win**2).mean(axis=1)).max(), rel=1e-9)
        assert im == int(np.argmax(win.mean(axis=1)))


# --- EN 50388-1 mean useful voltage and voltage limits ---------------------------------------------------------------

TWO_TRAINS = {
    # A draws in its first three steps and regenerates in the fourth: useful mean (3000 + 2800 + 2600) / 3 = 2800 V
    "A": ([3000.0, 2800.0, 2600.0, 3500.0], [4e6, 4e6, 4e6, -2e6]),
    # B draws in the first and last steps only: (3400 + 3600) / 2 = 3500 V
    "B": ([3400.0, 3200.0, 3300.0, 3600.0], [1e6, 0.0, 0.0, 1e6]),
}


def test_mean_useful_voltage_two_train_hand_example():
    tr = _trains(TWO_TRAINS)
    # zone: every (train, step) drawing traction weighs the same: (3000 + 2800 + 2600 + 3400 + 3600) / 5
    assert zone_mean_useful_voltage(tr) == pytest.approx(15400.0 / 5)  # 3080 V, not the mean of trains' 3150 V
    f = train_figures(tr, 1.0)
    assert f["A"]["u_mean_useful_v"] == pytest.approx(2800.0)
    assert f["B"]["u_mean_useful_v"] == pytest.approx(3500.0)
    assert f["A"]["traction_s"] == 3.0 and f["B"]["traction_s"] == 2.0


def test_zone_period_position_and_track_filters():
    tr = _trains(TWO_TRAINS)
    assert zone_mean_useful_voltage(tr, period_s=(0.0, 1.0)) == pytest.approx((3000 + 2800 + 3400) / 3)
    assert zone_mean_useful_voltage(tr, zone_m=(1500.0, 3500.0)) == pytest.approx((2600 + 3600) / 2)
    assert zone_mean_useful_voltage(tr, tracks=["2"]) is None
    assert zone_mean_useful_voltage(tr, period_s=(1.5, 2.5), zone_m=(0.0, 1000.0)) is None


def test_time_below_umin1_above_umax1():
    dt = 0.5
    v = [1900.0, 1999.0, 2000.0, 3000.0, 3600.0, 3601.0, 3700.0, np.nan, 3650.0]
    tr = _trains({"T": (v, [1e6] * len(v))}, dt)
    f = train_figures(tr, dt)["T"]
    assert f["time_below_umin1_s"] == 2 * dt  # 1900, 1999 (2000 is not below)
    assert f["time_above_umax1_s"] == 3 * dt  # 3601, 3700, 3650 (3600 is not above; NaN is off the network)
    assert f["longest_above_umax1_s"] == 2 * dt
    assert f["min_pantograph_voltage_v"] == 1900.0 and f["max_pantograph_voltage_v"] == 3700.0
    # the NaN step is not a traction step
    assert f["traction_s"] == 8 * dt
    g = train_figures(tr, dt, umin1_v=2500.0, umax1_v=3650.0)["T"]
    assert g["time_below_umin1_s"] == 3 * dt and g["time_above_umax1_s"] == 1 * dt  # 3700 only


def test_max_pantograph_current_per_train():
    tr = _trains(TWO_TRAINS)
    f = train_figures(tr, 1.0)
    assert f["A"]["max_pantograph_current_a"] == pytest.approx(4e6 / 2600.0)
    assert f["A"]["max_regen_current_a"] == pytest.approx(2e6 / 3500.0)
    assert f["B"]["max_pantograph_current_a"] == pytest.approx(1e6 / 3400.0)
    assert f["B"]["max_regen_current_a"] == 0.0


# --- the summary dict ------------------------------------------------------------------------------------------------

def test_supply_quality_is_json_ready_without_nan():
    tr = _trains({**TWO_TRAINS, "idle": ([3700.0, np.nan], [0.0, 0.0])})
    q = supply_quality(tr, _subs(np.full(30, 1e6), 1.0), 1.0, zone_min_v=2700.0, train_min_v=2900.0)
    json.dumps(q, allow_nan=False)  # raises on NaN / inf
    assert q["zone"]["u_mean_useful_v"] == pytest.approx(3080.0)
    assert q["zone"]["traction_samples"] == 5 and q["zone"]["traction_s"] == 5.0
    assert q["zone"]["ok"] is True
    assert q["trains"]["A"]["u_mean_useful_ok"] is False and q["trains"]["B"]["u_mean_useful_ok"] is True
    assert q["trains"]["idle"]["u_mean_useful_v"] is None and q["trains"]["idle"]["u_mean_useful_ok"] is None
    assert q["trains"]["idle"]["time_above_umax1_s"] == 1.0
    assert q["substations"]["SS1"]["windows"]["1min"]["truncated"] is True
    assert (q["umin1_v"], q["umax1_v"], q["dt_s"]) == (2000.0, 3600.0, 1.0)


def test_empty_tables():
    empty_t = _trains({"A": ([3000.0], [1e6])}).iloc[0:0]
    empty_s = _subs(np.zeros(1), 1.0).iloc[0:0]
    q = supply_quality(empty_t, empty_s, 0.5)
    assert q["zone"]["u_mean_useful_v"] is None
    assert q["trains"] == {} and q["substations"] == {}
    with pytest.raises(ValueError, match="dt_s"):
        supply_quality(empty_t, empty_s, 0.0)


def test_on_a_real_snapshot_series():
    """Three steps of a Direttissima snapshot: the figures agree with the solver's own columns."""
    import railnet
    from railnet import paths
    from railnet.power import solve_snapshot

    topo = railnet.load_topology(paths.topologies_dir() / "direttissima.yaml")
    t_rows, s_rows = [], []
    for k, x in enumerate([32e3, 36.6e3, 41e3]):
        snap = solve_snapshot(topo, pd.DataFrame({"track": ["1"], "position_m": [x], "power_w": [6e6]}))
        ld = snap.loads.iloc[0]
        t_rows.append({"train_id": "T", "track": "1", "t_s": float(k), "position_m": x,
                       "pantograph_voltage_v": ld["voltage_v"], "pantograph_current_a": ld["current_a"],
                       "power_pantograph_w": ld["accepted_power_w"]})
        s_rows.append(snap.substations.assign(t_s=float(k))[["t_s", "id", "voltage_v", "current_a", "power_w",
                                                              "conducting"]])
    tr, ss = pd.DataFrame(t_rows), pd.concat(s_rows, ignore_index=True)
    q = supply_quality(tr, ss, 1.0)
    assert q["trains"]["T"]["u_mean_useful_v"] == pytest.approx(tr["pantograph_voltage_v"].mean())
    assert 3000.0 < q["zone"]["u_mean_useful_v"] < 3700.0
    assert q["trains"]["T"]["max_pantograph_current_a"] == pytest.approx(tr["pantograph_current_a"].max())
    peak = ss.groupby("id")["power_w"].max()
    for sid, f in q["substations"].items():
        assert f["peak_power_w"] == pytest.approx(peak[sid])
        assert f["windows"]["1min"]["truncated"] is True

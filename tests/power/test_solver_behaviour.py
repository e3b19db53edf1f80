"""Solver behaviour: limits, low-voltage limitation, limiter, curtailment, balance, warm start, properties."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from railnet.power import LimiterFilter, PowerNetwork, PowerOptions, first_order_step, solve_snapshot

from .helpers import bilateral, topo

TWO_TRACK = {
    "contact_line_ohm_per_km": 0.05,
    "substations": [{"id": f"S{i}", "km": 12.0 * i, "voltage_v": 3700, "resistance_ohm": 0.09} for i in range(4)],
    "paralleling_posts": [{"km": 6.0 + 12.0 * i, "resistance_ohm": 0.001} for i in range(3)],
}


def _balance(st) -> float:
    trac = np.clip(st.accepted_power_w, 0, None).sum()
    regen = np.clip(-st.accepted_power_w, 0, None).sum()
    return st.source_power_w - st.grid_return_w - st.substation_losses_w - st.line_losses_w - trac + regen


def test_droop_power_limit_keeps_busbar_within_rating():
    t = bilateral(max_power_w=2.0e6)
    snap = solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [5000.0], "power_w": [6e6]}))
    s = snap.substations
    assert s["limited"].all()
    np.testing.assert_allclose(s["power_w"], 2.0e6, rtol=1e-9)
    # unlimited network supplies more at a higher voltage
    free = solve_snapshot(bilateral(), pd.DataFrame({"track": ["1"], "position_m": [5000.0], "power_w": [6e6]}))
    assert free.loads["voltage_v"].iloc[0] > snap.loads["voltage_v"].iloc[0]
    assert snap.converged and abs(snap.residual_w) < 1e-3


def test_thesis_power_rule_limits_source_emf_power():
    t = bilateral(max_power_w=2.0e6)
    snap = solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [5000.0], "power_w": [6e6]}),
                          PowerOptions(substation_limit="thesis"))
    s = snap.substations
    i = s["current_a"].to_numpy()
    emf = s["voltage_v"].to_numpy() + 0.1 * i
    np.testing.assert_allclose(emf * i, 2.0e6, rtol=1e-9)  # V_ESS = W_max / I_ESS
    # below the limit the rule leaves the source alone
    low = solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [5000.0], "power_w": [1e6]}),
                         PowerOptions(substation_limit="thesis"))
    assert not low.substations["limited"].any()


def test_current_limit():
    t = bilateral(max_current_a=500.0)
    snap = solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [5000.0], "power_w": [5e6]}))
    np.testing.assert_allclose(snap.substations["current_a"], 500.0, atol=1e-6)
    assert snap.loads["current_a"].iloc[0] == pytest.approx(1000.0, abs=1e-6)


def test_low_voltage_limitation_curtails_smoothly():
    t = bilateral(length_km=40.0, rho=0.1)
    net = PowerNetwork(t)
    prev = None
    for p in np.linspace(1e6, 30e6, 60):
        st = net.solve(np.array([0]), np.array([20000.0]), np.array([p]))
        assert st.converged and np.isfinite(st.voltage_v).all()
        v = st.voltage_v[0]
        assert v > 2000.0
        if v >= 2700.0 + 1e-6:
            assert st.curtailed_w[0] == pytest.approx(0.0, abs=1e-3)
        else:  # current falls linearly towards zero at 2000 V (rounded ends)
            k = st.accepted_power_w[0] / p
            assert 0.0 <= k < 1.0 and k == pytest.approx((v - 2000) / 700, abs=0.04)
            assert st.curtailed_w[0] == pytest.approx(p - st.accepted_power_w[0])
        if prev is not None:
            assert v <= prev + 1e-9  # more demand, lower voltage
        prev = v


def test_curtailment_without_lv_limitation():
    t = bilateral(length_km=40.0, rho=0.1)
    snap = solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [20000.0], "power_w": [40e6]}),
                          PowerOptions(lv_limitation=False))
    assert snap.curtailed and 0.0 < snap.scale < 1.0
    row = snap.loads.iloc[0]
    assert row["curtailed_w"] > 0 and np.isfinite(row["voltage_v"]) and row["voltage_v"] > 0
    assert row["accepted_power_w"] + row["curtailed_w"] == pytest.approx(40e6, rel=1e-6)
    # without the limitation a point below Umin2 = 2000 V is not accepted: the train gets what it can at 2000 V
    req = (0.1 + 2.0) ** 2 / (2 * 0.1 + 4.0)
    assert row["voltage_v"] == pytest.approx(2000.0, abs=5.0)
    assert row["accepted_power_w"] == pytest.approx(2000.0 * (3600.0 - 2000.0) / req, rel=2e-3)


def test_limiter_clamps_and_sends_excess_to_rheostat():
    t = bilateral()
    loads = pd.DataFrame({"track": ["1", "1"], "position_m": [9000.0, 1000.0], "power_w": [-6e6, 0.5e6],
                          "max_voltage_v": [3750.0, np.nan]})
    snap = solve_snapshot(t, loads)
    r = snap.loads.iloc[0]
    assert r["clamped"] and r["voltage_v"] == pytest.approx(3750.0, abs=1e-3)
    assert r["rheostat_w"] > 0 and -r["accepted_power_w"] + r["rheostat_w"] == pytest.approx(6e6)
    assert not snap.substations["conducting"].iloc[1] and snap.substations["current_a"].iloc[1] == 0.0
    assert abs(snap.residual_w) < 1e-3


def test_reversible_substation_returns_power():
    t = bilateral(reversible=True, return_efficiency=0.9)
    snap = solve_snapshot(t, pd.DataFrame({"track": ["1"], "position_m": [8000.0], "power_w": [-3e6]}))
    s = snap.substations
    assert (s["current_a"] < 0).all() and s["conducting"].all()
    assert snap.grid_return_w > 0 and abs(snap.residual_w) < 1e-3
    into = -(s["voltage_v"] + 0.1 * s["current_a"]) * s["current_a"]
    assert snap.grid_return_w == pytest.approx(0.9 * into.sum())


def test_warm_start_matches_cold_and_state_has_no_nan():
    t = topo(TWO_TRACK, 36.0, ("1", "2"))
    net = PowerNetwork(t)
    rng = np.random.default_rng(3)
    for _ in range(30):
        n = int(rng.integers(0, 12))
        ti = rng.integers(0, 2, n)
        x = rng.uniform(0, 36000, n)
        p = rng.uniform(-4e6, 6e6, n)
        warm = net.solve(ti, x, p)
        cold = PowerNetwork(t).solve(ti, x, p)
        np.testing.assert_allclose(warm.voltage_v, cold.voltage_v, atol=1e-5)
        np.testing.assert_allclose(warm.sub_current_a, cold.sub_current_a, atol=1e-4)
        for arr in (warm.voltage_v, warm.current_a, warm.sub_voltage_v, warm.node_voltage_v):
            assert np.isfinite(arr).all()
        assert abs(_balance(warm)) < 1e-3


def test_per_train_warm_start_matches_cold_through_mode_changes():
    """Each train started from its own port parameter of the step before (``port_s``, as the engine does) gives
    the cold solve's operating point, also where trains switch between drawing, idle, regeneration and the
    limiter's clamp from one step to the next (the start is put on the branch of the mode now)."""
    t = topo(TWO_TRACK, 36.0, ("1", "2"))
    net = PowerNetwork(t, PowerOptions(max_voltage_v=3800.0))
    rng = np.random.default_rng(11)
    n = 10
    ti = np.arange(n) % 2
    x = rng.uniform(1000.0, 35000.0, n)
    s_prev = None
    modes = set()
    for _ in range(40):
        x = np.clip(x + rng.uniform(30.0, 80.0, n) * np.where(ti == 0, 1.0, -1.0), 0.0, 36000.0)
        p = rng.choice([-5e6, -1e6, 0.0, 2e6, 6e6], n) * rng.uniform(0.5, 1.0, n)
        warm = net.solve(ti, x, p, port_s=s_prev)
        cold = PowerNetwork(t, PowerOptions(max_voltage_v=3800.0)).solve(ti, x, p)
        assert warm.converged and warm.scale == cold.scale
        np.testing.assert_allclose(warm.voltage_v, cold.voltage_v, atol=1e-5)
        np.testing.assert_allclose(warm.accepted_power_w, cold.accepted_power_w, atol=1e-2)
        np.testing.assert_array_equal(warm.clamped, cold.clamped)
        assert np.isfinite(warm.port_s).all()
        modes.update(zip(np.sign(p).tolist(), warm.clamped.tolist(), strict=True))
        s_prev = warm.port_s
    assert {(1.0, False), (-1.0, False), (-1.0, True), (0.0, False)} <= modes  # every branch was crossed


def test_blocked_line_fed_by_a_clamped_train_is_not_curtailed():
    """Rimini - Bologna, every rectifier blocked: a train regenerating 447 kW at its 3900 V clamp feeds, 104 km
    away, a train at a platform drawing 250 kW of auxiliaries. Newton misses that point from the no-load start
    and from the nodes' voltages; the curtailment search then converges at every scale up to 1 - 2^-14 and
    continues from there to the full demand, so nothing is curtailed (it used to report 15 W)."""
    from railnet.io.loader import load_topology

    net = PowerNetwork(load_topology("topologies/rimini_bologna.yaml"))
    st = net.solve(np.array([0, 1]), np.array([2758.0, 106862.03607048]), np.array([250000.0, -447266.03422111]))
    assert st.converged and st.scale == 1.0 and not st.curtailed
    assert st.curtailed_w.max() < 1e-6
    np.testing.assert_array_equal(st.clamped, [False, True])
    assert not st.sub_conducting.any()
    assert st.accepted_power_w[0] == pytest.approx(250000.0, abs=1e-3)
    assert abs(_balance(st)) < 1e-3


def test_simplified_topology_folds_positions():
    t = topo(TWO_TRACK, 36.0, ("1", "2"))
    simp = PowerNetwork(t, PowerOptions(simplified=True))
    assert len(simp.sub_ids) == 2
    a = simp.solve(np.array([0]), np.array([4000.0]), np.array([3e6]))
    b = simp.solve(np.array([0]), np.array([28000.0]), np.array([3e6]))  # same place in the third span
    np.testing.assert_allclose(a.voltage_v, b.voltage_v, atol=1e-6)


def test_limiter_filter_first_order():
    f = LimiterFilter(tau_s=2.0)
    f.reset(n=1)
    y = [f.update(np.array([1000.0]), 0.1)[0] for _ in range(200)]
    assert y[-1] == pytest.approx(1000.0, rel=1e-4)  # K = 1: settles on the clamp
    assert y[19] == pytest.approx(1000.0 * (1 - np.exp(-2.0 / 2.0)), rel=1e-9)  # after one time constant
    assert first_order_step(np.array([0.0]), np.array([10.0]), 1.0, 0.0, 0.5)[0] == 5.0


def test_disconnected_and_empty():
    t = bilateral()
    net = PowerNetwork(t)
    st = net.solve(np.array([], dtype=int), np.array([]), np.array([]))
    assert st.converged and np.allclose(st.sub_voltage_v, 3600.0) and st.line_losses_w == pytest.approx(0, abs=1e-6)
    st = net.solve(np.array([0, 0]), np.array([-50.0, 20000.0]), np.array([1e6, -1e6]))
    assert not st.connected.any() and st.curtailed_w[0] == 1e6 and st.rheostat_w[1] == 1e6


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, 1), st.floats(0, 36000), st.floats(-8e6, 12e6)), max_size=25),
       st.sampled_from([3700.0, 3900.0]))
def test_property_voltages_physical(trains, vmax):
    t = topo(TWO_TRACK, 36.0, ("1", "2"))
    net = _NET.setdefault("two", PowerNetwork(t))
    ti = np.array([a for a, _, _ in trains], dtype=int)
    x = np.array([b for _, b, _ in trains])
    p = np.array([c for _, _, c in trains])
    s = net.solve(ti, x, p, np.full(len(p), vmax))
    assert s.converged
    v = s.voltage_v
    assert np.isfinite(v).all() and (v >= 2000.0 - 1e-6).all() and (v <= max(vmax, 3700.0) + 0.01).all()
    assert (s.sub_current_a >= 0).all() and (s.sub_voltage_v <= 3700.0 + 0.01).all() or (p < 0).any()
    assert (s.curtailed_w >= 0).all() and (s.rheostat_w >= 0).all()
    assert (s.accepted_power_w[p > 0] <= p[p > 0] + 1e-3).all()
    assert (s.accepted_power_w[p < 0] >= p[p < 0] - 1e-3).all()
    assert abs(_balance(s)) < 1e-3 * max(1.0, np.abs(p).sum() / 1e6)


_NET: dict = {}

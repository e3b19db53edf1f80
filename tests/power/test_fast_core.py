"""The compiled solver core against the frozen numpy implementation it replaced (tests/power/reference_solver.py).

Random networks (1-4 tracks, 2-10 substations, posts, section gaps and neutral sections, feeders, reversible and
limited substations), random loads (drawing, regenerating, idle, off the line, low voltage, clamped, curtailed)
and storage converters at busbars and on the line, in sequences that exercise the warm start: every output field
must agree to round-off (1e-6 V, 1e-6 A, 1e-3 W), converged / curtailed / connected / clamped flags exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from railnet.power import PowerNetwork, PowerOptions
from railnet.power.solver import ConverterPorts

from . import reference_solver as ref
from .pinned_cases import random_network

FIELDS_V = ["voltage_v", "sub_voltage_v", "node_voltage_v", "conv_voltage_v"]
FIELDS_A = ["current_a", "sub_current_a", "conv_current_a"]
FIELDS_W = ["accepted_power_w", "rheostat_w", "curtailed_w", "sub_power_w", "conv_power_w"]
FLAGS = ["connected", "clamped", "sub_conducting", "sub_limited", "conv_connected", "conv_mode"]
SCALARS = ["source_power_w", "grid_return_w", "substation_losses_w", "line_losses_w", "storage_charge_w",
           "storage_discharge_w"]


def _converters(rng: np.random.Generator, net: PowerNetwork, n_tracks: int, length_km: float):
    k = int(rng.integers(1, 4))
    node = np.where(rng.random(k) < 0.5, net.m.sub_node[rng.integers(0, len(net.sub_ids), k)], -1)
    return ConverterPorts(node=node, v_charge_v=rng.uniform(3700, 3850, k), v_discharge_v=rng.uniform(3300, 3550, k),
                          p_charge_w=rng.uniform(0, 3e6, k), p_discharge_w=rng.uniform(0, 3e6, k),
                          track_index=rng.integers(0, n_tracks, k), position_m=rng.uniform(0, length_km * 1000, k),
                          droop_ohm=np.where(rng.random(k) < 0.5, 0.0, 0.05))


def _compare(a, b, where: str) -> None:
    for f in FIELDS_V:
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), atol=1e-6, rtol=0, err_msg=f"{where}: {f}")
    for f in FIELDS_A:
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), atol=1e-6, rtol=0, err_msg=f"{where}: {f}")
    for f in FIELDS_W:
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), atol=1e-3, rtol=1e-9, err_msg=f"{where}: {f}")
    for f in FLAGS:
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f"{where}: {f}")
    for f in SCALARS:
        assert getattr(a, f) == pytest.approx(getattr(b, f), abs=1e-3, rel=1e-9), f"{where}: {f}"
    assert (a.converged, a.curtailed) == (b.converged, b.curtailed), where
    assert a.scale == pytest.approx(b.scale, abs=1e-12), where


def _check_curtailed(a, b, new, old, args, where: str) -> None:
    """Curtailed snapshots: the bisection on the scale factor is not monotone beyond the network's limit, so a
    round-off difference can make one trial converge in one implementation and not in the other. Both must
    curtail, and each result must be the operating point of its own scaled demand (solved again from cold).
    Where every trial converged up to the search's top (1 - 2^-bisections), the compiled core continues from
    there to the full demand: it must find that point without curtailing, next to the reference's."""
    ti, x, p, vmax, conv = args
    top = 1.0 - 2.0 ** -new.options.bisections
    if not a.curtailed and b.scale == top:
        assert a.converged and a.scale == 1.0 and a.curtailed_w.max() < 1e-3, where
        np.testing.assert_allclose(a.voltage_v, b.voltage_v, atol=0.05, err_msg=where)
        new._V, old._V = a.node_voltage_v.copy(), b.node_voltage_v.copy()
        return
    assert a.curtailed and a.converged == b.converged, where
    for net, st in ((new, a), (old, b)):
        net.reset()
        again = net.solve(ti, x, np.where(p > 0, p * st.scale, p), vmax, converters=conv)
        assert again.converged and not again.curtailed, where
        np.testing.assert_allclose(again.voltage_v, st.voltage_v, atol=1e-5, err_msg=where)
    new._V, old._V = a.node_voltage_v.copy(), b.node_voltage_v.copy()


@pytest.mark.parametrize("options", [PowerOptions(), PowerOptions(substation_limit="thesis", diode_drop_v=0.7),
                                     PowerOptions(lv_limitation=False), PowerOptions(simplified=True)],
                         ids=["default", "thesis-drop", "no-lv", "simplified"])
def test_compiled_core_equals_numpy_reference(options: PowerOptions):
    rng = np.random.default_rng(20261214)
    cases = curtailed = 0
    for case in range(25):
        t, tracks, length = random_network(rng)
        new, old = PowerNetwork(t, options), ref.PowerNetwork(t, options)
        n = int(rng.integers(1, 25))
        ti = rng.integers(-1 if case % 5 == 0 else 0, len(tracks), n)  # -1: an unknown track (off the line)
        x = rng.uniform(-100.0, length * 1000 + 100.0, n)
        scale = float(rng.choice([1.0, 1.0, 3.0]))  # x3: low voltage, limitation, curtailment
        p = np.where(rng.random(n) < 0.35, -rng.uniform(0.2e6, 6e6, n), scale * rng.uniform(0.5e6, 6e6, n))
        p[rng.random(n) < 0.1] = 0.0
        vmax = np.where(rng.random(n) < 0.2, np.nan, rng.choice([3900.0, 3800.0, 3750.0], n))
        conv = _converters(rng, new, len(tracks), length) if rng.random() < 0.4 else None
        for step in range(3):  # warm-started sequence: trains move and change demand
            xs = x + 150.0 * step
            ps = p * (1.0 - 0.3 * step)
            a = new.solve(ti, xs, ps, vmax, converters=conv)
            b = old.solve(ti, xs, ps, vmax, converters=conv)
            if b.curtailed and a.scale != b.scale:
                _check_curtailed(a, b, new, old, (ti, xs, ps, vmax, conv), f"case {case} step {step}")
                curtailed += 1
            else:
                _compare(a, b, f"case {case} step {step}")
            cases += 1
    assert cases == 75
    assert curtailed <= 5


def test_injection_and_cold_reset_match():
    rng = np.random.default_rng(7)
    t, tracks, length = random_network(rng)
    new, old = PowerNetwork(t), ref.PowerNetwork(t)
    inj = np.zeros(new.n_nodes)
    inj[new.m.sub_node[0]] = 150.0
    ti = np.zeros(3, np.int64)
    x = np.array([1000.0, 2500.0, 2500.0])  # two trains at one point
    p = np.array([4e6, -2e6, 1e6])
    _compare(new.solve(ti, x, p, injection_a=inj), old.solve(ti, x, p, injection_a=inj), "injection")
    new.reset()
    old.reset()
    _compare(new.solve(ti, x, p), old.solve(ti, x, p), "reset")
    # no trains at all, and locate() unchanged
    e = np.zeros(0)
    _compare(new.solve(e.astype(np.int64), e, e), old.solve(e.astype(np.int64), e, e), "empty")
    for u, v in zip(new.locate(ti, x), old.locate(ti, x), strict=True):
        np.testing.assert_array_equal(u, v)


def test_inputs_of_any_layout_and_dtype():
    """Lists, read-only and strided arrays are accepted (the core is compiled for contiguous float64 / int64)."""
    t, _, _ = random_network(np.random.default_rng(3))
    net = PowerNetwork(t)
    x = np.array([1000.0, 0.0, 3000.0, 0.0])[::2]
    x.setflags(write=False)
    a = net.solve([0, 0], x, [2e6, -1e6])
    b = net.solve(np.array([0, 0], np.int32), np.array([1000.0, 3000.0]), np.array([2e6, -1e6], np.float32))
    np.testing.assert_allclose(a.voltage_v, b.voltage_v, atol=1e-6)

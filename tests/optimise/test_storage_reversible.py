"""The reversible substation of the optimiser (an inverter at the busbar: absorbs only, within its rating, with
its efficiency, into an ideal sink) against closed forms: one substation at km 0 and one regenerating train 5 km
away on 0.05 ohm/km (R = 0.25 ohm), the diode blocked (busbar above its 3700 V no-load voltage)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railnet.model.line import Line, Topology
from railnet.model.storage import StorageDevice
from railnet.optimise.storage_model import Option, Site, device_doc
from railnet.power import PowerNetwork
from railnet.power.storage import StorageBank

VC, VMAX, R, ETA = 3800.0, 3900.0, 0.25, 0.95  # inverter threshold (no-load + 100 V), limiter, line, efficiency


def _bank(p_lim_w: float) -> StorageBank:
    el = {"contact_line_ohm_per_km": 0.05, "substations": [
        {"id": "A", "km": 0.0, "voltage_v": 3700, "resistance_ohm": 0.09}]}
    topo = Topology(Line.model_validate({"name": "t", "length_km": 10.0, "tracks": [{"id": "1"}],
                                         "electrical": el}), "test")
    dev = StorageDevice.model_validate(device_doc("INV_A", Site("A", substation="A"),
                                                  Option("reversible", 0.0, p_lim_w), ETA))
    return StorageBank([dev], PowerNetwork(topo))


def _step(bank: StorageBank, p_regen_w: float, dt_s: float = 1.0):
    """The snapshot at ``p_regen_w`` over ``dt_s``: (state, step, energy into the sink [J])."""
    before = bank.ledger.j["storage_stored_change"]
    st, step = bank.solve_step(dt_s, np.array([0]), np.array([5000.0]), np.array([-p_regen_w]))
    assert st.converged
    return st, step, bank.ledger.j["storage_stored_change"] - before


def test_within_rating_holds_the_busbar_at_the_threshold():
    """V_t = (Vc + sqrt(Vc^2 + 4 R P)) / 2, I = P / V_t; the inverter takes Vc I; the grid gets eta Vc I."""
    bank = _bank(2e6)
    p = 0.8e6
    st, _, stored_j = _step(bank, p)
    vt = 0.5 * (VC + math.sqrt(VC**2 + 4 * R * p))
    i = p / vt
    assert st.voltage_v[0] == pytest.approx(vt, abs=1e-3) and st.rheostat_w[0] == pytest.approx(0.0, abs=1e-3)
    assert st.conv_voltage_v[0] == pytest.approx(VC, abs=1e-3)
    assert st.conv_power_w[0] == pytest.approx(VC * i, rel=1e-6)
    assert st.sub_current_a[0] == 0.0  # the rectifier blocks: everything goes back through the inverter
    assert stored_j == pytest.approx(ETA * VC * i * 1.0, rel=1e-6)  # over the 1 s step


def test_at_rating_the_train_clamps_and_the_rest_goes_to_its_rheostat():
    """Inverter at Plim: the busbar rises to Vb with Vb (Vmax - Vb) = Plim R; the train, clamped at Vmax, returns
    Vmax I with I = Plim / Vb; the rest of its braking power goes to its rheostat."""
    p_lim, p = 1e6, 2e6
    bank = _bank(p_lim)
    st, _, _ = _step(bank, p)
    vb = 0.5 * (VMAX + math.sqrt(VMAX**2 - 4 * p_lim * R))
    i = p_lim / vb
    assert st.conv_power_w[0] == pytest.approx(p_lim, rel=1e-6)
    assert st.conv_voltage_v[0] == pytest.approx(vb, abs=1e-2)
    assert -st.accepted_power_w[0] == pytest.approx(VMAX * i, rel=1e-5)
    assert st.rheostat_w[0] == pytest.approx(p - VMAX * i, rel=1e-5)


def test_never_discharges_and_sink_does_not_move():
    bank = _bank(2e6)
    st, step = bank.solve_step(1.0, np.array([0]), np.array([5000.0]), np.array([8e6]))  # a train drawing
    assert st.conv_power_w[0] == pytest.approx(0.0, abs=1e-6) and st.sub_current_a[0] > 0
    for _ in range(100):
        _step(bank, 0.8e6, 10.0)
    assert abs(step.soc[0] - 0.5) < 1e-12 and abs(bank.soc[0] - 0.5) < 1e-4


@pytest.mark.parametrize("p_regen_w", [0.95e6, 1.0e6, 1.1e6, 1.15e6])
def test_regeneration_into_the_regulating_converter_converges(p_regen_w):
    """Within the rating (2 MW) every regenerated power has the operating point of the first test. Between about
    0.95 and 1.15 MW no start of the solve found it until the start with the converters inside their charging
    region and the regenerating trains at the charge threshold was added (power/nodal.py)."""
    bank = _bank(2e6)
    st, _, _ = _step(bank, p_regen_w)
    vt = 0.5 * (VC + math.sqrt(VC**2 + 4 * R * p_regen_w))
    assert st.voltage_v[0] == pytest.approx(vt, abs=1e-3)

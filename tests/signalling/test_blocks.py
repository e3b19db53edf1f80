"""Block system unit checks: aspects, L2 authorities, moving block walls, mixed sections, constraints, bad data."""

from __future__ import annotations

import numpy as np
import pytest

from railnet.signalling.blocks import (
    CONVENTIONAL,
    ETCS_L2,
    ETCS_L3,
    BlockError,
    BlockSystem,
    EmergencyStop,
    MovingBlock,
    RedSignal,
    Section,
    SpeedRestriction,
    TrackLayout,
    safety_distance_m,
)

IDS = tuple(f"S{k}" for k in range(6))
XS = tuple(float(x) for x in range(0, 6000, 1000))


def _lay(system="etcs_l2", sections=None, direction=1):
    return TrackLayout("1", direction, IDS, XS, 0.0, 6000.0, sections or (Section(0.0, 6000.0, system),))


def _update(bs, heads, v=None, t=0.0, length=100.0, direction=1):
    n = len(heads)
    return bs.update(t, [f"t{k}" for k in range(n)], ["1"] * n, np.full(n, direction), np.asarray(heads, float),
                     np.full(n, length), np.zeros(n) if v is None else np.asarray(v, float), np.ones(n))


def test_three_aspects_and_l2_authority_to_block_ends():
    bs = BlockSystem([_lay()])
    st = _update(bs, [3500.0, 1200.0])  # leader occupies block S3 [3000, 4000)
    assert bs.aspects("1", 1) == {"S0": "yellow", "S1": "red", "S2": "yellow", "S3": "red",
                                  "S4": "green", "S5": "green"}
    assert st.eoa_ahead_m[1] == pytest.approx(3000.0 - 1200.0)  # EOA at the start of the occupied block
    assert st.svl_ahead_m[1] == pytest.approx(st.eoa_ahead_m[1] + 50.0)
    assert np.isinf(st.eoa_ahead_m[0]) and st.system[1] == ETCS_L2
    # the leader's tail still in block S2: the follower's authority ends at S2
    st = _update(bs, [3050.0, 1200.0])
    assert st.eoa_ahead_m[1] == pytest.approx(2000.0 - 1200.0)


def test_red_signal_injection_and_aspect_events():
    bs = BlockSystem([_lay()], constraints=[RedSignal("S4", 10.0, 20.0)])
    assert np.isinf(_update(bs, [1500.0], t=0.0).eoa_ahead_m[0])
    assert _update(bs, [1500.0], t=10.0).eoa_ahead_m[0] == pytest.approx(2500.0)
    assert np.isinf(_update(bs, [1500.0], t=20.0).eoa_ahead_m[0])
    changes = [(e.subject, e.detail) for e in bs.events if e.event == "aspect"]
    assert ("S4", "green -> red") in changes and ("S3", "green -> yellow") in changes
    assert ("S4", "red -> green") in changes


def test_hard_and_soft_wall():
    hard = BlockSystem([_lay("etcs_l3")], MovingBlock("hard", 50.0))
    st = _update(hard, [3000.0, 1000.0], v=[30.0, 30.0])
    assert st.system[1] == ETCS_L3
    assert st.eoa_ahead_m[1] == pytest.approx(3000.0 - 100.0 - 50.0 - 1000.0)
    soft = BlockSystem([_lay("etcs_l3")], MovingBlock("soft", 50.0))
    st = _update(soft, [3000.0, 1000.0], v=[30.0, 30.0])
    assert st.eoa_ahead_m[1] == pytest.approx(3000.0 - 100.0 - 50.0 - 1000.0 + 30.0 ** 2 / 2.0)
    # Eq 2.3 / 2.4 separations, never below the margin
    s_hard = safety_distance_m("hard", 30.0, 30.0, 0.8, 1.2, 2.0, 50.0)
    s_soft = safety_distance_m("soft", 30.0, 30.0, 0.8, 1.2, 2.0, 50.0)
    assert s_hard == pytest.approx(60.0 + 900 / 1.6) and s_soft == pytest.approx(60.0 + 900 / 1.6 - 900 / 2.4)
    assert safety_distance_m("soft", 10.0, 60.0, 0.8, 1.2, 1.0, 50.0) == 50.0


def test_mixed_sections_direttissima_style():
    secs = (Section(0.0, 1950.0, "conventional"), Section(1950.0, 4500.0, "etcs_l2"),
            Section(4500.0, 6000.0, "conventional"))
    bs = BlockSystem([_lay(sections=secs)])
    st = _update(bs, [500.0, 2500.0, 5000.0])
    assert list(st.system) == [CONVENTIONAL, ETCS_L2, CONVENTIONAL]
    assert list(st.etcs) == [False, True, False]


def test_conventional_driver_knowledge_and_spad():
    lay = TrackLayout("1", 1, IDS, XS, 0.0, 6000.0, (Section(0.0, 6000.0, "conventional"),), sighting_m=200.0)
    bs = BlockSystem([lay], constraints=[RedSignal("S3", 0.0)])
    # passed S1 at yellow? S2 shows yellow (S3 red); before sighting S2 the authority is S2 + 1 block after a green
    st = _update(bs, [1500.0])
    assert st.eoa_ahead_m[0] == pytest.approx(3000.0 - 1500.0)  # S1 was green: authority to S3
    st = _update(bs, [1850.0])  # S2 sighted, yellow: authority to S3
    assert st.eoa_ahead_m[0] == pytest.approx(3000.0 - 1850.0)
    _update(bs, [2990.0])
    st = _update(bs, [3010.0])  # passes S3 at red
    assert st.emergency[0] and any(e.event == "spad" and e.subject == "t0" for e in bs.events)


def test_emergency_stops_and_speed_restrictions():
    bs = BlockSystem([_lay()], constraints=[EmergencyStop(5.0, 6.0, location_m=2500.0),
                                            EmergencyStop(7.0, 8.0, train_ids=("t1",)),
                                            SpeedRestriction("1", 1000.0, 1500.0, 10.0, 0.0, direction=1)])
    st = _update(bs, [1000.0, 5500.0], t=5.0)
    assert st.eoa_ahead_m[0] == pytest.approx(1500.0) and st.emergency[1] and not st.emergency[0]
    st = _update(bs, [1000.0, 5500.0], t=7.0)
    assert list(st.emergency) == [False, True]
    assert st.speed_restrictions[0] == [(1000.0, 1500.0, 10.0)]


def test_decreasing_direction():
    lay = _lay(direction=-1)
    bs = BlockSystem([lay])
    # running towards decreasing km: a train at 2500 m ahead of one at 4500 m; block of S2 [2000 -> 1000)
    st = bs.update(0.0, ["a", "b"], ["1", "1"], np.array([-1, -1]), np.array([2500.0, 4500.0]),
                   np.array([100.0, 100.0]), np.zeros(2))
    assert st.eoa_ahead_m[1] == pytest.approx(4500.0 - 3000.0)


@pytest.mark.parametrize("kw, field", [
    (dict(signal_m=(0.0, 2000.0, 1000.0, 3000.0, 4000.0, 5000.0)), "signal_m[2]"),
    (dict(sections=(Section(0.0, 3000.0, "etcs_l2"), Section(2000.0, 6000.0, "conventional"))), "sections[1].from_m"),
    (dict(sections=(Section(0.0, 6000.0, "etcs_l9"),)), "sections[0].system"),
    (dict(direction=0), "direction"),
])
def test_bad_layouts_name_the_field(kw, field):
    base = dict(track="1", direction=1, signal_ids=IDS, signal_m=XS, start_m=0.0, end_m=6000.0)
    base.update(kw)
    with pytest.raises(BlockError) as ei:
        TrackLayout(**base)
    assert str(ei.value).startswith(field + ":")


def test_unknown_signal_in_constraint():
    with pytest.raises(BlockError, match="unknown signal"):
        BlockSystem([_lay()], constraints=[RedSignal("X9", 0.0)])


def test_information_point_ahead():
    """Conventional: the next point where the authority can extend is the next signal's sighting point; ETCS: now."""
    lay = TrackLayout("1", 1, IDS, XS, 0.0, 6000.0, (Section(0.0, 3000.0, "conventional"),
                                                       Section(3000.0, 6000.0, "etcs_l2")), sighting_m=200.0)
    bs = BlockSystem([lay])
    st = _update(bs, [1500.0, 3500.0])
    assert st.info_ahead_m[0] == pytest.approx(2000.0 - 200.0 - 1500.0) and st.info_ahead_m[1] == 0.0
    st = _update(bs, [1850.0, 3500.0])  # S2 sighted: the next information is S3's sighting point
    assert st.info_ahead_m[0] == pytest.approx(3000.0 - 200.0 - 1850.0)
    assert st.next_signal[0] == "S2" and st.next_signal[1] == "S4"


def test_state_follows_a_train_when_the_train_list_changes():
    """The per-train memory (last signal passed, SPAD) is keyed by train id, not by position in the list."""
    lay = TrackLayout("1", 1, IDS, XS, 0.0, 6000.0, (Section(0.0, 6000.0, "conventional"),), sighting_m=200.0)
    bs = BlockSystem([lay], constraints=[RedSignal("S3", 0.0)])
    args = lambda heads: (np.full(len(heads), 1), np.asarray(heads, float), np.full(len(heads), 100.0),  # noqa: E731
                          np.zeros(len(heads)), np.ones(len(heads)))
    bs.update(0.0, ["a"], ["1"], *args([2990.0]))
    st = bs.update(1.0, ["b", "a"], ["1", "1"], *args([500.0, 3010.0]))  # a passes S3 at red
    assert st.emergency[1] and not st.emergency[0]

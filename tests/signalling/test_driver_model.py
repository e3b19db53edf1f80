"""Driver model checks: pass-through without signalling, lower of mission and permitted, reaction time, late driver."""

from __future__ import annotations

import numpy as np
import pytest
from test_supervision_harness import PointTrain, simulate

from railnet.physics.forces import SERVICE_BRAKE_REQUEST
from railnet.signalling.driver_model import DriverError, DriverModel, DriverSpec, brake_commands
from railnet.signalling.supervision import (
    EMERGENCY_BRAKE,
    INDICATION,
    NO_BRAKE,
    NORMAL,
    SERVICE_BRAKE,
    WARNING,
    SupervisionState,
)


def _state(perm, ahead, status=NORMAL, interv=NO_BRAKE, active=True):
    a = np.array
    return SupervisionState(a([perm]), a([perm]), a([perm]), a([perm + 1]), a([perm + 2]), a([perm + 3]), a([ahead]),
                            a([0]), a([status]), a([interv]), a([np.inf]), a([np.inf]), a([active]))


def test_pass_through_without_signalling():
    d = DriverModel([DriverSpec()])
    out = d.command(0.0, np.array([0.0]), np.array([10.0]), np.array([0.37]), 0.5)
    assert out.a_cmd_mps2[0] == 0.37 and not out.engaged[0]


def test_reaction_time_then_follows_the_lower_profile():
    d = DriverModel([DriverSpec(reaction_s=1.0)])
    t, acts = 0.0, []
    for _ in range(4):
        acts.append(d.command(t, np.array([0.0]), np.array([30.0]), np.array([0.5]), 0.5, _state(29.0, 28.0))
                    .a_cmd_mps2[0])
        t += 0.5
    # during the reaction he neither brakes nor accelerates beyond the limit; then he brakes onto the curve
    assert acts[0] == 0.0 and acts[1] == 0.0 and acts[2] == pytest.approx((28.0 - 30.0) / 0.5)


def test_late_driver_waits_for_the_warning():
    d = DriverModel([DriverSpec(reaction_s=0.5, late=True)])
    out = d.command(0.0, np.array([0.0]), np.array([30.0]), np.array([0.5]), 0.5, _state(29.0, 28.0, INDICATION))
    assert out.a_cmd_mps2[0] == 0.5  # still accelerating
    d.command(0.5, np.array([0.0]), np.array([30.0]), np.array([0.5]), 0.5, _state(29.0, 28.0, WARNING))
    out = d.command(1.0, np.array([0.0]), np.array([30.0]), np.array([0.5]), 0.5, _state(29.0, 28.0, WARNING))
    assert out.a_cmd_mps2[0] < 0 and d.alert[0]


def test_brake_commands():
    a, req, emg = brake_commands(np.array([0.3, 0.3, 0.3]), SupervisionState(
        *[np.zeros(3)] * 7, np.zeros(3), np.zeros(3), np.array([NO_BRAKE, SERVICE_BRAKE, EMERGENCY_BRAKE]),
        np.zeros(3), np.zeros(3), np.ones(3, dtype=bool)))
    assert a[0] == 0.3 and np.isnan(req[0]) and req[1] == SERVICE_BRAKE_REQUEST and list(emg) == [False, False, True]


def test_mission_below_permitted_is_followed_exactly_with_signalling_on():
    """Fig 3.27: where the mission profile is the lower one, the train runs on it."""
    tr = [PointTrain("a", 30.0, [8000.0], v_line=60.0)]
    on = simulate(tr, until_s=200.0)
    off = simulate(tr, signalling=False, until_s=200.0)
    assert all(np.array_equal(a, b) for a, b in zip(on.s, off.s, strict=True))


@pytest.mark.parametrize("kw", [dict(reaction_s=-1.0), dict(stop_deceleration_mps2=0.0)])
def test_bad_driver_data(kw):
    with pytest.raises(DriverError):
        DriverSpec(**kw)


def test_no_acceleration_beyond_the_stopping_speed_at_the_next_information_point():
    """EOA 3000 m ahead, the next signal sighted in 300 m: at 0.5 m/s2 the driver may only reach the speed from which
    he can stop within the remaining 2700 m; above it he holds, he does not brake (the own curve is not binding)."""
    d = DriverModel([DriverSpec(reaction_s=0.0, stop_deceleration_mps2=0.5, stop_margin_m=0.0)])
    v_cap = np.sqrt(2 * 0.5 * 2700.0)
    s, eoa, info = np.array([0.0]), np.array([3000.0]), np.array([300.0])
    below = d.command(0.0, s, np.array([v_cap - 5.0]), np.array([0.6]), 0.5, None, eoa, info).a_cmd_mps2[0]
    assert 0.0 < below <= 0.6
    above = d.command(0.5, s, np.array([v_cap + 1.0]), np.array([0.6]), 0.5, None, eoa, info).a_cmd_mps2[0]
    assert above == 0.0
    # without the information point (ETCS) he may accelerate up to his stopping curve
    free = d.command(1.0, s, np.array([v_cap + 1.0]), np.array([0.6]), 0.5, None, eoa, None).a_cmd_mps2[0]
    assert free == 0.6

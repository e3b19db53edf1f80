"""The single implementations of the step's formulas against closed forms or an independent library."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from railnet.physics.forces import acceleration_mps2, phase_mean_speed_mps
from railnet.physics.power_chain import chain_efficiency, pantograph_power_w
from railnet.signalling.subset026 import G_SUBSET026_MPS2
from railnet.units import G_MPS2, KMH, MPS_TO_KMH


def test_efficiency_map_is_scipy_bilinear_on_clipped_points():
    rng = np.random.default_rng(3)
    gf, gv = np.array([0.0, 5e4, 1.5e5, 3e5]), np.array([0.0, 10.0, 30.0, 55.0, 80.0])
    tab = rng.uniform(0.7, 0.95, (4, 5))
    ref = RegularGridInterpolator((gf, gv), tab)
    for f, v in rng.uniform([-1e5, -10.0], [4e5, 95.0], (500, 2)):
        want = ref([[np.clip(abs(f), gf[0], gf[-1]), np.clip(abs(v), gv[0], gv[-1])]])[0]
        assert chain_efficiency(0.5, gf, gv, tab, 4, 5, f, v) == pytest.approx(want, abs=1e-12)
    assert chain_efficiency(0.83, gf, gv, tab, 0, 0, 1e5, 20.0) == 0.83  # no map: the constant


@pytest.mark.parametrize("v, a, T, want", [
    (20.0, -1.0, 10.0, 15.0),   # still moving at the end: v + aT/2
    (20.0, -4.0, 10.0, 10.0),   # stops after 5 s (first half of the phase): v/2 while moving
    (20.0, -2.5, 10.0, 10.0),   # stops after 8 s (second half): still v/2, not v + aT/2 = 7.5
    (0.0, 0.5, 4.0, 1.0),       # starting from rest
])
def test_mean_speed_while_moving(v, a, T, want):
    assert phase_mean_speed_mps(v, a, T) == pytest.approx(want)
    tm = min(T, -v / a) if a < 0 else T  # closed form: distance over time moving
    assert phase_mean_speed_mps(v, a, T) == pytest.approx((v * tm + 0.5 * a * tm * tm) / tm)


def test_pantograph_power_and_acceleration():
    eta, v = 0.85, 30.0
    assert pantograph_power_w(2e5, 0.0, v, eta, 3e5, True) == pytest.approx(2e5 * v / eta + 3e5)
    assert pantograph_power_w(0.0, 1e5, v, eta, 3e5, True) == pytest.approx(3e5 - 1e5 * v * eta)
    assert pantograph_power_w(0.0, 1e5, v, eta, 3e5, False) == pytest.approx(3e5)  # rheostat: nothing returned
    assert acceleration_mps2(3e5, 0.0, 0.0, 1e4, 2e4, 4.2e5) == pytest.approx(2.7e5 / 4.2e5)


def test_one_definition_of_the_constants():
    assert G_MPS2 == 9.80665 and G_SUBSET026_MPS2 == 9.81
    assert KMH * MPS_TO_KMH == pytest.approx(1.0)


def test_scalar_interp_is_numpy_interp():
    from railnet.engine.kernels import interp

    rng = np.random.default_rng(1)
    for n in (1, 2, 5, 37):
        xp = np.sort(rng.uniform(0.0, 1e5, n))
        if n > 3:
            xp[2] = xp[3]  # a repeated breakpoint (a step in a profile)
        fp = rng.uniform(-50.0, 300.0, n)
        for x in np.concatenate([rng.uniform(-1e4, 1.1e5, 500), xp]):
            assert interp(x, xp, fp) == pytest.approx(np.interp(x, xp, fp), rel=1e-12, abs=1e-12)

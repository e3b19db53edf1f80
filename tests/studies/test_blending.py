"""The ``electric_request`` blending (thesis percen_fren): a braking request is a fraction of the electric brake
curve, held at its peak where the curve fades; electric first, the pneumatic brake only fills in the fade."""

from __future__ import annotations

import numpy as np
import pytest

from railnet import paths
from railnet.io.loader import load_vehicle
from railnet.physics.forces import resolve
from railnet.physics.vehicle import Fleet, VehicleParams

KMH = 1 / 3.6


def e464(strategy: str) -> Fleet:
    v = load_vehicle(paths.rollingstock_dir() / "e464_5vivalto.yaml")
    v = v.model_copy(update={"blending": v.blending.model_copy(update={"strategy": strategy})})
    return Fleet([VehicleParams.from_model(v)])


def brake(fl: Fleet, v_kmh: float, request: float) -> tuple[float, float]:
    fs = resolve(fl, np.array([v_kmh * KMH]), 0.0, 0.0, np.nan, np.array([request]), False, False)
    return float(fs.brake_electric_n[0]), float(fs.brake_pneumatic_n[0])


@pytest.mark.parametrize("req", [0.3, 0.7, 1.0])
def test_request_scales_the_electric_curve(req: float) -> None:
    fl = e464("electric_request")
    # the bundled E464 curve: 3 MW / v between 72 and 127 km/h, 150 kN from 15 to 72 km/h, fading to 0 at 5 km/h
    for v_kmh, curve_n in ((100.0, 108.0e3), (40.0, 150.0e3)):
        eb, pb = brake(fl, v_kmh, req)
        assert eb == pytest.approx(req * curve_n, rel=1e-6)
        assert pb == 0.0
    eb, pb = brake(fl, 10.0, req)  # halfway down the fade: the electric brake gives 75 kN at most
    assert eb == pytest.approx(min(req * 150e3, 75e3), rel=1e-6)
    assert eb + pb == pytest.approx(req * 150e3, rel=1e-6)


def test_electric_first_request_is_of_the_total() -> None:
    eb_first, pb_first = brake(e464("electric_first"), 100.0, 1.0)
    eb_req, pb_req = brake(e464("electric_request"), 100.0, 1.0)
    assert eb_first == pytest.approx(eb_req)  # both brake electrically as much as the curve allows
    assert pb_first > 2 * eb_first and pb_req == 0.0  # the full total request adds the whole pneumatic brake


def test_without_request_it_is_electric_first() -> None:
    fa, fb = e464("electric_first"), e464("electric_request")
    for a in (-0.3, -np.inf):
        ra = resolve(fa, np.array([30.0]), 0.0, 0.0, a, np.nan, False, False)
        rb = resolve(fb, np.array([30.0]), 0.0, 0.0, a, np.nan, False, False)
        assert ra.brake_electric_n[0] == rb.brake_electric_n[0] and ra.brake_pneumatic_n[0] == rb.brake_pneumatic_n[0]

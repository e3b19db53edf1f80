"""RFI A1 curves towards a target speed above 0 (K_0 = 1 - c_r V_0 / V, Eq 3.35) and the ceiling speed limits
(Eq 3.45-3.50) printed by ``railnet etcs limits``, recomputed by hand from the first-attempt values."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from railnet.commands import etcs


def frame(tmp_path: Path, target_kmh: float, slope_permille: float = 0.0) -> Path:
    doc = {"national_model": "rfi_a1",
           "train": {"model": "lambda", "max_speed_kmh": 200, "length_m": 150, "brake_position": "passenger_p",
                     "brake_percentage": 125},
           "rfi": {"ep": 1}, "track": {"gradients_permille": [[0, slope_permille]]},
           "target": {"location_m": 10000, "speed_kmh": target_kmh}}
    p = tmp_path / "f.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def hand_ebi(v_kmh: float, v0_kmh: float, slope: float = 0.0) -> tuple[float, float]:
    """(S_EBI, S_P) in m from Eq 3.29-3.44: lambda 125 %, L 150 m, EP 1 (t_f = a_v), speeds in m/s."""
    v, v0 = v_kmh / 3.6, v0_kmh / 3.6
    h, t_f = 1.0, 3.5
    k_i = 0.9 if slope > 0 else (1.0 if slope > -0.021 else 1.1)
    d_i = k_i * 9.81 * slope
    d_r = 0.00685 * 125 + 0.094
    v_l = 4.492 * 125**0.443
    if v > v_l:
        d_r *= 1 - 0.00756 * (v - v_l)
    k_c = 1.0 if v <= 170 / 3.6 else 1 + 0.008 * (v - 170 / 3.6)
    k_0 = 1 - 0.05 * v0 / v
    d_p = k_0 * k_c * d_r
    v_b = max(v - d_i * (t_f + h), v0)
    s_ebi = (h + t_f) * v_b + (v_b**2 - v0**2) / (2 * (d_p + d_i))
    return s_ebi, s_ebi + 1.5 * v + 1.5 * v


@pytest.mark.parametrize(("v0_kmh", "slope"), [(80.0, 0.0), (120.0, -5.0), (40.0, 4.0)])
def test_curves_to_a_target_speed(tmp_path: Path, v0_kmh: float, slope: float) -> None:
    res = CliRunner().invoke(etcs.app, ["curves", str(frame(tmp_path, v0_kmh, slope)), "--speeds", "0,130,160,200"])
    assert res.exit_code == 0, res.output
    rows = {(r["curve"], float(r["speed_kmh"])): float(r["distance_before_target_m"])
            for r in csv.DictReader(io.StringIO(res.stdout))}
    for v in (130.0, 160.0, 200.0):
        if v < v0_kmh:
            continue
        ebi, perm = hand_ebi(v, v0_kmh, slope / 1000.0)
        assert rows[("EBI", v)] == pytest.approx(ebi, abs=0.01)
        assert rows[("Permitted", v)] == pytest.approx(perm, abs=0.01)
    assert rows[("EBI", 0.0)] != rows[("EBI", 0.0)]  # NaN below the target speed


def test_limits_eq_3_45_to_3_50(tmp_path: Path) -> None:
    res = CliRunner().invoke(etcs.app, ["limits", str(frame(tmp_path, 0.0)), "--speeds", "0,25,50,160"])
    assert res.exit_code == 0, res.output
    got = [[float(x) for x in r.values()] for r in csv.DictReader(io.StringIO(res.stdout))]
    # Table 3.3 case 1: dV_W 2->4, dV_SBI 3->8, dV_EBI 5->15 km/h, linear in V_P up to V_S = 50 km/h
    expect = []
    for vp in (0.0, 25.0, 50.0, 160.0):
        f = min(vp / 50.0, 1.0)
        expect.append([vp, vp + 2 + 2 * f, vp + 3 + 5 * f, vp + 5 + 10 * f])
    assert [x for r in got for x in r] == pytest.approx([x for r in expect for x in r], abs=1e-3)


def test_limits_bad_speeds_exit_2(tmp_path: Path) -> None:
    res = CliRunner().invoke(etcs.app, ["limits", str(frame(tmp_path, 0.0)), "--speeds", "50:10:5"])
    assert res.exit_code == 2

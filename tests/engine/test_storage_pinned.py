"""Runs with storage devices, the limiter filter and a rail-potential model give the results pinned before they
moved into the compiled loop (tests/engine/storage_pinning.py; 1e-9 relative on every number)."""

from __future__ import annotations

import json
import math

import pytest
import storage_pinning as P

FIX = json.loads(P.FIXTURE.read_text())
REL = 1e-9
# summary keys added after the pin by a new output layer (the supply adequacy of lines with ratings: railnet.supply),
# not changes of what was pinned: only these may be present without a pinned value
ADDED_KEYS = {"conductors", "protection", "supply_adequacy", "voltage_limits",  # top level; per substation:
              "adequate", "busbar_below_umin1_s", "dc_energy_kwh", "duty_classes", "duty_points", "grid_energy_kwh",
              "grid_losses_kwh", "groups", "groups_in_service", "max_load_pu", "min_busbar_voltage_v", "overload_s",
              "peak_grid_power_w_15min_metered", "peak_power_t_s_15min", "peak_power_t_s_1min",
              "peak_power_t_s_60min", "peak_power_w_15min", "peak_power_w_1min", "peak_power_w_60min",
              "rated_power_w", "thermal_limit_first_t_s", "thermal_limit_s", "thermal_utilisation_max", "tripped"}


def _close(got, ref, path: str = "") -> list[str]:
    bad: list[str] = []
    if isinstance(ref, dict):
        odd = (set(ref) - set(got)) | (set(got) - set(ref) - ADDED_KEYS)
        if odd:
            return [f"{path}: keys {sorted(odd)}"]
        for k in ref:
            bad += _close(got[k], ref[k], f"{path}/{k}")
    elif isinstance(ref, list):
        if len(got) != len(ref):
            return [f"{path}: {len(got)} items, pinned {len(ref)}"]
        for i, (a, b) in enumerate(zip(got, ref, strict=True)):
            bad += _close(a, b, f"{path}[{i}]")
    elif isinstance(ref, float) and isinstance(got, float):
        if not math.isclose(got, ref, rel_tol=REL, abs_tol=1e-9):
            bad.append(f"{path}: {got!r}, pinned {ref!r}")
    elif got != ref:
        bad.append(f"{path}: {got!r}, pinned {ref!r}")
    return bad


def test_fixture_covers_every_case(tmp_path):
    assert set(P.cases(tmp_path)) == set(FIX)


@pytest.mark.parametrize("name", sorted(FIX))
def test_same_as_pinned(tmp_path, name):
    path, kw = P.cases(tmp_path)[name]
    bad = _close(P.collect(path, kw), FIX[name])
    assert not bad, "\n".join(bad[:20])

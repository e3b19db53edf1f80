"""Engine results on the bundled scenarios are those pinned before the engine redesign (to rounding).

Tolerance: relative 1e-9 with an absolute floor of 1e-6 in each figure's unit (kWh, s, m, N). The engine is
deterministic; refactoring changes only the order of floating-point operations, whose effect after thousands of
steps stays many orders below 1e-9 relative. Pantograph power, voltage and current samples have a floor of 1e-3
(W, V, A): a train at standstill draws a few milliwatts of solver residue, which follows the network solver's
Newton tolerance, not the engine. Residuals of the ledgers are rounding noise and are compared with the absolute
floor only. The 240 s slices run in CI; the whole runs are marked slow.

History: pinned on the engine before the redesign (commit 7bb989f); regenerated once for the midpoint-speed fix
(arrival times moved by < 1e-5 s) and once for main's new network solver (e464 scenarios with storage: line
losses +0.27 kWh, storage charge -0.26 kWh; near-zero pantograph powers by 1e-5 W).
"""

from __future__ import annotations

import json
import math

import pytest
from pinning import FIXTURE, QUICK_UNTIL_S, cases, collect, key

REL, ABS, ABS_NETWORK = 1e-9, 1e-6, 1e-3
NETWORK_SAMPLES = ("samples.power_pantograph_w", "samples.pantograph_voltage_v", "samples.pantograph_current_a")
PINNED = json.loads(FIXTURE.read_text())


def _compare(path: str, got, want, bad: list[str]) -> None:
    if isinstance(want, dict):
        if set(got) != set(want):
            bad.append(f"{path}: keys {sorted(set(got) ^ set(want))} differ")
        for k in want:
            if k in got:
                _compare(f"{path}.{k}", got[k], want[k], bad)
    elif isinstance(want, list):
        if len(got) != len(want):
            bad.append(f"{path}: length {len(got)} != {len(want)}")
            return
        for k, (g, w) in enumerate(zip(got, want, strict=True)):
            _compare(f"{path}[{k}]", g, w, bad)
    elif isinstance(want, float) and want is not None:
        rel = 0.0 if path.endswith("residual") else REL
        tol = ABS_NETWORK if any(c in path for c in NETWORK_SAMPLES) else ABS
        if got is None or not math.isclose(got, want, rel_tol=rel, abs_tol=tol):
            bad.append(f"{path}: {got!r} != {want!r}")
    elif got != want and not (isinstance(want, int) and isinstance(got, float) and got == want):
        bad.append(f"{path}: {got!r} != {want!r}")


def _check(case) -> None:
    bad: list[str] = []
    _compare(key(*case), collect(*case), PINNED[key(*case)], bad)
    assert not bad, "\n".join(bad[:20])


QUICK = [c for c in cases() if c[1] == QUICK_UNTIL_S]
FULL = [c for c in cases() if c[1] is None]


def test_fixture_covers_every_case():
    assert set(PINNED) == {key(*c) for c in cases()}


@pytest.mark.parametrize("case", QUICK, ids=lambda c: key(*c))
def test_slice_same_as_pinned(case):
    _check(case)


@pytest.mark.slow
@pytest.mark.parametrize("case", FULL, ids=lambda c: key(*c))
def test_whole_run_same_as_pinned(case):
    _check(case)

"""Retiming a section from its tabulated variants (pure)."""

from __future__ import annotations

import numpy as np
import pytest

from railnet.driving.coasting import SectionPlan, _illinois

INF = np.inf
# minimum time 100 s; coasting from 900 m / 500 m: 104 / 110 s; cruise cap 50 m/s with coasting: 120 s;
# cruise cap 30 m/s alone: 150 s
PLAN = SectionPlan(np.array([100.0, 104.0, 110.0, 120.0, 150.0]), np.array([INF, 900.0, 500.0, 450.0, INF]),
                   np.array([INF, INF, INF, 50.0, 30.0]), np.array([0, 0, 0, 1, 2]))


@pytest.mark.parametrize(("available", "coast", "cap"), [
    (90.0, INF, INF),          # late: minimum running time
    (100.0, INF, INF),
    (107.0, 700.0, INF),       # between two coasting variants: linear
    (110.0, 500.0, INF),
    (115.0, 450.0, 50.0),      # between families: the slower variant
    (200.0, INF, 30.0),        # more time than the slowest variant: the slowest
])
def test_for_time(available, coast, cap):
    assert PLAN.for_time(available) == (pytest.approx(coast), pytest.approx(cap))


def test_for_time_next_to_minimum_time_takes_the_latest_coasting_point():
    # between minimum time (no coasting) and the latest coasting point tabulated: that point (at most the
    # difference between the two, here 4 s, later than asked)
    x, cap = SectionPlan(np.array([100.0, 104.0]), np.array([INF, 900.0]), np.array([INF, INF]),
                         np.array([0, 0])).for_time(102.0)
    assert x == pytest.approx(900.0) and cap == INF


def test_illinois_finds_the_root_in_few_steps():
    calls = []

    def f(x):
        calls.append(x)
        return 100.0 + 50.0 * np.sqrt(x)

    x = _illinois(f, 0.0, 100.0, 1.0, 150.0, 130.0, 1e-6, 30)
    assert f(x) == pytest.approx(130.0, abs=1e-6) and len(calls) < 15

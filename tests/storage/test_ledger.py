"""Cycle counting: ASTM E1049-85 rainflow, equivalent full cycles, the streaming recorder."""

from __future__ import annotations

import numpy as np
import pytest

from railnet.power.ledger import TurningPoints, count_cycles, equivalent_full_cycles, rainflow, reversals


def test_astm_e1049_example():
    # ASTM E1049-85 Fig 6 / X1 example series (loads -2 1 -3 5 -1 3 -4 4 -2)
    series = [-2, 1, -3, 5, -1, 3, -4, 4, -2]
    assert count_cycles(series) == [(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
    assert sum(n for _, _, n in rainflow(series)) == 4.0


def test_reversals_and_flats():
    assert reversals([0, 1, 2, 2, 3, 1, 1, 0, 4]) == [0.0, 3.0, 0.0, 4.0]
    assert rainflow([0.5]) == [] and rainflow([]) == []


def test_efc_and_full_cycles():
    soc = 0.5 + 0.1 * np.sin(np.linspace(0, 2 * np.pi * 10, 2001))  # ten 0.2-deep cycles
    assert equivalent_full_cycles(soc) == pytest.approx(10 * 0.2, rel=1e-3)
    cyc = count_cycles(soc, ndigits=6)
    deep = sum(n for r, n in cyc if r > 0.19)
    assert deep == pytest.approx(10.0, abs=0.5)


def test_streaming_matches_batch():
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(0, 0.01, (500, 2)), axis=0) + 0.5
    tp = TurningPoints(x[0])
    for row in x[1:]:
        tp.add(row)
    for k in range(2):
        assert tp.points[k] == reversals(x[:, k])
        s = tp.summary(k)
        assert s["equivalent_full_cycles"] == pytest.approx(equivalent_full_cycles(x[:, k]), rel=1e-12)
        assert s["rainflow_cycles"] == pytest.approx(sum(n for _, _, n in rainflow(x[:, k])))
        assert sum(s["rainflow_by_depth"].values()) == pytest.approx(s["rainflow_cycles"])


def test_streaming_through_a_small_buffer_matches_batch():
    """The turning-point buffer spills to Python lists when full (the compiled loop's flush): same points."""
    rng = np.random.default_rng(5)
    x = np.cumsum(rng.normal(0, 0.01, (400, 3)), axis=0) + 0.5
    tp = TurningPoints(x[0], cap=4)
    for row in x[1:]:
        tp.add(row)
    for k in range(3):
        assert tp.points[k] == reversals(x[:, k])

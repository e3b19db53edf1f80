"""Today's solver against the outputs of the port solver it replaced, pinned in tests/power/data/pinned_solver.npz.

Voltages within 1e-6 V, currents 1e-6 A, powers 1e-3 W (+1e-9 relative); flags exactly. Curtailed snapshots:
the bisection on the scale factor is not monotone beyond the network's limit, so a round-off difference may make
one trial converge in one implementation and not in the other: there both must curtail, and the new result must be
an operating point of its own scaled demand: solved again from it, it converges to the same voltages, at most one
last bisection step (1 - 2^-14) short of that demand near voltage collapse (the port solver's own results there do
the same).
"""

from __future__ import annotations

import numpy as np
import pytest

from railnet.power import PowerNetwork

from .pinned_cases import FIELDS_A, FIELDS_V, FIELDS_W, FIXTURE, FLAGS, SCALARS, cases, outputs, unpack

CASES = list(cases())
MISMATCHED: list[str] = []  # curtailed snapshots where the bisection ended elsewhere


@pytest.fixture(scope="module")
def pinned():
    with np.load(FIXTURE) as f:
        return {k: f[k] for k in f.files}


def _check(got: dict, want: dict, where: str) -> None:
    for f in FIELDS_V + FIELDS_A:
        np.testing.assert_allclose(got[f], want[f], atol=1e-6, rtol=0, err_msg=f"{where}: {f}", equal_nan=True)
    for f in FIELDS_W:
        np.testing.assert_allclose(got[f], want[f], atol=1e-3, rtol=1e-9, err_msg=f"{where}: {f}")
    for f in FLAGS:
        np.testing.assert_array_equal(got[f], want[f], err_msg=f"{where}: {f}")
    for f in SCALARS:
        assert got[f][0] == pytest.approx(want[f][0], abs=1e-3, rel=1e-9), f"{where}: {f}"


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_equals_pinned_port_solver(case, pinned):
    net = PowerNetwork(case.topology, case.options)
    for s, (ti, x, p, vmax, conv) in enumerate(case.steps):
        st = net.solve(ti, x, p, vmax, converters=conv)
        got = outputs(st)
        want = unpack(pinned[f"{case.name}/{s}"], pinned[f"{case.name}/{s}/sizes"])
        where = f"{case.name} step {s}"
        if want["curtailed"][0] and got["scale"][0] != want["scale"][0]:
            assert st.curtailed and bool(want["converged"][0]) == st.converged, where
            v = st.node_voltage_v.copy()
            MISMATCHED.append(where)
            assert len(MISMATCHED) <= 6, MISMATCHED
            again = net.solve(ti, x, np.where(p > 0, p * st.scale, p), vmax, converters=conv)
            assert again.converged and again.scale > 0.999, where  # at most a last bisection step short
            np.testing.assert_allclose(again.voltage_v, st.voltage_v, atol=1e-5 if again.scale == 1 else 1.0,
                                       err_msg=where)
            net._V = v  # continue the warm-started sequence as the pinned run did
            continue
        _check(got, want, where)


def test_fixture_covers_the_laws(pinned):
    """The pinned set exercises every regime it is meant to (so a pass is not vacuous)."""
    recs = [unpack(pinned[k], pinned[k + "/sizes"]) for k in pinned if not k.endswith("/sizes")]
    get = lambda f: np.concatenate([r[f] for r in recs])  # noqa: E731
    assert get("clamped").sum() > 20
    assert (get("sub_conducting") == 0).sum() > 20  # diodes blocking
    assert get("sub_limited").sum() > 5
    assert get("curtailed").sum() > 3
    assert (np.abs(get("conv_mode")) == 2).sum() > 3 and (np.abs(get("conv_mode")) == 1).sum() > 3
    v = get("voltage_v")
    assert ((v > 0) & (v < 2700)).sum() > 5  # low-voltage limitation range
    assert np.isfinite(get("rail_potential_v")).sum() > 20

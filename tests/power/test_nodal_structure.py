"""Structure of the nodal system (railnet.power.nodal): trains become nodes, the bandwidth stays that of the line.

The cost per Newton iteration is N k^2 for N nodes and half-bandwidth k. In chainage order k is the number of nodes
of the other tracks within one contact-line piece: it stays small as trains are added (3-9 on the Direttissima
from 1 to 450 trains), so the solve is about linear in the trains (timings: benchmarks/bench_scaling.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from railnet.io.loader import load_topology
from railnet.power import PowerNetwork
from railnet.power.nodal import DIM_KG, DIM_N, DIM_TRAIN_NODES, NOD_DIMS, NOD_PNODE, _assemble

ROOT = Path(__file__).resolve().parents[2]


def _system(net: PowerNetwork, ti: np.ndarray, x: np.ndarray):
    si, t, ok = net.locate(ti, x)
    assert ok.all()
    ns, mt = len(net.sub_ids), len(ti)
    m = mt + ns
    pa = np.concatenate([net._seg_i[si, 1], net._sub_node])
    pt = np.concatenate([t, np.zeros(ns)])
    pseg = np.concatenate([si, -np.ones(ns, np.int64)])
    return _assemble(net.n_nodes, net._seg_f, net._seg_i, net._fe_a, net._fe_b, net._fe_g, net._fix_order,
                     net._fix_pos, net._sub_node, net._sub_f, net._b, pa, pt, pseg, m)


@pytest.mark.parametrize("n_trains", [1, 25, 200, 450])
def test_bandwidth_stays_small_with_many_trains(n_trains):
    net = PowerNetwork(load_topology(ROOT / "topologies" / "direttissima.yaml"))
    rng = np.random.default_rng(n_trains)
    ti = np.arange(n_trains) % 2
    x = rng.uniform(0.0, net.topology.length_m, n_trains)
    nod = _system(net, ti, x)
    dims = nod[NOD_DIMS]
    assert dims[DIM_TRAIN_NODES] == n_trains  # distinct positions inside segments: one node each
    assert dims[DIM_N] == net.n_nodes + n_trains
    assert dims[DIM_KG] <= 10
    pnode = nod[NOD_PNODE]
    assert (pnode[:n_trains] >= net.n_nodes).all() and (pnode[n_trains:] == net._sub_node).all()


def test_coincident_trains_share_a_node_and_end_trains_sit_on_the_end_node():
    net = PowerNetwork(load_topology(ROOT / "topologies" / "direttissima.yaml"))
    seg = 5
    x0, x1 = net._seg_f[seg, 0], net._seg_f[seg, 1]
    track = net._seg_i[seg, 0]
    x = np.array([x0 + 100.0, x0 + 100.0 + 1e-7, x0 + 100.0, x1 - 1e-7, 0.5 * (x0 + x1)])
    nod = _system(net, np.full(len(x), track), x)
    pnode = nod[NOD_PNODE]
    assert pnode[0] == pnode[1] == pnode[2] >= net.n_nodes
    assert pnode[3] == net._seg_i[seg, 2]
    assert nod[NOD_DIMS][DIM_TRAIN_NODES] == 2

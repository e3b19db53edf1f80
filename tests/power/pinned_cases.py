"""Snapshot cases pinned against the port solver the nodal solver replaced (tests/power/data/pinned_solver.npz).

``cases()`` regenerates every input deterministically (seeded): random networks (1-4 tracks, diodes, limited and
reversible substations, section gaps, feeders, converters at busbars and on the line; loads drawing, regenerating,
idle, off the line, heavy enough for low-voltage limitation and curtailment) under four option sets, warm-started
sequences, a rail-potential network with leakage, and the bundled Direttissima and Rimini-Bologna lines with 20-120
trains. ``outputs(state)`` flattens a NetworkState into named arrays. tests/power/make_pinned.py wrote the fixture
with the port solver (commit 7bb989f); tests/power/test_pinned.py checks today's solver against it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from railnet.power import PowerOptions
from railnet.power.solver import ConverterPorts

from .helpers import topo

FIXTURE = Path(__file__).parent / "data" / "pinned_solver.npz"
ROOT = Path(__file__).resolve().parents[2]

FIELDS_V = ["voltage_v", "sub_voltage_v", "node_voltage_v", "conv_voltage_v", "rail_potential_v",
            "rail_sub_potential_v"]
FIELDS_A = ["current_a", "sub_current_a", "conv_current_a"]
FIELDS_W = ["accepted_power_w", "rheostat_w", "curtailed_w", "sub_power_w", "conv_power_w"]
FLAGS = ["connected", "clamped", "sub_conducting", "sub_limited", "conv_connected", "conv_mode"]
SCALARS = ["source_power_w", "grid_return_w", "substation_losses_w", "line_losses_w", "storage_charge_w",
           "storage_discharge_w", "scale", "converged", "curtailed"]

OPTIONS = {"default": PowerOptions(), "thesis-drop": PowerOptions(substation_limit="thesis", diode_drop_v=0.7),
           "no-lv": PowerOptions(lv_limitation=False), "simplified": PowerOptions(simplified=True)}


@dataclass
class Case:
    """One network and a warm-started sequence of snapshots (solved in order on one PowerNetwork)."""

    name: str
    topology: object
    options: PowerOptions
    steps: list[tuple]  # (track_index, position_m, power_w, max_voltage_v, converters)


def random_network(rng: np.random.Generator, rail: bool = False):
    n_tr = int(rng.integers(1, 5))
    tracks = [str(i + 1) for i in range(n_tr)]
    n_sub = int(rng.integers(2, 11))
    kms = np.round(np.concatenate([[0.0], np.cumsum(rng.uniform(4.0, 14.0, n_sub - 1))]), 2)
    length = float(kms[-1]) + float(np.round(rng.uniform(0.0, 3.0), 2))
    subs = []
    for i, k in enumerate(kms):
        sub: dict = {"id": f"S{i}", "km": float(k), "voltage_v": float(np.round(rng.uniform(3550, 3800))),
                     "resistance_ohm": float(np.round(rng.uniform(0.04, 0.15), 3))}
        if rng.random() < 0.15:
            sub["reversible"] = True
        if rng.random() < 0.2:
            sub["max_power_w"] = float(rng.uniform(2e6, 8e6))
        if rng.random() < 0.1:
            sub["max_current_a"] = float(rng.uniform(800, 3000))
        subs.append(sub)
    posts = [{"km": float(np.round(0.5 * (kms[i] + kms[i + 1]), 2)), "resistance_ohm": float(rng.choice([0, 1e-3]))}
             for i in range(n_sub - 1) if n_tr > 1 and rng.random() < 0.7]
    el: dict = {"contact_line_ohm_per_km": float(np.round(rng.uniform(0.03, 0.08), 4)), "substations": subs,
                "paralleling_posts": posts}
    if rng.random() < 0.4 and n_sub > 2:
        el["section_insulators"] = [{"track": "1", "km": float(kms[1]),
                                     "length_m": float(rng.choice([0.0, 0.0, 200.0]))}]
        if el["section_insulators"][0]["length_m"] > 0:
            el["section_insulators"][0]["km"] = float(np.round(kms[1] + 1.0, 2))
    if rng.random() < 0.3:
        el["feeders"] = [{"substation": "S0", "track": tracks[-1], "km": float(np.round(kms[1] * 0.4, 2)),
                          "resistance_ohm": 0.03}]
    if rail:
        el.update({"rail_ohm_per_km": 0.02, "rail_earth_siemens_per_km": 0.5, "negative_earth_ohm": 0.2})
    return topo(el, length, tuple(tracks)), tracks, length


def converters(rng: np.random.Generator, sub_nodes: np.ndarray, n_tracks: int, length_km: float) -> ConverterPorts:
    k = int(rng.integers(1, 4))
    node = np.where(rng.random(k) < 0.5, sub_nodes[rng.integers(0, len(sub_nodes), k)], -1)
    return ConverterPorts(node=node, v_charge_v=rng.uniform(3700, 3850, k), v_discharge_v=rng.uniform(3300, 3550, k),
                          p_charge_w=rng.uniform(0, 3e6, k), p_discharge_w=rng.uniform(0, 3e6, k),
                          track_index=rng.integers(0, n_tracks, k), position_m=rng.uniform(0, length_km * 1000, k),
                          droop_ohm=np.where(rng.random(k) < 0.5, 0.0, 0.05))


def _sub_nodes(t, options: PowerOptions) -> np.ndarray:
    from railnet.power.network import assemble, build_graph, simplified_topology

    if options.simplified:
        t = simplified_topology(t, options.simplified_span)[0]
    return assemble(build_graph(t)).sub_node


def _random_steps(rng, tracks, length, case: int, sub_nodes) -> list[tuple]:
    n = int(rng.integers(1, 25))
    ti = rng.integers(-1 if case % 5 == 0 else 0, len(tracks), n)
    x = rng.uniform(-100.0, length * 1000 + 100.0, n)
    scale = float(rng.choice([1.0, 1.0, 3.0]))
    p = np.where(rng.random(n) < 0.35, -rng.uniform(0.2e6, 6e6, n), scale * rng.uniform(0.5e6, 6e6, n))
    p[rng.random(n) < 0.1] = 0.0
    vmax = np.where(rng.random(n) < 0.2, np.nan, rng.choice([3900.0, 3800.0, 3750.0], n))
    conv = converters(rng, sub_nodes, len(tracks), length) if rng.random() < 0.4 else None
    return [(ti, x + 150.0 * s, p * (1.0 - 0.3 * s), vmax, conv) for s in range(3)]


def _line_steps(rng, topology, n: int, n_steps: int = 3) -> list[tuple]:
    tracks = topology.track_ids
    ti = np.arange(n) % len(tracks)
    x = np.sort(rng.uniform(0.0, topology.length_m, n))
    p = np.where(rng.random(n) < 0.3, -rng.uniform(0.5e6, 5e6, n), rng.uniform(0.5e6, 8e6, n))
    p[rng.random(n) < 0.1] = 0.0
    return [(ti, x + 80.0 * s * np.where(ti % 2 == 0, 1.0, -1.0), p * (1.0 + 0.2 * s), None, None)
            for s in range(n_steps)]


def cases() -> Iterator[Case]:
    """Every pinned case, in a fixed order."""
    from railnet.io.loader import load_topology

    for oname, opt in OPTIONS.items():
        rng = np.random.default_rng(20261215)
        for c in range(20):
            t, tracks, length = random_network(rng)
            yield Case(f"random-{oname}-{c}", t, opt, _random_steps(rng, tracks, length, c, _sub_nodes(t, opt)))
    rng = np.random.default_rng(99)
    for c in range(6):
        t, tracks, length = random_network(rng, rail=True)
        yield Case(f"rail-{c}", t, OPTIONS["default"], _random_steps(rng, tracks, length, c + 1,
                                                                      _sub_nodes(t, OPTIONS["default"])))
    rng = np.random.default_rng(5)
    for name in ("direttissima", "rimini_bologna"):
        t = load_topology(ROOT / "topologies" / f"{name}.yaml")
        for n in (20, 60, 120):
            yield Case(f"{name}-{n}", t, OPTIONS["default"], _line_steps(rng, t, n))


def unpack(flat: np.ndarray, sizes: np.ndarray) -> dict[str, np.ndarray]:
    """A fixture record (outputs() fields concatenated) back into named arrays."""
    names = FIELDS_V + FIELDS_A + FIELDS_W + FLAGS + SCALARS
    assert len(sizes) == len(names)
    return dict(zip(names, np.split(flat, np.cumsum(sizes)[:-1]), strict=True))


def outputs(st) -> dict[str, np.ndarray]:
    """The compared fields of a NetworkState as arrays."""
    out = {f: np.asarray(getattr(st, f), dtype=float) for f in FIELDS_V + FIELDS_A + FIELDS_W + FLAGS}
    for f in SCALARS:
        out[f] = np.array([float(getattr(st, f))])
    return out

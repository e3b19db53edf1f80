"""Minimum headway per track [s]: stated, or estimated from the track's block layout.

With fixed blocks a follower running at speed ``v`` sees a proceed aspect only when the leader's tail has cleared
the block ahead of it plus the follower's braking distance, so the minimum line headway is about (a blocking-time
estimate in the spirit of Pachl, Railway Operation and Control, ch. 4)

    H = t_reaction + (L_block + L_train + v^2 / (2 b)) / v

with ``L_block`` the longest block of the track, ``L_train`` the longest train on it, ``v`` its top speed (the
line's highest limit, capped by the vehicle) and ``b`` the lowest service deceleration the optimiser may choose.
The estimate is rounded up to 10 s. A track without a block layout takes the stated default.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from railnet.model.line import Topology
from railnet.optimise.timetable_vars import DEFAULT_HEADWAY_S, Service
from railnet.physics.vehicle import VehicleParams


def block_headway_s(block_m: float, train_m: float, v_mps: float, decel_mps2: float, reaction_s: float) -> float:
    """The formula of the module docstring [s] (not rounded)."""
    return reaction_s + (block_m + train_m + v_mps * v_mps / (2.0 * decel_mps2)) / v_mps


def min_headways(topo: Topology, services: Sequence[Service], vehicles: dict[str, VehicleParams],
                 lowest_braking_mps2: float | None, stated_s: float | None, reaction_s: float = 1.0
                 ) -> tuple[dict[str, float], dict[str, str]]:
    """(headway [s], how it was found) per track the services use."""
    heads: dict[str, float] = {}
    how: dict[str, str] = {}
    sig = topo.line.signalling
    for track in sorted({s.track for s in services}):
        if stated_s is not None:
            heads[track], how[track] = float(stated_s), "stated (--min-headway-s)"
            continue
        blocks = [t.block_spacing.length_m for t in (sig.tracks if sig is not None else [])
                  if t.track == track and t.block_spacing is not None]
        vehs = [vehicles[s.vehicle] for s in services if s.track == track]
        if not blocks:
            heads[track], how[track] = DEFAULT_HEADWAY_S, "default (no block layout on the track)"
            continue
        _, vlim = topo.speed_limit_profile(track)
        v_line = float(max(x for x in vlim if math.isfinite(x))) if any(math.isfinite(x) for x in vlim) else math.inf
        v = min(v_line, max(q.max_speed_mps for q in vehs))
        b = min(q.service_deceleration_mps2 for q in vehs)
        if lowest_braking_mps2 is not None:
            b = min(b, lowest_braking_mps2)
        h = block_headway_s(max(blocks), max(q.length_m for q in vehs), v, b, reaction_s)
        heads[track] = float(math.ceil(h / 10.0) * 10.0)
        how[track] = (f"block layout: {max(blocks):.0f} m blocks, {max(q.length_m for q in vehs):.0f} m train, "
                      f"{v * 3.6:.0f} km/h, {b:.2f} m/s2 -> {h:.0f} s")
    return heads, how

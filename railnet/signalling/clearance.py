"""Which train keeps which: the interlocking's view of starts and waits on the block layouts.

Two questions the engine asks outside the per-step authorities (railnet.signalling.blocks), only when a departure
is due or a train has stood still for the stall time, so plain numpy is enough:

- :func:`start_blocker`: may a train be put on the line at its start now? Its *start zone* must be free: with
  fixed blocks (conventional or ETCS L2) the blocks under the train and the block beyond its exit signal (the first
  board ahead of its front), which is what a starting signal showing a proceed aspect means; in a moving-block
  (L3) section the train's extent plus the moving-block margin on both sides. No other train may stand in the zone
  and none may be approaching it (from behind, or head-on on a single track) so close that it could not stop
  before it at its service deceleration after ``REACTION_S`` of reaction and brake build-up.
  A train coming the other way on a single track must be able to stop at its next signal, where its authority
  will end once this one is on the track.
- :func:`train_ahead`: the train whose occupation holds a standing train: the nearest train ahead on the same
  track whose near end lies inside the block beyond the next signal (fixed blocks), or within the margin plus
  ``L3_SLACK_M`` (moving block), or a train coming the other way anywhere ahead. The engine follows these links to
  tell waiting from deadlock.

Chainages in metres, speeds in m/s, decelerations in m/s2; arrays run over the trains of the run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railnet.signalling.blocks import ETCS_L3, BlockSystem

REACTION_S = 5.0     # driver reaction and brake build-up before an approaching train decelerates [s]
L3_SLACK_M = 100.0   # beyond the moving-block margin, a leader still counts as the one holding a train [m]
NO_BLOCK_MARGIN_M = 50.0  # clearance used where a track has no signalling layout [m]


@dataclass(frozen=True)
class Fleet:
    """Where every train is now: track, direction (+1/-1), front chainage [m], length [m], speed [m/s], service
    deceleration [m/s2], and whether it occupies track (running, dwelling or stalled)."""

    track: np.ndarray
    direction: np.ndarray
    head_m: np.ndarray
    length_m: np.ndarray
    v_mps: np.ndarray
    decel_mps2: np.ndarray
    on_track: np.ndarray

    def extent_u(self, d: int) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) ends of every train in the line coordinate u = d * chainage of a layout of direction d."""
        a = d * self.head_m
        b = d * (self.head_m - self.direction * self.length_m)
        return np.minimum(a, b), np.maximum(a, b)


def _layout(blocks: BlockSystem | None, track: str, d: int) -> dict | None:
    return None if blocks is None else blocks.prepared(track, d)


def _zone(P: dict | None, head_u: float, tail_u: float, margin_m: float) -> tuple[float, float]:
    """The start zone [lo, hi) in u of a train with front ``head_u`` and rear ``tail_u`` (see the module text)."""
    if P is None or P["system_at"](head_u) == ETCS_L3 or len(P["boards"]) == 0:  # no layout, or moving block
        return tail_u - margin_m, head_u + margin_m
    boards, ends, l3 = P["boards"], P["ends"], P["l3"]
    nb = len(boards)
    k_tail = max(int(np.searchsorted(boards, tail_u, side="right")) - 1, 0)
    k_head = max(int(np.searchsorted(boards, head_u - 1e-6, side="right")) - 1, 0)
    k_next = k_head + 1
    lo = float(boards[k_tail])
    hi = float(ends[k_next]) if k_next < nb and not l3[k_next] else float(ends[k_head]) + margin_m
    return min(lo, tail_u), max(hi, head_u)


def start_blocker(blocks: BlockSystem | None, fleet: Fleet, i: int, margin_m: float = NO_BLOCK_MARGIN_M
                  ) -> tuple[int, str] | None:
    """The first train that keeps train ``i`` from starting at its current position and why, or None when its
    start zone is clear. ``fleet.on_track[i]`` is ignored (the train is not on the line yet)."""
    tr, d = str(fleet.track[i]), int(fleet.direction[i])
    P = _layout(blocks, tr, d)
    mb = blocks.mb.margin_m if blocks is not None else margin_m
    head_u = d * float(fleet.head_m[i])
    lo_z, hi_z = _zone(P, head_u, head_u - float(fleet.length_m[i]), mb if P is not None else margin_m)
    others = fleet.on_track & (fleet.track == tr)
    others[i] = False
    if not others.any():
        return None
    lo, hi = fleet.extent_u(d)
    for j in np.flatnonzero(others & (lo < hi_z) & (hi > lo_z)):
        return int(j), "start zone occupied"
    v = fleet.v_mps
    stop_m = v * REACTION_S + v * v / (2.0 * np.maximum(fleet.decel_mps2, 1e-6))
    same = fleet.direction * d > 0
    behind = others & same & (hi <= lo_z) & (lo_z - hi <= stop_m)
    for j in np.flatnonzero(behind & (v > 0.0)):
        return int(j), "a train approaching the start zone could not stop before it"
    # a train coming the other way on this track loses its authority beyond its next signal once this one starts
    # (railnet.signalling.blocks): it must be able to stop there
    Q = _layout(blocks, tr, -d)
    for j in np.flatnonzero(others & ~same & (lo >= hi_z - 1e-6) & (v > 0.0)):
        room = np.inf
        if Q is not None and len(Q["boards"]):
            u_j = -d * float(fleet.head_m[j])
            k = int(np.searchsorted(Q["boards"], u_j - 1e-6, side="left"))
            room = float(Q["boards"][k]) - u_j if k < len(Q["boards"]) else np.inf
        if Q is None or stop_m[j] > room:
            return int(j), "a train coming the other way could not stop at its next signal"
    return None


def train_ahead(blocks: BlockSystem | None, fleet: Fleet, i: int, margin_m: float = NO_BLOCK_MARGIN_M) -> int:
    """The train whose occupation holds train ``i`` where it stands (see the module text), or -1 for none."""
    tr, d = str(fleet.track[i]), int(fleet.direction[i])
    P = _layout(blocks, tr, d)
    head_u = d * float(fleet.head_m[i])
    others = fleet.on_track & (fleet.track == tr)
    others[i] = False
    lo, hi = fleet.extent_u(d)
    ahead = others & (hi > head_u) & (lo > head_u - float(fleet.length_m[i]))  # overlapping ones count too
    if P is not None and len(P["boards"]) and P["system_at"](head_u) != ETCS_L3:
        k0 = int(np.searchsorted(P["boards"], head_u - 1e-6, side="left"))
        reach = float(P["ends"][k0]) if k0 < len(P["boards"]) else P["u_end"]
    else:
        mb = blocks.mb.margin_m if blocks is not None else margin_m
        reach = head_u + mb + L3_SLACK_M
    # a train coming the other way holds this one wherever it is on the track (no authority towards it)
    cand = np.flatnonzero(ahead & ((lo <= reach) | (fleet.direction * d < 0)))
    if len(cand) == 0:
        return -1
    return int(cand[np.argmin(np.abs(lo[cand] - head_u))])

"""Where each train sits on the DC network: its contact line (track index) and chainage there [m].

On a linear line a train stays on its track and its network chainage is its head chainage. A train following an
itinerary through a station area (railnet.stations) changes contact line section by section: its engine
chainage (on the virtual line) maps, piece by piece, to a section's contact line and a position on it, with an
optional run on a line track before the graph (prefix) and after its edge (run-out). :func:`place` is that map,
shared by the Python supply (:class:`railnet.engine.station.StationSupply`) and the compiled multi-step loop.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit


class Placement(NamedTuple):
    """Piecewise maps, one row per train (``n_pieces[i] == 0``: the train stays on its own track at its head
    chainage). For train i at running position s = chainage - ``offset_m[i]`` [m]:

    - before the graph (s < ``pre_len_m[i]``; -inf: none): track ``pre_ti[i]`` at ``pre_x0_m[i] + pre_sign[i] * s``;
    - beyond its edge (s > ``post_s_m[i]``; inf: none): track ``post_ti[i]`` at
      ``post_x0_m[i] + post_sign[i] * (s - post_s_m[i])``;
    - else on piece k (the last with ``s0_m[i, k] <= s``, clamped to the first and last):
      track ``ti[i, k]`` at ``x0_m[i, k] + sign[i, k] * (s - s0_m[i, k])``.
    """

    n_pieces: np.ndarray
    offset_m: np.ndarray
    s0_m: np.ndarray
    ti: np.ndarray
    x0_m: np.ndarray
    sign: np.ndarray
    pre_len_m: np.ndarray
    pre_ti: np.ndarray
    pre_x0_m: np.ndarray
    pre_sign: np.ndarray
    post_s_m: np.ndarray
    post_ti: np.ndarray
    post_x0_m: np.ndarray
    post_sign: np.ndarray

    @classmethod
    def linear(cls, n: int) -> Placement:
        """Every train on its own track at its head chainage."""
        z, zi = np.zeros(n), np.zeros(n, np.int64)
        return cls(zi, z, np.zeros((n, 1)), np.zeros((n, 1), np.int64), np.zeros((n, 1)), np.zeros((n, 1)),
                   np.full(n, -np.inf), zi, z, z, np.full(n, np.inf), zi, z, z)


@njit(cache=True, error_model="numpy")
def place(pl, track_index, i, chainage_m):  # pragma: no cover - compiled
    """(track index, network chainage [m]) of train ``i`` at engine chainage ``chainage_m`` (see
    :class:`Placement`; ``track_index``: each train's own track, used where it has no pieces)."""
    m = pl.n_pieces[i]
    if m == 0:
        return track_index[i], chainage_m
    s = chainage_m - pl.offset_m[i]
    if s < pl.pre_len_m[i]:
        return pl.pre_ti[i], pl.pre_x0_m[i] + pl.pre_sign[i] * s
    if s > pl.post_s_m[i]:
        return pl.post_ti[i], pl.post_x0_m[i] + pl.post_sign[i] * (s - pl.post_s_m[i])
    s0 = pl.s0_m[i]
    k = 0  # bisect_right(s0[:m], s) - 1, clamped to [0, m - 1]
    while k + 1 < m and s0[k + 1] <= s:
        k += 1
    return pl.ti[i, k], pl.x0_m[i, k] + pl.sign[i, k] * (s - s0[k])


@njit(cache=True, error_model="numpy")
def place_all(pl, track_index, on, chainage_m, ti_out, x_out):  # pragma: no cover - compiled
    """:func:`place` for every train in ``on`` into ``ti_out`` and ``x_out`` (others left as they are)."""
    for i in range(on.shape[0]):
        if on[i]:
            ti_out[i], x_out[i] = place(pl, track_index, i, chainage_m[i])

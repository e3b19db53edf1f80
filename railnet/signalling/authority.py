"""An interlocking's movement authorities held over the ticks where nothing of the interlocking changes.

A station interlocking (railnet.stations) limits each train's end of authority (EOA) to the start signal of its
first route not yet set. It has work only when a train reaches one of its points (its tail clears a section, or
its head reaches where the next route is requested, at the request time), when a locked route's signal clears
(route setting time), when a train starts or stops standing at a red signal, when the set of trains on the track
changes, or for its periodic deadlock check while a train stands at a red signal. :class:`AuthorityHold` is
what the interlocking returned at its last call with those points, and :func:`hold_expired` tells, at the start
of a tick, whether any of them is reached: until then the interlocking would return the same authorities and
change nothing, so the compiled multi-step loop (railnet.engine.stretch) uses the held ones; from then on Python
runs it again.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

RED_SPEED_MPS = 0.05  # a running train slower than this ...
RED_GAP_M = 60.0  # ... with its EOA less than this ahead stands at a red signal
_RUNNING, _DWELL, _STALLED = 1, 2, 4  # railnet.driving.driver statuses


class AuthorityHold(NamedTuple):
    """Per train, in its running coordinate [m]: EOA and supervised location (inf: no limit); on the track at the
    last call; the interlocking's next points: head position where its tail clears a held resource, head position
    and time [s] of its next route request, time its EOA's signal clears [s]; standing at a red signal. ``check_s``
    (one value): time of the next deadlock check while a train stands at a red signal (inf: none)."""

    eoa_m: np.ndarray
    svl_m: np.ndarray
    on_track: np.ndarray
    release_s_m: np.ndarray
    request_s_m: np.ndarray
    request_t_s: np.ndarray
    clears_t_s: np.ndarray
    at_red: np.ndarray
    check_s: np.ndarray

    @classmethod
    def none(cls, n: int) -> AuthorityHold:
        """No interlocking: nothing limits the authorities, nothing expires."""
        inf, no = np.full(n, np.inf), np.zeros(n, np.bool_)
        return cls(inf, inf.copy(), no, inf.copy(), inf.copy(), inf.copy(), inf.copy(), no.copy(),
                   np.full(1, np.inf))


@njit(cache=True, error_model="numpy", inline="always")
def at_red_signal(status, v_mps, eoa_m, s_m):  # pragma: no cover - compiled
    """A running train at (almost) standstill just before its end of authority."""
    return status == _RUNNING and v_mps < RED_SPEED_MPS and eoa_m - s_m < RED_GAP_M


@njit(cache=True, error_model="numpy")
def hold_expired(A, t_s, s, v, status):  # pragma: no cover - compiled
    """Whether the interlocking has work at ``t_s`` [s] with the trains at running positions ``s`` [m], speeds
    ``v`` [m/s] and statuses ``status`` (see the module docstring)."""
    red_any = False
    for i in range(s.shape[0]):
        k = status[i]
        on = k == _RUNNING or k == _DWELL or k == _STALLED
        if on != A.on_track[i]:
            return True
        if not on:
            continue
        x = s[i]
        if not (x < A.release_s_m[i] - 1e-9 and (x < A.request_s_m[i] - 1e-9 or t_s < A.request_t_s[i] - 1e-9)):
            return True
        if A.clears_t_s[i] <= t_s + 1e-9:
            return True
        red = at_red_signal(k, v[i], A.eoa_m[i], x)
        if red != A.at_red[i]:
            return True
        red_any = red_any or red
    return red_any and t_s >= A.check_s[0]

"""Storage ledger helpers: energy accumulators, equivalent full cycles and rainflow cycle counting.

Rainflow counting is ASTM E1049-85 (reapproved 2017) section 5.4.4, three-point method with the starting point
counted as half cycles, implemented here (about 30 lines; the ``rainflow`` PyPI package gives the same counts,
so it is not a dependency). Ranges are in the units of the series (SOC fraction for the storage ledger).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numba import njit

STORAGE_KEYS = ("storage_charge", "storage_discharge", "storage_losses", "storage_stored_change",
                "onboard_regen_absorbed", "onboard_supplied_offline")


def reversals(series: Iterable[float]) -> list[float]:
    """Turning points of a series: first and last points and every strict change of direction (flats merged)."""
    out: list[float] = []
    for x in series:
        x = float(x)
        if not out:
            out.append(x)
        elif x == out[-1]:
            continue
        elif len(out) >= 2 and (out[-1] - out[-2]) * (x - out[-1]) > 0:
            out[-1] = x  # same direction: extend the excursion
        else:
            out.append(x)
    return out


def rainflow(series: Iterable[float]) -> list[tuple[float, float, float]]:
    """Rainflow cycles (ASTM E1049-85 5.4.4): ``[(range, mean, count)]`` with count 1.0 (full) or 0.5 (half),
    in the order they are extracted."""
    out: list[tuple[float, float, float]] = []
    stack: list[float] = []
    for x in reversals(series):
        stack.append(x)
        while len(stack) >= 3:
            xr = abs(stack[-1] - stack[-2])
            yr = abs(stack[-2] - stack[-3])
            if xr < yr:
                break
            a, b = stack[-3], stack[-2]
            if len(stack) == 3:  # Y contains the starting point: half cycle, drop the start
                out.append((yr, 0.5 * (a + b), 0.5))
                stack.pop(0)
            else:
                out.append((yr, 0.5 * (a + b), 1.0))
                last = stack.pop()
                stack.pop()
                stack.pop()
                stack.append(last)
    for a, b in zip(stack[:-1], stack[1:], strict=True):
        out.append((abs(b - a), 0.5 * (a + b), 0.5))
    return out


def count_cycles(series: Iterable[float], ndigits: int | None = None) -> list[tuple[float, float]]:
    """``[(range, total count)]`` sorted by range; ranges rounded to ``ndigits`` before grouping (None: exact)."""
    acc: dict[float, float] = {}
    for r, _, n in rainflow(series):
        key = round(r, ndigits) if ndigits is not None else r
        acc[key] = acc.get(key, 0.0) + n
    return sorted(acc.items())


def equivalent_full_cycles(series: Iterable[float]) -> float:
    """Equivalent full cycles of a SOC series: total |dSOC| / 2 (one 0 -> 1 -> 0 swing is one cycle)."""
    x = np.asarray(list(series), dtype=float)
    return float(np.abs(np.diff(x)).sum() / 2.0) if len(x) > 1 else 0.0


@njit(cache=True, error_model="numpy")
def tp_push(buf, cnt, thr, last, values):  # pragma: no cover - compiled
    """Add one value per device to its turning points (rows of ``buf`` holding ``cnt`` points): flats merged, a move
    in the same direction extends the last point; ``thr`` sums |change|, ``last`` the values added last."""
    for k in range(cnt.shape[0]):
        x = values[k]
        thr[k] += abs(x - last[k])
        if x != last[k]:
            c = cnt[k]
            b = buf[k]
            if c >= 2 and (b[c - 1] - b[c - 2]) * (x - b[c - 1]) > 0:
                b[c - 1] = x
            else:
                b[c] = x
                cnt[k] = c + 1
        last[k] = x


class TurningPoints:
    """Streaming turning-point recorder per device (keeps memory to the reversals) plus |dSOC| throughput.

    The newest points are in a fixed buffer (``buf`` rows with ``cnt`` points, written by :func:`tp_push`, also from
    compiled code: railnet.power.storage_laws); :meth:`spill` moves all but the last two to Python lists once the
    buffer is full (:meth:`room`)."""

    CAP = 1024  # points per device in the buffer

    def __init__(self, initial: np.ndarray, cap: int | None = None):
        x = np.ascontiguousarray(initial, dtype=float).reshape(-1)
        n = len(x)
        self.buf = np.zeros((n, max(int(cap or self.CAP), 3)))
        self.buf[:, 0] = x
        self.cnt = np.ones(n, np.int64)
        self.throughput = np.zeros(n)  # sum |dSOC|
        self.last = x.copy()
        self._spilled: list[list[float]] = [[] for _ in range(n)]

    def add(self, values: np.ndarray) -> None:
        tp_push(self.buf, self.cnt, self.throughput, self.last, np.ascontiguousarray(values, dtype=float))
        if not self.room():
            self.spill()

    def room(self) -> bool:
        """The buffer takes one more point for every device."""
        return bool(len(self.cnt) == 0 or self.cnt.max() < self.buf.shape[1])

    def spill(self) -> None:
        """Move the buffered points but the last two (the next point's direction test reads them) to the lists."""
        for k, c in enumerate(self.cnt.tolist()):
            if c > 2:
                self._spilled[k].extend(self.buf[k, :c - 2].tolist())
                self.buf[k, :2] = self.buf[k, c - 2:c]
                self.cnt[k] = 2

    @property
    def points(self) -> list[list[float]]:
        """Turning points per device, oldest first."""
        return [self._spilled[k] + self.buf[k, :c].tolist() for k, c in enumerate(self.cnt.tolist())]

    def summary(self, k: int, bins: tuple[float, ...] = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)) -> dict:
        """Per device: ``equivalent_full_cycles``, ``rainflow_cycles`` (total count), ``rainflow_by_depth``
        (count per depth-of-discharge bin, upper edges ``bins``), ``max_depth``."""
        cyc = rainflow(self.points[k])
        edges = np.asarray(bins)
        hist = np.zeros(len(edges))
        for r, _, n in cyc:
            i = min(int(np.searchsorted(edges, r, side="left")), len(edges) - 1)
            hist[i] += n
        return {"equivalent_full_cycles": float(self.throughput[k] / 2.0),
                "rainflow_cycles": float(sum(n for _, _, n in cyc)),
                "rainflow_by_depth": {f"<= {e:g}": float(h) for e, h in zip(edges, hist, strict=True)},
                "max_depth": float(max((r for r, _, _ in cyc), default=0.0))}


class StorageLedger:
    """Storage energy accumulators [J] (keys :data:`STORAGE_KEYS`).

    ``storage_charge`` / ``storage_discharge``: at the converters' line terminals (network side; what enters the
    network balance); ``storage_losses``: converters and devices (series/parallel resistance, coulombic,
    ESR, leakage); ``storage_stored_change``: change of stored energy; on-board flows that never reach the line:
    ``onboard_regen_absorbed`` (the train's own regeneration) and ``onboard_supplied_offline`` (traction supplied
    off a live contact line). Device balance: charge - discharge + onboard_regen_absorbed - onboard_supplied_offline
    = losses + stored_change.
    """

    def __init__(self, sums: np.ndarray | None = None) -> None:
        self.sums = np.zeros(len(STORAGE_KEYS)) if sums is None else sums  # [J], STORAGE_KEYS order, in place

    @property
    def j(self) -> dict[str, float]:
        """The accumulators by key [J]."""
        return {k: float(v) for k, v in zip(STORAGE_KEYS, self.sums.tolist(), strict=True)}

    def add(self, key: str, joules: float) -> None:
        self.sums[STORAGE_KEYS.index(key)] += float(joules)

    def kwh(self) -> dict[str, float]:
        return {k: v / 3.6e6 for k, v in self.j.items()}

    def residual_j(self) -> float:
        """Device-side balance residual [J] (~0)."""
        j = self.j
        return (j["storage_charge"] - j["storage_discharge"] + j["onboard_regen_absorbed"]
                - j["onboard_supplied_offline"] - j["storage_losses"] - j["storage_stored_change"])

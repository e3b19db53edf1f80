"""Collects the engine's time series (trains, substations, storage) and streams them to a table store in chunks.

Trains rows are appended by a compiled kernel into a fixed buffer of ``chunk_rows`` rows; a full buffer goes to
the store (a Parquet row group, CSV lines, or memory), so memory does not grow with simulated time. Rows are
written in time order (within a step in the scenario's train order); ``Results.trains`` sorts them by
(train_id, t_s) on reading.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
import pyarrow as pa

from railnet.engine.kernels import record_rows
from railnet.io.tables import TableSource, TableStore, arrow_schema
from railnet.power.storage_laws import N_SROW, S_CONN, S_CUR, S_LINE_P, S_LINE_V, S_POW, S_SOC, S_VOLT

TRAIN_COLUMNS = ("t_s", "position_m", "speed_mps", "accel_mps2", "tractive_force_n", "brake_electric_n",
                 "brake_pneumatic_n", "resistance_n", "gradient_force_n", "power_wheel_w", "power_pantograph_w",
                 "power_rheostat_w", "power_pneumatic_w")
NETWORK_COLUMNS = ("pantograph_voltage_v", "pantograph_current_a")
SUBSTATION_DTYPES = {"t_s": "float64", "id": "str", "voltage_v": "float64", "current_a": "float64",
                     "power_w": "float64", "conducting": "bool"}
STORAGE_DTYPES = {"t_s": "float64", "id": "str", "soc": "float64", "voltage_v": "float64", "current_a": "float64",
                  "power_w": "float64"}


def _labels(values: pa.Array, idx: np.ndarray) -> pd.Series:
    """``values[idx]`` as a string column, taken in Arrow: building it from Python strings costs about 0.3 us a row,
    more than the rest of a flush."""
    return pd.Series(values.take(pa.array(idx)), dtype="str")


class Recorder:
    """One row per train per step while it is on the network; substation and storage rows per network step."""

    def __init__(self, train_ids: list[str], tracks: list[str], network: bool = False,
                 store: TableStore | None = None, substation_ids: Sequence[str] = ()):
        self.columns = TRAIN_COLUMNS + (NETWORK_COLUMNS if network else ())
        self.train_ids = pa.array([str(t) for t in train_ids], pa.large_string())  # pandas' str storage
        self.tracks = pa.array([str(t) for t in tracks], pa.large_string())
        self.n = len(train_ids)
        self.store = store if store is not None else TableStore()
        self.buf = self._new_buffer()
        self.pos = 0
        dtypes = {"train_id": "str", "track": "str", **{c: "float64" for c in self.columns}}
        self.trains = self.store.table("trains", dtypes, sort_by=("train_id", "t_s"))
        self.substations = self.store.table("substations", SUBSTATION_DTYPES)
        self.storage = self.store.table("storage", None)
        self.sub_ids = pa.array([str(s) for s in substation_ids], pa.large_string())
        k = len(self.sub_ids)
        steps = max(1, -(-self.store.chunk_rows // max(k, 1)))  # a full buffer is at least one chunk
        self.sub_t = np.zeros(steps)
        self.sub_buf = np.zeros((4, steps, k))  # voltage_v, current_a, power_w, conducting per step
        self.sub_pos = 0
        self.storage_buffer([])

    def storage_buffer(self, device_ids: Sequence[str]) -> None:
        """A block of storage rows per step for these devices (railnet.power.storage_laws.S_* rows; the compiled
        loop fills it too)."""
        self.st_ids = np.array([str(d) for d in device_ids], dtype=str)
        k = len(self.st_ids)
        steps = max(1, -(-self.store.chunk_rows // max(k, 1)))
        self.st_t = np.zeros(steps)
        self.st_buf = np.zeros((steps, N_SROW, k))
        self.st_pos = 0

    def _new_buffer(self) -> np.ndarray:
        """A trains buffer, column-major: a flush hands its columns to pandas as they are (no copy) and takes a
        new one (a transposing copy of a row-major buffer cost twice the fresh pages)."""
        return np.zeros((max(self.store.chunk_rows, self.n), 1 + len(self.columns)), order="F")

    def record(self, mask: np.ndarray, t_s: float, head_m: np.ndarray, v_mps: np.ndarray, v_start: np.ndarray,
               acc: np.ndarray, dt_s: float, network: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Append the step's rows (step-mean forces and powers from the accumulators ``acc``)."""
        if self.pos + self.n > len(self.buf):
            self.flush()
        start = self.pos
        self.pos = record_rows(self.buf, self.pos, mask, t_s, head_m, v_mps, v_start, acc, dt_s)
        if network is not None and self.pos > start:
            idx = self.buf[start:self.pos, 0].astype(np.int64)
            c = 1 + len(TRAIN_COLUMNS)
            self.buf[start:self.pos, c] = network[0][idx]
            self.buf[start:self.pos, c + 1] = network[1][idx]

    def flush(self) -> None:
        """Send the buffered train rows to the store."""
        if self.pos == 0:
            return
        b = self.buf[: self.pos]
        idx = b[:, 0].astype(np.int64)
        df = pd.DataFrame(b[:, 1:], columns=list(self.columns), copy=False)  # the buffer's columns, not copied
        self.buf = self._new_buffer()
        df.insert(0, "track", _labels(self.tracks, idx))
        df.insert(0, "train_id", _labels(self.train_ids, idx))
        self.pos = 0
        self.trains.write_frame(df)

    def record_substations(self, t_s: float, voltage_v: np.ndarray, current_a: np.ndarray, power_w: np.ndarray,
                           conducting: np.ndarray) -> None:
        """One row per substation at ``t_s`` (busbar voltage [V], current [A], power [W], diode conducting)."""
        if self.sub_pos == len(self.sub_t):
            self.flush_substations()
        j = self.sub_pos
        self.sub_t[j] = t_s
        b = self.sub_buf
        b[0, j], b[1, j], b[2, j], b[3, j] = voltage_v, current_a, power_w, conducting
        self.sub_pos = j + 1

    def flush_substations(self) -> None:
        """Send the buffered substation rows to the store (time-major, substations in topology order)."""
        n, k = self.sub_pos, len(self.sub_ids)
        if n == 0:
            return
        b = self.sub_buf[:, :n].copy()  # the buffer is reused
        self.substations.write_frame(pd.DataFrame({
            "t_s": np.repeat(self.sub_t[:n], k), "id": _labels(self.sub_ids, np.tile(np.arange(k), n)),
            "voltage_v": b[0].ravel(), "current_a": b[1].ravel(), "power_w": b[2].ravel(),
            "conducting": b[3].ravel() != 0.0}))
        self.sub_pos = 0

    def record_storage(self, t_s: float, rows: np.ndarray) -> None:
        """The storage devices' figures at ``t_s`` (``StorageBank.k.last``: rows storage_laws.S_* per device)."""
        if self.st_pos == len(self.st_t):
            self.flush_storage()
        self.st_t[self.st_pos] = t_s
        self.st_buf[self.st_pos] = rows
        self.st_pos += 1

    def flush_storage(self) -> None:
        """Send the buffered storage rows to the store (time-major, devices in bank order)."""
        n, k = self.st_pos, len(self.st_ids)
        if n == 0:
            return
        b = self.st_buf[:n]
        col = {name: b[:, r].ravel() for name, r in (("soc", S_SOC), ("voltage_v", S_VOLT), ("current_a", S_CUR),
                                                     ("power_w", S_POW), ("line_power_w", S_LINE_P),
                                                     ("line_voltage_v", S_LINE_V))}
        self.storage.append({"t_s": np.repeat(self.st_t[:n], k), "id": np.tile(self.st_ids, n), **col,
                             "connected": b[:, S_CONN].ravel() != 0.0})
        self.st_pos = 0

    def close(self) -> dict[str, TableSource]:
        """Flush everything; the finished tables (``trains``, ``substations``, ``storage``) as lazy sources."""
        self.flush()
        self.flush_substations()
        self.flush_storage()
        if self.storage.schema is None and not self.storage._pending:
            self.storage.schema = arrow_schema(STORAGE_DTYPES)
        return {w.name: w.close() for w in (self.trains, self.substations, self.storage)}

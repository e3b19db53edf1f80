"""Collects per-step rows of the trains on the network into a growing buffer (compiled append)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from railnet.engine.kernels import record_rows

TRAIN_COLUMNS = ("t_s", "position_m", "speed_mps", "accel_mps2", "tractive_force_n", "brake_electric_n",
                 "brake_pneumatic_n", "resistance_n", "gradient_force_n", "power_wheel_w", "power_pantograph_w",
                 "power_rheostat_w", "power_pneumatic_w")
NETWORK_COLUMNS = ("pantograph_voltage_v", "pantograph_current_a")


class Recorder:
    """One row per train per step while it is on the network; a long-format DataFrame at the end."""

    def __init__(self, train_ids: list[str], tracks: list[str], network: bool = False):
        self.columns = TRAIN_COLUMNS + (NETWORK_COLUMNS if network else ())
        self.train_ids = np.array(train_ids, dtype=object)
        self.tracks = np.array(tracks, dtype=object)
        self.n = len(train_ids)
        self.buf = np.zeros((max(1024, 64 * self.n), 1 + len(self.columns)))
        self.pos = 0

    def record(self, mask: np.ndarray, t_s: float, head_m: np.ndarray, v_mps: np.ndarray, v_start: np.ndarray,
               acc: np.ndarray, dt_s: float, network: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Append the step's rows (step-mean forces and powers from the accumulators ``acc``)."""
        if self.pos + self.n > len(self.buf):
            self.buf = np.concatenate([self.buf, np.zeros_like(self.buf)])
        start = self.pos
        self.pos = record_rows(self.buf, self.pos, mask, t_s, head_m, v_mps, v_start, acc, dt_s)
        if network is not None and self.pos > start:
            idx = self.buf[start:self.pos, 0].astype(np.int64)
            c = 1 + len(TRAIN_COLUMNS)
            self.buf[start:self.pos, c] = network[0][idx]
            self.buf[start:self.pos, c + 1] = network[1][idx]

    def frame(self) -> pd.DataFrame:
        b = self.buf[: self.pos]
        idx = b[:, 0].astype(np.int64)
        data = {"train_id": self.train_ids[idx], "track": self.tracks[idx]}
        for c, name in enumerate(self.columns):
            data[name] = b[:, 1 + c]
        df = pd.DataFrame(data)
        return df.sort_values(["train_id", "t_s"], kind="stable").reset_index(drop=True)

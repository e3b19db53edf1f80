"""Results of a simulation: summary, long-format tables, and writing them per the DESIGN contract."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from railnet.io.writers import write_json, write_table

SUBSTATION_COLUMNS = ["t_s", "id", "voltage_v", "current_a", "power_w", "conducting"]
STORAGE_COLUMNS = ["t_s", "id", "soc", "voltage_v", "current_a", "power_w"]
EVENT_COLUMNS = ["t_s", "train_id", "event", "position_m", "speed_mps", "detail"]


@dataclass
class Results:
    """What ``railnet.simulate`` returns."""

    summary: dict[str, Any]
    trains: pd.DataFrame
    events: pd.DataFrame
    energy: pd.DataFrame
    substations: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=SUBSTATION_COLUMNS))
    storage: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=STORAGE_COLUMNS))

    def write(self, out_dir: str | Path, format: str = "parquet", plot: bool = True) -> list[Path]:  # noqa: A002
        """Write every output file into ``out_dir`` atomically; summary.json last marks a complete run."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        written = [write_table(out / name, df, format) for name, df in (
            ("trains", self.trains), ("substations", self.substations), ("storage", self.storage),
            ("events", self.events))]
        written.append(write_table(out / "energy", self.energy, "csv"))
        if plot and len(self.trains):
            from railnet.report.plots import speed_forces_png

            written.append(speed_forces_png(self.trains, out / "speed_forces.png"))
        from railnet.report.energy import write_energy_by_substation

        written += [p for p in [write_energy_by_substation(out, self.summary)] if p is not None]
        write_json(out / "summary.json", self.summary)
        written.append(out / "summary.json")
        return written

"""The figures written with a run's files (``railnet run`` without ``--no-plot``, or
``Results.write(dir, plot=draw)``): speed_forces.png, and a station run's own figures (layout, platform Gantt,
time-distance, voltage map: :mod:`railnet.stations.figures`). The engine draws nothing; this is the one call
that does, after the run."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from railnet.results import Results

PLOT_MAX_TRAINS = 12  # speed_forces.png shows at most this many trains (its title says which)
PLOT_COLUMNS = ("train_id", "t_s", "position_m", "speed_mps", "tractive_force_n", "brake_electric_n",
                "brake_pneumatic_n")


def draw(res: Results, out_dir: Path) -> list[Path]:
    """Draw the run's figures into ``out_dir``; the paths written."""
    out: list[Path] = []
    if set(PLOT_COLUMNS) <= set(res.source("trains").columns) and res.has_rows("trains"):
        out.append(speed_forces(res, Path(out_dir) / "speed_forces.png"))
    station = getattr(res, "station", None)
    if station is not None:
        from railnet.stations.figures import figure_writers

        out += [fig(Path(out_dir)) for fig in figure_writers(station.graph, res, station.virtual)]
    return out


def speed_forces(res: Results, path: Path) -> Path:
    """speed_forces.png of at most :data:`PLOT_MAX_TRAINS` trains (railnet.report.plots.select_trains)."""
    from railnet.report.plots import select_trains, speed_forces_png

    seen = {str(t) for c in res.iter_chunks("trains", ["train_id"]) for t in c["train_id"].unique()}
    ids = [t for t in res.summary.get("trains", {}) if t in seen] or sorted(seen)
    chosen, text = select_trains(res.summary.get("trains", {}), ids, PLOT_MAX_TRAINS)
    return speed_forces_png(res.trains_subset(PLOT_COLUMNS, chosen), path, text)

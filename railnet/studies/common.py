"""Shared pieces of the thesis chapter 4 studies: running the cases (through :mod:`railnet.sweep`), the thesis
battery, and energies of a time window of a finished run."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from railnet.errors import InputError, Problem
from railnet.model.storage import StorageDevice
from railnet.results import Results

R = TypeVar("R")

J_PER_KWH = 3.6e6


@dataclass(frozen=True)
class Runner:
    """Where and how a study runs its cases (the CLI's ``--workers``, ``--scheduler``, ``--dask-local``,
    ``--cache``): passed to :func:`run_study_cases`."""

    workers: int = 1
    scheduler: str | None = None
    dask_local: bool = False
    cache_dir: str | Path | None = None
    progress: bool = True

    def describe(self) -> str:
        where = (f"the Dask cluster at {self.scheduler}" if self.scheduler else
                 f"a Dask LocalCluster of {self.workers} worker(s)" if self.dask_local else
                 f"{self.workers} worker(s)")
        return where + (f", cache {self.cache_dir}" if self.cache_dir is not None else "")


def run_study_cases(fn: Callable[[Any], R], cases: Sequence[Any], runner: Runner | None = None,
                    description: str = "cases") -> list[R]:
    """``[fn(c) for c in cases]`` in case order through :func:`railnet.sweep.run_cases` (process pool, Dask,
    content-hash cache: a rerun computes only the cases not yet cached). Bad runner options and a case's own
    InputError are InputErrors; any other failure of a case is raised as :class:`railnet.sweep.CaseFailed`."""
    from railnet.sweep import CaseFailed, SweepError, run_cases

    r = runner or Runner()
    if r.workers < 1:
        raise InputError(Problem("--workers", "", f"must be >= 1, got {r.workers}"))
    try:
        return run_cases(fn, cases, workers=r.workers, scheduler=r.scheduler, dask_local=r.dask_local,
                         cache_dir=r.cache_dir, progress=r.progress, description=description)
    except SweepError as exc:
        raise InputError(Problem("--scheduler" if r.scheduler else "--dask-local" if r.dask_local else "--workers",
                                 "", str(exc))) from None
    except CaseFailed as exc:
        if isinstance(exc.__cause__, InputError):
            raise exc.__cause__ from None
        raise


def thesis_battery_doc(device_id: str, substation: str, charge_offset_v: float | None = None) -> dict:
    """The Li-ion pack of thesis 4.3/4.6 at a substation busbar, as a scenario ``storage`` entry: 4 stacks x 1010
    cells, 53 Ah, SOC 0.5. The thesis connects it without a converter limit: a 12 MW converter never binds.

    ``charge_offset_v``: the converter's charge threshold above the substation's no-load voltage [V]; None: the
    converter default (+100 V, as the bundled traffic scenarios use). 0 is the thesis's feasibility set-up,
    storage "in parallel with the ESSs, to represent a reversible system": the pack takes whatever would lift the
    busbar above the no-load voltage."""
    conv: dict[str, float] = {"rated_power_w": 12.0e6}
    if charge_offset_v is not None:
        conv["charge_offset_v"] = float(charge_offset_v)
    return {"id": device_id, "substation": substation,
            "battery": {"cells_series": 1010, "stacks_parallel": 4, "cell_capacity_ah": 53.0, "soc_initial": 0.5},
            "converter": conv}


def thesis_battery(device_id: str, substation: str, charge_offset_v: float | None = None) -> StorageDevice:
    """:func:`thesis_battery_doc` validated."""
    return StorageDevice.model_validate(thesis_battery_doc(device_id, substation, charge_offset_v))


@dataclass(frozen=True)
class WindowEnergy:
    """Energies [kWh] exchanged in a time window (t0, t1] of a run; sign conventions of the output tables."""

    regen_to_line_kwh: float       # returned by the trains' pantographs
    traction_kwh: float            # drawn by the trains' pantographs
    substations_kwh: float         # delivered by the substations at their busbars
    storage_charge_kwh: float      # net energy taken by lineside storage from the line
    line_losses_kwh: float         # substations - storage - trains (contact line and rail resistances)
    electric_brake_kwh: float      # work of the electric brakes at the wheels
    pneumatic_brake_kwh: float     # work of the pneumatic brakes at the wheels


def window_energy(res: Results, t0_s: float, t1_s: float, train_ids: Iterable[str] | None = None) -> WindowEnergy:
    """Energies of the steps ending in (t0_s, t1_s]: each table row holds the mean power of the step ending at
    ``t_s``. ``train_ids`` restricts the train terms (regen, traction, brakes) to those trains; the network terms
    and the line losses always count every train."""
    dt = float(res.summary["dt_s"])

    def sel(df: Any) -> Any:
        return df[(df["t_s"] > t0_s + 1e-9) & (df["t_s"] <= t1_s + 1e-9)] if len(df) else df

    tr = sel(res.trains)
    p = tr["power_pantograph_w"].to_numpy() if len(tr) else np.zeros(0)
    pick = tr if train_ids is None else tr[tr["train_id"].isin(list(train_ids))]
    pp = pick["power_pantograph_w"].to_numpy() if len(pick) else np.zeros(0)
    sub = sel(res.substations)
    sto = sel(res.storage)
    e_sub = float(sub["power_w"].sum()) * dt if len(sub) else 0.0
    e_sto = float(sto["line_power_w"].sum()) * dt if len(sto) and "line_power_w" in sto else 0.0
    v = pick["speed_mps"].to_numpy() if len(pick) else np.zeros(0)
    eb = float((pick["brake_electric_n"].to_numpy() * v).sum()) * dt if len(pick) else 0.0
    pb = float((pick["brake_pneumatic_n"].to_numpy() * v).sum()) * dt if len(pick) else 0.0
    return WindowEnergy(
        regen_to_line_kwh=float(np.clip(-pp, 0, None).sum()) * dt / J_PER_KWH,
        traction_kwh=float(np.clip(pp, 0, None).sum()) * dt / J_PER_KWH,
        substations_kwh=e_sub / J_PER_KWH,
        storage_charge_kwh=e_sto / J_PER_KWH,
        line_losses_kwh=(e_sub - e_sto - float(p.sum()) * dt) / J_PER_KWH,
        electric_brake_kwh=eb / J_PER_KWH,
        pneumatic_brake_kwh=pb / J_PER_KWH,
    )

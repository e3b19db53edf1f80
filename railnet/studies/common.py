"""Shared pieces of the thesis chapter 4 studies: value grids, the local process pool, the thesis battery, and
energies of a time window of a finished run."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from railnet.errors import InputError, Problem
from railnet.model.storage import StorageDevice
from railnet.results import Results

T = TypeVar("T")
R = TypeVar("R")

J_PER_KWH = 3.6e6


def parse_grid(spec: str, option: str, lo: float | None = None, hi: float | None = None) -> list[float]:
    """``a:b:step`` (b included) or a comma list; values must be finite and within [lo, hi]."""
    problem = f"expected a:b:step (b >= a, step > 0) or a comma list of numbers, got {spec!r}"
    try:
        if ":" in spec:
            parts = [float(x) for x in spec.split(":")]
            if len(parts) != 3:
                raise ValueError
            a, b, st = parts
            if not (st > 0 and b >= a):
                raise ValueError
            n = int(math.floor((b - a) / st + 1e-9))
            vals = [round(a + k * st, 10) for k in range(n + 1)]
        else:
            vals = [float(x) for x in spec.split(",") if x.strip()]
    except ValueError:
        raise InputError(Problem(option, "", problem)) from None
    if not vals:
        raise InputError(Problem(option, "", f"empty range: {problem}"))
    for v in vals:
        if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
            raise InputError(Problem(option, "", f"every value must be a finite number in [{lo}, {hi}], got {v}"))
    return vals


def run_pool(fn: Callable[[T], R], cases: Sequence[T], workers: int,
             progress: Callable[[int, int], None] | None = None) -> list[R]:
    """``[fn(c) for c in cases]`` on ``workers`` local processes (1: in this process), in input order."""
    if workers < 1:
        raise InputError(Problem("--workers", "", f"must be >= 1, got {workers}"))
    out: list[R] = []
    if workers == 1 or len(cases) <= 1:
        for k, c in enumerate(cases):
            out.append(fn(c))
            if progress is not None:
                progress(k + 1, len(cases))
        return out
    with ProcessPoolExecutor(max_workers=min(workers, len(cases))) as pool:
        for k, r in enumerate(pool.map(fn, cases)):
            out.append(r)
            if progress is not None:
                progress(k + 1, len(cases))
    return out


def thesis_battery_doc(device_id: str, substation: str) -> dict:
    """The Li-ion pack of thesis 4.3/4.6 at a substation busbar, as a scenario ``storage`` entry: 4 stacks x 1010
    cells, 53 Ah, SOC 0.5. The thesis connects it without a converter limit: a 12 MW converter never binds."""
    return {"id": device_id, "substation": substation,
            "battery": {"cells_series": 1010, "stacks_parallel": 4, "cell_capacity_ah": 53.0, "soc_initial": 0.5},
            "converter": {"rated_power_w": 12.0e6}}


def thesis_battery(device_id: str, substation: str) -> StorageDevice:
    """:func:`thesis_battery_doc` validated."""
    return StorageDevice.model_validate(thesis_battery_doc(device_id, substation))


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

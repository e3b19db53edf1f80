"""Energy storage devices (the top-level ``storage:`` list of a topology file, and on-board storage).

A device is a storage element (``battery`` or ``supercapacitor``) behind a DC/DC ``converter`` with a ``control``
policy, placed at a substation busbar (``substation: SS2``) or at any km of a track (``track: "1", km: 12.5``).
Units in the file: V, A, W, Ah, F, ohm, km, s; SOC as a fraction 0..1. The defaults reproduce the thesis's
battery (3.2.2, 4.3-4.6): 4 stacks in parallel of 1010 Li-ion cells in series, 3700 V nominal, 53 Ah per stack,
so 212 Ah and E = V0 C0 = 784 kWh (Eq 3.26, 4.3), initial SOC 0.5.

Checks that need the line (substation ids, track ids, length) are in :func:`storage_problems`; they report
``storage[i].field`` paths.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from railnet.model.base import SafeId, Strict, bounded


def _gt0(v: float) -> float:
    if not v > 0:
        raise ValueError("must be > 0")
    return v


def _ge0(v: float) -> float:
    if not v >= 0:
        raise ValueError("must be >= 0")
    return v


def _frac(v: float) -> float:
    if not 0.0 <= v <= 1.0:
        raise ValueError("must be within 0..1")
    return v


def _eff(v: float) -> float:
    if not 0.0 < v <= 1.0:
        raise ValueError("must be within (0, 1]")
    return v


def _as_str(v: object) -> object:
    return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


Pos = Annotated[float, AfterValidator(_gt0)]
NonNeg = Annotated[float, AfterValidator(_ge0)]
Frac = Annotated[float, AfterValidator(_frac)]
Eff = Annotated[float, AfterValidator(_eff)]
Id = SafeId

# Illustrative Li-ion open-circuit voltage per cell against SOC (shape of thesis Fig 3.15: steep at low SOC,
# flat in the middle, rising near full), scaled so that 1010 cells give 3700 V at SOC 0.5. An assumption.
DEFAULT_OCV_SOC = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0)
_SHAPE = (3.00, 3.30, 3.42, 3.52, 3.58, 3.625, 3.66, 3.71, 3.78, 3.86, 3.95, 4.02, 4.10)
DEFAULT_OCV_CELL_V = tuple(v * (3700.0 / 1010.0) / 3.66 for v in _SHAPE)


def _increasing(xs: list[float], what: str) -> None:
    for i in range(1, len(xs)):
        if not xs[i] > xs[i - 1]:
            raise ValueError(f"{what}[{i}]: must be increasing, got {xs[i]} after {xs[i - 1]}")


class Ocv(Strict):
    """Open-circuit voltage against SOC.

    ``kind: table`` (default): linear between ``soc`` points, constant beyond the ends; give ``cell_v`` (per cell;
    the battery's OCV is cells_series x cell_v) or ``voltage_v`` (whole battery); neither: the default Li-ion shape.
    ``kind: tremblay``: the Tremblay / Shepherd curve per cell (the static part of the Simscape battery model),
    E(SOC) = e0_v - k_v (1 - SOC) / SOC + a_v exp(-b_per_ah (1 - SOC) cell_capacity_ah), SOC clipped to
    [soc_floor, 1]; ``k_v`` polarisation voltage [V], ``a_v`` exponential-zone amplitude [V], ``b_per_ah`` [1/Ah].
    """

    kind: Literal["table", "tremblay"] = "table"
    soc: list[Frac] = Field(default_factory=lambda: list(DEFAULT_OCV_SOC))
    cell_v: list[Pos] | None = None
    voltage_v: list[Pos] | None = None
    e0_v: Pos | None = None
    k_v: NonNeg = 0.0
    a_v: NonNeg = 0.0
    b_per_ah: NonNeg = 0.0
    soc_floor: Frac = 0.02

    @model_validator(mode="after")
    def _shape(self) -> Ocv:
        if self.kind == "tremblay":
            if self.e0_v is None:
                raise ValueError("e0_v: required field is missing (kind: tremblay)")
            return self
        if self.cell_v is not None and self.voltage_v is not None:
            raise ValueError("give either 'cell_v' or 'voltage_v', not both")
        vals = self.cell_v if self.cell_v is not None else self.voltage_v
        if vals is None:
            if tuple(self.soc) != DEFAULT_OCV_SOC:
                raise ValueError("cell_v: required when soc is given (one voltage per SOC point)")
            return self
        if len(self.soc) < 2:
            raise ValueError("soc: needs at least 2 points")
        _increasing(list(self.soc), "soc")
        if len(vals) != len(self.soc):
            name = "cell_v" if self.cell_v is not None else "voltage_v"
            raise ValueError(f"{name}: needs one value per soc point ({len(self.soc)}), got {len(vals)}")
        return self

    def cell_points(self, cells_series: int) -> tuple[list[float], list[float]]:
        """(soc, cell OCV [V]) points of a table."""
        if self.voltage_v is not None:
            return list(self.soc), [v / cells_series for v in self.voltage_v]
        return list(self.soc), list(self.cell_v if self.cell_v is not None else DEFAULT_OCV_CELL_V)


class EfficiencyTable(Strict):
    """Coulombic efficiency eta(|I|, SOC), bilinear in ``current_a`` (battery current magnitude [A]) and ``soc``;
    ``eta[i][j]`` at current_a[i], soc[j]; constant beyond the axes."""

    current_a: list[NonNeg] = Field(min_length=1)
    soc: list[Frac] = Field(min_length=1)
    eta: list[list[Eff]]

    @model_validator(mode="after")
    def _shape(self) -> EfficiencyTable:
        _increasing(list(self.current_a), "current_a")
        _increasing(list(self.soc), "soc")
        if len(self.eta) != len(self.current_a):
            raise ValueError(f"eta: needs one row per current_a point ({len(self.current_a)}), got {len(self.eta)}")
        for i, row in enumerate(self.eta):
            if len(row) != len(self.soc):
                raise ValueError(f"eta[{i}]: needs one value per soc point ({len(self.soc)}), got {len(row)}")
        return self


class Battery(Strict):
    """Battery: ``stacks_parallel`` stacks of ``cells_series`` cells (thesis Fig 3.13: an ideal source with a
    series resistance and a parallel (self-discharge) resistance, here given per cell).

    SOC follows Eq 3.27 with consistent units: SOC = SOC0 + int(eta I dt) / (3600 Q_Ah), I > 0 charging,
    eta on charge and 1/eta on discharge; Q_Ah = stacks_parallel x cell_capacity_ah. ``efficiency`` is a constant
    or an :class:`EfficiencyTable`. Current limits [A] and power limits [W] are at the battery terminals
    (absent = unlimited). Defaults: the thesis battery; cell resistances and efficiency are assumptions.
    """

    cells_series: int = Field(default=1010, ge=1, le=100_000)
    stacks_parallel: int = Field(default=4, ge=1, le=10_000)
    cell_capacity_ah: bounded(0.0, 100_000.0, "Ah", lo_open=True) = 53.0  # type: ignore[valid-type]
    nominal_voltage_v: Pos = Field(default=3700.0, description="V0 = n_cell V_cell (Eq 3.26), at SOC 0.5 by default")
    ocv: Ocv = Field(default_factory=Ocv)
    cell_series_ohm: NonNeg = Field(default=0.0006, description="assumed, typical of a 50 Ah Li-ion power cell")
    cell_parallel_ohm: Pos | None = Field(default=None, description="self-discharge resistance; none = negligible")
    efficiency: Eff | EfficiencyTable = 0.98
    soc_initial: Frac = 0.5
    soc_min: Frac = 0.1
    soc_max: Frac = 0.9
    max_charge_current_a: Pos | None = None
    max_discharge_current_a: Pos | None = None
    max_charge_power_w: Pos | None = None
    max_discharge_power_w: Pos | None = None

    @model_validator(mode="after")
    def _window(self) -> Battery:
        if not self.soc_max > self.soc_min:
            raise ValueError(f"soc_max: must be > soc_min ({self.soc_min}), got {self.soc_max}")
        if not self.soc_min <= self.soc_initial <= self.soc_max:
            raise ValueError(f"soc_initial: must be within soc_min..soc_max ({self.soc_min}..{self.soc_max}), "
                             f"got {self.soc_initial}")
        return self

    @property
    def capacity_ah(self) -> float:
        """Q_Ah of the whole battery [Ah]."""
        return self.stacks_parallel * self.cell_capacity_ah

    @property
    def energy_kwh(self) -> float:
        """Nominal energy E = V0 C0 (Eq 4.3) [kWh]."""
        return self.nominal_voltage_v * self.capacity_ah / 1000.0

    @property
    def series_ohm(self) -> float:
        """Series resistance of the battery [ohm]."""
        return self.cells_series * self.cell_series_ohm / self.stacks_parallel

    @property
    def parallel_ohm(self) -> float | None:
        """Parallel (self-discharge) resistance of the battery [ohm]."""
        return None if self.cell_parallel_ohm is None else self.cells_series * self.cell_parallel_ohm / \
            self.stacks_parallel


class Supercapacitor(Strict):
    """Supercapacitor bank: capacitance [F] behind its ESR [ohm], usable window v_min_v..v_max_v [V] of the
    capacitor voltage, self-discharge through ``leakage_ohm`` (absent = none). SOC is the usable-energy
    fraction (V^2 - Vmin^2) / (Vmax^2 - Vmin^2). Initial state: ``v_initial_v`` or ``soc_initial`` (0.5)."""

    capacitance_f: bounded(0.0, 1e7, "F", lo_open=True)  # type: ignore[valid-type]
    esr_ohm: NonNeg = 0.0
    v_min_v: Pos
    v_max_v: Pos
    leakage_ohm: Pos | None = None
    v_initial_v: Pos | None = None
    soc_initial: Frac = 0.5
    max_current_a: Pos | None = None

    @model_validator(mode="after")
    def _window(self) -> Supercapacitor:
        if not self.v_max_v > self.v_min_v:
            raise ValueError(f"v_max_v: must be > v_min_v ({self.v_min_v}), got {self.v_max_v}")
        if self.v_initial_v is not None and not self.v_min_v <= self.v_initial_v <= self.v_max_v:
            raise ValueError(f"v_initial_v: must be within v_min_v..v_max_v ({self.v_min_v}..{self.v_max_v}), "
                             f"got {self.v_initial_v}")
        return self


class Converter(Strict):
    """DC/DC converter between the device and the line, solved inside the network solve as a controlled source.

    Charges only while the line is above ``charge_threshold_v`` (holding the line there, i.e. braking energy),
    discharges while it is below ``discharge_threshold_v`` (holding it there), idle in between; within
    ``rated_power_w`` (line side; ``charge_power_w`` / ``discharge_power_w`` override per direction), derated
    linearly to zero over ``derate_soc_band`` before the SOC limits. Thresholds absent: the reference no-load
    voltage (the device's substation, else the highest substation no-load voltage of the line) +
    ``charge_offset_v`` / + ``discharge_offset_v``. ``droop_ohm``: regulation slope [V/A] (0: ideal clamp).
    """

    charge_threshold_v: Pos | None = None
    discharge_threshold_v: Pos | None = None
    charge_offset_v: float = 100.0
    discharge_offset_v: float = -150.0
    rated_power_w: bounded(0.0, 1e9, "W", lo_open=True) = 4.0e6  # type: ignore[valid-type]
    charge_power_w: NonNeg | None = None
    discharge_power_w: NonNeg | None = None
    efficiency: Eff = 0.97
    derate_soc_band: NonNeg = 0.05
    droop_ohm: NonNeg = 0.0

    @model_validator(mode="after")
    def _order(self) -> Converter:
        if (self.charge_threshold_v is not None and self.discharge_threshold_v is not None
                and not self.discharge_threshold_v < self.charge_threshold_v):
            raise ValueError(f"discharge_threshold_v: must be < charge_threshold_v ({self.charge_threshold_v}), "
                             f"got {self.discharge_threshold_v}")
        if self.charge_threshold_v is None and self.discharge_threshold_v is None \
                and not self.discharge_offset_v < self.charge_offset_v:
            raise ValueError(f"discharge_offset_v: must be < charge_offset_v ({self.charge_offset_v}), "
                             f"got {self.discharge_offset_v}")
        return self

    def thresholds(self, reference_v: float) -> tuple[float, float]:
        """(charge, discharge) thresholds [V] for a reference no-load voltage [V]."""
        ch = self.charge_threshold_v if self.charge_threshold_v is not None else reference_v + self.charge_offset_v
        dis = (self.discharge_threshold_v if self.discharge_threshold_v is not None
               else reference_v + self.discharge_offset_v)
        return ch, dis


class Control(Strict):
    """Control policy. ``voltage``: the converter's thresholds alone. ``thesis_switch``: also the thesis's
    switches (Figs 3.17-3.19): a device is connected only while a train moving at >= ``min_speed_mps`` (speed
    switch, 0.01 m/s) has the device's span at or ahead of it (span switch A_i; spans between substation km).
    ``rule``: ``any`` - any such train closes the switch (one train: Fig 3.18; two trains in opposite directions:
    Fig 3.19's function); ``rear`` - only the rearmost train of each direction commands it (the thesis's
    same-direction variant)."""

    policy: Literal["voltage", "thesis_switch"] = "voltage"
    min_speed_mps: NonNeg = 0.01
    rule: Literal["any", "rear"] = "any"


class _Device(Strict):
    battery: Battery | None = None
    supercapacitor: Supercapacitor | None = None
    converter: Converter = Field(default_factory=Converter)

    @model_validator(mode="after")
    def _one(self) -> _Device:
        if (self.battery is None) == (self.supercapacitor is None):
            raise ValueError("give exactly one of 'battery' or 'supercapacitor'")
        return self

    @property
    def element(self) -> Battery | Supercapacitor:
        return self.battery if self.battery is not None else self.supercapacitor  # type: ignore[return-value]


class StorageDevice(_Device):
    """A lineside device: ``substation`` (busbar) or ``track`` + ``km``; one of ``battery``/``supercapacitor``."""

    id: Id
    substation: Id | None = None
    track: Id | None = None
    km: bounded(0.0, 10_000.0, "km") | None = None  # type: ignore[valid-type]
    control: Control = Field(default_factory=Control)
    notes: str = ""

    @model_validator(mode="after")
    def _place(self) -> StorageDevice:
        on_track = self.track is not None or self.km is not None
        if self.substation is None and not (self.track is not None and self.km is not None):
            raise ValueError("needs 'substation', or both 'track' and 'km'")
        if self.substation is not None and on_track:
            raise ValueError("give either 'substation' or 'track'/'km', not both")
        return self


class OnBoardStorage(_Device):
    """Storage on a vehicle: absorbs the train's own regeneration before the line does (within its limits) and
    supplies traction while the train is off a live contact line, or while the pantograph voltage is below the
    converter's discharge threshold (default ``weak_line_v``), up to the train's own demand."""

    weak_line_v: Pos = 3300.0
    absorb_regeneration: bool = True


def storage_problems(devices: list[StorageDevice], track_ids: list[str], length_km: float,
                     substation_ids: list[str], extents: dict[str, tuple[float, float]] | None = None,
                     prefix: str = "storage") -> list[tuple[str, str]]:
    """Checks against the line: ``[(field path, message)]``, empty when consistent.

    ``extents``: electrified extent per track [km] (default the whole line).
    """
    out: list[tuple[str, str]] = []
    ids = [d.id for d in devices]
    for i, d in enumerate(devices):
        p = f"{prefix}[{i}]"
        if ids.index(d.id) != i:
            out.append((f"{p}.id", f"duplicate storage id {d.id!r}"))
        if d.substation is not None and d.substation not in substation_ids:
            out.append((f"{p}.substation", f"unknown substation {d.substation!r}, expected one of {substation_ids}"))
        if d.track is not None:
            if d.track not in track_ids:
                out.append((f"{p}.track", f"unknown track {d.track!r}, expected one of {track_ids}"))
            elif d.km is not None:
                a, b = (extents or {}).get(d.track, (0.0, length_km))
                if not a - 1e-9 <= d.km <= b + 1e-9:
                    out.append((f"{p}.km", f"must be within track {d.track!r}'s electrified extent {a}..{b} km, "
                                           f"got {d.km}"))
    return out


class StorageList(Strict):
    """Wrapper used where a file holds only a ``storage:`` list (tests, scenario overrides)."""

    storage: list[StorageDevice] = Field(default_factory=list)

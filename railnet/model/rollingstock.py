"""Rolling stock input model: one vehicle or consist per file.

File units: t, m, km/h, kN, kW, per cent. Conversion to SI happens in :mod:`railnet.physics.vehicle`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from railnet.model.base import SafeId, Strict, bounded, zero_or_bounded
from railnet.model.storage import OnBoardStorage

# physical ranges (generous: they reject nonsense such as 1e30 t, not unusual trains)
# plausible ranges (docs/input_rules.md): an error outside; railnet.model.plausible warns of the unusual inside
MassT = bounded(0.0, 200_000.0, "t", lo_open=True)
LengthM = bounded(2.0, 10_000.0, "m")  # a train or unit shorter than 2 m is a unit slip (km? cm?)
SpeedKmh = bounded(0.0, 600.0, "km/h", lo_open=True)
ForceKn = bounded(0.0, 10_000.0, "kN", lo_open=True)
PowerKw = bounded(10.0, 100_000.0, "kW")  # traction and electric-brake power (a tram: ~300 kW, an ETR 1000 9.8 MW)
AuxKw = zero_or_bounded(1.0, 1e6, "kW")  # 0: no auxiliaries modelled
MAX_TABLE_POINTS = 10_000


class Unit(Strict):
    """A vehicle of a consist (locomotive, coach, car)."""

    name: str
    count: int = Field(default=1, ge=1, le=1000)
    mass_t: MassT
    length_m: LengthM
    electric_brake: bool = Field(default=False, description="its axles carry traction and electric braking")
    notes: str = ""


def _table_ok(table: list[tuple[float, float]], what: str) -> list[tuple[float, float]]:
    if not 2 <= len(table) <= MAX_TABLE_POINTS:
        raise ValueError(f"{what} needs 2..{MAX_TABLE_POINTS} [km/h, kN] points, got {len(table)}")
    if table[0][0] != 0.0:
        raise ValueError(f"[0]: {what} must start at 0 km/h (the curve must cover zero speed), got {table[0][0]}")
    for i in range(1, len(table)):
        if table[i][0] <= table[i - 1][0]:
            raise ValueError(f"[{i}]: {what} speeds must increase, entry {i} ({table[i][0]} km/h) is not above the "
                             "previous")
    for i, (kmh, kn) in enumerate(table):
        if not 0 <= kmh <= 600:
            raise ValueError(f"[{i}]: {what} speeds must be within [0, 600] km/h, got {kmh}")
        if not 0 <= kn <= 10_000:
            raise ValueError(f"[{i}]: {what} forces must be within [0, 10000] kN, got {kn} at {kmh} km/h")
    return table


class EffortCurve(Strict):
    """Tractive or electric-braking effort at the wheels as a function of speed.

    Either ``table_kmh_kn`` (linear interpolation, constant beyond the last point) or the parametric
    form of thesis Fig 3.3: constant force ``max_force_kn`` (optionally falling linearly to
    ``force_at_base_kn`` at the base speed where it meets the power hyperbola), constant power
    ``power_kw`` up to ``isopower_end_kmh``, then power falling as 1/v (force as 1/v^2).
    ``power_kw`` may be a map by supply system (for example ``{3kV_DC: 6900, 25kV_50Hz: 9800}``).
    """

    table_kmh_kn: list[tuple[float, float]] | None = None
    max_force_kn: ForceKn | None = None
    force_at_base_kn: ForceKn | None = None
    power_kw: PowerKw | dict[str, PowerKw] | None = None
    isopower_end_kmh: SpeedKmh | None = None
    max_speed_kmh: SpeedKmh | None = Field(default=None, description="no effort above this speed")

    @field_validator("table_kmh_kn")
    @classmethod
    def _table(cls, v: list[tuple[float, float]] | None) -> list[tuple[float, float]] | None:
        return None if v is None else _table_ok(v, "table_kmh_kn")

    @field_validator("power_kw")
    @classmethod
    def _power(cls, v: float | dict[str, float] | None) -> float | dict[str, float] | None:
        if isinstance(v, dict) and not v:
            raise ValueError("power map by supply system must not be empty")
        return v

    @model_validator(mode="after")
    def _form(self) -> EffortCurve:
        if self.table_kmh_kn is None and self.max_force_kn is None:
            raise ValueError("give either table_kmh_kn or max_force_kn (+ power_kw)")
        if self.table_kmh_kn is not None and self.max_force_kn is not None:
            raise ValueError("give either table_kmh_kn or max_force_kn, not both")
        if self.force_at_base_kn is not None and self.max_force_kn is not None:
            if self.force_at_base_kn > self.max_force_kn:
                raise ValueError("force_at_base_kn must not exceed max_force_kn")
        return self


class Resistance(Strict):
    """Running resistance.

    ``davis``: absolute R = A + B v + C v^2 with A [N], B [N/(m/s)], C [N/(m/s)^2];
    ``specific``: the thesis's form per unit mass, R = m (c + b v + a v^2) with c [N/kg], b [N s/(m kg)],
    a [N s^2/(m^2 kg)] (Eq 3.1's a, b, c);
    ``italian``: r = r0 + k (V/10)^2 in N/kN with V in km/h, R = r m g / 1000.
    """

    form: Literal["davis", "specific", "italian"] = "davis"
    a_n: bounded(0.0, 1e6, "N") | None = None  # type: ignore[valid-type]
    b_n_per_mps: bounded(0.0, 1e5, "N/(m/s)") | None = None  # type: ignore[valid-type]
    c_n_per_mps2: bounded(0.0, 1e3, "N/(m/s)^2") | None = None  # type: ignore[valid-type]
    a_specific: bounded(0.0, 1.0, "N s^2/(m^2 kg)") | None = Field(  # type: ignore[valid-type]
        default=None, description="N s^2/(m^2 kg), quadratic term")
    b_specific: bounded(0.0, 10.0, "N s/(m kg)") | None = Field(  # type: ignore[valid-type]
        default=None, description="N s/(m kg), linear term")
    c_specific: bounded(0.0, 10.0, "N/kg") | None = Field(  # type: ignore[valid-type]
        default=None, description="N/kg, constant term")
    r0_n_per_kn: bounded(0.0, 100.0, "N/kN") | None = None  # type: ignore[valid-type]
    k_n_per_kn: bounded(0.0, 100.0, "N/kN") | None = None  # type: ignore[valid-type]
    estimated: bool = False
    source: str = ""

    @model_validator(mode="after")
    def _complete(self) -> Resistance:
        need = {
            "davis": ("a_n", "b_n_per_mps", "c_n_per_mps2"),
            "specific": ("a_specific", "b_specific", "c_specific"),
            "italian": ("r0_n_per_kn", "k_n_per_kn"),
        }[self.form]
        missing = [k for k in need if getattr(self, k) is None]
        if missing:
            raise ValueError(f"form {self.form!r} needs {', '.join(missing)}")
        return self


class Adhesion(Strict):
    """Wheel-rail adhesion: Mueller Eq 3.7 mu = f0 / (1 + k v_kmh), or the TSI braking limit."""

    model: Literal["mueller", "tsi", "none"] = "mueller"
    f0: float = Field(default=0.35, gt=0, le=1)
    k_mueller: float = Field(default=0.008, ge=0)
    tsi_braking_mu: float = Field(default=0.15, gt=0, le=1, description="TSI max adhesion demand in braking")


class Efficiency(Strict):
    """Traction chain efficiencies (thesis Eq 3.17-3.18). ``map_kmh_kn_eta`` overrides with a map."""

    gearbox: float = Field(default=0.98, gt=0, le=1)
    motor: float = Field(default=0.95, gt=0, le=1)
    drive: float = Field(default=0.97, gt=0, le=1)
    map_speeds_kmh: list[float] | None = None
    map_forces_kn: list[float] | None = None
    map_eta: list[list[float]] | None = Field(default=None, description="eta[force_index][speed_index]")

    @model_validator(mode="after")
    def _map(self) -> Efficiency:
        parts = (self.map_speeds_kmh, self.map_forces_kn, self.map_eta)
        if any(p is not None for p in parts):
            if any(p is None for p in parts):
                raise ValueError("an efficiency map needs map_speeds_kmh, map_forces_kn and map_eta")
            assert self.map_eta is not None and self.map_forces_kn is not None and self.map_speeds_kmh is not None
            if len(self.map_eta) != len(self.map_forces_kn) or any(
                    len(r) != len(self.map_speeds_kmh) for r in self.map_eta):
                raise ValueError("map_eta must have one row per force and one column per speed")
            if any(not 0 < e <= 1 for r in self.map_eta for e in r):
                raise ValueError("map_eta values must be in (0, 1]")
        return self


class ElectricBrake(Strict):
    """Electric braking: effort curve and what happens to the energy."""

    effort: EffortCurve
    regenerative: bool = True
    rheostat: bool = True


class PneumaticBrake(Strict):
    """Pneumatic (friction) brake: maximum force or maximum deceleration, on every braked axle."""

    max_force_kn: ForceKn | None = None
    max_deceleration_mps2: bounded(0.0, 5.0, "m/s2", lo_open=True) | None = None  # type: ignore[valid-type]
    pad_wear_cm3_per_mj: bounded(0.0, 100.0, "cm3/MJ") = Field(  # type: ignore[valid-type]
        default=0.15, description="brake pad wear, Table 4.2: 0.1-0.2")

    @model_validator(mode="after")
    def _one(self) -> PneumaticBrake:
        if (self.max_force_kn is None) == (self.max_deceleration_mps2 is None):
            raise ValueError("max_deceleration_mps2: give exactly one of max_force_kn or max_deceleration_mps2")
        return self


class Blending(Strict):
    """Electric/pneumatic brake blending strategy.

    ``electric_request``: as ``electric_first``, but a braking request (Eq 4.1) is a fraction of the electric brake
    curve rather than of the total available effort (the thesis's percen_fren; docs/studies.md).
    """

    strategy: Literal["electric_first", "pneumatic_only", "proportional", "electric_request"] = "electric_first"


class Vehicle(Strict):
    """A vehicle or consist as one train for longitudinal dynamics."""

    name: str
    description: str = ""
    notes: list[str] = Field(default_factory=list, description="sources and which values are estimates")
    mass_t: MassT | None = None
    mass_kg: bounded(0.0, 2e8, "kg", lo_open=True) | None = None  # type: ignore[valid-type]
    length_m: LengthM
    rotating_mass_percent: float = Field(default=6.0, ge=0, le=50, description="m_i = m (1 + p/100)")
    max_speed_kmh: SpeedKmh
    motored_mass_fraction: float | None = Field(default=None, gt=0, le=1,
                                                description="share of the weight on axles that carry traction")
    units: list[Unit] = Field(default_factory=list)
    resistance: Resistance
    traction: EffortCurve
    electric_brake: ElectricBrake | None = None
    pneumatic_brake: PneumaticBrake
    blending: Blending = Field(default_factory=Blending)
    adhesion: Adhesion = Field(default_factory=Adhesion)
    efficiency: Efficiency = Field(default_factory=Efficiency)
    auxiliary_power_kw: AuxKw = 0.0  # type: ignore[valid-type]
    max_acceleration_mps2: bounded(0.0, 5.0, "m/s2", lo_open=True) | None = Field(  # type: ignore[valid-type]
        default=None, description="comfort limit for driving")
    service_deceleration_mps2: bounded(0.0, 5.0, "m/s2", lo_open=True) = Field(  # type: ignore[valid-type]
        default=0.6, description="deceleration used by the driver")
    supply_systems: list[SafeId] = Field(default_factory=lambda: ["3kV_DC"], min_length=1)
    storage: OnBoardStorage | None = Field(default=None, description="on-board energy storage")
    braked_mass_percent: bounded(10.0, 300.0, "%") | None = Field(  # type: ignore[valid-type]
        default=None, description="brake percentage lambda, 10-300 % (ETCS conversion model, RFI A1/A2)")

    @model_validator(mode="after")
    def _mass(self) -> Vehicle:
        if (self.mass_t is None) == (self.mass_kg is None):
            raise ValueError("mass_t: give exactly one of mass_t or mass_kg")
        return self

    @model_validator(mode="after")
    def _units(self) -> Vehicle:
        """The units (the consist's vehicles, their tare) add up to the train: their mass 60-105 % of its mass (a
        passenger load of up to 40 % beside the tare), their length within 10 % of its length (couplings)."""
        if not self.units:
            return self
        mass_t = sum(u.count * u.mass_t for u in self.units)
        length_m = sum(u.count * u.length_m for u in self.units)
        train_t = self.total_mass_kg / 1000.0
        if not 0.6 * train_t <= mass_t <= 1.05 * train_t:
            raise ValueError(f"units: the units weigh {mass_t:g} t together, the vehicle {train_t:g} t: they must "
                             "add up to 60-105 % of its mass (the units' tare, a load of up to 40 %)")
        if not 0.9 * self.length_m <= length_m <= 1.1 * self.length_m:
            raise ValueError(f"units: the units are {length_m:g} m long together, the vehicle {self.length_m:g} m: "
                             "they must add up to its length within 10 %")
        return self

    @model_validator(mode="after")
    def _systems(self) -> Vehicle:
        """Each supply system once; a power map by supply system names only systems the vehicle runs on."""
        for i, sys_name in enumerate(self.supply_systems):
            if sys_name in self.supply_systems[:i]:
                raise ValueError(f"supply_systems[{i}]: {sys_name!r} is listed twice")
        curves = [("traction", self.traction)]
        if self.electric_brake is not None:
            curves.append(("electric_brake.effort", self.electric_brake.effort))
        for where, curve in curves:
            if isinstance(curve.power_kw, dict):
                for key in curve.power_kw:
                    if key not in self.supply_systems:
                        raise ValueError(f"{where}.power_kw.{key}: {key!r} is not one of the vehicle's "
                                         f"supply_systems {self.supply_systems}")
        return self

    @property
    def total_mass_kg(self) -> float:
        return self.mass_kg if self.mass_kg is not None else float(self.mass_t) * 1000.0  # type: ignore[arg-type]

    @property
    def adhesive_fraction(self) -> float:
        """Share of the train weight on axles carrying traction and electric braking."""
        if self.motored_mass_fraction is not None:
            return self.motored_mass_fraction
        if self.units:
            total = sum(u.count * u.mass_t for u in self.units)
            motored = sum(u.count * u.mass_t for u in self.units if u.electric_brake)
            return motored / total if motored > 0 else 1.0
        return 1.0

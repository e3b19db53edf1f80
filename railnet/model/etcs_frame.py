"""Input model of a braking-curve "frame" file (YAML): train, national values, ceiling margins, gradients, target
and the RFI model's parameters, in the file's units (km/h, per mille, m).

Validation only (unknown keys are errors naming their path); :mod:`railnet.signalling.frame` builds the SI objects
of the braking-curve models from these. The topology's ``signalling.national_values``, ``ceiling`` and ``rfi``
parts take the same forms.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from railnet.model.base import Strict

Pair = tuple[float, float]
Pos = Annotated[float, Field(gt=0)]
NonNeg = Annotated[float, Field(ge=0)]


def _check_steps(steps: list[Pair], what: str, positive: bool = True) -> list[Pair]:
    if not steps:
        raise ValueError(f"at least one [from_kmh, {what}] pair is required")
    if steps[0][0] != 0:
        raise ValueError("the first speed step must start at 0 km/h")
    if any(b[0] <= a[0] for a, b in zip(steps, steps[1:], strict=False)):
        raise ValueError("speed steps must be in strictly increasing order of speed")
    if positive and any(v <= 0 for _, v in steps):
        raise ValueError(f"every {what} must be > 0")
    return steps


class EmergencyBrakeSpec(Strict):
    deceleration_mps2: list[Pair]
    t_brake_s: Pos
    kdry: list[Pair] = [(0.0, 1.0)]
    kwet: list[Pair] = [(0.0, 1.0)]

    @field_validator("deceleration_mps2")
    @classmethod
    def _decel(cls, v: list[Pair]) -> list[Pair]:
        return _check_steps(v, "deceleration")

    @field_validator("kdry", "kwet")
    @classmethod
    def _k(cls, v: list[Pair]) -> list[Pair]:
        return _check_steps(v, "correction factor")


class ServiceBrakeSpec(Strict):
    deceleration_mps2: list[Pair]
    t_brake_s: Pos
    normal_deceleration_mps2: list[Pair] | None = None

    @field_validator("deceleration_mps2", "normal_deceleration_mps2")
    @classmethod
    def _decel(cls, v: list[Pair] | None) -> list[Pair] | None:
        return None if v is None else _check_steps(v, "deceleration")


class TrainSpec(Strict):
    model: Literal["gamma", "lambda"] = "gamma"
    max_speed_kmh: Pos
    length_m: Pos
    brake_position: Literal["freight_g", "freight_p", "passenger_p"] = "passenger_p"
    brake_percentage: Annotated[float, Field(gt=0)] | None = None
    emergency_brake: EmergencyBrakeSpec | None = None
    service_brake: ServiceBrakeSpec | None = None
    rotating_mass_percent: NonNeg | None = None
    service_brake_command: bool = False
    service_brake_feedback: bool = False
    traction_cut_off_interface: bool = False
    t_traction_cut_off_s: NonNeg = 0.0
    estimated_acceleration_mps2: float = 0.0

    @model_validator(mode="after")
    def _by_model(self) -> TrainSpec:
        if self.model == "gamma":
            if self.emergency_brake is None:
                raise ValueError("emergency_brake is required for a gamma train")
            if self.service_brake is None:
                raise ValueError("service_brake is required for a gamma train")
        else:
            if self.brake_percentage is None:
                raise ValueError("brake_percentage is required for a lambda train")
            if self.emergency_brake is not None or self.service_brake is not None:
                raise ValueError("a lambda train takes its decelerations from brake_percentage: "
                                 "remove emergency_brake/service_brake")
        return self


class NationalValuesSpec(Strict):
    q_nvsbtsmperm: bool = True
    q_nvinhsmicperm: bool = False
    q_nvguiperm: bool = False
    q_nvsbfbperm: bool = False
    m_nvavadh: Annotated[float, Field(ge=0, le=1)] = 0.0
    a_nvmaxredadh: tuple[Pos, Pos, Pos] = (1.0, 0.7, 0.7)
    m_rotating_min_percent: NonNeg = 2.0
    m_rotating_max_percent: NonNeg = 15.0
    t_warning_s: NonNeg = 2.0
    t_driver_s: NonNeg = 4.0
    t_preindication_s: NonNeg = 7.0
    kt_int: Pos = 1.1
    kr_int: list[Pair] = [(0.0, 0.9)]
    kv_int: list[tuple[float, float, float]] = [(0.0, 0.7, 0.7)]
    a_nvp12: NonNeg = 0.0
    a_nvp23: NonNeg = 0.0

    @field_validator("kr_int")
    @classmethod
    def _kr(cls, v: list[Pair]) -> list[Pair]:
        if not v or v[0][0] != 0 or any(b[0] <= a[0] for a, b in zip(v, v[1:], strict=False)):
            raise ValueError("kr_int needs [from_length_m, kr] pairs starting at 0 m in increasing order")
        if any(k <= 0 for _, k in v):
            raise ValueError("every kr must be > 0")
        return v

    @field_validator("kv_int")
    @classmethod
    def _kv(cls, v: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
        if not v or v[0][0] != 0 or any(b[0] <= a[0] for a, b in zip(v, v[1:], strict=False)):
            raise ValueError("kv_int needs [from_kmh, kv_a, kv_b] triples starting at 0 km/h in increasing order")
        if any(a <= 0 or b <= 0 for _, a, b in v):
            raise ValueError("every kv must be > 0")
        return v

    @model_validator(mode="after")
    def _order(self) -> NationalValuesSpec:
        if self.m_rotating_min_percent > self.m_rotating_max_percent:
            raise ValueError("m_rotating_min_percent must not exceed m_rotating_max_percent")
        if self.a_nvp23 < self.a_nvp12:
            raise ValueError("a_nvp23 must not be below a_nvp12")
        return self


class CeilingSpec(Strict):
    dv_ebi_min_kmh: NonNeg = 7.5
    dv_ebi_max_kmh: NonNeg = 15.0
    v_ebi_min_kmh: NonNeg = 110.0
    v_ebi_max_kmh: NonNeg = 210.0
    dv_sbi_min_kmh: NonNeg = 5.5
    dv_sbi_max_kmh: NonNeg = 10.0
    v_sbi_min_kmh: NonNeg = 110.0
    v_sbi_max_kmh: NonNeg = 210.0
    dv_warning_min_kmh: NonNeg = 4.0
    dv_warning_max_kmh: NonNeg = 5.0
    v_warning_min_kmh: NonNeg = 110.0
    v_warning_max_kmh: NonNeg = 140.0


class TrackSpec(Strict):
    gradients_permille: list[Pair] = [(0.0, 0.0)]
    reduced_adhesion: bool = False

    @field_validator("gradients_permille")
    @classmethod
    def _grads(cls, v: list[Pair]) -> list[Pair]:
        if not v:
            raise ValueError("at least one [from_m, gradient_permille] pair is required")
        if v[0][0] > 0:
            raise ValueError("the gradient profile must start at or behind the train (first location <= 0 m)")
        for k, (a, b) in enumerate(zip(v, v[1:], strict=False)):
            if b[0] <= a[0]:
                raise ValueError(f"gradients out of order: entry {k + 1} at {b[0]:g} m does not follow {a[0]:g} m")
        return v


class TargetSpec(Strict):
    location_m: float
    speed_kmh: NonNeg = 0.0
    kind: Literal["eoa_svl", "speed_restriction", "loa"] = "eoa_svl"
    release_speed_kmh: NonNeg | None = None
    svl_location_m: float | None = None
    ebd_foot: Literal["dv_ebi", "zero"] = "dv_ebi"

    @field_validator("location_m")
    @classmethod
    def _ahead(cls, v: float) -> float:
        if v <= 0:
            raise ValueError("the target is behind the train: location_m must be > 0 (the train front is at 0 m)")
        return v

    @model_validator(mode="after")
    def _svl(self) -> TargetSpec:
        if self.svl_location_m is not None and self.svl_location_m < self.location_m:
            raise ValueError("svl_location_m must not lie before the end of authority (location_m)")
        return self


class RfiSpec(Strict):
    ep: Annotated[float, Field(ge=0, le=1)] = 1.0
    slope_permille: float | None = None
    h_s: NonNeg = 1.0
    a_v: float = 3.5
    b_v: float = 0.0
    c_v: float = 0.15
    d_f: Annotated[float, Field(ge=1, le=2)] = 1.0
    k_r: Pos = 1.0
    k_i1: float = 0.9
    k_i2: float = 1.0
    k_i3: float = 1.1
    i_1: float = 0.0
    i_2: float = -0.021
    c_r: float = 0.05
    n_c: float = 0.008
    v_c_kmh: NonNeg = 170.0
    a: float = 0.00685
    b: float = 0.094
    c: float = 0.00756
    x: float = 4.492
    y: float = 0.443
    t_w_s: float = 1.5
    t_p_s: float = 1.5
    t_r_case1_s: float = 4.0
    t_r_case2_s: float = 1.0
    sbi_case: Literal[1, 2] = 1
    t_f_s: NonNeg | None = None
    d_p_mps2: Pos | None = None
    t_sbi_s: NonNeg | None = None
    rotating_mass_percent: NonNeg = 0.0
    a_t_mps2: NonNeg = 0.0
    t_tt_s: NonNeg = 0.0


class FrameSpec(Strict):
    national_model: Literal["subset026", "rfi_a1", "rfi_a2"] = "subset026"
    train: TrainSpec
    national_values: NationalValuesSpec = NationalValuesSpec()
    ceiling: CeilingSpec = CeilingSpec()
    track: TrackSpec = TrackSpec()
    target: TargetSpec
    rfi: RfiSpec = RfiSpec()

    @model_validator(mode="after")
    def _rfi_needs_lambda(self) -> FrameSpec:
        if self.national_model != "subset026" and self.train.brake_percentage is None:
            raise ValueError("the RFI models need train.brake_percentage (lambda)")
        return self

"""Braking-curve "frame" files (YAML): train, national values, gradients and target; the I/O boundary of signalling.

km/h and per mille appear only here; :func:`load_frame` returns SI objects ready for
:class:`~railnet.signalling.subset026.BrakingCurves` or :class:`~railnet.signalling.rfi.RfiCurves`.
Missing national values take SUBSET-026's defaults; unknown keys are errors naming their path.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from railnet.errors import InputError, Problem
from railnet.io.yamlio import read_yaml
from railnet.model.base import validate
from railnet.model.etcs_frame import (  # noqa: F401  (the frame file's input model, re-exported)
    CeilingSpec,
    EmergencyBrakeSpec,
    FrameSpec,
    NationalValuesSpec,
    NonNeg,
    Pair,
    Pos,
    RfiSpec,
    ServiceBrakeSpec,
    TargetSpec,
    TrackSpec,
    TrainSpec,
)
from railnet.signalling import rfi
from railnet.signalling.subset026 import (
    KMH,
    BrakingCurves,
    Conditions,
    CurveError,
    FixedValues,
    GradientProfile,
    NationalValues,
    SpeedSteps,
    Target,
    TrainData,
    lambda_train,
)


@dataclass(frozen=True)
class Frame:
    """A loaded frame: the validated spec and the SI objects built from it."""

    spec: FrameSpec
    train: TrainData
    national: NationalValues
    fixed: FixedValues
    gradients: GradientProfile
    target: Target
    conditions: Conditions
    curves: BrakingCurves | None
    rfi_curves: rfi.RfiCurves | None

    def value(self, curve: str, speed_mps: float | np.ndarray) -> np.ndarray | None:
        """Curve value per speed (m before target; A_Safe in m/s2); None where the model has no such curve."""
        if self.rfi_curves is not None:
            return self.rfi_curves.distance(curve, speed_mps)
        return self.curves.distance(curve, speed_mps)


def _steps(pairs: list[Pair]) -> SpeedSteps:
    return SpeedSteps.from_pairs(pairs, KMH)


def national_values(nvs: NationalValuesSpec) -> NationalValues:
    """SI national values from their file form."""
    return NationalValues(
        q_nvsbtsmperm=nvs.q_nvsbtsmperm, q_nvinhsmicperm=nvs.q_nvinhsmicperm, q_nvguiperm=nvs.q_nvguiperm,
        q_nvsbfbperm=nvs.q_nvsbfbperm, m_nvavadh=nvs.m_nvavadh, a_nvmaxredadh_mps2=tuple(nvs.a_nvmaxredadh),
        m_rotating_min_percent=nvs.m_rotating_min_percent, m_rotating_max_percent=nvs.m_rotating_max_percent,
        kt_int=nvs.kt_int, kr_int=tuple(tuple(p) for p in nvs.kr_int),
        kv_int_from_speed_mps=tuple(k[0] * KMH for k in nvs.kv_int),
        kv_int_a=tuple(k[1] for k in nvs.kv_int), kv_int_b=tuple(k[2] for k in nvs.kv_int),
        a_nvp12_mps2=nvs.a_nvp12, a_nvp23_mps2=nvs.a_nvp23,
    )


def fixed_values(c: CeilingSpec, nvs: NationalValuesSpec) -> FixedValues:
    """SI ceiling-supervision margins and target-supervision times from their file form."""
    return FixedValues(
        dv_ebi_min_mps=c.dv_ebi_min_kmh * KMH, dv_ebi_max_mps=c.dv_ebi_max_kmh * KMH,
        v_ebi_min_mps=c.v_ebi_min_kmh * KMH, v_ebi_max_mps=c.v_ebi_max_kmh * KMH,
        dv_sbi_min_mps=c.dv_sbi_min_kmh * KMH, dv_sbi_max_mps=c.dv_sbi_max_kmh * KMH,
        v_sbi_min_mps=c.v_sbi_min_kmh * KMH, v_sbi_max_mps=c.v_sbi_max_kmh * KMH,
        dv_warning_min_mps=c.dv_warning_min_kmh * KMH, dv_warning_max_mps=c.dv_warning_max_kmh * KMH,
        v_warning_min_mps=c.v_warning_min_kmh * KMH, v_warning_max_mps=c.v_warning_max_kmh * KMH,
        t_warning_s=nvs.t_warning_s, t_driver_s=nvs.t_driver_s, t_preindication_s=nvs.t_preindication_s,
    )


def rfi_parameters(r: RfiSpec) -> rfi.RfiParameters:
    """SI RFI A1/A2 parameters (thesis Tables 3.1-3.4) from their file form."""
    return rfi.RfiParameters(
        h_s=r.h_s, a_v=r.a_v, b_v=r.b_v, c_v=r.c_v, k_i1=r.k_i1, k_i2=r.k_i2, k_i3=r.k_i3, i_1=r.i_1, i_2=r.i_2,
        c_r=r.c_r, n_c_per_mps=r.n_c, v_c_mps=r.v_c_kmh * KMH, a_coef=r.a, b_coef=r.b, c_coef_per_mps=r.c,
        x_coef=r.x, y_coef=r.y, t_w_s=r.t_w_s, t_p_s=r.t_p_s, t_r_case1_s=r.t_r_case1_s,
        t_r_case2_s=r.t_r_case2_s, sbi_case=r.sbi_case, d_f=r.d_f, k_r=r.k_r, t_f_s=r.t_f_s,
        d_p_mps2=r.d_p_mps2, t_sbi_s=r.t_sbi_s, rotating_mass_percent=r.rotating_mass_percent,
        a_t_mps2=r.a_t_mps2, t_tt_s=r.t_tt_s,
    )


def build_frame(spec: FrameSpec, file: str | Path = "<frame>") -> Frame:
    """Convert a validated spec to SI objects and build the curves; physics errors become :class:`InputError`."""
    t, nvs, c = spec.train, spec.national_values, spec.ceiling
    common = dict(
        rotating_mass_percent=t.rotating_mass_percent,
        service_brake_command=t.service_brake_command,
        service_brake_feedback=t.service_brake_feedback,
        traction_cut_off_interface=t.traction_cut_off_interface,
        t_traction_cut_off_s=t.t_traction_cut_off_s,
    )
    try:
        if t.model == "lambda":
            train = lambda_train(t.brake_percentage, t.brake_position, t.length_m, t.max_speed_kmh * KMH,
                                 target_speed_zero=spec.target.speed_kmh == 0, **common)
        else:
            eb, sb = t.emergency_brake, t.service_brake
            train = TrainData(
                max_speed_mps=t.max_speed_kmh * KMH, length_m=t.length_m, brake_position=t.brake_position,
                emergency_decel=_steps(eb.deceleration_mps2), t_brake_emergency_s=eb.t_brake_s,
                kdry=_steps(eb.kdry), kwet=_steps(eb.kwet),
                service_decel=_steps(sb.deceleration_mps2), t_brake_service_s=sb.t_brake_s,
                normal_service_decel=_steps(sb.normal_deceleration_mps2) if sb.normal_deceleration_mps2 else None,
                **common,
            )
    except CurveError as exc:
        raise InputError(Problem(str(file), "train", str(exc))) from None
    national = national_values(nvs)
    fixed = fixed_values(c, nvs)
    g = spec.track.gradients_permille
    gradients = GradientProfile(tuple(p[0] for p in g), tuple(p[1] for p in g))
    ts = spec.target
    target = Target(
        location_m=ts.location_m, speed_mps=ts.speed_kmh * KMH, kind=ts.kind,
        release_speed_mps=None if ts.release_speed_kmh is None else ts.release_speed_kmh * KMH,
        svl_location_m=ts.svl_location_m, ebd_foot=ts.ebd_foot,
    )
    conditions = Conditions(estimated_acceleration_mps2=t.estimated_acceleration_mps2,
                            reduced_adhesion=spec.track.reduced_adhesion)
    curves = rfi_curves = None
    if spec.national_model == "subset026":
        try:
            curves = BrakingCurves(train, national, gradients, target, fixed, conditions)
        except CurveError as exc:
            raise InputError(Problem(str(file), "track.gradients_permille", str(exc))) from None
    else:
        r = spec.rfi
        params = rfi_parameters(r)
        if r.slope_permille is not None:
            slope = r.slope_permille / 1000.0
        else:  # the most unfavourable gradient between the train and the target
            slope = min(gr for loc, gr in g if loc < ts.location_m) / 1000.0
        rfi_curves = rfi.RfiCurves(
            approach="a1" if spec.national_model == "rfi_a1" else "a2", brake_percentage=t.brake_percentage,
            length_m=t.length_m, ep=r.ep, gradient=slope, target_speed_mps=target.speed_mps, params=params,
        )
        # the curves are defined from the target speed up (K_0 of Eq 3.35 has V_0 / V): check that range only
        span = np.linspace(max(target.speed_mps, 1e-3), max(train.max_speed_mps, target.speed_mps), 64)
        if np.any(rfi_curves.a_safe(span) <= 0):
            raise InputError(Problem(str(file), "track.gradients_permille",
                                     "guaranteed deceleration d_p + d_i <= 0: braking cannot overcome the slope"))
    return Frame(spec, train, national, fixed, gradients, target, conditions, curves, rfi_curves)


def load_frame(path: str | Path) -> Frame:
    """Read, validate and build a frame file; bad input raises :class:`InputError` (file, field path, message)."""
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise InputError(Problem(str(path), "", "expected a YAML mapping with train, track and target"))
    spec = validate(FrameSpec, data, path)
    return build_frame(spec, path)

"""ETCS braking curves after ERA SUBSET-026 chapter 3.13 (Baseline 3).

Pure, vectorised physics: SI units inside (m, m/s, m/s2, s). Distances returned by the curves are *distances before
the target* (positive upstream of the target, negative beyond it), which is how the ERA verification frames state them.

Contents
- :class:`SpeedSteps`: a step function of speed (``[(from_speed_mps, value), ...]``), as SUBSET-026 models
  decelerations and correction factors.
- :class:`TrainData` for gamma trains, :func:`lambda_train` for the conversion model of 3.13.3 (brake percentage).
- :class:`NationalValues` (SUBSET-026 defaults), :class:`FixedValues` (ceiling and target supervision constants).
- :class:`GradientProfile` with the train-length rule and the rotating-mass compensation of 3.13.4.
- :class:`Target` and :class:`BrakingCurves`: EBD, EBI, SBD, SBI1, SBI2, Warning, Permitted, Indication, guidance,
  their inverses (speed limit at a distance to the target), A_safe, release speed; :func:`ceiling_limits`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal

import numpy as np

from railnet.units import KMH

G_SUBSET026_MPS2 = 9.81  # the standard's fixed g (gradient acceleration), not standard gravity

BrakePosition = Literal["passenger_p", "freight_p", "freight_g"]
TargetKind = Literal["eoa_svl", "speed_restriction", "loa"]
EbdFoot = Literal["dv_ebi", "zero"]

CURVE_LABELS = ("A_Safe", "EBD", "EBI", "SBD", "SBI1", "SBI2", "Warning", "Permitted", "Indication", "Guidance")


def kmh_to_mps(v_kmh: float | np.ndarray) -> float | np.ndarray:
    """Convert km/h to m/s."""
    return np.asarray(v_kmh, dtype=float) * KMH if isinstance(v_kmh, np.ndarray) else float(v_kmh) * KMH


def mps_to_kmh(v_mps: float | np.ndarray) -> float | np.ndarray:
    """Convert m/s to km/h."""
    return np.asarray(v_mps, dtype=float) * 3.6 if isinstance(v_mps, np.ndarray) else float(v_mps) * 3.6


class CurveError(ValueError):
    """A braking curve cannot be built from the given data (e.g. the safe deceleration is not positive)."""


@dataclass(frozen=True)
class SpeedSteps:
    """Step function of speed: ``value`` applies from ``from_speed_mps`` (inclusive) up to the next step.

    Below the first step the first value applies (the first step is normally 0 m/s).
    """

    from_speed_mps: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.from_speed_mps) == 0 or len(self.from_speed_mps) != len(self.values):
            raise ValueError("speed steps need at least one (speed, value) pair")
        if any(b <= a for a, b in zip(self.from_speed_mps, self.from_speed_mps[1:], strict=False)):
            raise ValueError("speed steps must be strictly increasing")

    @classmethod
    def constant(cls, value: float) -> SpeedSteps:
        return cls((0.0,), (float(value),))

    @classmethod
    def from_pairs(cls, pairs: Sequence[Sequence[float]], speed_unit: float = 1.0) -> SpeedSteps:
        """Build from ``[(from_speed, value), ...]``; ``speed_unit`` converts the speeds to m/s (KMH for km/h)."""
        return cls(tuple(float(p[0]) * speed_unit for p in pairs), tuple(float(p[1]) for p in pairs))

    def __call__(self, speed_mps: float | np.ndarray) -> np.ndarray:
        idx = np.searchsorted(np.asarray(self.from_speed_mps), np.asarray(speed_mps, dtype=float), side="right") - 1
        return np.asarray(self.values)[np.clip(idx, 0, len(self.values) - 1)]

    @property
    def breakpoints_mps(self) -> np.ndarray:
        """Speeds where the value changes (excluding the first step)."""
        return np.asarray(self.from_speed_mps[1:], dtype=float)

    def scaled(self, factor: SpeedSteps | float) -> SpeedSteps:
        """Pointwise product with a constant or another step function (union of the breakpoints)."""
        other = factor if isinstance(factor, SpeedSteps) else SpeedSteps.constant(float(factor))
        speeds = sorted(set(self.from_speed_mps) | set(other.from_speed_mps))
        values = [float(self(s) * other(s)) for s in speeds]
        return SpeedSteps(tuple(speeds), tuple(values))


# --------------------------------------------------------------------------------------------------------------------
# National and fixed values
# --------------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class NationalValues:
    """National values used by the braking curves; defaults are SUBSET-026's default national values (A.3.2).

    Kv_int is given as speed steps of ``(kv_a, kv_b)``: ``kv_a`` applies when the train's maximum emergency brake
    deceleration is at most ``a_nvp12_mps2``, ``kv_b`` at or above ``a_nvp23_mps2``, linear in between (freight trains
    use ``kv_a``). Kr_int is a step function of the train length ``[(from_length_m, kr)]``.
    """

    q_nvsbtsmperm: bool = True
    q_nvinhsmicperm: bool = False
    q_nvguiperm: bool = False
    q_nvsbfbperm: bool = False
    m_nvavadh: float = 0.0
    a_nvmaxredadh_mps2: tuple[float, float, float] = (1.0, 0.7, 0.7)
    m_rotating_min_percent: float = 2.0
    m_rotating_max_percent: float = 15.0
    kt_int: float = 1.1
    kr_int: tuple[tuple[float, float], ...] = ((0.0, 0.9),)
    kv_int_from_speed_mps: tuple[float, ...] = (0.0,)
    kv_int_a: tuple[float, ...] = (0.7,)
    kv_int_b: tuple[float, ...] = (0.7,)
    a_nvp12_mps2: float = 0.0
    a_nvp23_mps2: float = 0.0

    def kr(self, length_m: float) -> float:
        """Integrated correction factor Kr_int for a train of ``length_m``."""
        lengths = np.asarray([p[0] for p in self.kr_int])
        idx = int(np.clip(np.searchsorted(lengths, length_m, side="right") - 1, 0, len(lengths) - 1))
        return float(self.kr_int[idx][1])

    def kv(self, a_max_emergency_mps2: float, passenger: bool) -> SpeedSteps:
        """Integrated correction factor Kv_int(V) for a train whose maximum emergency deceleration is given."""
        a = np.asarray(self.kv_int_a, dtype=float)
        b = np.asarray(self.kv_int_b, dtype=float)
        if not passenger:
            vals = a
        elif a_max_emergency_mps2 <= self.a_nvp12_mps2:
            vals = a
        elif a_max_emergency_mps2 >= self.a_nvp23_mps2:
            vals = b
        else:
            w = (a_max_emergency_mps2 - self.a_nvp12_mps2) / (self.a_nvp23_mps2 - self.a_nvp12_mps2)
            vals = a + (b - a) * w
        return SpeedSteps(tuple(self.kv_int_from_speed_mps), tuple(float(v) for v in vals))


@dataclass(frozen=True)
class FixedValues:
    """Ceiling and target supervision constants (SUBSET-026 A.3.1 defaults), speeds in m/s, times in s."""

    dv_ebi_min_mps: float = 7.5 * KMH
    dv_ebi_max_mps: float = 15.0 * KMH
    v_ebi_min_mps: float = 110.0 * KMH
    v_ebi_max_mps: float = 210.0 * KMH
    dv_sbi_min_mps: float = 5.5 * KMH
    dv_sbi_max_mps: float = 10.0 * KMH
    v_sbi_min_mps: float = 110.0 * KMH
    v_sbi_max_mps: float = 210.0 * KMH
    dv_warning_min_mps: float = 4.0 * KMH
    dv_warning_max_mps: float = 5.0 * KMH
    v_warning_min_mps: float = 110.0 * KMH
    v_warning_max_mps: float = 140.0 * KMH
    t_warning_s: float = 2.0
    t_driver_s: float = 4.0
    t_preindication_s: float = 7.0


def _ramp(v: np.ndarray, dv_min: float, dv_max: float, v_min: float, v_max: float) -> np.ndarray:
    c = (dv_max - dv_min) / (v_max - v_min) if v_max > v_min else 0.0
    return np.where(v <= v_min, dv_min, np.minimum(dv_min + c * (v - v_min), dv_max))


def dv_ebi(v_mrsp_mps: float | np.ndarray, fixed: FixedValues = FixedValues()) -> np.ndarray:
    """Ceiling EBI margin dV_ebi(V_MRSP) in m/s (3.13.9.2.3)."""
    v = np.asarray(v_mrsp_mps, dtype=float)
    return _ramp(v, fixed.dv_ebi_min_mps, fixed.dv_ebi_max_mps, fixed.v_ebi_min_mps, fixed.v_ebi_max_mps)


def dv_sbi(v_mrsp_mps: float | np.ndarray, fixed: FixedValues = FixedValues()) -> np.ndarray:
    """Ceiling SBI margin dV_sbi(V_MRSP) in m/s."""
    v = np.asarray(v_mrsp_mps, dtype=float)
    return _ramp(v, fixed.dv_sbi_min_mps, fixed.dv_sbi_max_mps, fixed.v_sbi_min_mps, fixed.v_sbi_max_mps)


def dv_warning(v_mrsp_mps: float | np.ndarray, fixed: FixedValues = FixedValues()) -> np.ndarray:
    """Ceiling warning margin dV_warning(V_MRSP) in m/s."""
    v = np.asarray(v_mrsp_mps, dtype=float)
    f = fixed
    return _ramp(v, f.dv_warning_min_mps, f.dv_warning_max_mps, f.v_warning_min_mps, f.v_warning_max_mps)


def ceiling_limits(v_mrsp_mps: float | np.ndarray, fixed: FixedValues = FixedValues()) -> dict[str, np.ndarray]:
    """Ceiling supervision limits for a permitted (MRSP) speed: ``permitted``, ``warning``, ``sbi``, ``ebi`` in m/s."""
    v = np.asarray(v_mrsp_mps, dtype=float)
    return {
        "permitted": v,
        "warning": v + dv_warning(v, fixed),
        "sbi": v + dv_sbi(v, fixed),
        "ebi": v + dv_ebi(v, fixed),
    }


def speed_inaccuracy_mps(v_mps: float | np.ndarray) -> np.ndarray:
    """Default speed under-reading V_ura(V), m/s: 2 km/h up to 30 km/h, then linear to 12 km/h at 500 km/h."""
    v = np.asarray(v_mps, dtype=float)
    return np.where(v <= 30 * KMH, 2 * KMH, 2 * KMH + (v - 30 * KMH) * (10.0 / 470.0))


# --------------------------------------------------------------------------------------------------------------------
# Train data: gamma trains and the lambda conversion model
# --------------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrainData:
    """Braking-relevant train data (gamma model unless ``brake_percentage`` is set by :func:`lambda_train`).

    Decelerations are positive numbers (m/s2); ``kdry``/``kwet`` are Kdry_rst / Kwet_rst per speed step.
    ``rotating_mass_percent`` None means "not available": national M_rotating min/max apply on the gradient term.
    """

    max_speed_mps: float
    length_m: float
    emergency_decel: SpeedSteps
    t_brake_emergency_s: float
    service_decel: SpeedSteps
    t_brake_service_s: float
    brake_position: BrakePosition = "passenger_p"
    kdry: SpeedSteps = field(default_factory=lambda: SpeedSteps.constant(1.0))
    kwet: SpeedSteps = field(default_factory=lambda: SpeedSteps.constant(1.0))
    normal_service_decel: SpeedSteps | None = None
    rotating_mass_percent: float | None = None
    service_brake_command: bool = False
    service_brake_feedback: bool = False
    traction_cut_off_interface: bool = False
    t_traction_cut_off_s: float = 0.0
    brake_percentage: float | None = None

    @property
    def conversion_model_used(self) -> bool:
        """True for a lambda train (decelerations from the brake percentage)."""
        return self.brake_percentage is not None


_LAMBDA_BANDS_KMH = (100.0, 120.0, 150.0, 180.0)
_LAMBDA_POLY = (  # A(lambda) = c3 l^3 + c2 l^2 + c1 l + c0 per speed band (3.13.3.4.2), m/s2
    (-0.00000063, 0.000061, 0.00472, 0.0663),
    (0.000000273, -0.00000454, 0.00514, 0.13),
    (0.0000000558, -0.00000676, 0.00581, 0.0479),
    (0.00000003, -0.00000385, 0.00552, 0.048),
    (0.00000000323, 0.00000166, 0.00506, 0.0559),
)

# T_brake_basic = a + b (L/100) + c (L/100)^2, per brake position and length class (<= 900 m, > 900 m)
_T_EB_COEFF = {
    "passenger_p": ((2.3, 0.0, 0.17), (2.3, 0.0, 0.17)),
    "freight_p": ((2.3, 0.0, 0.17), (-0.4, 1.6, 0.03)),
    "freight_g": ((12.0, 0.0, 0.05), (-0.4, 1.6, 0.03)),
}
_T_SB_COEFF = {
    "passenger_p": ((3.0, 1.5, 0.1), (3.0, 1.5, 0.1)),
    "freight_p": ((3.0, 2.77, 0.0), (10.5, 0.32, 0.18)),
    "freight_g": ((3.0, 2.77, 0.0), (10.5, 0.32, 0.18)),
}
_KTO = {"passenger_p": 1.2, "freight_p": 1.2, "freight_g": 1.16}


def conversion_deceleration(brake_percentage: float) -> SpeedSteps:
    """Basic deceleration A(V) from the brake percentage lambda (SUBSET-026 3.13.3.4.2), speed steps in m/s."""
    lam = float(brake_percentage)

    def band(v_kmh: float) -> float:
        k = int(np.searchsorted(_LAMBDA_BANDS_KMH, v_kmh, side="right"))
        c3, c2, c1, c0 = _LAMBDA_POLY[k]
        return c3 * lam**3 + c2 * lam**2 + c1 * lam + c0

    v_lim = 16.85 * lam**0.428
    speeds = [0.0, v_lim]
    values = [0.0075 * lam + 0.076, band(v_lim)]
    for b in _LAMBDA_BANDS_KMH:
        if b > v_lim:
            speeds.append(b)
            values.append(band(b))
    return SpeedSteps(tuple(s * KMH for s in speeds), tuple(values))


def conversion_build_up_times(
    brake_position: BrakePosition, length_m: float, target_speed_zero: bool = True
) -> tuple[float, float]:
    """Emergency and full-service brake build-up times (s) of the conversion model (3.13.3.4.3-4)."""
    cls = 0 if length_m <= 900.0 else 1
    l_eb = max(length_m, 400.0) if brake_position != "freight_g" else length_m
    l_sb = length_m if brake_position != "freight_g" else max(length_m, 400.0)
    a, b, c = _T_EB_COEFF[brake_position][cls]
    t_eb = a + b * (l_eb / 100.0) + c * (l_eb / 100.0) ** 2
    a, b, c = _T_SB_COEFF[brake_position][cls]
    t_sb = a + b * (l_sb / 100.0) + c * (l_sb / 100.0) ** 2
    if not target_speed_zero:
        t_eb *= _KTO[brake_position]
        t_sb *= _KTO[brake_position]
    return t_eb, t_sb


def lambda_train(
    brake_percentage: float,
    brake_position: BrakePosition,
    length_m: float,
    max_speed_mps: float,
    *,
    target_speed_zero: bool = True,
    **extra: object,
) -> TrainData:
    """A lambda train: decelerations and build-up times from the conversion model (3.13.3.4).

    Validity (3.13.3.2): 30 <= lambda <= 250 %, V_max <= 200 km/h, L <= 900 m (passenger) / 1500 m (freight).
    The service brake uses min(lambda, 135 %). ``extra`` passes further :class:`TrainData` fields.
    """
    if not 30.0 <= brake_percentage <= 250.0:
        raise CurveError("brake percentage must be within 30..250 % for the conversion model")
    if max_speed_mps > 200.0 * KMH + 1e-9:
        raise CurveError("the conversion model applies up to 200 km/h maximum train speed")
    l_max = 900.0 if brake_position == "passenger_p" else 1500.0
    if not 0.0 < length_m <= l_max:
        raise CurveError(f"the conversion model applies to train lengths up to {l_max:g} m for this brake position")
    t_eb, t_sb = conversion_build_up_times(brake_position, length_m, target_speed_zero)
    service = conversion_deceleration(min(brake_percentage, 135.0))
    return TrainData(
        max_speed_mps=max_speed_mps,
        length_m=length_m,
        emergency_decel=conversion_deceleration(brake_percentage),
        t_brake_emergency_s=t_eb,
        service_decel=service,
        t_brake_service_s=t_sb,
        brake_position=brake_position,
        brake_percentage=float(brake_percentage),
        **extra,  # type: ignore[arg-type]
    )


# --------------------------------------------------------------------------------------------------------------------
# Gradients
# --------------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GradientProfile:
    """Gradient sections: ``gradient_permille[k]`` applies from ``from_m[k]`` to ``from_m[k+1]`` (positive uphill).

    The first section extends backwards and the last one forwards without end.
    """

    from_m: tuple[float, ...]
    gradient_permille: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.from_m) == 0 or len(self.from_m) != len(self.gradient_permille):
            raise ValueError("a gradient profile needs at least one section")
        if any(b <= a for a, b in zip(self.from_m, self.from_m[1:], strict=False)):
            raise ValueError("gradient sections must be in increasing order of location")

    @classmethod
    def flat(cls) -> GradientProfile:
        return cls((0.0,), (0.0,))

    def under_train(self, train_length_m: float) -> tuple[np.ndarray, np.ndarray]:
        """Effective gradient for the train front at d: the lowest gradient under [d - L, d] (3.13.4.2).

        Returns (breakpoints_m, gradient_permille) with ``len(grad) == len(breakpoints) + 1`` (read-only: they
        are kept per profile and length, since every curve table of a train on a route needs the same).
        """
        return _under_train(self, float(train_length_m))

    def _under_train(self, train_length_m: float) -> tuple[np.ndarray, np.ndarray]:
        starts = np.asarray(self.from_m, dtype=float)
        grads = np.asarray(self.gradient_permille, dtype=float)
        bps = np.unique(np.concatenate([starts[1:], starts[1:] + max(train_length_m, 0.0)]))
        probes = np.concatenate([[bps[0] - 1.0] if len(bps) else [0.0], (bps[:-1] + bps[1:]) / 2, bps[-1:] + 1.0])
        vals = np.array([self._min_between(p - train_length_m, p, starts, grads) for p in probes])
        return bps, vals

    @staticmethod
    def _min_between(a: float, b: float, starts: np.ndarray, grads: np.ndarray) -> float:
        i0 = max(int(np.searchsorted(starts, a, side="right")) - 1, 0)
        i1 = max(int(np.searchsorted(starts, b, side="right")) - 1, 0)
        return float(grads[i0 : i1 + 1].min())


@lru_cache(maxsize=64)
def _under_train(profile: GradientProfile, train_length_m: float) -> tuple[np.ndarray, np.ndarray]:
    bps, vals = profile._under_train(train_length_m)
    bps.flags.writeable = False
    vals.flags.writeable = False
    return bps, vals


def gradient_acceleration(
    gradient_permille: float | np.ndarray, rotating_mass_percent: float | None, nv: NationalValues
) -> np.ndarray:
    """Deceleration contribution of the gradient, m/s2 (positive uphill): g * grad / (1000 + 10 * M_rotating).

    Without a train value, M_rotating_max applies uphill and M_rotating_min downhill (the unfavourable cases).
    """
    grad = np.asarray(gradient_permille, dtype=float)
    if rotating_mass_percent is None:
        m_rot = np.where(grad >= 0, nv.m_rotating_max_percent, nv.m_rotating_min_percent)
    else:
        m_rot = np.full_like(grad, float(rotating_mass_percent))
    return G_SUBSET026_MPS2 * grad / (1000.0 + 10.0 * m_rot)


# --------------------------------------------------------------------------------------------------------------------
# Deceleration curves (piecewise parabolas)
# --------------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DecelerationCurve:
    """A speed/distance curve through tiles of constant deceleration, stored as nodes from the zero-speed point.

    ``location_m`` decreases and ``speed_mps`` increases along the nodes; between nodes i and i+1 the deceleration
    ``decel_mps2[i]`` applies: v^2 = v_i^2 + 2 a_i (d_i - d).
    """

    location_m: np.ndarray
    speed_mps: np.ndarray
    decel_mps2: np.ndarray

    def location_for_speed(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """Location (m) where the curve has ``speed_mps``."""
        v = np.asarray(speed_mps, dtype=float)
        i = np.clip(np.searchsorted(self.speed_mps, v, side="right") - 1, 0, len(self.decel_mps2) - 1)
        return self.location_m[i] - (v**2 - self.speed_mps[i] ** 2) / (2.0 * self.decel_mps2[i])

    def speed_at(self, location_m: float | np.ndarray) -> np.ndarray:
        """Curve speed (m/s) at ``location_m``; 0 beyond the zero-speed point."""
        d = np.asarray(location_m, dtype=float)
        neg = -self.location_m  # increasing
        i = np.clip(np.searchsorted(neg, -d, side="right") - 1, 0, len(self.decel_mps2) - 1)
        v2 = self.speed_mps[i] ** 2 + 2.0 * self.decel_mps2[i] * (self.location_m[i] - d)
        return np.sqrt(np.maximum(v2, 0.0))

    def decel_at_speed(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """Deceleration of the tile the curve crosses at ``speed_mps`` (m/s2)."""
        v = np.asarray(speed_mps, dtype=float)
        i = np.clip(np.searchsorted(self.speed_mps, v, side="right") - 1, 0, len(self.decel_mps2) - 1)
        return self.decel_mps2[i]


def _build_curve(
    decel: SpeedSteps,
    grad_bps_m: np.ndarray,
    grad_accel_mps2: np.ndarray,
    foot_location_m: float,
    foot_speed_mps: float,
    v_cap_mps: float,
    what: str,
) -> DecelerationCurve:
    """Integrate a deceleration curve through (foot_location, foot_speed), down to 0 and up to ``v_cap``.

    ``decel`` gives the braking deceleration per speed step; ``grad_accel_mps2[k]`` is added on the k-th interval of
    ``grad_bps_m`` (len = len(bps) + 1).
    """
    speed_bps = decel.breakpoints_mps

    def a_tile(v_lo: float, d_hi: float) -> float:
        # tile just above speed v_lo and just upstream of (before) location d_hi
        k = int(np.searchsorted(grad_bps_m, d_hi, side="left"))
        a = float(decel(v_lo)) + float(grad_accel_mps2[k])
        if a <= 0.0:
            raise CurveError(
                f"{what}: deceleration {a:.4f} m/s2 <= 0 at {mps_to_kmh(v_lo):.1f} km/h, {d_hi:.1f} m "
                "(braking cannot overcome the gradient)"
            )
        return a

    # forward from the foot to speed 0 (the curve continues beyond the target)
    d, v = float(foot_location_m), float(foot_speed_mps)
    while v > 1e-12:
        lower = speed_bps[speed_bps < v - 1e-12]
        v_next = float(lower[-1]) if len(lower) else 0.0
        k = int(np.searchsorted(grad_bps_m, d, side="right"))
        a = float(decel(v_next)) + float(grad_accel_mps2[k])
        if a <= 0.0:
            raise CurveError(f"{what}: deceleration {a:.4f} m/s2 <= 0 beyond the target")
        dd = (v**2 - v_next**2) / (2 * a)
        d_next_bp = grad_bps_m[grad_bps_m > d + 1e-9]
        if len(d_next_bp) and d + dd > d_next_bp[0]:
            dd = float(d_next_bp[0]) - d
            v = float(np.sqrt(max(v**2 - 2 * a * dd, 0.0)))
            d = float(d_next_bp[0])
        else:
            d, v = d + dd, v_next
    locs, speeds, decels = [d], [0.0], []
    # backward from the zero point up to v_cap
    v = 0.0
    for _ in range(10000):
        if v >= v_cap_mps:
            break
        a = a_tile(v, d)
        higher = speed_bps[speed_bps > v + 1e-12]
        v_next = min(float(higher[0]) if len(higher) else np.inf, v_cap_mps)
        dd = (v_next**2 - v**2) / (2 * a)
        prev_bp = grad_bps_m[grad_bps_m < d - 1e-9]
        if len(prev_bp) and d - dd < prev_bp[-1]:
            dd = d - float(prev_bp[-1])
            v = float(np.sqrt(v**2 + 2 * a * dd))
            d = float(prev_bp[-1])
        else:
            d, v = d - dd, v_next
        locs.append(d)
        speeds.append(v)
        decels.append(a)
    return DecelerationCurve(np.asarray(locs), np.asarray(speeds), np.asarray(decels))


# --------------------------------------------------------------------------------------------------------------------
# Targets and the curve set
# --------------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Target:
    """A supervised target ahead of the train (locations measured along the track, the train front at 0).

    - ``eoa_svl``: end of authority (SvL at ``svl_location_m``, default the EOA itself), target speed usually 0.
    - ``speed_restriction``: a speed decrease of the MRSP to ``speed_mps`` at ``location_m``.
    - ``loa``: limit of authority with a target speed.

    ``ebd_foot`` decides the speed of the EBD at the target: ``dv_ebi`` puts it at V_target + dV_ebi(V_target), as the
    ERA verification frames do for every target (this is where their 2.21 m EBD offset comes from, see
    docs/signalling.md); ``zero`` keeps V_target (the EBD of an SvL then reaches 0 exactly at the SvL).
    """

    location_m: float
    speed_mps: float = 0.0
    kind: TargetKind = "eoa_svl"
    release_speed_mps: float | None = None
    svl_location_m: float | None = None
    ebd_foot: EbdFoot = "dv_ebi"

    @property
    def svl_m(self) -> float:
        return self.location_m if self.svl_location_m is None else self.svl_location_m


@dataclass(frozen=True)
class Conditions:
    """Run-time inputs of the EBI term: estimated acceleration (m/s2, A_est1/A_est2) and adhesion state."""

    estimated_acceleration_mps2: float = 0.0
    reduced_adhesion: bool = False


class BrakingCurves:
    """SUBSET-026 supervision curves of one train towards one target.

    All ``*_distance`` methods take speeds (m/s, scalars or arrays) and return the distance before the target (m).
    The ``*_speed`` methods are the inverses: the speed limit (m/s) at a given distance to the target (m).
    """

    def __init__(
        self,
        train: TrainData,
        national: NationalValues,
        gradients: GradientProfile,
        target: Target,
        fixed: FixedValues = FixedValues(),
        conditions: Conditions = Conditions(),
        v_cap_mps: float = 600.0 * KMH,
    ) -> None:
        if target.location_m <= 0.0:
            raise CurveError("the target must lie ahead of the train (location > 0 m)")
        self.train, self.national, self.gradients, self.target = train, national, gradients, target
        self.fixed, self.conditions = fixed, conditions
        self.v_cap_mps = float(v_cap_mps)
        bps, grads = gradients.under_train(train.length_m)
        self._grad_bps = bps
        self._grad_accel = gradient_acceleration(grads, train.rotating_mass_percent, national)
        self.brake_safe = self._brake_safe()
        self.ebd_foot_speed_mps = float(
            target.speed_mps + (dv_ebi(target.speed_mps, fixed) if target.ebd_foot == "dv_ebi" else 0.0)
        )
        self._ebd = _build_curve(
            self.brake_safe, bps, self._grad_accel, target.svl_m, self.ebd_foot_speed_mps, self.v_cap_mps, "EBD"
        )
        self._sbd = _build_curve(
            train.service_decel, bps, self._grad_accel, target.location_m, target.speed_mps, self.v_cap_mps, "SBD"
        )
        normal = train.normal_service_decel or train.service_decel
        self._gui = _build_curve(normal, bps, self._grad_accel, target.location_m, target.speed_mps, self.v_cap_mps,
                                 "GUI")

    # ---- braking parameters -------------------------------------------------------------------------------------
    def _brake_safe(self) -> SpeedSteps:
        t, nv = self.train, self.national
        if t.conversion_model_used:
            a_max = max(t.emergency_decel.values)
            kv = nv.kv(a_max, passenger=t.brake_position == "passenger_p")
            safe = t.emergency_decel.scaled(kv).scaled(nv.kr(t.length_m))
        else:
            speeds = sorted(set(t.emergency_decel.from_speed_mps) | set(t.kdry.from_speed_mps)
                            | set(t.kwet.from_speed_mps))
            vals = []
            for s in speeds:
                kwet = float(t.kwet(s))
                vals.append(float(t.emergency_decel(s)) * float(t.kdry(s)) * (kwet + nv.m_nvavadh * (1 - kwet)))
            safe = SpeedSteps(tuple(speeds), tuple(vals))
        if self.conditions.reduced_adhesion:
            idx = 0 if not t.service_brake_command else (2 if t.service_brake_feedback else 1)
            cap = nv.a_nvmaxredadh_mps2[idx]
            safe = SpeedSteps(safe.from_speed_mps, tuple(min(v, cap) for v in safe.values))
        return safe

    @property
    def t_be_s(self) -> float:
        """Equivalent emergency brake build-up time T_be (Kt_int applies to lambda trains)."""
        t = self.train
        return t.t_brake_emergency_s * (self.national.kt_int if t.conversion_model_used else 1.0)

    @property
    def t_bs_s(self) -> float:
        """Service brake build-up time T_bs."""
        return self.train.t_brake_service_s

    @property
    def t_bs12_s(self) -> float:
        """T_bs1 = T_bs2: T_bs when the service brake command is implemented, else 0."""
        return self.t_bs_s if self.train.service_brake_command else 0.0

    @property
    def t_traction_s(self) -> float:
        """Time to cut traction after an EB command, T_traction."""
        t = self.train
        if t.traction_cut_off_interface:
            return max(t.t_traction_cut_off_s - (self.fixed.t_warning_s + self.t_bs12_s), 0.0)
        return t.t_traction_cut_off_s

    @property
    def t_berem_s(self) -> float:
        """Remaining brake build-up time after traction is cut, T_berem."""
        return max(self.t_be_s - self.t_traction_s, 0.0)

    @property
    def t_indication_s(self) -> float:
        """T_indication = max(0.8 T_bs, 5 s); 5 s when the service brake feedback is used."""
        if self.train.service_brake_feedback and self.national.q_nvsbfbperm:
            return 5.0
        return max(0.8 * self.t_bs_s, 5.0)

    @property
    def uses_sbd(self) -> bool:
        """Whether SBI1 (from the SBD to the EOA) is supervised alongside SBI2 (3.13.9.3.3)."""
        return self.target.kind == "eoa_svl" and self.national.q_nvsbtsmperm and self.train.service_brake_command

    # ---- curves ---------------------------------------------------------------------------------------------------
    def _before(self, location_m: np.ndarray) -> np.ndarray:
        return self.target.location_m - location_m

    def a_safe(self, speed_mps: float | np.ndarray, location_m: float | np.ndarray) -> np.ndarray:
        """A_safe(V, d) = A_brake_safe(V) + A_gradient(d), m/s2, at train front location ``location_m``."""
        k = np.searchsorted(self._grad_bps, np.asarray(location_m, dtype=float), side="right")
        return self.brake_safe(speed_mps) + self._grad_accel[k]

    def a_safe_on_ebd(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """A_safe at the speed and location where the EBD has that speed (the ERA frames' A_Safe rows)."""
        return self._ebd.decel_at_speed(speed_mps)

    def ebd_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        return self._before(self._ebd.location_for_speed(speed_mps))

    def sbd_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        return self._before(self._sbd.location_for_speed(speed_mps))

    def guidance_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        return self._before(self._gui.location_for_speed(speed_mps))

    def ebi_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """EBI: d_EBD(V_bec) plus D_bec (traction cut-off and brake build-up terms, 3.13.9.3.2)."""
        v = np.asarray(speed_mps, dtype=float)
        a_est = self.conditions.estimated_acceleration_mps2
        t_tr, t_berem = self.t_traction_s, self.t_berem_s
        vd0 = 0.0 if self.national.q_nvinhsmicperm else speed_inaccuracy_mps(v)
        vd1 = a_est * t_tr
        vd2 = min(max(a_est, 0.0), 0.4) * t_berem
        vt = self.target.speed_mps
        v_bec = np.maximum(v + vd0 + vd1, vt) + vd2
        d_bec = np.maximum(v + vd0 + vd1 / 2, vt) * t_tr + (np.maximum(v + vd0 + vd1, vt) + vd2 / 2) * t_berem
        return self.ebd_distance(v_bec) + d_bec

    def sbi2_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        v = np.asarray(speed_mps, dtype=float)
        return self.ebi_distance(v) + v * self.t_bs12_s

    def sbi1_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        v = np.asarray(speed_mps, dtype=float)
        return self.sbd_distance(v) + v * self.t_bs12_s

    def sbi_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """The SBI that Warning/Permitted/Indication follow: the more restrictive of SBI1 and SBI2 if SBI1 applies."""
        if self.uses_sbd:
            return np.maximum(self.sbi1_distance(speed_mps), self.sbi2_distance(speed_mps))
        return self.sbi2_distance(speed_mps)

    def warning_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        v = np.asarray(speed_mps, dtype=float)
        return self._warning(self.sbi_distance(v), v)

    def _warning(self, sbi_m: np.ndarray, v: np.ndarray) -> np.ndarray:
        return sbi_m + v * self.fixed.t_warning_s

    def _indication(self, sbi_m: np.ndarray, v: np.ndarray) -> np.ndarray:
        return sbi_m + v * (self.fixed.t_driver_s + self.t_indication_s)

    def _preindication(self, indication_m: np.ndarray, v: np.ndarray) -> np.ndarray:
        return indication_m + v * self.fixed.t_preindication_s

    def supervision_distances(self, speed_mps: np.ndarray) -> tuple[np.ndarray, ...]:
        """(EBI, SBI, Warning, SBI + driver time, Indication, Pre-indication) distances at ``speed_mps``, each as
        its ``*_distance`` method gives it, with the EBI and SBI evaluated once."""
        v = np.asarray(speed_mps, dtype=float)
        sbi = self.sbi_distance(v)
        ind = self._indication(sbi, v)
        return (self.ebi_distance(v), sbi, self._warning(sbi, v), sbi + v * self.fixed.t_driver_s, ind,
                self._preindication(ind, v))

    def permitted_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """Permitted speed limit; at or below the target speed it sits at the target (0 m), as in the ERA frames."""
        v = np.asarray(speed_mps, dtype=float)
        return np.where(v <= self.target.speed_mps, 0.0, self.sbi_distance(v) + v * self.fixed.t_driver_s)

    def indication_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        v = np.asarray(speed_mps, dtype=float)
        return self._indication(self.sbi_distance(v), v)

    def preindication_distance(self, speed_mps: float | np.ndarray) -> np.ndarray:
        """Pre-indication location (3.13.9.3.?): the Indication point plus T_preindication at that speed."""
        v = np.asarray(speed_mps, dtype=float)
        return self._preindication(self.indication_distance(v), v)

    def distance(self, curve: str, speed_mps: float | np.ndarray) -> np.ndarray:
        """Distance before target for a curve label of :data:`CURVE_LABELS` (A_Safe returns m/s2)."""
        funcs = {
            "A_Safe": self.a_safe_on_ebd,
            "EBD": self.ebd_distance,
            "EBI": self.ebi_distance,
            "SBD": self.sbd_distance,
            "SBI1": self.sbi1_distance,
            "SBI2": self.sbi2_distance,
            "Warning": self.warning_distance,
            "Permitted": self.permitted_distance,
            "Indication": self.indication_distance,
            "Guidance": self.guidance_distance,
        }
        return funcs[curve](speed_mps)

    # ---- inverses: speed limit at a distance to the target --------------------------------------------------------
    def _invert(self, func, distance_m: float | np.ndarray) -> np.ndarray:
        d = np.asarray(distance_m, dtype=float)
        lo = np.zeros_like(d)
        hi = np.full_like(d, self.v_cap_mps)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            below = func(mid) <= d
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
        v = np.where(func(np.zeros_like(d)) > d, 0.0, lo)
        return np.maximum(v, np.where(d <= 0.0, self.target.speed_mps, 0.0))

    def ebd_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._ebd.speed_at(self.target.location_m - np.asarray(distance_m, dtype=float))

    def sbd_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._sbd.speed_at(self.target.location_m - np.asarray(distance_m, dtype=float))

    def guidance_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._gui.speed_at(self.target.location_m - np.asarray(distance_m, dtype=float))

    def ebi_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._invert(self.ebi_distance, distance_m)

    def sbi_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._invert(self.sbi_distance, distance_m)

    def warning_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._invert(self.warning_distance, distance_m)

    def permitted_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._invert(lambda v: self.sbi_distance(v) + v * self.fixed.t_driver_s, distance_m)

    def indication_speed(self, distance_m: float | np.ndarray) -> np.ndarray:
        return self._invert(self.indication_distance, distance_m)

    # ---- release speed ----------------------------------------------------------------------------------------------
    def release_speed_mps(self) -> float:
        """Release speed (m/s): the target's value if given, else the highest speed at which an emergency brake
        triggered at the EOA still stops the train before the SvL (EBI distance to the EOA <= 0, 3.13.9.4)."""
        if self.target.release_speed_mps is not None:
            return float(self.target.release_speed_mps)
        # the EBI distance rises with speed: narrow [0, v_cap] by 1024 four times (to ~1e-10 m/s, as a bisection
        # would, in four vectorised evaluations)
        lo, hi = 0.0, self.v_cap_mps
        if float(self.ebi_distance(np.asarray(0.0))) > 0.0:
            return 0.0
        for _ in range(4):
            xs = np.linspace(lo, hi, 1025)
            k = int(np.argmax(self.ebi_distance(xs) > 0.0)) - 1  # last speed before the first one beyond
            if k < 0:  # none beyond: the whole bracket stops before the SvL
                lo = hi
                break
            lo, hi = float(xs[k]), float(xs[k + 1])
        return min(lo, self.train.max_speed_mps)

    def table(self, speeds_mps: np.ndarray, curves: Sequence[str] = CURVE_LABELS) -> list[tuple[str, float, float]]:
        """Rows (curve, speed_mps, value) for every curve and speed."""
        rows = []
        for c in curves:
            vals = np.atleast_1d(self.distance(c, speeds_mps))
            rows.extend((c, float(v), float(x)) for v, x in zip(np.atleast_1d(speeds_mps), vals, strict=True))
        return rows

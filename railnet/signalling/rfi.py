"""The RFI (Rete Ferroviaria Italiana) braking-space approaches A1 and A2 of the thesis (Eq 3.29-3.57).

Every parameter of Tables 3.1-3.4 is a field of :class:`RfiParameters` with its first-attempt value as default.
Unit reading (see docs/signalling.md): every speed inside Eq 3.35-3.40 and 3.55 is in m/s (V_C = 170 km/h of
Table 3.1 is converted), so ``C`` and ``n_C`` are per m/s and V_L = x * lambda^y is in m/s. This is the only reading
that keeps d_r > 0 at high speed (in km/h, d_r of a lambda = 125 % train turns negative above ~170 km/h).
Tabulated speed margins (km/h) are converted to m/s on entry. Gradients ``i`` are pure numbers (0.002 = 2 per mille).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from railnet.signalling.subset026 import G_SUBSET026_MPS2 as G_MPS2
from railnet.units import KMH

Approach = Literal["a1", "a2"]


@dataclass(frozen=True)
class RfiParameters:
    """Tables 3.1-3.4 (first-attempt values), plus the values the thesis leaves to the railway undertaking.

    ``d_f`` (safety coefficient of Eq 3.30, range 1-2) and ``k_r`` (brake-dispersion coefficient of Eq 3.34) are not
    in the tables; they default to 1. For A2, ``t_f_s``, ``d_p_mps2`` and ``t_sbi_s`` are "provided by the railway
    company": None computes them as A1 does. ``rotating_mass_percent`` (R, Eq 3.33), ``a_t_mps2`` and ``t_tt_s``
    (Eq 3.40, 3.55) default to 0. ``sbi_case`` selects Table 3.2/3.3 case 1 (traction cut + electric brake) or 2 (MVB
    service brake).
    """

    # Table 3.1
    h_s: float = 1.0
    a_v: float = 3.5
    b_v: float = 0.0
    c_v: float = 0.15
    k_i1: float = 0.9
    k_i2: float = 1.0
    k_i3: float = 1.1
    i_1: float = 0.0
    i_2: float = -0.021
    c_r: float = 0.05
    n_c_per_mps: float = 0.008
    v_c_mps: float = 170.0 * KMH
    a_coef: float = 0.00685
    b_coef: float = 0.094
    c_coef_per_mps: float = 0.00756
    x_coef: float = 4.492
    y_coef: float = 0.443
    t_w_s: float = 1.5
    t_p_s: float = 1.5
    # Table 3.2
    t_r_case1_s: float = 4.0
    t_r_case2_s: float = 1.0
    sbi_case: Literal[1, 2] = 1
    # not tabulated
    d_f: float = 1.0
    k_r: float = 1.0
    # Table 3.3 (A1 speed limits), m/s
    v_s_mps: float = 50.0 * KMH
    dv_w_min_case1_mps: float = 2.0 * KMH
    dv_w_max_case1_mps: float = 4.0 * KMH
    dv_sbi_min_case1_mps: float = 3.0 * KMH
    dv_sbi_max_case1_mps: float = 8.0 * KMH
    dv_w_min_case2_mps: float = 1.0 * KMH
    dv_w_max_case2_mps: float = 3.0 * KMH
    dv_sbi_min_case2_mps: float = 2.0 * KMH
    dv_sbi_max_case2_mps: float = 7.0 * KMH
    dv_ebi_min_mps: float = 5.0 * KMH
    dv_ebi_max_mps: float = 15.0 * KMH
    # Table 3.4 (A2 speed limits)
    c_ebi: float = 0.1
    dv_ebi_min_a2_mps: float = 5.0 * KMH
    dv_ebi_max_a2_mps: float = 15.0 * KMH
    # A2 values from the railway undertaking
    t_f_s: float | None = None
    d_p_mps2: float | None = None
    t_sbi_s: float | None = None
    rotating_mass_percent: float = 0.0
    a_t_mps2: float = 0.0
    t_tt_s: float = 0.0

    @property
    def t_r_s(self) -> float:
        return self.t_r_case1_s if self.sbi_case == 1 else self.t_r_case2_s


def delay_time_s(p: RfiParameters, length_m: float, ep: float) -> float:
    """t_f = D_f * (a_v + b_v X + c_v X^2), X = L (1 - EP) / 100 (Eq 3.30-3.31)."""
    x = length_m * (1.0 - ep) / 100.0
    return p.d_f * (p.a_v + p.b_v * x + p.c_v * x * x)


def slope_deceleration(i: float | np.ndarray, p: RfiParameters, approach: Approach) -> np.ndarray:
    """d_i (m/s2, positive on rises): Eq 3.32 (A1) or Eq 3.33 (A2); ``i`` is a pure number."""
    i = np.asarray(i, dtype=float)
    if approach == "a2":
        return G_MPS2 * 100.0 * i / (100.0 + p.rotating_mass_percent)
    k = np.where(i > p.i_1, p.k_i1, np.where(i > p.i_2, p.k_i2, p.k_i3))
    return k * G_MPS2 * i


def braked_mass_deceleration(v_mps: float | np.ndarray, brake_percentage: float, p: RfiParameters) -> np.ndarray:
    """d_r (m/s2) from the braked-mass percentage lambda, Eq 3.37-3.38, with V and V_L in m/s."""
    v = np.asarray(v_mps, dtype=float)
    base = p.a_coef * brake_percentage + p.b_coef
    v_l = p.x_coef * brake_percentage**p.y_coef
    return np.where(v <= v_l, base, base * (1.0 - p.c_coef_per_mps * (v - v_l)))


def brake_deceleration(
    v_mps: float | np.ndarray, v0_mps: float, brake_percentage: float, p: RfiParameters, approach: Approach
) -> np.ndarray:
    """d_p = K_0 K_C K_r d_r (Eq 3.34-3.36) for A1; for A2 the railway value ``d_p_mps2`` if given."""
    v = np.asarray(v_mps, dtype=float)
    if approach == "a2" and p.d_p_mps2 is not None:
        return np.full_like(v, p.d_p_mps2)
    k0 = 1.0 - p.c_r * v0_mps / np.maximum(v, 1e-9) if v0_mps > 0 else np.ones_like(v)
    kc = np.where(v <= p.v_c_mps, 1.0, 1.0 + p.n_c_per_mps * (v - p.v_c_mps))
    return k0 * kc * p.k_r * braked_mass_deceleration(v, brake_percentage, p)


@dataclass(frozen=True)
class RfiCurves:
    """Braking spaces S_EBI, S_SBI, S_W, S_P (m before the target) of one train, vectorised over speed (m/s).

    ``gradient`` is the "secure" track slope i as a pure number (positive uphill); ``ep`` is 1 with an efficient
    electro-pneumatic brake, else 0.
    """

    approach: Approach
    brake_percentage: float
    length_m: float
    ep: float = 1.0
    gradient: float = 0.0
    target_speed_mps: float = 0.0
    params: RfiParameters = RfiParameters()

    @property
    def t_f_s(self) -> float:
        if self.approach == "a2" and self.params.t_f_s is not None:
            return self.params.t_f_s
        return delay_time_s(self.params, self.length_m, self.ep)

    @property
    def d_i_mps2(self) -> float:
        return float(slope_deceleration(self.gradient, self.params, self.approach))

    @property
    def t_sbi_s(self) -> float:
        """t_SBI = t_r + t_f (Eq 3.42), or the railway value for A2."""
        if self.approach == "a2" and self.params.t_sbi_s is not None:
            return self.params.t_sbi_s
        return self.params.t_r_s + self.t_f_s

    def d_p(self, v_mps: float | np.ndarray) -> np.ndarray:
        return brake_deceleration(v_mps, self.target_speed_mps, self.brake_percentage, self.params, self.approach)

    def a_safe(self, v_mps: float | np.ndarray) -> np.ndarray:
        """Total guaranteed deceleration d_p + d_i (m/s2)."""
        return self.d_p(v_mps) + self.d_i_mps2

    def v_beta(self, v_mps: float | np.ndarray) -> np.ndarray:
        """Speed when braking becomes effective, Eq 3.39 (A1) / 3.40 (A2), m/s."""
        p = self.params
        v = np.asarray(v_mps, dtype=float) - self.d_i_mps2 * (self.t_f_s + p.h_s)
        if self.approach == "a2":
            v = v + p.a_t_mps2 * p.t_tt_s
        return np.where(v > self.target_speed_mps, v, self.target_speed_mps)

    def s_ebd(self, v_mps: float | np.ndarray) -> np.ndarray:
        """Pure braking distance (V^2 - V_0^2) / (2 (d_p + d_i)) from speed V."""
        v = np.asarray(v_mps, dtype=float)
        return (v**2 - self.target_speed_mps**2) / (2.0 * self.a_safe(v))

    def s_ebi(self, v_mps: float | np.ndarray) -> np.ndarray:
        """S_EBI = (h + t_f) V_beta + (V_beta^2 - V_0^2) / (2 (d_p + d_i)) (Eq 3.29)."""
        v = np.asarray(v_mps, dtype=float)
        vb = self.v_beta(v)
        return (self.params.h_s + self.t_f_s) * vb + (vb**2 - self.target_speed_mps**2) / (2.0 * self.a_safe(v))

    def s_sbi(self, v_mps: float | np.ndarray) -> np.ndarray:
        """S_SBI = t_SBI V_beta + S_EBI (Eq 3.41)."""
        return self.t_sbi_s * self.v_beta(v_mps) + self.s_ebi(v_mps)

    def s_w(self, v_mps: float | np.ndarray) -> np.ndarray:
        """S_W = t_W V + S_EBI (Eq 3.43)."""
        return self.params.t_w_s * np.asarray(v_mps, dtype=float) + self.s_ebi(v_mps)

    def s_p(self, v_mps: float | np.ndarray) -> np.ndarray:
        """S_P = t_P V + S_W (Eq 3.44)."""
        return self.params.t_p_s * np.asarray(v_mps, dtype=float) + self.s_w(v_mps)

    def distance(self, curve: str, v_mps: float | np.ndarray) -> np.ndarray | None:
        """Curve by label (A_Safe in m/s2); None for the labels the RFI model does not define.

        The curves lead down to the target speed V_0: below it (where K_0 = 1 - c_r V_0 / V of Eq 3.35 has no
        meaning) the value is NaN.
        """
        funcs = {"A_Safe": self.a_safe, "EBD": self.s_ebd, "EBI": self.s_ebi, "SBI2": self.s_sbi,
                 "Warning": self.s_w, "Permitted": self.s_p}
        f = funcs.get(curve)
        if f is None:
            return None
        v = np.asarray(v_mps, dtype=float)
        below = v < self.target_speed_mps
        with np.errstate(divide="ignore", invalid="ignore"):
            out = f(np.where(below, self.target_speed_mps, v))
        return np.where(below, np.nan, out)

    def speed_limits(self, v_p_mps: float | np.ndarray) -> dict[str, np.ndarray]:
        """Ceiling speed limits above the permitted speed V_P: ``warning``, ``sbi``, ``ebi`` (m/s), Eq 3.45-3.57."""
        v_p = np.asarray(v_p_mps, dtype=float)
        p = self.params
        if self.approach == "a1":
            def ramp(lo: float, hi: float) -> np.ndarray:
                return np.where(v_p < p.v_s_mps, lo + (hi - lo) / p.v_s_mps * v_p, hi)

            if p.sbi_case == 1:
                dv_w = ramp(p.dv_w_min_case1_mps, p.dv_w_max_case1_mps)
                dv_sbi = ramp(p.dv_sbi_min_case1_mps, p.dv_sbi_max_case1_mps)
            else:
                dv_w = ramp(p.dv_w_min_case2_mps, p.dv_w_max_case2_mps)
                dv_sbi = ramp(p.dv_sbi_min_case2_mps, p.dv_sbi_max_case2_mps)
            dv_ebi = ramp(p.dv_ebi_min_mps, p.dv_ebi_max_mps)
        else:
            dv_ebi = np.minimum(p.dv_ebi_min_a2_mps + p.c_ebi * v_p, p.dv_ebi_max_a2_mps)
            gi = G_MPS2 * self.gradient
            cap = p.dv_sbi_max_case1_mps if p.sbi_case == 1 else p.dv_sbi_max_case2_mps
            if self.gradient > 0:
                dv_sbi_p = np.minimum(dv_ebi - p.t_tt_s * (p.a_t_mps2 - gi), cap)
            else:
                dv_sbi_p = dv_ebi - p.t_tt_s * p.a_t_mps2 + self.t_sbi_s * gi
            dv_sbi = np.maximum(dv_ebi / 2.0, dv_sbi_p)
            dv_w = dv_sbi / 2.0
        return {"warning": v_p + dv_w, "sbi": v_p + dv_sbi, "ebi": v_p + dv_ebi}

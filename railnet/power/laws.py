"""Element laws of the DC network's nonlinear ports (compiled), and the layout of the packed parameter arrays.

Each port (train, storage converter, substation) is written on a parameter s so that the on-board voltage limiter
is exact: its terminal voltage u(s) and its injection into the line j(s) [A] with their slopes du/ds, dj/ds.
Trains: constant power with the low-voltage current limitation below ``lv_full_v``; regenerating trains at
u = s, j = -P/s up to their Vmax, then clamped (u = Vmax, j falls with s: the rest goes to the rheostat).
Converters: idle between their thresholds, regulating the line at a threshold, then at their power rating.
Substations: a diode behind an EMF and resistance (Norton equivalent in the network), with the "droop" or
"thesis" power limit and a current limit, written as a correction js to the Norton current at the busbar.

Packed arrays (one row per item; columns named by the constants below):
  seg_f[k, SEG_*], seg_i[k, SEGI_*]  contact-line segments     sub_f[k, SUB_*]  substations
  conv_f[r, CONV_*]                  converters in the solve   opt_f[OPT_*]     solver options
"""

from __future__ import annotations

import numpy as np
from numba import njit

KEY_STRIDE_M = 1.0e7  # track-index stride of the (track, position) search key [m]
G0 = 1.0  # slope of the limiter's current against the parameter s beyond Vmax [A/V]
G_LEAK = 1e-9  # reverse leakage of a blocked rectifier [S] (reported current is 0; < 1 uA at 1 kV)
G_OFF = 1e-6  # a train pushed above its Vmax with nothing to return: 1 uS leak (fixes a floating line's voltage)
P_IDLE_W = 10.0  # |demand| below this is treated as idle [W] (the solve resolves currents to ~1 uA)
EPS_CLAMP = 1e-7  # residual slope of the clamped voltage (keeps two clamped trains at one point determinate)
BIG = 1.7976931348623157e308  # np.nan_to_num's +inf

# contact-line segments: float and int columns
SEG_X0, SEG_X1, SEG_R_PER_M, SEG_KEY0, SEG_KEY1 = 0, 1, 2, 3, 4
SEG_NF = 5
SEGI_TRACK, SEGI_A, SEGI_B = 0, 1, 2
SEG_NI = 3
# substations
SUB_EMF, SUB_R, SUB_DROP, SUB_PMAX, SUB_IMAX, SUB_KNEE, SUB_EFF, SUB_REVERSIBLE, SUB_RULE = 0, 1, 2, 3, 4, 5, 6, 7, 8
SUB_NF = 9
RULE_DROOP, RULE_THESIS = 0.0, 1.0
# solver options
(OPT_VMAX, OPT_LV_ON, OPT_LV_ZERO, OPT_LV_WIDTH, OPT_LV_ROUND, OPT_LV_SLOPE, OPT_LV_CURV, OPT_TOL, OPT_MAX_ITER,
 OPT_BISECTIONS, OPT_SIMPLIFIED, OPT_SPAN0, OPT_SPAN) = range(13)
OPT_N = 13
# converters inside the solve: thresholds [V], ratings [W], regulating slope du/ds, parameter span of regulation
CONV_VC, CONV_VD, CONV_PC, CONV_PD, CONV_SLOPE, CONV_Q0C, CONV_Q0D = 0, 1, 2, 3, 4, 5, 6
CONV_N = 7
# port kinds
KIND_DRAW, KIND_REGEN, KIND_IDLE, KIND_CONV, KIND_SUB = 0, 1, 2, 3, 4


@njit(cache=True, error_model="numpy")
def locate(seg_f, seg_i, opt_f, ti, pos_in):  # pragma: no cover - compiled
    """Segment index, fraction along it and connected flag for loads at (track index, chainage [m])."""
    nl = len(ti)
    nseg = seg_f.shape[0]
    si = np.zeros(nl, np.int64)
    t = np.zeros(nl)
    ok = np.zeros(nl, np.bool_)
    if nseg == 0:
        return si, t, ok
    key0 = seg_f[:, SEG_KEY0]
    periodic = opt_f[OPT_SIMPLIFIED] != 0.0 and opt_f[OPT_SPAN] > 0.0
    for k in range(nl):
        pos = pos_in[k]
        if periodic:
            pos = np.mod(pos - opt_f[OPT_SPAN0], opt_f[OPT_SPAN])
        key = ti[k] * KEY_STRIDE_M + pos
        i = np.searchsorted(key0, key, side="right") - 1
        if i < 0:
            i = 0
        elif i > nseg - 1:
            i = nseg - 1
        si[k] = i
        x0 = seg_f[i, SEG_X0]
        length = seg_f[i, SEG_X1] - x0
        good = (ti[k] >= 0 and seg_i[i, SEGI_TRACK] == ti[k] and key <= seg_f[i, SEG_KEY1] + 1e-6
                and key >= seg_f[i, SEG_KEY0] - 1e-6 and seg_i[i, SEGI_A] >= 0 and seg_i[i, SEGI_B] >= 0
                and np.isfinite(pos))
        ok[k] = good
        if good:
            tt = (pos - x0) / (length if length > 0 else 1.0)
            t[k] = min(max(tt, 0.0), 1.0)
    return si, t, ok


@njit(cache=True, error_model="numpy", inline="always")
def lv_factor(s, opt_f):  # pragma: no cover - compiled
    """Low-voltage limitation factor k(u) in [0, 1] and dk/du [1/V] (C1 ramp with rounded ends)."""
    width = opt_f[OPT_LV_WIDTH]
    w = opt_f[OPT_LV_ROUND]
    a = opt_f[OPT_LV_CURV]
    x = (s - opt_f[OPT_LV_ZERO]) / width
    if x <= w:
        xc = max(x, 0.0)
        k = a * xc * xc
        dk = 2.0 * a * xc
    elif x >= 1.0 - w:
        xc = max(1.0 - x, 0.0)
        k = 1.0 - a * xc * xc
        dk = 2.0 * a * xc
    else:
        k = opt_f[OPT_LV_SLOPE] * (x - 0.5) + 0.5
        dk = opt_f[OPT_LV_SLOPE]
    return min(max(k, 0.0), 1.0), dk / width


@njit(cache=True, error_model="numpy", inline="always")
def sub_law(s, sub_f, k):  # pragma: no cover - compiled
    """Substation k at busbar voltage s: (current i [A], Norton correction js [A], d js/ds [S], limited, conducting)."""
    E = sub_f[k, SUB_EMF]
    R = sub_f[k, SUB_R]
    i = (E - s) / R
    di = -1.0 / R
    limited = False
    if s < sub_f[k, SUB_KNEE]:  # knee (-inf without a power limit)
        pmax = sub_f[k, SUB_PMAX]
        if sub_f[k, SUB_RULE] == RULE_DROOP:
            sv = max(s, 1.0)
            i = pmax / sv
            di = -pmax / (sv * sv)
        else:  # thesis rule
            root = np.sqrt(s * s + 4.0 * R * pmax)
            i = (-s + root) / (2.0 * R)
            di = (-1.0 + s / root) / (2.0 * R)
        limited = True
    if i > sub_f[k, SUB_IMAX]:
        i = sub_f[k, SUB_IMAX]
        di = 0.0
        limited = True
    conducting = True
    if i < 0.0 and sub_f[k, SUB_REVERSIBLE] == 0.0:
        i = G_LEAK * (E - s)
        di = -G_LEAK
        limited = False
        conducting = False
    return i, i - (E - s) / R, di + 1.0 / R, limited, conducting


@njit(cache=True, error_model="numpy")
def port_laws(s, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, u, j, du, dj):  # pragma: no cover - compiled
    """Laws of every port at parameters s: u [V], j (injection into the line [A]), du/ds, dj/ds (in place).

    Ports are ordered trains [0, mt), converters [mt, mp), substations [mp, m).
    """
    m = len(s)
    lv_on = opt_f[OPT_LV_ON] != 0.0
    for p in range(m):
        sp = s[p]
        kd = kind[p]
        if kd == KIND_SUB:
            _, js, djs, _, _ = sub_law(sp, sub_f, p - mp)
            u[p] = sp
            du[p] = 1.0
            j[p] = js
            dj[p] = djs
            continue
        u[p] = sp
        du[p] = 1.0
        j[p] = 0.0
        dj[p] = 0.0
        if kd == KIND_DRAW:
            pt = Ps[p]
            if lv_on:
                k, dk = lv_factor(sp, opt_f)
                sv = max(sp, 1.0)
                j[p] = -pt * k / sv
                dj[p] = -pt * (dk * sv - k) / (sv * sv)
            else:
                vf = 100.0
                if sp >= vf:
                    j[p] = -pt / sp
                    dj[p] = pt / (sp * sp)
                else:
                    j[p] = -pt * sp / (vf * vf)
                    dj[p] = -pt / (vf * vf)
        elif kd == KIND_REGEN:
            g = -Ps[p]
            vm = vmax[p]
            q = sp - vm
            q0 = g / (vm * G0)
            if q <= 0.0:
                sv = max(sp, 100.0)
                j[p] = g / sv
                dj[p] = -g / (sv * sv)
            elif q <= q0:
                u[p] = vm + EPS_CLAMP * q
                du[p] = EPS_CLAMP
                j[p] = g / vm - G0 * q
                dj[p] = -G0
            else:
                u[p] = vm + EPS_CLAMP * q0 + (q - q0)
                j[p] = -G_OFF * (q - q0)
                dj[p] = -G_OFF
        elif kd == KIND_CONV:
            c = p - mt
            vc = conv_f[c, CONV_VC]
            vd = conv_f[c, CONV_VD]
            cc = conv_f[c, CONV_SLOPE]
            qc = sp - vc
            if qc > 0.0:
                q0 = conv_f[c, CONV_Q0C]
                pp = conv_f[c, CONV_PC]
                reg = qc <= q0
                ur = vc + cc * min(qc, q0) + (0.0 if reg else qc - q0)
                uv = max(ur, 100.0)
                u[p] = ur
                du[p] = cc if reg else 1.0
                j[p] = -G0 * qc if reg else -pp / uv
                dj[p] = -G0 if reg else pp / (uv * uv)
            qd = vd - sp
            if qd > 0.0:
                q0 = conv_f[c, CONV_Q0D]
                pp = conv_f[c, CONV_PD]
                reg = qd <= q0
                ur = vd - cc * min(qd, q0) - (0.0 if reg else qd - q0)
                uv = max(ur, 100.0)
                u[p] = ur
                du[p] = cc if reg else 1.0
                j[p] = G0 * qd if reg else pp / uv
                if reg:
                    dj[p] = -G0
                else:
                    dj[p] = -pp / (uv * uv) if ur > 100.0 else 0.0

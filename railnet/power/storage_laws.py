"""The compiled per-step work of the storage bank (the laws of railnet.power.storage, one implementation).

Every run steps its storage devices through these functions: the Python step through
:class:`railnet.power.storage.StorageBank`, the compiled multi-step loop (railnet.engine.stretch) directly. The
device parameters are packed once into arrays (:class:`BatteryLaw`, :class:`CapLaw`, :class:`BankArrays`; table OCV
and efficiency as padded arrays); the state (battery SOC, capacitor voltage, ledger sums, per-device energies, SOC
turning points, the last step's figures) lives in those arrays and is written in place.

Signs and laws as in railnet.power.storage: device current and power > 0 charging; the line-side converter power
of the network solve is held over the step.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railnet.power.ledger import tp_push

# ledger sums [J], in railnet.power.ledger.STORAGE_KEYS order
LED_CHARGE, LED_DISCHARGE, LED_LOSSES, LED_STORED, LED_ABSORBED, LED_OFFLINE = range(6)
# rows of BankArrays.last (the last step's figures per device, the storage table's columns)
S_SOC, S_VOLT, S_CUR, S_POW, S_LINE_P, S_LINE_V, S_CONN, S_MODE = range(8)
N_SROW = 8


class BatteryLaw(NamedTuple):
    """n batteries: cells in series, capacity [Ah], series and parallel resistance [ohm] (inf: none), SOC (state)
    and window, current [A] and power [W] limits (inf: none); OCV per cell (``ocv_tab``: a table of ``ocv_m``
    points ``ocv_s``/``ocv_v``, else Tremblay with ``ocv_f`` = e0, k, a, b, SOC floor, cell capacity [Ah]);
    coulombic efficiency (``eta_const``, NaN where a table: currents ``eta_ca`` (``eta_nc``), SOC ``eta_sa``
    (``eta_ns``), values ``eta_tab``)."""

    ns: np.ndarray
    q_ah: np.ndarray
    r_s: np.ndarray
    r_p: np.ndarray
    soc: np.ndarray
    soc_min: np.ndarray
    soc_max: np.ndarray
    i_ch: np.ndarray
    i_dis: np.ndarray
    p_ch: np.ndarray
    p_dis: np.ndarray
    ocv_tab: np.ndarray
    ocv_f: np.ndarray
    ocv_s: np.ndarray
    ocv_v: np.ndarray
    ocv_m: np.ndarray
    eta_const: np.ndarray
    eta_ca: np.ndarray
    eta_sa: np.ndarray
    eta_tab: np.ndarray
    eta_nc: np.ndarray
    eta_ns: np.ndarray


class CapLaw(NamedTuple):
    """n supercapacitor banks: capacitance [F], ESR [ohm], leakage resistance [ohm] (inf: none), voltage window
    [V], current limit [A] (inf: none), capacitor voltage Q / C [V] (state)."""

    c: np.ndarray
    esr: np.ndarray
    r_l: np.ndarray
    v_min: np.ndarray
    v_max: np.ndarray
    i_max: np.ndarray
    v_c: np.ndarray


class BankArrays(NamedTuple):
    """A storage bank (bank order: lineside devices, then on-board ones): each device's law (``is_batt``, index
    ``sub`` into ``B`` or ``C``), converter (efficiency, ratings [W], derating band, droop [ohm], thresholds [V]),
    placement (fixed node, -2 where its substation is not in the network; track index and chainage [m]; km), thesis
    switch (lineside: ``switched``, ``rear``, ``min_speed`` [m/s]; ``span_km`` substation km), on-board devices'
    ``absorb`` flag; state: ``led`` ledger sums [J], ``dev_j`` per device (line-side charge, discharge, stored
    change [J]), SOC turning points (``tp_buf`` rows with ``tp_cnt`` points, ``tp_thr`` sum |dSOC|, ``tp_last``),
    ``last`` the last step's figures (rows ``S_*``)."""

    is_batt: np.ndarray
    sub: np.ndarray
    B: BatteryLaw
    C: CapLaw
    eta_c: np.ndarray
    rating_ch: np.ndarray
    rating_dis: np.ndarray
    band: np.ndarray
    droop: np.ndarray
    node: np.ndarray
    track_ix: np.ndarray
    position_m: np.ndarray
    km: np.ndarray
    v_charge: np.ndarray
    v_discharge: np.ndarray
    switched: np.ndarray
    rear: np.ndarray
    min_speed: np.ndarray
    span_km: np.ndarray
    absorb: np.ndarray
    led: np.ndarray
    dev_j: np.ndarray
    tp_buf: np.ndarray
    tp_cnt: np.ndarray
    tp_thr: np.ndarray
    tp_last: np.ndarray
    last: np.ndarray


# ----------------------------------------------------------------------------------------------- battery
@njit(cache=True, error_model="numpy")
def batt_cell_ocv(B, j, soc):  # pragma: no cover - compiled
    """Open-circuit voltage per cell [V] of battery ``j`` at ``soc``."""
    if B.ocv_tab[j]:
        m = B.ocv_m[j]
        return np.interp(soc, B.ocv_s[j, :m], B.ocv_v[j, :m])
    f = B.ocv_f[j]
    s = min(max(soc, f[4]), 1.0)
    return f[0] - f[1] * (1.0 - s) / s + f[2] * np.exp(-f[3] * (1.0 - s) * f[5])


@njit(cache=True, error_model="numpy")
def batt_ocv(B, j, soc):  # pragma: no cover - compiled
    """Battery open-circuit voltage [V] = cells_series x cell OCV (Eq 3.26)."""
    return B.ns[j] * batt_cell_ocv(B, j, soc)


@njit(cache=True, error_model="numpy")
def batt_eta(B, j, i_abs, soc):  # pragma: no cover - compiled
    """Coulombic efficiency eta(|I|, SOC) of battery ``j`` (bilinear in a table, constant beyond its axes)."""
    e = B.eta_const[j]
    if e == e:
        return e
    nc, ns = B.eta_nc[j], B.eta_ns[j]
    row = np.empty(nc)
    for r in range(nc):
        row[r] = np.interp(soc, B.eta_sa[j, :ns], B.eta_tab[j, r, :ns])
    return np.interp(i_abs, B.eta_ca[j, :nc], row) if nc > 1 else row[0]


@njit(cache=True, error_model="numpy")
def batt_limits(B, j, dt_s):  # pragma: no cover - compiled
    """Largest terminal powers [W] (charge, discharge; >= 0) battery ``j`` can take this step within its SOC
    window, current and power limits."""
    soc = B.soc[j]
    voc = batt_ocv(B, j, soc)
    leak = voc / B.r_p[j] if np.isfinite(B.r_p[j]) else 0.0
    cap_c = 3600.0 * B.q_ah[j]
    r_s = B.r_s[j]
    # charge: eta evaluated at the limit current (two passes)
    head = max(B.soc_max[j] - soc, 0.0) * cap_c / dt_s
    i = min(head, B.i_ch[j])
    for _ in range(2):
        e = batt_eta(B, j, abs(i), soc)
        i = min(head / e, B.i_ch[j] - leak)
    it = max(min(i + leak, B.i_ch[j]), 0.0)
    p_ch = min((voc + r_s * it) * it, B.p_ch[j])
    # discharge
    head = max(soc - B.soc_min[j], 0.0) * cap_c / dt_s
    i = min(head, B.i_dis[j] + leak)
    for _ in range(2):
        e = batt_eta(B, j, abs(i), soc)
        i = min(head * e, B.i_dis[j] + leak)
    it = max(min(i - leak, B.i_dis[j]), 0.0)
    it = min(it, voc / (2.0 * r_s) if r_s > 0 else np.inf)  # maximum power point
    p_dis = min((voc - r_s * it) * it, B.p_dis[j])
    return max(p_ch, 0.0), max(p_dis, 0.0)


@njit(cache=True, error_model="numpy")
def batt_current_for_power(B, j, p_w):  # pragma: no cover - compiled
    """Terminal current [A] of battery ``j`` delivering terminal power ``p_w`` [W]: R_s I^2 + V_oc I = P."""
    voc = batt_ocv(B, j, B.soc[j])
    disc = max(voc**2 + 4.0 * B.r_s[j] * p_w, 0.0)
    return 2.0 * p_w / (voc + np.sqrt(disc))


@njit(cache=True, error_model="numpy")
def batt_advance(B, j, dt_s, i_t):  # pragma: no cover - compiled
    """Hold terminal current ``i_t`` [A] on battery ``j`` for ``dt_s`` (Eq 3.27); returns (terminal voltage at
    the step's end [V], terminal power [W], stored-energy change [J])."""
    soc = B.soc[j]
    voc = batt_ocv(B, j, soc)
    p_b = (voc + B.r_s[j] * i_t) * i_t
    leak = voc / B.r_p[j] if np.isfinite(B.r_p[j]) else 0.0
    i_src = i_t - leak
    e = batt_eta(B, j, abs(i_src), soc)
    d_ah = (e * i_src if i_src > 0 else i_src / e) * dt_s / 3600.0
    new = min(max(soc + d_ah / B.q_ah[j], 0.0), 1.0)
    stored = voc * (new - soc) * 3600.0 * B.q_ah[j]
    B.soc[j] = new
    return batt_ocv(B, j, new) + B.r_s[j] * i_t, p_b, stored


# ----------------------------------------------------------------------------------------------- supercap
@njit(cache=True, error_model="numpy")
def cap_soc(C, j):  # pragma: no cover - compiled
    """Usable-energy fraction (V^2 - Vmin^2) / (Vmax^2 - Vmin^2) of bank ``j``."""
    return (C.v_c[j] ** 2 - C.v_min[j] ** 2) / (C.v_max[j] ** 2 - C.v_min[j] ** 2)


@njit(cache=True, error_model="numpy")
def cap_limits(C, j, dt_s):  # pragma: no cover - compiled
    """Largest terminal powers [W] (charge, discharge; >= 0) of bank ``j`` this step within its voltage window."""
    a = C.esr[j] + dt_s / (2.0 * C.c[j])
    v = C.v_c[j]
    i = min(max(C.v_max[j] - v, 0.0) * C.c[j] / dt_s, C.i_max[j])
    p_ch = (v + a * i) * i
    i = min(max(v - C.v_min[j], 0.0) * C.c[j] / dt_s, C.i_max[j])
    i = min(i, v / (2.0 * a))
    p_dis = (v - a * i) * i
    return max(p_ch, 0.0), max(p_dis, 0.0)


@njit(cache=True, error_model="numpy")
def cap_current_for_power(C, j, dt_s, p_w):  # pragma: no cover - compiled
    """Terminal current [A] for terminal power ``p_w`` [W] over ``dt_s``: (ESR + dt/2C) I^2 + V_c I = P."""
    a = C.esr[j] + dt_s / (2.0 * C.c[j])
    disc = max(C.v_c[j] ** 2 + 4.0 * a * p_w, 0.0)
    return 2.0 * p_w / (C.v_c[j] + np.sqrt(disc))


@njit(cache=True, error_model="numpy")
def cap_advance(C, j, dt_s, i_t):  # pragma: no cover - compiled
    """Hold terminal current ``i_t`` [A] on bank ``j`` for ``dt_s`` (leakage exact over the step); returns
    (terminal voltage at the step's end [V], terminal power [W], stored-energy change [J])."""
    v0 = C.v_c[j]
    p_b = (v0 + (C.esr[j] + dt_s / (2.0 * C.c[j])) * i_t) * i_t  # mid-step capacitor voltage + ESR drop
    r_l = C.r_l[j]
    tau = r_l * C.c[j]
    if np.isfinite(tau):
        v1 = i_t * r_l + (v0 - i_t * r_l) * np.exp(-dt_s / tau)
    else:
        v1 = v0 + i_t * dt_s / C.c[j]
    v1 = max(v1, 0.0)
    stored = 0.5 * C.c[j] * (v1**2 - v0**2)
    C.v_c[j] = v1
    return v1 + C.esr[j] * i_t, p_b, stored


# ----------------------------------------------------------------------------------------------- the bank
@njit(cache=True, error_model="numpy")
def bank_soc(K, k):  # pragma: no cover - compiled
    """SOC of device ``k`` (bank order)."""
    j = K.sub[k]
    return K.B.soc[j] if K.is_batt[k] else cap_soc(K.C, j)


@njit(cache=True, error_model="numpy")
def bank_available(K, dt_s, p_ch, p_dis):  # pragma: no cover - compiled
    """Line-side power available this step [W] into ``p_ch``/``p_dis``: device limits through the converter,
    the rating, and the linear derating within the band of the SOC limits."""
    for k in range(K.is_batt.shape[0]):
        j = K.sub[k]
        if K.is_batt[k]:
            pc, pd = batt_limits(K.B, j, dt_s)
            lo, hi, soc = K.B.soc_min[j], K.B.soc_max[j], K.B.soc[j]
        else:
            pc, pd = cap_limits(K.C, j, dt_s)
            lo, hi, soc = 0.0, 1.0, cap_soc(K.C, j)
        band = K.band[k]
        der_c = min(max((hi - soc) / band, 0.0), 1.0) if band > 0 else 1.0
        der_d = min(max((soc - lo) / band, 0.0), 1.0) if band > 0 else 1.0
        p_ch[k] = min(pc / K.eta_c[k], K.rating_ch[k] * der_c)
        p_dis[k] = min(pd * K.eta_c[k], K.rating_dis[k] * der_d)


@njit(cache=True, error_model="numpy")
def bank_switch(K, x_m, v_mps, direction, closed):  # pragma: no cover - compiled
    """Thesis switch state per lineside device into ``closed`` (True = connected; voltage-policy devices always):
    a train at chainage ``x_m`` [m] moving at >= min_speed closes a device's switch when the device's km is
    within its span or ahead of it (direction +1 increasing chainage, -1 decreasing); ``rear`` devices listen
    only to the rearmost train of each direction."""
    nl = closed.shape[0]
    closed[:] = True
    anysw = False
    for k in range(nl):
        anysw = anysw or K.switched[k]
    if not anysw:
        return
    m = x_m.shape[0]
    if m == 0:
        for k in range(nl):
            if K.switched[k]:
                closed[k] = False
        return
    kms = K.span_km
    nk = kms.shape[0]
    rear = np.zeros(m, np.bool_)
    for sgn in (1.0, -1.0):
        best = -1
        for t in range(m):
            d = -1.0 if direction[t] < 0 else 1.0
            if d == sgn and (best < 0 or x_m[t] / 1000.0 * sgn < x_m[best] / 1000.0 * sgn):
                best = t
        if best >= 0:
            rear[best] = True
    for k in range(nl):
        if not K.switched[k]:
            continue
        any_rule = False
        rear_rule = False
        dev = K.km[k]
        for t in range(m):
            x = x_m[t] / 1000.0
            if nk >= 2:
                i = min(max(np.searchsorted(kms, x, side="right") - 1, 0), nk - 2)
                lo, hi = kms[i], kms[i + 1]
            else:
                lo, hi = -np.inf, np.inf
            ahead = dev >= lo - 1e-9 if direction[t] >= 0 else dev <= hi + 1e-9
            if ahead and abs(v_mps[t]) >= K.min_speed[k]:
                any_rule = True
                rear_rule = rear_rule or rear[t]
        closed[k] = rear_rule if K.rear[k] else any_rule


@njit(cache=True, error_model="numpy")
def bank_prepare(K, dt_s, ti, x_m, p_w, v_mps, direction, dev_load, ok, ci, cf, pre, offline, active
                 ):  # pragma: no cover - compiled
    """The converter ports of this step's network solve into ``ci`` (node, track index) and ``cf`` (chainage,
    charge and discharge thresholds, available powers, droop; railnet.power.nodal.solve_core's layout), and the
    loads' demand after on-board storage in ``p_w`` (in place). Loads at (``ti``, ``x_m``) drawing ``p_w`` [W]
    at ``v_mps`` in ``direction``, on a live contact line where ``ok``; ``dev_load``: the load carrying each
    on-board device (-1: its train is not on the network). Also ``pre`` (on-board line-side power exchanged
    before the solve [W], + absorbed regeneration), ``offline`` (an on-board device supplied its train off the
    line), ``active`` (switch closed; on-board: its train is running)."""
    n = K.is_batt.shape[0]
    nl = K.switched.shape[0]
    p_ch = np.empty(n)
    p_dis = np.empty(n)
    bank_available(K, dt_s, p_ch, p_dis)
    closed = np.empty(nl, np.bool_)
    bank_switch(K, x_m, v_mps, direction, closed)
    for k in range(n):
        pre[k] = 0.0
        offline[k] = False
        active[k] = True
        ci[1, k] = K.track_ix[k]
        cf[0, k] = K.position_m[k]
    for k in range(nl):
        c = 1.0 if closed[k] else 0.0
        p_ch[k] *= c
        p_dis[k] *= c
        active[k] = closed[k]
    for k in range(nl, n):
        i = dev_load[k]
        if i < 0:  # train not running: device idle
            p_ch[k] = 0.0
            p_dis[k] = 0.0
            active[k] = False
            continue
        ci[1, k] = ti[i]
        cf[0, k] = x_m[i]
        if p_w[i] < 0 and K.absorb[k]:
            a = min(-p_w[i], p_ch[k])
            pre[k] += a
            p_w[i] += a
        if p_w[i] > 0 and not ok[i]:
            s = min(p_w[i], p_dis[k])
            pre[k] -= s
            p_w[i] -= s
            offline[k] = True
        p_ch[k] = 0.0
        p_dis[k] = min(p_dis[k], max(p_w[i], 0.0)) if ok[i] else 0.0
    for k in range(n):
        gone = K.node[k] == -2  # its substation is not in this (simplified) network: disconnected
        ci[0, k] = -1 if gone else K.node[k]
        if gone:
            ci[1, k] = -1
        cf[1, k] = K.v_charge[k]
        cf[2, k] = K.v_discharge[k]
        cf[3, k] = p_ch[k]
        cf[4, k] = p_dis[k]
        cf[5, k] = K.droop[k]


@njit(cache=True, error_model="numpy")
def bank_soc_all(K, out):  # pragma: no cover - compiled
    """SOC of every device into ``out`` (bank order)."""
    for k in range(K.is_batt.shape[0]):
        out[k] = bank_soc(K, k)


@njit(cache=True, error_model="numpy")
def tp_room(K):  # pragma: no cover - compiled
    """The turning-point buffer takes another step's point for every device."""
    cap = K.tp_buf.shape[1]
    for k in range(K.tp_cnt.shape[0]):
        if K.tp_cnt[k] + 1 > cap:
            return False
    return True


@njit(cache=True, error_model="numpy")
def bank_advance(K, dt_s, port_p, conv_v, conv_conn, conv_mode, has_conv, pre, offline, active
                 ):  # pragma: no cover - compiled
    """Apply the solved converter line-side powers ``port_p`` [W] (+ absorbed; with their line voltages,
    connection and mode where ``has_conv``) and the on-board exchange ``pre`` over ``dt_s`` [s]: SOC, ledger,
    per-device energies, turning points and the step's figures ``K.last``."""
    n = K.is_batt.shape[0]
    last = K.last
    s_ch = 0.0
    s_dis = 0.0
    s_loss = 0.0
    s_st = 0.0
    s_abs = 0.0
    s_off = 0.0
    for k in range(n):
        pp = port_p[k]
        line_p = pp + pre[k]
        e = K.eta_c[k]
        p_dev = line_p * e if line_p > 0 else line_p / e
        j = K.sub[k]
        if K.is_batt[k]:
            i = batt_current_for_power(K.B, j, p_dev)
            volt, pw, stored = batt_advance(K.B, j, dt_s, i)
        else:
            i = cap_current_for_power(K.C, j, dt_s, p_dev)
            volt, pw, stored = cap_advance(K.C, j, dt_s, i)
        s_ch += max(pp, 0.0)
        s_dis += max(-pp, 0.0)
        s_loss += line_p * dt_s - stored
        s_st += stored
        s_abs += max(pre[k], 0.0)
        s_off += max(-pre[k], 0.0)
        K.dev_j[0, k] += max(pp, 0.0) * dt_s
        K.dev_j[1, k] += max(-pp, 0.0) * dt_s
        K.dev_j[2, k] += stored / dt_s * dt_s
        last[S_VOLT, k] = volt
        last[S_CUR, k] = i
        last[S_POW, k] = pw
        last[S_LINE_P, k] = line_p
        conn = active[k]
        lv = 0.0
        mode = 0
        if has_conv:
            conn = conn and (conv_conn[k] or offline[k])
            lv = conv_v[k]
            mode = conv_mode[k]
        if pre[k] > 0:
            mode = 1
        elif pre[k] < 0:
            mode = -1
        last[S_LINE_V, k] = lv
        last[S_CONN, k] = 1.0 if conn else 0.0
        last[S_MODE, k] = mode
    led = K.led
    led[LED_CHARGE] += s_ch * dt_s
    led[LED_DISCHARGE] += s_dis * dt_s
    led[LED_LOSSES] += s_loss
    led[LED_STORED] += s_st
    led[LED_ABSORBED] += s_abs * dt_s
    led[LED_OFFLINE] += s_off * dt_s
    bank_soc_all(K, last[S_SOC])
    tp_push(K.tp_buf, K.tp_cnt, K.tp_thr, K.tp_last, last[S_SOC])


@njit(cache=True, error_model="numpy")
def bank_rest(K, dt_s, ticks, rest_step_s):  # pragma: no cover - compiled
    """``ticks`` steps of ``dt_s`` [s] with every converter idle: batteries self-discharge through R_p by the step
    law at zero current in steps of up to ``rest_step_s``, supercapacitors exactly over the whole time; booked as
    storage losses."""
    n = K.is_batt.shape[0]
    per = max(1, int(rest_step_s // dt_s))
    tot = 0.0
    for k in range(n):
        j = K.sub[k]
        stored = 0.0
        if K.is_batt[k]:
            if np.isfinite(K.B.r_p[j]):
                left = ticks
                while left > 0:
                    m = min(per, left)
                    stored += batt_advance(K.B, j, dt_s * m, 0.0)[2]
                    left -= m
        elif np.isfinite(K.C.r_l[j]):
            stored += cap_advance(K.C, j, dt_s * ticks, 0.0)[2]
        K.dev_j[2, k] += stored
        tot += stored
    K.led[LED_LOSSES] += -tot
    K.led[LED_STORED] += tot
    soc = np.empty(n)
    bank_soc_all(K, soc)
    tp_push(K.tp_buf, K.tp_cnt, K.tp_thr, K.tp_last, soc)

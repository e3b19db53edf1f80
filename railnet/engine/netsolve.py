"""The step's network solve in compiled form, one implementation for every run: storage plan (on-board exchange,
converter ports), the network's snapshot solve with the trains and the converters, and the voltage limiter's
first-order filter (Eq 3.12) with the re-solve of the trains it lags behind.

:meth:`railnet.engine.supply.NetworkSupply.solve` (the Python step) and :func:`railnet.engine.stretch.run_stretch`
(the compiled multi-step loop) both call :func:`supply_solve`; the storage devices then take the solve's converter
powers with :func:`railnet.power.storage_laws.bank_advance`. Only the rail-potential model (scipy's sparse LU,
railnet.power.rail) runs after it in Python.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railnet.engine.placement import Placement, place
from railnet.power.laws import locate
from railnet.power.limiter import filter_step
from railnet.power.nodal import solve_core
from railnet.power.storage_laws import bank_prepare, bank_rest


class NetArrays(NamedTuple):
    """The packed network of a :class:`railnet.power.solver.PowerNetwork` (what ``solve_core`` takes), the
    track index of every train, and empty voltage-limit, injection and converter arrays.

    ``track_index`` is the very array ``NetworkSupply.track_index`` (int64, one per train): the one place a train
    is mapped to its contact line, read by both the Python and the compiled step; so is ``port_s``, each train's
    port parameter in its last solve (Newton's start for it, written by every solve). ``pl``: trains that change
    contact line along an itinerary (a station area), placed by :func:`railnet.engine.placement.place`."""

    seg_f: np.ndarray
    seg_i: np.ndarray
    sub_f: np.ndarray
    sub_node: np.ndarray
    fe_a: np.ndarray
    fe_b: np.ndarray
    fe_g: np.ndarray
    fix_order: np.ndarray
    fix_pos: np.ndarray
    b: np.ndarray
    opt_f: np.ndarray
    track_index: np.ndarray
    vmax: np.ndarray
    inj: np.ndarray
    ci: np.ndarray
    cf: np.ndarray
    pl: Placement
    port_s: np.ndarray


class SubOut(NamedTuple):
    """Substation results of the step's last solve: busbar voltage [V], current [A], power [W], conducting."""

    voltage_v: np.ndarray
    current_a: np.ndarray
    power_w: np.ndarray
    conducting: np.ndarray


class StoragePlan(NamedTuple):
    """A solve's storage arrays (one per device unless said): ``ob_dev`` the on-board device of each train (-1:
    none; per train), ``dev_load`` the load carrying each on-board device; the converter ports ``ci``/``cf``
    (railnet.power.nodal.solve_core's layout); ``pre`` on-board line-side exchange before the solve [W],
    ``offline``, ``active`` (railnet.power.storage_laws.bank_prepare); ``onboard_w`` per train, what it exchanged
    with its on-board device rather than the line [W]; the solve's converter results: line-side voltage [V],
    current [A], power [W] (+ absorbed), connected, mode."""

    ob_dev: np.ndarray
    dev_load: np.ndarray
    ci: np.ndarray
    cf: np.ndarray
    pre: np.ndarray
    offline: np.ndarray
    active: np.ndarray
    onboard_w: np.ndarray
    conv_v: np.ndarray
    conv_i: np.ndarray
    conv_p: np.ndarray
    conv_conn: np.ndarray
    conv_mode: np.ndarray


class Limiter(NamedTuple):
    """The on-board voltage limiter's first-order filter (Eq 3.12): time constant [s] (0: instantaneous clamp),
    gain K, each train's filtered returned power [W] (state)."""

    tau_s: float
    gain: float
    filtered_w: np.ndarray


def storage_plan(n_trains: int, n_dev: int, ob_dev: np.ndarray | None = None) -> StoragePlan:
    """Scratch and result arrays of a bank of ``n_dev`` devices for ``n_trains`` trains."""
    f, b = np.zeros(n_dev), np.zeros(n_dev, dtype=bool)
    return StoragePlan(np.full(n_trains, -1, np.int64) if ob_dev is None else ob_dev, np.full(n_dev, -1, np.int64),
                       np.zeros((2, n_dev), np.int64), np.zeros((6, n_dev)), f.copy(), b.copy(), b.copy(),
                       np.zeros(n_trains), f.copy(), f.copy(), f.copy(), b.copy(), np.zeros(n_dev, np.int64))


@njit(cache=True, error_model="numpy")
def _core(na, V, ti, x, p, ci, cf, s0):  # pragma: no cover - compiled
    return solve_core(na.seg_f, na.seg_i, na.sub_f, na.sub_node, na.fe_a, na.fe_b, na.fe_g, na.fix_order,
                      na.fix_pos, na.b, na.opt_f, V, ti, x, p, na.vmax, na.inj, ci, cf, s0)


@njit(cache=True, error_model="numpy")
def supply_solve(na, V, on_net, head, power, speed, direction, dt, out, sub, K, sp, lim
                 ):  # pragma: no cover - compiled
    """:meth:`railnet.engine.supply.NetworkSupply.solve`: the trains in ``on_net`` at chainage ``head`` [m]
    (placed on the network by ``na.pl``) drawing ``power`` [W] at ``speed`` [m/s] in ``direction``; the storage
    bank ``K`` (railnet.power.storage_laws; None without devices: numba then prunes the storage code from that
    specialisation) planned into ``sp``; the limiter ``lim``. Per-train
    results into ``out`` (a TrainSupply; zeros and NaN voltage off the network), substations into ``sub``,
    converters into ``sp``. Returns (new warm start, source, grid return, substation losses, line losses [W],
    converged, curtailed, storage charge, storage discharge [W])."""
    n = on_net.shape[0]
    m = 0
    for i in range(n):
        m += on_net[i]
    idx = np.empty(m, np.int64)
    m = 0
    for i in range(n):
        if on_net[i]:
            idx[m] = i
            m += 1
    ti = np.empty(m, np.int64)
    x = np.empty(m)
    p = np.empty(m)
    s0 = np.empty(m)
    for k in range(m):
        i = idx[k]
        ti[k], x[k] = place(na.pl, na.track_index, i, head[i])
        p[k] = power[i]
        s0[k] = na.port_s[i]
    ci, cf = na.ci, na.cf
    for i in range(n):
        sp.onboard_w[i] = 0.0
    if K is not None:
        nd = K.is_batt.shape[0]
        v = np.empty(m)
        d = np.empty(m)
        for k in range(m):
            v[k] = speed[idx[k]]
            d[k] = direction[idx[k]]
        for q in range(nd):
            sp.dev_load[q] = -1
        for k in range(m):
            q = sp.ob_dev[idx[k]]
            if q >= 0:
                sp.dev_load[q] = k
        ok = locate(na.seg_f, na.seg_i, na.opt_f, ti, x)[2]
        p0 = p.copy()
        bank_prepare(K, dt, ti, x, p, v, d, sp.dev_load, ok, sp.ci, sp.cf, sp.pre, sp.offline, sp.active)
        for k in range(m):
            sp.onboard_w[idx[k]] = p0[k] - p[k]
        ci, cf = sp.ci, sp.cf
    fb, ib, Vn = _core(na, V, ti, x, p, ci, cf, s0)
    for i in range(n):
        out.accepted_w[i] = 0.0
        out.rheostat_w[i] = 0.0
        out.curtailed_w[i] = 0.0
        out.voltage_v[i] = np.nan
        out.current_a[i] = 0.0
    for k in range(m):
        i = idx[k]
        out.accepted_w[i] = fb[2 * m + k]
        out.rheostat_w[i] = fb[3 * m + k]
        out.curtailed_w[i] = fb[4 * m + k]
    ns = na.sub_node.shape[0]
    ncv = ci.shape[1]
    f = 5 * m + 3 * ns + 3 * ncv  # the network totals, then each load's port parameter
    if lim.tau_s > 0.0:
        # Eq 3.12: the returned power follows the clamp's target through K / (1 + tau s); a filter that lags
        # behind the accepted power sends the difference to the rheostat (it never returns more than accepted)
        y = lim.filtered_w
        for i in range(n):
            yi = filter_step(y[i], max(-out.accepted_w[i], 0.0), dt, lim.tau_s, lim.gain)
            y[i] = yi if on_net[i] else 0.0
        lag = False
        for k in range(m):
            i = idx[k]
            target = max(-out.accepted_w[i], 0.0)
            if ib[m + k] != 0 and y[i] < target:
                lag = True
                out.rheostat_w[i] = out.rheostat_w[i] + target - y[i]
                out.accepted_w[i] = -y[i]
        if lag:
            p2 = np.empty(m)
            s2 = np.empty(m)
            for k in range(m):
                p2[k] = out.accepted_w[idx[k]]
                s2[k] = fb[f + 7 + k]
            fb, ib, Vn = _core(na, Vn, ti, x, p2, ci, cf, s2)
            for k in range(m):
                out.accepted_w[idx[k]] = fb[2 * m + k]
    for k in range(m):
        i = idx[k]
        out.voltage_v[i] = fb[k]
        out.current_a[i] = fb[m + k]
    o = 5 * m
    for k in range(ns):
        sub.voltage_v[k] = fb[o + k]
        sub.current_a[k] = fb[o + ns + k]
        sub.power_w[k] = fb[o + 2 * ns + k]
        sub.conducting[k] = ib[2 * m + k] != 0
    q = o + 3 * ns
    s_ch = 0.0
    s_dis = 0.0
    if K is not None:
        for k in range(ncv):
            sp.conv_v[k] = fb[q + k]
            sp.conv_i[k] = fb[q + ncv + k]
            c = fb[q + 2 * ncv + k]
            sp.conv_p[k] = c
            sp.conv_conn[k] = ib[2 * m + 2 * ns + k] != 0
            sp.conv_mode[k] = ib[2 * m + 2 * ns + ncv + k]
            s_ch += max(c, 0.0)
            s_dis += max(-c, 0.0)
    for i in range(n):
        na.port_s[i] = np.nan
    for k in range(m):
        na.port_s[idx[k]] = fb[f + 7 + k]
    return Vn, fb[f], fb[f + 1], fb[f + 2], fb[f + 3], fb[f + 4] != 0.0, fb[f + 5] < 1.0, s_ch, s_dis


@njit(cache=True, error_model="numpy")
def idle_rest(na, V, K, sp, dt, ticks, rest_step_s):  # pragma: no cover - compiled
    """:meth:`railnet.power.storage.StorageBank.rest`: ``ticks`` steps with no train on the network. False,
    changing nothing, when a converter would exchange power with the unloaded line (the steps then need solving);
    else the devices self-discharge (:func:`railnet.power.storage_laws.bank_rest`)."""
    nd = K.is_batt.shape[0]
    if ticks <= 0 or nd == 0:
        return True
    e0 = np.empty(0)
    i0 = np.empty(0, np.int64)
    b0 = np.empty(0, np.bool_)
    for q in range(nd):
        sp.dev_load[q] = -1  # no train running: on-board devices idle
    bank_prepare(K, dt, i0, e0, e0.copy(), e0, e0, sp.dev_load, b0, sp.ci, sp.cf, sp.pre, sp.offline, sp.active)
    fb, ib, Vn = _core(na, V.copy(), i0, e0, e0, sp.ci, sp.cf, e0)
    ns = na.sub_node.shape[0]
    q = 3 * ns + 2 * nd
    for k in range(nd):
        if abs(fb[q + k]) > 0.0:
            return False
    bank_rest(K, dt, ticks, rest_step_s)
    return True

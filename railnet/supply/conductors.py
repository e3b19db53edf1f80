"""Contact-line conductor loading: the current in every contact-line segment per step, reconstructed from what
the run recorded, and its RMS over 5, 15 and 60 min windows against the conductor's ratings.

Reconstruction: the network is linear between its sources, so with the substations' busbar currents, the
storage devices' line currents and the trains' pantograph currents known per step, the conductors' currents
follow from one solve of the conductors' Laplacian per step (all steps at once). A train at fraction a of a
segment a-b draws its current I as (1-a) I at a and a I at b (exact: Kron reduction of its node); the current at
the segment's ends is the reduced segment current plus those parts. A segment's current in a step is the larger
of its two end currents (the highest along it while the trains on it all draw or all regenerate).

Allowed RMS over a window T: the short-time rating for T <= its duration, the continuous rating for T >= 1 h, and
between them sqrt(Ic^2 + (Ist^2 - Ic^2) Tst / T) (the extra heating a short-time rating allows, spread over T).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu

from railnet.supply.nodal import Net
from railnet.supply.series import window_steps

WINDOWS_S = {"5min": 300.0, "15min": 900.0, "60min": 3600.0}
CONTINUOUS_FROM_S = 3600.0


def allowed_rms_a(window_s: float, continuous_a: float, short_time_a: float, short_time_s: float) -> float:
    """The RMS current a conductor may carry over a window [A] (module doc)."""
    if window_s <= short_time_s:
        return short_time_a
    if window_s >= CONTINUOUS_FROM_S:
        return continuous_a
    return float(np.sqrt(continuous_a**2 + (short_time_a**2 - continuous_a**2) * short_time_s / window_s))


def _grounded(net: Net) -> sp.csc_matrix:
    """The conductors' Laplacian with each connected part tied to ground at one of its substations (1 S): the
    injections of a part balance, so the tie carries only their rounding."""
    L = sp.csc_matrix(net.L)
    _, comp = connected_components(sp.csr_matrix(np.abs(net.L) > 0), directed=False)
    ties = np.zeros(net.n)
    done: set[int] = set()
    for node in net.m.sub_node:
        if node >= 0 and comp[node] not in done:
            done.add(int(comp[node]))
            ties[node] = 1.0
    for c in set(comp.tolist()) - done:  # a part without a substation (nothing flows there)
        ties[int(np.flatnonzero(comp == c)[0])] = 1.0
    return (L + sp.diags(ties)).tocsc()


BLOCK_STEPS = 4096  # steps solved at once: memory follows the block, not the run (a day is 60,000 steps)


def segment_currents(net: Net, t0: float, steps: int, dt_s: float, subs: pd.DataFrame, trains: pd.DataFrame,
                     storage: pd.DataFrame | None = None,
                     device_site: Mapping[str, str] | None = None) -> tuple[np.ndarray, float]:
    """Current per contact-line segment and step [A] (segments x steps, the larger end), and the largest
    injection imbalance of a step [A] (the recorded currents' KCL residue). Solved in blocks of BLOCK_STEPS."""
    m = net.m
    k_of = lambda t: np.rint((np.asarray(t, dtype=float) - t0) / dt_s).astype(np.int64)  # noqa: E731
    sub_index = {s: i for i, s in enumerate(m.sub_ids)}
    # injections as (node, step, current) triples: substations, storage, and the trains' shares at segment ends
    nodes: list[np.ndarray] = []
    ks: list[np.ndarray] = []
    cur: list[np.ndarray] = []
    if len(subs):
        si = subs["id"].astype(str).map(sub_index).to_numpy()
        ok = ~pd.isna(si)
        node = m.sub_node[si[ok].astype(np.int64)]
        good = node >= 0
        nodes.append(node[good])
        ks.append(k_of(subs["t_s"].to_numpy()[ok])[good])
        cur.append(np.nan_to_num(subs["current_a"].to_numpy(dtype=float)[ok])[good])
    if storage is not None and len(storage) and device_site and "line_power_w" in storage and len(subs):
        vbus = pd.Series(subs["voltage_v"].to_numpy(dtype=float),
                         index=pd.MultiIndex.from_arrays([subs["id"].astype(str), k_of(subs["t_s"])]))
        for dev, g in storage.groupby(storage["id"].astype(str)):
            site = device_site.get(dev)
            if site not in sub_index or m.sub_node[sub_index[site]] < 0:
                continue
            kk = k_of(g["t_s"])
            v = vbus.reindex(pd.MultiIndex.from_arrays([np.full(len(kk), site), kk])).to_numpy()
            pw = g["line_power_w"].to_numpy(dtype=float)
            ok = np.isfinite(v) & (v > 0) & np.isfinite(pw)
            nodes.append(np.full(int(ok.sum()), m.sub_node[sub_index[site]]))
            ks.append(kk[ok])
            cur.append(-pw[ok] / v[ok])
    nseg = len(m.seg_x0)
    tr_seg, tr_k, tr_a, tr_i = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros(0))
    if len(trains) and "pantograph_current_a" in trains:
        tr_ix = {t: i for i, t in enumerate(m.track_ids)}
        ti = trains["track"].astype(str).map(tr_ix).to_numpy()
        x = trains["position_m"].to_numpy(dtype=float)
        ic = np.nan_to_num(trains["pantograph_current_a"].to_numpy(dtype=float))
        k = k_of(trains["t_s"].to_numpy())
        live = net.seg_live()
        parts = []
        for t_name, t_i in tr_ix.items():
            segs = net.track_segments(t_name)
            if not len(segs):
                continue
            sel = np.flatnonzero((ti == t_i) & (ic != 0.0) & (k >= 0) & (k < steps))
            j = np.searchsorted(m.seg_x0[segs], x[sel], side="right") - 1
            inside = j >= 0
            sg = segs[np.where(inside, j, 0)]
            inside &= (x[sel] <= m.seg_x1[sg] + 1e-6) & live[sg]
            sel, sg = sel[inside], sg[inside]
            a = np.clip((x[sel] - m.seg_x0[sg]) / (m.seg_x1[sg] - m.seg_x0[sg]), 0.0, 1.0)
            parts.append((sg, k[sel], a, ic[sel]))
        if parts:
            tr_seg, tr_k, tr_a, tr_i = (np.concatenate(z) for z in zip(*parts, strict=True))
        nodes += [m.seg_a[tr_seg], m.seg_b[tr_seg]]
        ks += [tr_k, tr_k]
        cur += [-(1.0 - tr_a) * tr_i, -tr_a * tr_i]
    node_all = np.concatenate(nodes) if nodes else np.zeros(0, np.int64)
    k_all = np.concatenate(ks) if ks else np.zeros(0, np.int64)
    c_all = np.concatenate(cur) if cur else np.zeros(0)
    keep = (k_all >= 0) & (k_all < steps)
    node_all, k_all, c_all = node_all[keep], k_all[keep], c_all[keep]
    lu = splu(_grounded(net)) if steps else None
    live = net.seg_live()
    a_n, b_n, g_l = m.seg_a[live], m.seg_b[live], net.seg_g[live][:, None]
    out = np.zeros((nseg, steps))
    imbalance = 0.0
    o_inj, o_tr = np.argsort(k_all, kind="stable"), np.argsort(tr_k, kind="stable")
    k_inj, k_tr = k_all[o_inj], tr_k[o_tr]
    for lo in range(0, steps, BLOCK_STEPS):
        hi = min(lo + BLOCK_STEPS, steps)
        n = hi - lo
        r0, r1 = np.searchsorted(k_inj, [lo, hi])
        sel = o_inj[r0:r1]
        inj = np.zeros((net.n, n))
        np.add.at(inj, (node_all[sel], k_all[sel] - lo), c_all[sel])
        imbalance = max(imbalance, float(np.abs(inj.sum(axis=0)).max()))
        V = lu.solve(inj)
        q0, q1 = np.searchsorted(k_tr, [lo, hi])
        ts = o_tr[q0:q1]
        part_a = np.zeros((nseg, n))  # (1 - a) I and a I of the trains on each segment
        part_b = np.zeros((nseg, n))
        np.add.at(part_a, (tr_seg[ts], tr_k[ts] - lo), (1.0 - tr_a[ts]) * tr_i[ts])
        np.add.at(part_b, (tr_seg[ts], tr_k[ts] - lo), tr_a[ts] * tr_i[ts])
        ie = (V[a_n] - V[b_n]) * g_l
        out[live, lo:hi] = np.maximum(np.abs(ie + part_a[live]), np.abs(ie - part_b[live]))
    return out, imbalance


def feeder_load_currents(net: Net, seg_i: np.ndarray) -> dict[tuple[str, str, int], float]:
    """Largest current each substation fed into each adjacent segment [A]: (substation id, track, +1 up / -1
    down) -> A (the segment current next to the feeding point)."""
    out = {}
    for f in net.feeds:
        sid = net.m.sub_ids[f.sub]
        for side, s in ((1, f.up), (-1, f.down)):
            if s >= 0:
                out[(sid, f.track, side)] = float(seg_i[s].max()) if seg_i.shape[1] else 0.0
    return out


def conductor_loading(net: Net, seg_i: np.ndarray, dt_s: float, ratings: Any) -> dict[str, Any]:
    """Per segment its largest RMS current over each window [A], the allowed RMS where the segment's conductor
    is rated, and the loading (RMS / allowed); ``overloaded`` lists the segments above 1."""
    m = net.m
    steps = seg_i.shape[1]
    rows = []
    for s in np.flatnonzero(net.seg_live()):
        track = m.track_ids[int(m.seg_track[s])]
        x0, x1 = float(m.seg_x0[s]) / 1e3, float(m.seg_x1[s]) / 1e3
        c = np.concatenate(([0.0], np.cumsum(seg_i[s] ** 2)))
        row: dict[str, Any] = {"track": track, "from_km": x0, "to_km": x1, "peak_a": float(seg_i[s].max()) if
                               steps else 0.0, "rms_a": {}, "allowed_a": {}, "loading": {}}
        ctype = ratings.conductor_at(track, 0.5 * (x0 + x1)) if ratings is not None else None
        rt = ratings.conductor_types[ctype] if ctype is not None else None
        row["type"] = ctype
        for name, w in WINDOWS_S.items():
            n = window_steps(w, dt_s, steps)
            rms = float(np.sqrt(max(((c[n:] - c[:-n]) / n).max(), 0.0))) if steps else 0.0
            row["rms_a"][name] = rms
            if rt is not None:
                allow = allowed_rms_a(w, rt.continuous_a, rt.short_time_a, rt.short_time_s)
                row["allowed_a"][name] = allow
                row["loading"][name] = rms / allow
        row["max_loading"] = max(row["loading"].values()) if row["loading"] else None
        rows.append(row)
    over = [f"track {r['track']} km {r['from_km']:.2f}-{r['to_km']:.2f}" for r in rows
            if r["max_loading"] is not None and r["max_loading"] > 1.0]
    rated = [r["max_loading"] for r in rows if r["max_loading"] is not None]
    return {"windows_s": dict(WINDOWS_S), "segments": rows, "overloaded": over,
            "max_loading": max(rated) if rated else None, "rated_segments": len(rated)}

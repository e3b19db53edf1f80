"""DC short-circuit discrimination along each feeding section (the classic check of a DC supply design).

A feeding section is a track's contact line between two consecutive feeding points (substations) or between a
feeding point and an open end. Each substation feeds each track through one feeder breaker per direction. For
faults along the section (``points_per_segment`` points on every segment), the current each end's breaker sees
is computed with both ends feeding and with the substation at the other end out, from the line's nodal model:
the substations are their no-load voltage behind their internal resistance (every rectifier conducts in a
fault), the fault a resistance ``fault_resistance_ohm`` to the return. A breaker protects its section when its
smallest fault current, with the neighbour out, is above its setting (it trips) and above the highest load
current recorded (a far-end fault can be told from a train); with both ends feeding, a breaker that sees less
than its setting trips only after the other end has (``sequential``).

Fault on segment a-b at fraction f (resistances r1 = f r, r2 = (1 - f) r): with the network without the segment
described by its open-circuit voltages V' and impedance matrix Z' = inv(G'), the currents i_a, i_b from a and b
into the fault solve [[r1 + Zaa + Rf, Zab + Rf], [Zba + Rf, r2 + Zbb + Rf]] [i_a, i_b] = [V'a, V'b], and every
node voltage is V' - Z'[:, a] i_a - Z'[:, b] i_b.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from railnet.supply.nodal import FeedPoint, Net

POINTS_PER_SEGMENT = 20
SHUNT_S = 1e-9  # ties floating parts (a stub cut by the faulted segment) to the return, numerically only


def sections(net: Net) -> list[dict[str, Any]]:
    """Feeding sections per track: ``track``, ``segments`` (indices), ``from_km``, ``to_km`` and the feed points
    at its lower (``low``) and upper (``high``) end (FeedPoint or None: an open end)."""
    m = net.m
    out = []
    for track in m.track_ids:
        up = {f.up: f for f in net.feeds if f.track == track and f.up >= 0}
        dn = {f.down: f for f in net.feeds if f.track == track and f.down >= 0}
        cur: list[int] = []
        for s in net.track_segments(track).tolist():
            if cur and (s in up or cur[-1] in dn or m.seg_a[s] != m.seg_b[cur[-1]]):  # a feeding point, a break
                out.append(_section(net, track, cur, up.get(cur[0]), dn.get(cur[-1])))
                cur = []
            cur.append(s)
        if cur:
            out.append(_section(net, track, cur, up.get(cur[0]), dn.get(cur[-1])))
    return [s for s in out if s["low"] is not None or s["high"] is not None]


def _section(net: Net, track: str, segs: list[int], low: FeedPoint | None, high: FeedPoint | None) -> dict:
    m = net.m
    return {"track": track, "segments": list(segs), "from_km": float(m.seg_x0[segs[0]]) / 1e3,
            "to_km": float(m.seg_x1[segs[-1]]) / 1e3, "low": low, "high": high}


def _case(net: Net, out_subs: set[int]) -> tuple[np.ndarray, np.ndarray]:
    """(G, J) with the substations ``out_subs`` (indices) out of service."""
    m = net.m
    G = net.L.copy()
    J = np.zeros(net.n)
    for i, node in enumerate(m.sub_node):
        if node >= 0 and i not in out_subs:
            G[node, node] += 1.0 / m.sub_r_ohm[i]
            J[node] += m.sub_emf_v[i] / m.sub_r_ohm[i]
    return G, J


def feeder_currents(net: Net, G: np.ndarray, J: np.ndarray, seg: int, frac: np.ndarray, rf_ohm: float,
                    feeders: list[tuple[FeedPoint, int]]) -> tuple[np.ndarray, np.ndarray]:
    """Faults at fractions ``frac`` of segment ``seg``: the total fault current [A] and the current of each
    feeder in ``feeders`` ((feed point, +1 up / -1 down) -> rows) [A], positive out of the feeding node."""
    m = net.m
    a, b, g = int(m.seg_a[seg]), int(m.seg_b[seg]), float(net.seg_g[seg])
    Gp = G.copy()
    Gp[a, a] -= g
    Gp[b, b] -= g
    Gp[a, b] += g
    Gp[b, a] += g
    Z = np.linalg.inv(Gp + SHUNT_S * np.eye(net.n))
    Vp = Z @ J
    r = 1.0 / g
    f = np.clip(frac, 1e-6, 1.0 - 1e-6)
    r1, r2 = f * r, (1.0 - f) * r
    A11, A12 = r1 + Z[a, a] + rf_ohm, Z[a, b] + rf_ohm
    A21, A22 = Z[b, a] + rf_ohm, r2 + Z[b, b] + rf_ohm
    det = A11 * A22 - A12 * A21
    ia = (Vp[a] * A22 - A12 * Vp[b]) / det
    ib = (A11 * Vp[b] - A21 * Vp[a]) / det
    V = Vp[:, None] - np.outer(Z[:, a], ia) - np.outer(Z[:, b], ib)
    rows = []
    for fp, side in feeders:
        s = fp.up if side > 0 else fp.down
        if s == seg:
            rows.append(ia if side > 0 else ib)
        elif s >= 0:
            sa, sb = int(m.seg_a[s]), int(m.seg_b[s])
            d = (V[sa] - V[sb]) * net.seg_g[s]
            rows.append(d if side > 0 else -d)
        else:
            rows.append(np.zeros(len(f)))
    return ia + ib, np.array(rows)


def _sweep(net: Net, sec: dict, out_subs: set[int], rf_ohm: float, feeders: list[tuple[FeedPoint, int]],
           n_pts: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fault positions [km], total fault currents [A] and feeder currents (feeders x points) [A] along a section."""
    G, J = _case(net, out_subs)
    m = net.m
    frac = np.linspace(0.0, 1.0, n_pts + 1)
    km, tot, fc = [], [], []
    for s in sec["segments"]:
        i_f, i_b = feeder_currents(net, G, J, s, frac, rf_ohm, feeders)
        km.append((m.seg_x0[s] + frac * (m.seg_x1[s] - m.seg_x0[s])) / 1e3)
        tot.append(i_f)
        fc.append(i_b)
    return np.concatenate(km), np.concatenate(tot), np.concatenate(fc, axis=1)


def discrimination(net: Net, ratings: Any, load_a: dict[tuple[str, str, int], float], max_train_a: dict[str, float],
                   n_pts: int = POINTS_PER_SEGMENT) -> dict[str, Any]:
    """The check of every feeding section (module doc): per section its breakers' smallest fault currents with
    both ends feeding and with the neighbour out, against setting and load; ``failing`` names the sections
    where a breaker does not trip or cannot tell a fault from a train."""
    m = net.m
    rf = float(ratings.fault_resistance_ohm) if ratings is not None else 0.0
    rows, failing = [], []
    for sec in sections(net):
        ends = [(sec["low"], 1), (sec["high"], -1)]
        feeders = [(fp, side) for fp, side in ends if fp is not None]
        label = (f"track {sec['track']} km {sec['from_km']:.2f}-{sec['to_km']:.2f} ("
                 + "-".join(m.sub_ids[fp.sub] if fp is not None else "open end" for fp, _ in ends) + ")")
        km, tot, fc = _sweep(net, sec, set(), rf, feeders, n_pts)
        brs = []
        reasons = []
        for j, (fp, side) in enumerate(feeders):
            sid = m.sub_ids[fp.sub]
            other = [o for o, _ in feeders if o is not fp]
            if other:
                km2, _, fc2 = _sweep(net, sec, {other[0].sub}, rf, feeders, n_pts)
                nout = fc2[j]
            else:
                km2, nout = km, fc[j]
            setting = ratings.breaker_setting_a(sid, sec["track"]) if ratings is not None else None
            load = max(load_a.get((sid, sec["track"], side), 0.0), max_train_a.get(sec["track"], 0.0))
            i_both, i_nout = int(np.argmin(fc[j])), int(np.argmin(nout))
            b = {"substation": sid, "direction": "up" if side > 0 else "down", "setting_a": setting,
                 "max_load_a": load, "min_fault_a_both_ends": float(fc[j][i_both]),
                 "at_km_both_ends": float(km[i_both]), "min_fault_a_neighbour_out": float(nout[i_nout]),
                 "at_km_neighbour_out": float(km2[i_nout])}
            b["discriminates"] = bool(b["min_fault_a_neighbour_out"] > load)
            if setting is not None:
                b["trips_neighbour_out"] = bool(b["min_fault_a_neighbour_out"] >= setting)
                b["sequential"] = bool(b["min_fault_a_both_ends"] < setting)
                b["above_load"] = bool(setting > load)
                if not b["trips_neighbour_out"]:
                    reasons.append(f"{sid} breaker ({b['direction']}) does not trip for a fault at km "
                                   f"{b['at_km_neighbour_out']:.2f} with the neighbour out: "
                                   f"{b['min_fault_a_neighbour_out']:.0f} A < setting {setting:.0f} A")
            if not b["discriminates"]:
                reasons.append(f"{sid} breaker ({b['direction']}): the smallest fault current "
                               f"{b['min_fault_a_neighbour_out']:.0f} A (km {b['at_km_neighbour_out']:.2f}, "
                               f"neighbour out) is not above the highest load current {load:.0f} A")
            brs.append(b)
        row = {"section": label, "track": sec["track"], "from_km": sec["from_km"], "to_km": sec["to_km"],
               "min_fault_a": float(tot.min()), "min_fault_at_km": float(km[int(np.argmin(tot))]),
               "breakers": brs, "ok": not reasons, "reasons": reasons}
        rows.append(row)
        if reasons:
            failing.append(label)
    return {"fault_resistance_ohm": rf, "sections": rows, "failing": failing,
            "max_train_current_a": max(max_train_a.values(), default=0.0)}


def setting_warnings(ratings: Any, max_train: dict[str, tuple[float, str, float]]) -> list[str]:
    """A breaker set below the largest train current recorded on its track(s): a warning naming the field
    (``max_train``: track -> (current [A], train id, t [s]))."""
    out = []
    for i, b in enumerate(ratings.breakers if ratings is not None else []):
        for track, (cur, tid, t) in sorted(max_train.items()):
            if (b.track is None or b.track == track) and b.setting_a < cur:
                out.append(f"electrical.ratings.breakers[{i}].setting_a: warning: {b.setting_a:.0f} A is below the "
                           f"largest train current recorded on track {track}, {cur:.0f} A (train {tid} at t = "
                           f"{t:.0f} s): the breaker would trip on a train")
    return out

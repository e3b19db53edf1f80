"""Rail potential: the running rails as a resistive ladder with leakage to earth, solved after the network solve.

Where the topology gives a rail resistance (``electrical.rail_ohm_per_km`` or a track's override), the return
circuit is modelled on its own (the power solve keeps using the loop resistance, contact line + rail):

- the running rails of each track (over its electrified extent) are a uniform line with series resistance
  ``rail_ohm_per_km`` and leakage conductance to earth ``rail_earth_siemens_per_km`` (per km of track; absent = 0,
  a perfectly insulated track), represented *exactly* between fixed points by the line's two-port
  (series ``1 / (r sinh(gL)/g)``, shunt ``2 g' sinh^2(gL/2)/g^2 / (sinh(gL)/g)`` at each end, g = sqrt(r g'));
- the rails are cross-bonded (solid bonds) where the installation bonds tracks: at paralleling posts, at switches,
  and at substations (each substation's negative busbar is bonded to the rails of every track it feeds);
- each negative busbar is earthed through ``negative_earth_ohm`` (absent: floating; 0: solidly earthed, 1 GS);
- each train returns its pantograph current into the rails at its position, each substation draws its current
  out of the rails at its negative busbar, storage converters return theirs where they sit.

The fixed rail network (fixed points, bonds, busbar earthing) is a scipy.sparse nodal matrix factorised once
(splu). A train inside a ladder segment is a current source: it injects the exact short-circuit currents
``I sinh(g(L-x))/sinh(gL)`` and ``I sinh(gx)/sinh(gL)`` into the segment ends, and its own potential adds the
segment's grounded-ends Green's function ``r shc(x<) shc(L - x>) / shc(L)`` (``shc(x) = sinh(g x)/g``) over the
sources on that segment; with zero leakage these are the linear split (L-x)/L, x/L and ``r x (L-x)/L``.
Potentials are relative to remote earth [V]. When nothing connects the rails to earth (floating busbars and no
leakage) every negative busbar gets a 1 nS reference leak: the potentials are then relative to the busbars' mean.
Return currents injected at fixed nodes through ``injection_a`` of the solve are not routed into the rails.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

if TYPE_CHECKING:
    from railnet.model.line import Topology
    from railnet.power.views import NetworkStateView as NetworkState  # views: the solver builds RailNetwork
    from railnet.power.views import PowerNetworkView as PowerNetwork

_G_SOLID = 1e9  # a solidly earthed busbar [S]
_G_REF = 1e-9  # reference leak of a floating rail network [S]


def _track_rail(el: object, track: str) -> tuple[float | None, float]:
    """(rail resistance [ohm/m] or None, leakage conductance [S/m]) of a track."""
    o = el.tracks.get(track)  # type: ignore[attr-defined]
    r = o.rail_ohm_per_km if o is not None and o.rail_ohm_per_km is not None else el.rail_ohm_per_km  # type: ignore[attr-defined]
    g = (o.rail_earth_siemens_per_km if o is not None and o.rail_earth_siemens_per_km is not None
         else el.rail_earth_siemens_per_km)  # type: ignore[attr-defined]
    return (None if r is None else r / 1000.0), (0.0 if g is None else g / 1000.0)


def rail_resistance_given(topology: Topology) -> bool:
    """True when the topology gives a rail resistance (globally or for a track): the rail model is built."""
    el = topology.line.electrical
    if el is None:
        return False
    return el.rail_ohm_per_km is not None or any(o.rail_ohm_per_km is not None for o in el.tracks.values())


def shc(gamma: np.ndarray | float, x: np.ndarray | float) -> np.ndarray:
    """sinh(gamma x) / gamma, -> x as gamma -> 0 [m]."""
    gamma = np.asarray(gamma, dtype=float)
    x = np.asarray(x, dtype=float)
    pos = gamma > 0
    safe = np.where(pos, gamma, 1.0)
    return np.where(pos, np.sinh(np.where(pos, gamma * x, 0.0)) / safe, x)


class RailNetwork:
    """The return circuit of a :class:`~railnet.power.solver.PowerNetwork`: fixed rail nodes, factorised once.

    Attributes: ``n`` fixed rail nodes (merged across solid bonds); ``sub_rail_node`` per substation (its negative
    busbar); per track index: sorted fixed points ``xs[t]`` [m], their nodes ``nodes[t]``, ``r[t]`` [ohm/m],
    ``g[t]`` [S/m], ``gamma[t]`` [1/m] (None where the track has no rail resistance).
    """

    def __init__(self, topology: Topology, net: PowerNetwork):
        el = topology.line.electrical
        assert el is not None
        L = topology.line.length_km
        tracks = list(net.track_ids)
        self.track_ids = tracks
        self.simplified = bool(net.options.simplified and net.span_m > 0)
        self.span_start_m, self.span_m = net.span_start_m, net.span_m
        keys: dict[object, int] = {}

        def node(k: object) -> int:
            if k not in keys:
                keys[k] = len(keys)
            return keys[k]

        pts: dict[str, set[float]] = {t: set() for t in tracks}
        par: dict[str, tuple[float | None, float]] = {t: _track_rail(el, t) for t in tracks}
        ext = {t: tuple(round(k * 1000.0, 6) for k in el.extent_km(t, L)) for t in tracks}
        for t in tracks:
            if par[t][0] is not None:
                pts[t].update(ext[t])
        bonds: list[tuple[object, object]] = []

        def at(t: str, km: float) -> tuple[str, float] | None:
            x = round(km * 1000.0, 6)
            if par[t][0] is None or not ext[t][0] - 1e-6 <= x <= ext[t][1] + 1e-6:
                return None
            pts[t].add(x)
            return (t, x)

        sub_keys = []
        for s in el.substations:
            sk = ("neg", s.id)
            node(sk)
            sub_keys.append(sk)
            for t in el.tracks_at(s.tracks, s.km, tracks, L):
                p = at(t, s.km)
                if p is not None:
                    bonds.append((sk, p))
        groups: list[list[str]] = [list(el.tracks_at(p.tracks, p.km, tracks, L)) for p in el.paralleling_posts]
        groups += [list(w.tracks) for w in el.switches]
        kms = [p.km for p in el.paralleling_posts] + [w.km for w in el.switches]
        for trs, km in zip(groups, kms, strict=True):
            here = [q for q in (at(t, km) for t in trs) if q is not None]
            bonds += list(zip(here[:-1], here[1:], strict=False))
        for t in tracks:
            for x in sorted(pts[t]):
                node((t, x))
        # merge solid bonds (union-find), then number the merged nodes
        parent = list(range(len(keys)))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for u, v in bonds:
            a, b = find(keys[u]), find(keys[v])
            if a != b:
                parent[max(a, b)] = min(a, b)
        roots = sorted({find(i) for i in range(len(keys))})
        num = {r_: j for j, r_ in enumerate(roots)}
        idx = {k: num[find(i)] for k, i in keys.items()}
        n = len(roots)
        self.n = n
        self.sub_rail_node = np.array([idx[k] for k in sub_keys], dtype=np.int64)
        rows: list[np.ndarray] = []
        cols: list[np.ndarray] = []
        vals: list[np.ndarray] = []
        self.xs: list[np.ndarray | None] = []
        self.nodes: list[np.ndarray | None] = []
        self.r = np.zeros(len(tracks))
        self.g = np.zeros(len(tracks))
        self.gamma = np.zeros(len(tracks))
        self._seg = []  # per track: (end-node a, end-node b, y_series, y_shunt) of each segment, for leakage figures
        for ti_, t in enumerate(tracks):
            r, g = par[t]
            if r is None or len(pts[t]) < 2:
                self.xs.append(None)
                self.nodes.append(None)
                self._seg.append(None)
                continue
            xs = np.array(sorted(pts[t]))
            nd = np.array([idx[(t, x)] for x in xs], dtype=np.int64)
            gam = float(np.sqrt(r * g))
            self.r[ti_], self.g[ti_], self.gamma[ti_] = r, g, gam
            lg = np.diff(xs)
            a, b = nd[:-1], nd[1:]
            ys = 1.0 / (r * shc(gam, lg))  # series admittance of the exact two-port [S]
            ysh = 2.0 * g * shc(gam, lg / 2.0) ** 2 / shc(gam, lg)  # shunt to earth at each end [S]
            rows += [a, b, a, b, a, b]
            cols += [a, b, b, a, a, b]
            vals += [ys, ys, -ys, -ys, ysh, ysh]
            self.xs.append(xs)
            self.nodes.append(nd)
            self._seg.append((a, b, ys, ysh))
        re = el.negative_earth_ohm
        g_bus = 0.0 if re is None else (_G_SOLID if re == 0 else 1.0 / re)
        diag = np.zeros(n)
        np.add.at(diag, self.sub_rail_node, g_bus)
        leak_total = float(sum(float(s[3].sum()) for s in self._seg if s is not None))
        self.floating = g_bus == 0.0 and leak_total == 0.0
        if self.floating:
            np.add.at(diag, self.sub_rail_node, _G_REF)
        self.g_earth = diag  # lumped conductance of each fixed node to earth [S]
        rows.append(np.arange(n))
        cols.append(np.arange(n))
        vals.append(diag)
        G = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsc()
        self.G = G
        self._lu = splu(G)
        # converters at a fixed node of the positive network: where their return current enters the rails
        self._conv_rail_of_node = np.full(net.n_nodes, -1, dtype=np.int64)
        for k, i in net.m.node_of.items():
            if i < 0:
                continue
            rn = -1
            if k[0] == "substation":
                rn = idx.get(("neg", k[1]), -1)
            elif k[0] == "line" and (k[1], k[2]) in idx:
                rn = idx[(k[1], k[2])]
            if rn >= 0 and (self._conv_rail_of_node[i] < 0 or k[0] == "substation"):
                self._conv_rail_of_node[i] = rn

    @classmethod
    def from_topology(cls, topology: Topology, net: PowerNetwork) -> RailNetwork:
        """The rail network of ``topology`` for ``net`` (call only when :func:`rail_resistance_given`)."""
        return cls(topology, net)

    # ------------------------------------------------------------------ per snapshot
    def _place(self, ti: np.ndarray, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Segment (global id), end nodes and position along the segment [m] of points (track index, chainage).

        Returns (seg key, node a, node b, x from a [m], segment length [m], ok); seg key = track * 2**20 + k.
        """
        m = len(ti)
        key = np.full(m, -1, dtype=np.int64)
        na = np.zeros(m, dtype=np.int64)
        nb = np.zeros(m, dtype=np.int64)
        xa = np.zeros(m)
        ln = np.ones(m)
        ok = np.zeros(m, dtype=bool)
        if self.simplified:
            pos = np.mod(pos - self.span_start_m, self.span_m)
        for t, xs in enumerate(self.xs):
            if xs is None:
                continue
            sel = np.flatnonzero((ti == t) & np.isfinite(pos) & (pos >= xs[0] - 1e-6) & (pos <= xs[-1] + 1e-6))
            if not len(sel):
                continue
            x = np.clip(pos[sel], xs[0], xs[-1])
            k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, len(xs) - 2)
            nd = self.nodes[t]
            assert nd is not None
            key[sel] = t * (1 << 20) + k
            na[sel], nb[sel] = nd[k], nd[k + 1]
            xa[sel] = x - xs[k]
            ln[sel] = xs[k + 1] - xs[k]
            ok[sel] = True
        return key, na, nb, xa, ln, ok  # type: ignore[return-value]

    def potentials(self, ti: np.ndarray, pos: np.ndarray, current_a: np.ndarray, sub_current_a: np.ndarray,
                   conv_node: np.ndarray | None = None, conv_ti: np.ndarray | None = None,
                   conv_pos: np.ndarray | None = None, conv_current_a: np.ndarray | None = None) -> dict:
        """Rail potentials [V] for train return currents ``current_a`` [A] (> 0 into the rails at (ti, pos)),
        substation currents ``sub_current_a`` [A] (drawn out of the rails at the negative busbars) and converter
        line currents (> 0 absorbed from the line, returned to the rails where the converter sits).

        Returns ``train_v`` (per point, NaN off a rail), ``sub_v`` (negative busbars), ``node_v`` (fixed rail nodes),
        ``max_abs_v`` and ``net_earth_a`` (net current from the rails into earth [A], computed from the potentials:
        equal to the net injection by Kirchhoff's law, ~0 when every return current reaches a substation).
        """
        ti = np.asarray(ti, dtype=np.int64)
        pos = np.asarray(pos, dtype=float)
        cur = np.nan_to_num(np.asarray(current_a, dtype=float))
        src_ti, src_pos, src_i = [ti], [pos], [cur]
        rhs = np.zeros(self.n)
        np.add.at(rhs, self.sub_rail_node, -np.asarray(sub_current_a, dtype=float))
        if conv_node is not None and conv_current_a is not None and len(conv_node):
            cn = np.asarray(conv_node, dtype=np.int64)
            ci = np.nan_to_num(np.asarray(conv_current_a, dtype=float))
            fixed = (cn >= 0) & (cn < len(self._conv_rail_of_node))
            rn = np.where(fixed, self._conv_rail_of_node[np.clip(cn, 0, len(self._conv_rail_of_node) - 1)], -1)
            np.add.at(rhs, rn[rn >= 0], ci[rn >= 0])
            if conv_ti is not None and conv_pos is not None:
                line = ~fixed
                src_ti.append(np.where(line, conv_ti, -1))
                src_pos.append(np.asarray(conv_pos, dtype=float))
                src_i.append(np.where(line, ci, 0.0))
        all_ti, all_pos, all_i = np.concatenate(src_ti), np.concatenate(src_pos), np.concatenate(src_i)
        key, na, nb, xa, ln, ok = self._place(all_ti, all_pos)
        tix = np.clip(all_ti, 0, len(self.r) - 1)
        gam, r = self.gamma[tix], self.r[tix]
        sL = shc(gam, ln)
        wa = np.where(ok, shc(gam, ln - xa) / sL, 0.0)
        wb = np.where(ok, shc(gam, xa) / sL, 0.0)
        i_ok = np.where(ok, all_i, 0.0)
        np.add.at(rhs, na, wa * i_ok)
        np.add.at(rhs, nb, wb * i_ok)
        V = self._lu.solve(rhs)
        vp = wa * V[na] + wb * V[nb]
        # sources on the same segment: the grounded-ends Green's function r shc(x<) shc(L - x>) / shc(L)
        on = np.flatnonzero(ok & (i_ok != 0.0))
        pts = np.flatnonzero(ok)
        if len(on) and len(pts):
            same = key[pts][:, None] == key[on][None, :]
            if same.any():
                xl = np.minimum.outer(xa[pts], xa[on])
                xh = np.maximum.outer(xa[pts], xa[on])
                gp, lp = gam[pts][:, None], ln[pts][:, None]
                gf = r[pts][:, None] * shc(gp, xl) * shc(gp, lp - xh) / shc(gp, lp)
                vp[pts] += np.where(same, gf, 0.0) @ i_ok[on]
        vp = np.where(ok, vp, np.nan)
        nt = len(ti)
        # current to earth: lumped at fixed nodes, the segments' shunts, and what each source inside a segment
        # sends to earth in the grounded-ends solution (I (1 - wa - wb)); equals the net injection (KCL)
        leak = float(np.dot(self.g_earth, V)) + float(np.sum(i_ok * (1.0 - wa - wb)))
        for seg in self._seg:
            if seg is not None:
                a, b, _, ysh = seg
                leak += float(np.dot(ysh, V[a] + V[b]))
        vals = np.concatenate([V, vp[ok]]) if self.n else vp[ok]
        max_abs = float(np.max(np.abs(vals))) if len(vals) else 0.0
        return {"train_v": vp[:nt], "sub_v": V[self.sub_rail_node], "node_v": V, "max_abs_v": max_abs,
                "net_earth_a": leak}

    def apply(self, st: NetworkState, ti: np.ndarray, pos: np.ndarray, conv: tuple | None = None) -> None:
        """Fill the state's rail fields from its currents (``conv``: node, track index, position, current)."""
        cn, cti, cpos, ci = conv if conv is not None else (None, None, None, None)
        out = self.potentials(ti, pos, st.current_a, st.sub_current_a, cn, cti, cpos, ci)
        st.rail_potential_v = out["train_v"]
        st.rail_sub_potential_v = out["sub_v"]
        st.rail_node_potential_v = out["node_v"]
        st.rail_max_abs_v = out["max_abs_v"]

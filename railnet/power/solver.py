"""The DC network's snapshot solve: constant-power trains, diodes, limiters, source limits, storage converters.

API. :class:`PowerNetwork` is built once per line (graph, merged electrical nodes, packed arrays);
:meth:`PowerNetwork.solve` solves one snapshot of loads at (track, chainage) and returns a :class:`NetworkState`.

Method (railnet.power.nodal). The fixed network plus one node per train on its contact-line segment (the segment split
by position) is a sparse nodal system; every nonlinear element (train, storage converter, substation) is a port at its
node with the laws of railnet.power.laws, written on a parameter s so that the on-board voltage limiter (a regenerating
train clamped at Vmax, the rest to its rheostat) is exact. Nodes are ordered by chainage, so the conductance matrix and
the Newton matrix are banded (bandwidth about the number of tracks) and each Newton iteration costs a banded LU linear
in the nodes (railnet.power.banded). Newton starts from the previous solution (warm start: the fixed nodes' voltages
and, where the caller keeps them, each train's port parameter in its own last solve, which is closer where trains sit
between fixed nodes), is damped by backtracking, and must end on the physical (high-voltage) root, checked by the sign
of the Jacobian's determinant (positive on the branch continued from no load). Where no operating point is found,
traction demand is scaled by bisection on a factor in [0, 1] and the shortfall reported as curtailed. The whole
per-snapshot solve is one numba-compiled call (``nodal.solve_core``, ``cache=True``); only the NetworkState is built in
Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from scipy.sparse.linalg import splu

from railnet.power import laws as L
from railnet.power.network import Matrices, assemble, build_graph, simplified_topology
from railnet.power.nodal import solve_core
from railnet.power.rail import RailNetwork, rail_resistance_given

if TYPE_CHECKING:
    import networkx as nx

    from railnet.model.line import Topology


@dataclass(frozen=True)
class PowerOptions:
    """Solver and on-board settings. Voltages in V.

    ``lv_full_v``/``lv_zero_v``: low-voltage traction current limitation in the manner of EN 50388-1: full current
    at or above ``lv_full_v`` (2700 V, an assumption: the standard's factor was not available), falling linearly to
    zero at ``lv_zero_v`` (Umin2 = 2000 V, EN 50163); the ramp's ends are rounded over ``lv_rounding`` of its width
    (C1, so Newton does not chatter). ``substation_limit``: "droop" keeps the busbar output within max_power_w
    (source voltage drooping along V*I = Pmax) and max_current_a; "thesis" applies Eq. 3.2.1's rule
    (source EMF = Pmax / I once E*I exceeds Pmax). ``diode_drop_v``: forward drop of non-reversible substations'
    rectifiers (0 ideal). ``simplified``: the thesis's simplified topology (one span crossed periodically).
    """

    max_voltage_v: float = 3900.0
    lv_limitation: bool = True
    lv_full_v: float = 2700.0
    lv_zero_v: float = 2000.0
    lv_rounding: float = 0.05
    substation_limit: Literal["droop", "thesis"] = "droop"
    diode_drop_v: float = 0.0
    simplified: bool = False
    simplified_span: int = 0
    tol_v: float = 1e-7
    max_iter: int = 40
    bisections: int = 14


@dataclass
class ConverterPorts:
    """Storage converters as controlled sources for :meth:`PowerNetwork.solve` (arrays of length n_conv).

    Placement: ``node`` >= 0 is a fixed electrical node (for example a substation busbar, ``net.sub_node_of``);
    ``node`` = -1 places the port on a contact line at (``track_index``, ``position_m``), like a train.
    Law (line side, injection j into the line): idle between the thresholds; above ``v_charge_v`` it absorbs what
    holds the line at the threshold (plus ``droop_ohm`` x current), up to ``p_charge_w``; below ``v_discharge_v``
    it delivers what holds the line there, up to ``p_discharge_w`` [W, >= 0; 0 disables that direction].
    """

    node: np.ndarray
    v_charge_v: np.ndarray
    v_discharge_v: np.ndarray
    p_charge_w: np.ndarray
    p_discharge_w: np.ndarray
    track_index: np.ndarray | None = None
    position_m: np.ndarray | None = None
    droop_ohm: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.node)


_EMPTY = np.zeros(0)


@dataclass
class NetworkState:
    """One network solve. Per load (input order): arrays of length n_loads; per substation: length n_subs.

    Signs: load ``current_a``/``accepted_power_w`` > 0 drawing, < 0 returning to the line; substation
    ``current_a`` > 0 supplying (< 0 only for reversible ones returning to the grid).
    """

    voltage_v: np.ndarray  # pantograph voltage [V] (0 where not on a live contact line)
    current_a: np.ndarray
    accepted_power_w: np.ndarray
    rheostat_w: np.ndarray  # regenerated power the line refused [W] >= 0
    curtailed_w: np.ndarray  # traction demand not supplied [W] >= 0
    connected: np.ndarray  # bool: on a live contact line
    clamped: np.ndarray  # bool: voltage limiter active
    sub_voltage_v: np.ndarray  # busbar [V]
    sub_current_a: np.ndarray
    sub_power_w: np.ndarray  # busbar output V*I [W]
    sub_conducting: np.ndarray  # bool
    sub_limited: np.ndarray  # bool: power or current limit active
    node_voltage_v: np.ndarray  # fixed electrical nodes (PowerNetwork.node_labels) [V]
    source_power_w: float  # out of the substations' sources (EMF side) [W]
    grid_return_w: float  # into the grid through reversible substations [W]
    substation_losses_w: float  # internal resistance, rectifier drop, return inefficiency [W]
    line_losses_w: float  # contact lines, returns, bonds, feeders [W]
    converged: bool
    curtailed: bool  # demand was scaled down (scale < 1)
    scale: float  # factor applied to traction demand
    iterations: int
    port_s: np.ndarray = field(default_factory=lambda: _EMPTY)  # per load: its port parameter (the next warm start)
    extra: dict = field(default_factory=dict)
    # storage converters (ConverterPorts order; empty without converters). Current/power > 0: absorbed from the line
    conv_voltage_v: np.ndarray = field(default_factory=lambda: _EMPTY)  # line-side terminal voltage [V]
    conv_current_a: np.ndarray = field(default_factory=lambda: _EMPTY)
    conv_power_w: np.ndarray = field(default_factory=lambda: _EMPTY)
    conv_connected: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    conv_mode: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int8))  # +-1 regulating, +-2 at rating
    storage_charge_w: float = 0.0  # sum of absorbed converter power [W]
    storage_discharge_w: float = 0.0  # sum of delivered converter power [W]
    # rail potential (railnet.power.rail; only where the topology gives a rail resistance, else empty / None)
    rail_potential_v: np.ndarray = field(default_factory=lambda: _EMPTY)  # per load, vs remote earth [V] (NaN off rail)
    rail_sub_potential_v: np.ndarray = field(default_factory=lambda: _EMPTY)  # substations' negative busbars [V]
    rail_node_potential_v: np.ndarray = field(default_factory=lambda: _EMPTY)  # fixed rail nodes [V]
    rail_max_abs_v: float | None = None  # largest |rail potential| of the snapshot [V]


def _f64(x: object) -> np.ndarray:
    """A writeable, contiguous 1-D float64 array (what the compiled core is specialised for)."""
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim != 1:
        a = a.reshape(-1)
    return a if a.flags.writeable else a.copy()


def _i64(x: object) -> np.ndarray:
    """A writeable, contiguous 1-D int64 array."""
    a = np.ascontiguousarray(x, dtype=np.int64)
    if a.ndim != 1:
        a = a.reshape(-1)
    return a if a.flags.writeable else a.copy()


_NO_CI = np.zeros((2, 0), np.int64)
_NO_CF = np.zeros((6, 0))


class PowerNetwork:
    """A line's DC network, built once; :meth:`solve` is the per-step array API (warm-started)."""

    def __init__(self, topology: Topology, options: PowerOptions | None = None):
        self.options = opt = options or PowerOptions()
        self.span_start_m = 0.0
        self.span_m = 0.0
        if opt.simplified:
            topology, self.span_start_m, self.span_m = simplified_topology(topology, opt.simplified_span)
        self.topology = topology
        self.graph: nx.MultiGraph = build_graph(topology)
        M: Matrices = assemble(self.graph)
        self.m = M
        self.track_ids = M.track_ids
        self.sub_ids = M.sub_ids
        n = M.n
        drop = np.where(M.sub_reversible, 0.0, opt.diode_drop_v)
        E = M.sub_emf_v - drop  # Norton EMF [V]
        R = M.sub_r_ohm
        self._b = np.zeros(n)  # Norton currents of the substations at their busbars [A]
        np.add.at(self._b, M.sub_node, E / R)
        self._V0 = splu(M.G).solve(self._b) if n else np.zeros(0)  # no-load node voltages [V]
        pmax = M.sub_pmax_w
        with np.errstate(invalid="ignore", divide="ignore"):
            disc = E**2 - 4.0 * R * pmax
            knee_droop = np.where(np.isfinite(pmax) & (disc > 0), 0.5 * (E + np.sqrt(np.maximum(disc, 0))), -np.inf)
            knee_thesis = np.where(np.isfinite(pmax), E - R * pmax / E, -np.inf)
        self._V = self._V0.copy()  # warm start: fixed-node voltages of the last solve
        labels: list[object] = [None] * n
        for k, i in M.node_of.items():
            if i >= 0 and (labels[i] is None or k[0] == "substation"):
                labels[i] = k
        self.node_labels = labels
        # packed arrays for the compiled core (columns named in railnet.power.laws)
        thesis = opt.substation_limit == "thesis"
        ns = len(E)
        sub_f = np.zeros((ns, L.SUB_NF))
        sub_f[:, L.SUB_EMF], sub_f[:, L.SUB_R], sub_f[:, L.SUB_DROP] = E, R, drop
        sub_f[:, L.SUB_PMAX], sub_f[:, L.SUB_IMAX] = pmax, M.sub_imax_a
        sub_f[:, L.SUB_KNEE] = knee_thesis if thesis else knee_droop
        sub_f[:, L.SUB_EFF], sub_f[:, L.SUB_REVERSIBLE] = M.sub_eff, M.sub_reversible
        sub_f[:, L.SUB_RULE] = L.RULE_THESIS if thesis else L.RULE_DROOP
        self._sub_f = sub_f
        self._sub_node = _i64(M.sub_node)
        nseg = len(M.seg_x0)
        seg_f = np.zeros((nseg, L.SEG_NF))
        seg_f[:, L.SEG_X0], seg_f[:, L.SEG_X1], seg_f[:, L.SEG_R_PER_M] = M.seg_x0, M.seg_x1, M.seg_r_per_m
        seg_f[:, L.SEG_KEY0] = M.seg_track * L.KEY_STRIDE_M + M.seg_x0
        seg_f[:, L.SEG_KEY1] = M.seg_track * L.KEY_STRIDE_M + M.seg_x1
        seg_i = np.zeros((nseg, L.SEG_NI), np.int64)
        seg_i[:, L.SEGI_TRACK], seg_i[:, L.SEGI_A], seg_i[:, L.SEGI_B] = M.seg_track, M.seg_a, M.seg_b
        self._seg_f, self._seg_i = seg_f, seg_i
        fixed = ~M.edge_contact  # the conductors other than contact-line segments (those are split per snapshot)
        self._fe_a, self._fe_b, self._fe_g = _i64(M.edge_a[fixed]), _i64(M.edge_b[fixed]), _f64(M.edge_g[fixed])
        self._fix_pos = _f64(M.node_position_m)
        self._fix_order = _i64(np.argsort(self._fix_pos, kind="stable"))
        w = min(max(opt.lv_rounding, 1e-6), 0.5)
        slope = 1.0 / (1.0 - w)
        opt_f = np.zeros(L.OPT_N)
        opt_f[L.OPT_VMAX], opt_f[L.OPT_LV_ON] = opt.max_voltage_v, float(opt.lv_limitation)
        opt_f[L.OPT_LV_ZERO], opt_f[L.OPT_LV_WIDTH] = opt.lv_zero_v, opt.lv_full_v - opt.lv_zero_v
        opt_f[L.OPT_LV_ROUND], opt_f[L.OPT_LV_SLOPE], opt_f[L.OPT_LV_CURV] = w, slope, slope / (2.0 * w)
        opt_f[L.OPT_TOL], opt_f[L.OPT_MAX_ITER], opt_f[L.OPT_BISECTIONS] = opt.tol_v, opt.max_iter, opt.bisections
        opt_f[L.OPT_SIMPLIFIED], opt_f[L.OPT_SPAN0], opt_f[L.OPT_SPAN] = opt.simplified, self.span_start_m, self.span_m
        self._opt_f = opt_f
        self.rail: RailNetwork | None = RailNetwork.from_topology(topology, self) if rail_resistance_given(topology) \
            else None

    # ------------------------------------------------------------------ helpers
    @property
    def n_nodes(self) -> int:
        return self.m.n

    def track_index(self, track_ids: list[str] | np.ndarray) -> np.ndarray:
        """Integer track indices (as :meth:`solve` takes them) for track ids; -1 for unknown ids."""
        tix = {t: i for i, t in enumerate(self.track_ids)}
        return np.array([tix.get(str(t), -1) for t in track_ids], dtype=np.int64)

    def reset(self) -> None:
        """Forget the warm start."""
        self._V = self._V0.copy()

    def locate(self, track_index: np.ndarray, position_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Segment index, fraction along it and a connected mask for loads at (track, position [m])."""
        return L.locate(self._seg_f, self._seg_i, self._opt_f, _i64(track_index), _f64(position_m))

    def sub_node_of(self, substation_id: str) -> int:
        """Fixed electrical node of a substation's busbar (-1 unknown / dead)."""
        try:
            return int(self.m.sub_node[self.sub_ids.index(str(substation_id))])
        except ValueError:
            return -1

    def set_available(self, available: np.ndarray) -> None:
        """Substations in service (bool per ``sub_ids``; railnet.engine.outages). One out of service has its
        rectifier open both ways: not reversible, and a negative current limit that puts its law on the blocked
        branch at any busbar voltage (a blocked rectifier's leak, reported as 0 A): it neither supplies nor takes
        power back."""
        a = np.asarray(available, dtype=bool)
        self._sub_f[:, L.SUB_IMAX] = np.where(a, self.m.sub_imax_a, -1.0)
        self._sub_f[:, L.SUB_REVERSIBLE] = np.where(a, self.m.sub_reversible, False)

    # ------------------------------------------------------------------ solve
    def solve(self, track_index: np.ndarray, position_m: np.ndarray, power_w: np.ndarray,
              max_voltage_v: np.ndarray | None = None, injection_a: np.ndarray | None = None,
              converters: ConverterPorts | None = None, port_s: np.ndarray | None = None) -> NetworkState:
        """Solve one snapshot.

        track_index: int per load (index into ``track_ids``); position_m: chainage [m]; power_w: demand at the
        pantograph [W] (+ draws, - regenerates); max_voltage_v: voltage-limiter setting per load [V] (NaN or None:
        options.max_voltage_v); injection_a: optional extra current injected at each fixed node [A] (length
        n_nodes); converters: storage converters as controlled sources solved together with everything else
        (:class:`ConverterPorts`; results in the state's ``conv_*`` fields). With a rail resistance in the
        topology the state also carries the rail potentials (``rail_*`` fields, :mod:`railnet.power.rail`).
        port_s: each load's port parameter in its last solve (the state's ``port_s`` then; NaN: none), to start
        Newton from; without it, loads start from the fixed nodes' voltages interpolated along their segment.
        """
        ti = _i64(track_index)
        pos = _f64(position_m)
        pw = _f64(power_w)
        vm = _EMPTY if max_voltage_v is None else _f64(max_voltage_v)
        inj = _EMPTY if injection_a is None else _f64(injection_a)
        if converters is not None and len(converters):
            cv = converters
            cnode = _i64(cv.node)
            ncv = len(cnode)
            ci = np.empty((2, ncv), np.int64)
            ci[0] = cnode
            ci[1] = -1 if cv.track_index is None else cv.track_index
            cf = np.zeros((6, ncv))
            if cv.position_m is not None:
                cf[0] = cv.position_m
            cf[1], cf[2], cf[3], cf[4] = cv.v_charge_v, cv.v_discharge_v, cv.p_charge_w, cv.p_discharge_w
            if cv.droop_ohm is not None:
                cf[5] = cv.droop_ohm
        else:
            ncv, ci, cf = 0, _NO_CI, _NO_CF
        fb, ib, V = solve_core(self._seg_f, self._seg_i, self._sub_f, self._sub_node, self._fe_a, self._fe_b,
                               self._fe_g, self._fix_order, self._fix_pos, self._b, self._opt_f, self._V,
                               ti, pos, pw, vm, inj, ci, cf, _EMPTY if port_s is None else _f64(port_s))
        self._V = V
        nl, ns = len(pw), len(self._sub_node)
        bb = ib.view(np.bool_)
        o, p = 5 * nl, 5 * nl + 3 * ns
        f = p + 3 * ncv  # the network totals, then each load's port parameter
        src, grid, sub_loss, line_loss, conv, scale, total_it = fb[f:f + 7].tolist()
        st = NetworkState(
            voltage_v=fb[:nl], current_a=fb[nl:2 * nl], accepted_power_w=fb[2 * nl:3 * nl],
            rheostat_w=fb[3 * nl:4 * nl], curtailed_w=fb[4 * nl:o], connected=bb[:nl], clamped=bb[nl:2 * nl],
            sub_voltage_v=fb[o:o + ns], sub_current_a=fb[o + ns:o + 2 * ns], sub_power_w=fb[o + 2 * ns:p],
            sub_conducting=bb[2 * nl:2 * nl + ns], sub_limited=bb[2 * nl + ns:2 * nl + 2 * ns], node_voltage_v=V,
            source_power_w=src, grid_return_w=grid, substation_losses_w=sub_loss, line_losses_w=line_loss,
            converged=conv != 0.0, curtailed=scale < 1.0, scale=scale, iterations=int(total_it),
            port_s=fb[f + 7:],
        )
        if ncv:
            q = 2 * nl + 2 * ns
            cvp = fb[p + 2 * ncv:p + 3 * ncv]
            st.conv_voltage_v, st.conv_current_a, st.conv_power_w = fb[p:p + ncv], fb[p + ncv:p + 2 * ncv], cvp
            st.conv_connected, st.conv_mode = bb[q:q + ncv], ib[q + ncv:q + 2 * ncv]
            st.storage_charge_w = float(np.maximum(cvp, 0.0).sum())
            st.storage_discharge_w = float(np.maximum(-cvp, 0.0).sum())
        if self.rail is not None:
            self.rail.apply(st, ti, pos, (ci[0], ci[1], cf[0], st.conv_current_a) if ncv else None)
        return st

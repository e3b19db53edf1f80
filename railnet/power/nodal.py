"""The per-snapshot nodal solve of the DC network (compiled): trains inserted as nodes, banded Newton-Raphson.

System. The fixed network's nodes (contact-line points, busbars, posts; zero-ohm edges merged) plus one node per
train position strictly inside a contact-line segment: the segment's conductance is replaced by a chain through
its trains, piece resistances by position (trains closer than ``MERGE_M`` share a node; a train at a segment end
sits on the end's node). Every nonlinear element is a port at its node with a parameter s (railnet.power.laws):
unknowns are the node voltages V and the port parameters s; equations are Kirchhoff's current law at every node,
G V = b + E j(s) (G: conductances and the substations' Norton conductances, b: their Norton currents, E: port
incidence), and at every port u(s) - V[node] = 0.

Ordering. Nodes are numbered along the line by chainage (all tracks interleaved; fixed nodes sorted once per
network, train nodes merged in per snapshot), so G is banded; its half-bandwidth is the number of nodes of the other
tracks within one contact-line piece (or a feeder's reach): 3-9 on the Direttissima from 1 to 450 trains.

Newton. Because the equations are linear in V, the Newton step in s equals that of the port system this solver
replaced (u(s) - V(j(s)) = 0 with V eliminated), and so do the residual (F = u(s) - V[node], one solve with G's
factors, factorised once per snapshot), the backtracking line search and the physical-root test. Each port is
eliminated into its node (ds = (dV[node] - F) / du, du > 0), so the Newton matrix is G - E diag(dj/du) E': G's
pattern with modified diagonal entries. It is factorised as a symmetric banded L D L' (railnet.power.banded) when
positive definite, which is then the sign test (det > 0); otherwise by pivoted banded LU, whose pivots give the
determinant's sign (det of this matrix x prod(du) = det G x det of the port Jacobian). Cost per iteration: linear in
the nodes (N k^2 for half-bandwidth k).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from railnet.power.banded import band_lu, band_solve, ldl, ldl_solve, sym_add, sym_alloc, sym_to_band
from railnet.power.laws import (
    BIG,
    CONV_N,
    CONV_PC,
    CONV_PD,
    CONV_Q0C,
    CONV_Q0D,
    CONV_SLOPE,
    CONV_VC,
    CONV_VD,
    EPS_CLAMP,
    G0,
    KIND_CONV,
    KIND_DRAW,
    KIND_IDLE,
    KIND_REGEN,
    KIND_SUB,
    OPT_BISECTIONS,
    OPT_LV_ON,
    OPT_LV_WIDTH,
    OPT_LV_ZERO,
    OPT_MAX_ITER,
    OPT_TOL,
    OPT_VMAX,
    P_IDLE_W,
    SEG_R_PER_M,
    SEG_X0,
    SEG_X1,
    SEGI_A,
    SEGI_B,
    SUB_DROP,
    SUB_EFF,
    SUB_EMF,
    SUB_R,
    SUB_REVERSIBLE,
    locate,
    port_laws,
    sub_law,
)

MERGE_M = 1e-6  # trains closer than this on one segment share a node [m] (< 1e-10 ohm between them)
WARM_CLAMP_V = 5.0  # a regenerating train this close to its Vmax in the warm start starts clamped [V]
G_REFINE_S = 1e5  # a conductance above this (a train millimetres from a node) makes G solves refine once [S]

# the snapshot's nodal system, a tuple built by _assemble (items named by these indices)
NOD_GFAC, NOD_G, NOD_RANK, NOD_PNODE, NOD_RHS0, NOD_DIMS, NOD_EA, NOD_EB, NOD_EG, NOD_GSUB = range(10)
DIM_KG, DIM_N, DIM_TRAIN_NODES, DIM_REFINE = 0, 1, 2, 3


@njit(cache=True, error_model="numpy")
def _g_solve_into(nod, rhs, x, V):  # pragma: no cover - compiled
    """V = G^-1 rhs (node numbering, into ``V``), with G's banded L D L' factors in chainage order (``x``:
    workspace of the node count)."""
    rank = nod[NOD_RANK]
    N = len(rank)
    for i in range(N):
        x[rank[i]] = rhs[i]
    ldl_solve(nod[NOD_GFAC], x)
    for i in range(N):
        V[i] = x[rank[i]]


@njit(cache=True, error_model="numpy")
def _g_solve_raw(nod, rhs):  # pragma: no cover - compiled
    """V = G^-1 rhs (node numbering), with G's banded L D L' factors in chainage order."""
    N = len(nod[NOD_RANK])
    V = np.empty(N)
    _g_solve_into(nod, rhs, np.empty(N), V)
    return V


@njit(cache=True, error_model="numpy")
def _g_mv(nod, V):  # pragma: no cover - compiled
    """G V from the snapshot's edge list (conductance x voltage difference: exact for short pieces) and the
    substations' Norton conductances."""
    ea, eb, eg, gsub = nod[NOD_EA], nod[NOD_EB], nod[NOD_EG], nod[NOD_GSUB]
    y = np.empty(len(V))
    for i in range(len(V)):
        y[i] = gsub[i] * V[i]
    for e in range(len(ea)):
        a = ea[e]
        b = eb[e]
        c = eg[e] * (V[a] - V[b])
        y[a] += c
        y[b] -= c
    return y


@njit(cache=True, error_model="numpy")
def _refine(nod, rhs, V):  # pragma: no cover - compiled
    """Iterative refinement of V = G^-1 rhs in place where a train sits millimetres from a node: that adds a
    conductance of ~1e7 S beside the substations' ~10 S; the residual, computed from voltage differences,
    restores the digits elimination loses there (until the correction is below 1e-10 V, at most 4 steps)."""
    if nod[NOD_DIMS][DIM_REFINE] == 0:
        return
    for _ in range(4):
        dV = _g_solve_raw(nod, rhs - _g_mv(nod, V))
        big = 0.0
        for i in range(len(V)):
            V[i] += dV[i]
            big = max(big, abs(dV[i]))
        if big < 1e-10:
            break


@njit(cache=True, error_model="numpy")
def _g_solve(nod, rhs):  # pragma: no cover - compiled
    """V = G^-1 rhs, refined where a train sits millimetres from a node (:func:`_refine`)."""
    V = _g_solve_raw(nod, rhs)
    _refine(nod, rhs, V)
    return V


@njit(cache=True, error_model="numpy")
def _resid(s, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod, F, u, j, du, dj, rhs, x, V
           ):  # pragma: no cover - compiled
    """Port residual F = u(s) - V[node] with V = G^-1 (b + E j(s)) (in place, with the laws' derivatives;
    ``rhs``, ``x``, ``V``: arrays of the node count, V written); returns (max |F| or NaN, V)."""
    port_laws(s, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, u, j, du, dj)
    pnode = nod[NOD_PNODE]
    rhs[:] = nod[NOD_RHS0]
    m = len(s)
    for p in range(m):
        rhs[pnode[p]] += j[p]
    _g_solve_into(nod, rhs, x, V)
    _refine(nod, rhs, V)
    nF = 0.0
    for p in range(m):
        F[p] = u[p] - V[pnode[p]]
        a = abs(F[p])
        if np.isnan(a):
            return np.nan, V
        if a > nF:
            nF = a
    return nF, V


@njit(cache=True, error_model="numpy")
def _newton(scale, s0, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod):  # pragma: no cover - compiled
    """Damped Newton on the nodal system from port parameters s0 (traction scaled by ``scale``):
    (converged, s, iterations, V, j) with the node voltages V and port injections j at the s returned (its last
    residual). Converged needs the residual below tol and det > 0 (the physical branch)."""
    m = len(s0)
    tol = opt_f[OPT_TOL]
    max_iter = int(opt_f[OPT_MAX_ITER])
    pnode = nod[NOD_PNODE]
    N = nod[NOD_DIMS][DIM_N]
    Ps = P.copy()
    if scale != 1.0:
        for p in range(mt):
            if P[p] > 0.0:
                Ps[p] = P[p] * scale
    s = s0.copy()
    F = np.empty(m)
    u = np.empty(m)
    j = np.empty(m)
    du = np.empty(m)
    dj = np.empty(m)
    s_new = np.empty(m)
    full = np.empty(m)
    g_sym, rank = nod[NOD_G], nod[NOD_RANK]
    piv = np.empty(N, np.int64)
    x = np.empty(N)
    rw, xw, V = np.empty(N), np.empty(N), np.empty(N)  # the residuals' workspace; V: the last one's voltages
    nF, V = _resid(s, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod, F, u, j, du, dj, rw, xw, V)
    if not m:
        nF = 0.0
    # every operating point has its port parameters below the highest source, clamp or converter voltage plus the
    # clamps' spans; an iterate 4x beyond has left for a floating line's runaway: give this start up early
    s_bound = 0.0
    for p in range(m):
        if p < mt:
            top = vmax[p] - (Ps[p] / (vmax[p] * G0) if Ps[p] < 0.0 else 0.0)  # a clamp's span: g / (Vmax G0)
        elif p < mp:
            top = conv_f[p - mt, CONV_VC] + conv_f[p - mt, CONV_Q0C]
        else:
            top = sub_f[p - mp, SUB_EMF]
        s_bound = max(s_bound, top)
    s_bound *= 4.0
    sign_ok = True
    it = 0
    while nF >= tol and it < max_iter:
        it += 1
        # ports eliminated into their nodes: ds = (dV[node] - F) / du, so (G - E (dj/du) E') dV = -E (dj F / du)
        J = g_sym.copy()
        x[:] = 0.0
        for p in range(m):
            if dj[p] != 0.0:
                r = rank[pnode[p]]
                sym_add(J, r, r, -dj[p] / du[p])
                x[r] -= dj[p] * F[p] / du[p]
        if ldl(J):  # positive definite: det > 0
            ldl_solve(J, x)
            sign_ok = True
        else:  # indefinite (near voltage collapse, or beyond it): pivoted LU, det's sign from it
            J = g_sym.copy()
            for p in range(m):
                if dj[p] != 0.0:
                    r = rank[pnode[p]]
                    sym_add(J, r, r, -dj[p] / du[p])
            ab, k = sym_to_band(J)
            ok, neg = band_lu(ab, k, k, piv)
            if not ok:
                return False, s, it, V, j
            band_solve(ab, k, k, piv, x)
            sign_ok = neg % 2 == 0  # det(this) x prod(du) = det G x det(port Jacobian), with du > 0, det G > 0
        for p in range(m):
            full[p] = (x[rank[pnode[p]]] - F[p]) / du[p]
            if not np.isfinite(full[p]):
                return False, s, it, V, j
        alpha = 1.0
        done = False
        for _ in range(10):
            for p in range(m):
                s_new[p] = s[p] + alpha * full[p]
            nF_new, V = _resid(s_new, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod, F, u, j, du, dj, rw, xw, V)
            if nF_new < (1.0 - 1e-4 * alpha) * nF or nF_new < tol:
                done = True
                break
            alpha *= 0.5
        if not done:  # no decrease along the direction (a kink): take the full step
            for p in range(m):
                s_new[p] = s[p] + full[p]
            nF_new, V = _resid(s_new, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod, F, u, j, du, dj, rw, xw, V)
        for p in range(m):
            s[p] = s_new[p]
        nF = nF_new
        if not np.isfinite(nF):
            return False, s, it, V, j
        s_top, s_nan = 0.0, False  # np.max(np.abs(s)) without its temporary (NaN propagates as in np.max)
        for p in range(m):
            a = abs(s[p])
            if a != a:
                s_nan = True
            elif a > s_top:
                s_top = a
        if not s_nan and s_top > s_bound:
            return False, s, it, V, j
    conv = nF < tol and sign_ok
    if conv and opt_f[OPT_LV_ON] == 0.0:
        for p in range(mt):
            if kind[p] == KIND_DRAW and s[p] < opt_f[OPT_LV_ZERO]:
                conv = False  # no limitation: a point below Umin2 is not an operating point
    return conv, s, it, V, j


@njit(cache=True, error_model="numpy", inline="always")
def _clamp_start(p_w, vmax_v):  # pragma: no cover - compiled
    """A regenerating train's start on its limiter clamp: half-way along the clamp's span, whose width in the
    parameter s is the offered power over Vmax G0 (``p_w`` < 0: offered) [V]."""
    return vmax_v + 0.5 * (-p_w) / (vmax_v * G0)


@njit(cache=True, error_model="numpy")
def _load_start(s_nodes, s_load, cidx, P, vmax, mt):  # pragma: no cover - compiled
    """Port parameters to start Newton from: each connected train's own from its last solve ``s_load`` (by load;
    NaN: none, then ``s_nodes``'s), put on the branch of its mode now (a train clamped then and not regenerating
    now starts at its Vmax; one regenerating now starts clamped if within WARM_CLAMP_V of its Vmax, or where it
    was on its clamp if that is still inside the clamp's span for its power now); the other ports from
    ``s_nodes`` (the start from the fixed nodes' voltages)."""
    s = s_nodes.copy()
    for q in range(mt):
        sq = s_load[cidx[q]]
        if not np.isfinite(sq):
            continue
        vm = vmax[q]
        if P[q] >= 0.0:
            sq = min(sq, vm)
        elif sq > vm:  # on its clamp then: kept if still inside the clamp's span at this power
            if sq - vm >= -P[q] / (vm * G0):
                sq = _clamp_start(P[q], vm)
        elif sq >= vm - WARM_CLAMP_V:
            sq = _clamp_start(P[q], vm)
        s[q] = sq
    return s


@njit(cache=True, error_model="numpy")
def _assemble(n, seg_f, seg_i, fe_a, fe_b, fe_g, fix_order, fix_pos, sub_node, sub_f, rhs_fixed,
              pa, pt, pseg, m):  # pragma: no cover - compiled
    """The snapshot's nodal system (a tuple, items named by the NOD_* indices): G's symmetric banded L D L'
    factors and G itself in chainage order (rank of each node), the node of each port, the right-hand side b
    (+ injections), sizes (DIM_*), the edge list and the substations' conductance per node."""
    # ---- train nodes: ports on segments sorted by (segment, fraction); a new node unless at an end / merged
    pnode = np.empty(m, np.int64)
    on = np.empty(m, np.int64)
    n_on = 0
    for p in range(m):
        if pseg[p] >= 0:
            on[n_on] = p
            n_on += 1
        else:
            pnode[p] = pa[p]
    key = np.empty(n_on)
    for r in range(n_on):
        key[r] = 2.0 * pseg[on[r]] + pt[on[r]]
    order = np.argsort(key)
    in_seg = np.empty(n_on, np.int64)
    in_t = np.empty(n_on)
    in_pos = np.empty(n_on)
    ni = 0
    for r in range(n_on):
        p = on[order[r]]
        g = pseg[p]
        L = seg_f[g, SEG_X1] - seg_f[g, SEG_X0]
        d = pt[p] * L
        if d <= MERGE_M:
            pnode[p] = seg_i[g, SEGI_A]
        elif L - d <= MERGE_M:
            pnode[p] = seg_i[g, SEGI_B]
        elif ni > 0 and in_seg[ni - 1] == g and d - in_t[ni - 1] * L <= MERGE_M:
            pnode[p] = n + ni - 1
        else:
            in_seg[ni] = g
            in_t[ni] = pt[p]
            in_pos[ni] = seg_f[g, SEG_X0] + d
            pnode[p] = n + ni
            ni += 1
    N = n + ni
    # ---- edges: fixed conductors, then contact-line segments (chained through their train nodes)
    nseg = seg_f.shape[0]
    ne_max = len(fe_a) + nseg + ni
    ea = np.empty(ne_max, np.int64)
    eb = np.empty(ne_max, np.int64)
    eg = np.empty(ne_max)
    ne = len(fe_a)
    ea[:ne] = fe_a
    eb[:ne] = fe_b
    eg[:ne] = fe_g
    q = 0
    for g in range(nseg):
        a = seg_i[g, SEGI_A]
        b = seg_i[g, SEGI_B]
        if a < 0 or b < 0:
            continue
        R = seg_f[g, SEG_R_PER_M] * (seg_f[g, SEG_X1] - seg_f[g, SEG_X0])
        prev = a
        t_prev = 0.0
        while q < ni and in_seg[q] == g:
            ea[ne] = prev
            eb[ne] = n + q
            eg[ne] = 1.0 / (R * (in_t[q] - t_prev))
            ne += 1
            prev = n + q
            t_prev = in_t[q]
            q += 1
        if prev != b:
            ea[ne] = prev
            eb[ne] = b
            eg[ne] = 1.0 / (R * (1.0 - t_prev))
            ne += 1
    ea = ea[:ne]
    eb = eb[:ne]
    eg = eg[:ne]
    # ---- chainage order: fixed nodes (sorted once) merged with the train nodes
    rank = np.empty(N, np.int64)
    iorder = np.argsort(in_pos[:ni])
    fi = 0
    ti = 0
    for r in range(N):
        if ti >= ni or (fi < n and fix_pos[fix_order[fi]] <= in_pos[iorder[ti]]):
            rank[fix_order[fi]] = r
            fi += 1
        else:
            rank[n + iorder[ti]] = r
            ti += 1
    # ---- G: banded in chainage order, factorised once per snapshot
    kg = 0
    gmax = 0.0
    for e in range(ne):
        kg = max(kg, abs(rank[ea[e]] - rank[eb[e]]))
        gmax = max(gmax, eg[e])
    g_sym = sym_alloc(N, kg)
    for e in range(ne):
        a = rank[ea[e]]
        b = rank[eb[e]]
        v = eg[e]
        sym_add(g_sym, a, a, v)
        sym_add(g_sym, b, b, v)
        sym_add(g_sym, a, b, -v)
    gsub = np.zeros(N)
    for k in range(len(sub_node)):
        gsub[sub_node[k]] += 1.0 / sub_f[k, SUB_R]
    for i in range(N):
        if gsub[i] != 0.0:
            sym_add(g_sym, rank[i], rank[i], gsub[i])
    g_fac = g_sym.copy()
    ldl(g_fac)  # G is positive definite: every live node reaches a substation
    rhs0 = np.zeros(N)
    rhs0[:n] = rhs_fixed
    dims = np.array([kg, N, ni, 1 if gmax > G_REFINE_S else 0])
    return g_fac, g_sym, rank, pnode, rhs0, dims, ea, eb, eg, gsub


@njit(cache=True, error_model="numpy")
def solve_core(seg_f, seg_i, sub_f, sub_node, fe_a, fe_b, fe_g, fix_order, fix_pos, b, opt_f, Vw,
               ti, pos, P_in, vmax_in, inj, ci, cf, s_load):  # pragma: no cover - compiled
    """One snapshot (see :meth:`railnet.power.solver.PowerNetwork.solve`). Converters: ``ci`` = (node, track
    index) and ``cf`` = (position_m, v_charge_v, v_discharge_v, p_charge_w, p_discharge_w, droop_ohm), one column
    per converter. Warm start: the fixed-node voltages ``Vw`` of the last solve and, per load, its port parameter
    in its own last solve ``s_load`` (empty, or NaN for a load: none; see :func:`_load_start`).

    Returns (fb, ib, V): fb = [voltage, current, accepted, rheostat, curtailed (n_loads each); busbar voltage,
    current, power (n_subs each); converter voltage, current, power (n_conv each); source, grid return,
    substation losses, line losses, converged, scale, iterations; each load's port parameter (NaN if not
    connected: the ``s_load`` of its next solve)], ib (int8) = [connected, clamped (n_loads);
    conducting, limited (n_subs); converter connected, mode (n_conv)], V = fixed-node voltages. Packed because
    boxing each returned array costs ~0.6 us.
    """
    n = len(Vw)
    ns = len(sub_node)
    nl = len(P_in)
    ncv = ci.shape[1]
    cnode = ci[0]
    cti = ci[1]
    cpos = cf[0]
    cvc = cf[1]
    cvd = cf[2]
    cpc = cf[3]
    cpd = cf[4]
    cdroop = cf[5]
    # ---------------------------------------------------------------- loads
    P_all = np.empty(nl)
    vmax_all = np.empty(nl)
    for k in range(nl):
        p = P_in[k]
        P_all[k] = p if np.isfinite(p) else 0.0
        v = vmax_in[k] if len(vmax_in) else opt_f[OPT_VMAX]
        vmax_all[k] = v if (np.isfinite(v) and v > 0.0) else opt_f[OPT_VMAX]
    si, tl, ok = locate(seg_f, seg_i, opt_f, ti, pos)
    cidx = np.flatnonzero(ok)
    mt = len(cidx)
    # ---------------------------------------------------------------- converters
    cok = np.zeros(ncv, np.bool_)
    onn = np.zeros(ncv, np.bool_)
    csi = np.zeros(ncv, np.int64)
    ct = np.zeros(ncv)
    if ncv:
        any_line = False
        for k in range(ncv):
            if cnode[k] < 0 and cti[k] >= 0:
                any_line = True
        if any_line:
            lti = np.empty(ncv, np.int64)
            lpos = np.empty(ncv)
            for k in range(ncv):
                lti[k] = cti[k] if cnode[k] < 0 else -1
                lpos[k] = cpos[k] if cnode[k] < 0 else 0.0
            csi, ct, lok = locate(seg_f, seg_i, opt_f, lti, lpos)
        else:
            lok = np.zeros(ncv, np.bool_)
        for k in range(ncv):
            onn[k] = cnode[k] >= 0 and cnode[k] < n
            cok[k] = True if onn[k] else (lok[k] and cnode[k] < 0)
    ccx = np.flatnonzero(cok)
    mc = len(ccx)
    mp = mt + mc
    m = mp + ns
    # ---------------------------------------------------------------- ports: trains, converters, substations
    pa = np.empty(m, np.int64)
    pb = np.empty(m, np.int64)
    pt = np.zeros(m)
    pseg = np.empty(m, np.int64)
    kind = np.empty(m, np.int64)
    P = np.zeros(m)
    vmax = np.zeros(m)
    conv_f = np.zeros((mc, CONV_N))
    for q in range(mt):
        k = cidx[q]
        g = si[k]
        pa[q] = seg_i[g, SEGI_A]
        pb[q] = seg_i[g, SEGI_B]
        pt[q] = tl[k]
        pseg[q] = g
        pw = P_all[k]
        if abs(pw) < P_IDLE_W:  # below the solver's resolution (uA at kV): idle
            pw = 0.0
        P[q] = pw
        vmax[q] = vmax_all[k]
        kind[q] = KIND_DRAW if pw > 0.0 else (KIND_REGEN if pw < 0.0 else KIND_IDLE)
    for r in range(mc):
        k = ccx[r]
        q = mt + r
        kind[q] = KIND_CONV
        if onn[k]:
            pa[q] = cnode[k]
            pb[q] = cnode[k]
            pseg[q] = -1
        else:
            g = csi[k]
            pa[q] = seg_i[g, SEGI_A]
            pb[q] = seg_i[g, SEGI_B]
            pt[q] = ct[k]
            pseg[q] = g
        vc = cvc[k]
        vd = cvd[k]
        pc = cpc[k]
        pd = cpd[k]
        pc = 0.0 if np.isnan(pc) else (BIG if pc > BIG else pc)
        pd = 0.0 if np.isnan(pd) else (BIG if pd > BIG else pd)
        pc = max(pc, 0.0)
        pd = max(pd, 0.0)
        sl = EPS_CLAMP + cdroop[k] * G0
        conv_f[r, CONV_VC] = vc
        conv_f[r, CONV_VD] = vd
        conv_f[r, CONV_PC] = pc
        conv_f[r, CONV_PD] = pd
        conv_f[r, CONV_SLOPE] = sl
        conv_f[r, CONV_Q0C] = 2.0 * pc / (G0 * vc + np.sqrt((G0 * vc) ** 2 + 4.0 * sl * G0 * pc))
        conv_f[r, CONV_Q0D] = 2.0 * pd / (G0 * vd + np.sqrt(max((G0 * vd) ** 2 - 4.0 * sl * G0 * pd, 0.0)))
    for k in range(ns):
        q = mp + k
        pa[q] = sub_node[k]
        pb[q] = sub_node[k]
        pseg[q] = -1
        kind[q] = KIND_SUB
    # ---------------------------------------------------------------- the snapshot's nodal system
    has_inj = len(inj) > 0
    rhs_fixed = b.copy()
    if has_inj:
        for i in range(n):
            rhs_fixed[i] += inj[i]
    nod = _assemble(n, seg_f, seg_i, fe_a, fe_b, fe_g, fix_order, fix_pos, sub_node, sub_f,
                                rhs_fixed, pa, pt, pseg, m)
    pnode = nod[NOD_PNODE]
    rhs0 = nod[NOD_RHS0]
    # ---------------------------------------------------------------- no-load and warm-start port voltages
    s_init = np.empty(m)
    for p in range(m):
        s_init[p] = (1.0 - pt[p]) * Vw[pa[p]] + pt[p] * Vw[pb[p]]
    cap = 0.0  # a line where nothing conducts floats: start it no higher than the highest source or clamp
    for k in range(ns):
        cap = max(cap, sub_f[k, SUB_EMF])
    any_rg = False
    any_tr = False
    for p in range(mt):
        if P[p] < 0.0:
            if s_init[p] > vmax[p]:
                s_init[p] = vmax[p]
            cap = max(cap, vmax[p])
            any_rg = True
        elif P[p] > 0.0:
            any_tr = True
    for p in range(m):
        s_init[p] = min(s_init[p], cap)
    for p in range(mt):  # at its Vmax in the last solve (within WARM_CLAMP_V): start it on its clamp branch
        if P[p] < 0.0 and s_init[p] >= vmax[p] - WARM_CLAMP_V:
            s_init[p] = _clamp_start(P[p], vmax[p])
    # ---------------------------------------------------------------- Newton attempts
    total_it = 0
    u0 = np.empty(0)  # no-load port voltages, computed if the warm start fails
    conv = False
    if len(s_load) == nl:  # each train from its own last solve (a step earlier: a closer start than the nodes')
        s_tr = _load_start(s_init, s_load, cidx, P, vmax, mt)
        conv, s, it, V_n, j_n = _newton(1.0, s_tr, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
    if not conv:  # from the last solve's fixed-node voltages
        conv, s, it, V_n, j_n = _newton(1.0, s_init, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
    if not conv:  # cold start from no load
        V_nl = _g_solve(nod, rhs0)
        u0 = np.empty(m)
        for p in range(m):
            u0[p] = V_nl[pnode[p]]
        s_c = u0.copy()
        for p in range(mt):
            if P[p] < 0.0:
                s_c[p] = min(u0[p], vmax[p])
        conv, s, it, V_n, j_n = _newton(1.0, s_c, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
    if not conv and any_rg:  # small regeneration into a blocked line: start with regenerating trains clamped
        s_c = u0.copy()
        for p in range(mt):
            if P[p] < 0.0:
                s_c[p] = _clamp_start(P[p], vmax[p])
        conv, s, it, V_n, j_n = _newton(1.0, s_c, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
    if not conv and any_rg and mp > mt:  # regeneration into a converter that regulates the line at its threshold
        vc_min = np.inf
        for c in range(mp - mt):
            vc_min = min(vc_min, conv_f[c, CONV_VC])
        s_c = u0.copy()
        for p in range(mt, mp):
            s_c[p] = max(u0[p], conv_f[p - mt, CONV_VC] + 0.5 * conv_f[p - mt, CONV_Q0C])
        for p in range(mt):
            if P[p] < 0.0:
                s_c[p] = min(max(u0[p], vc_min), vmax[p])
        conv, s, it, V_n, j_n = _newton(1.0, s_c, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
    if not conv and opt_f[OPT_LV_ON] != 0.0 and any_tr:  # the operating point on the current-limited branch
        s_c = np.minimum(u0, opt_f[OPT_LV_ZERO] + 0.5 * opt_f[OPT_LV_WIDTH])
        conv, s, it, V_n, j_n = _newton(1.0, s_c, P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
    scale = 1.0
    if not conv:  # curtail traction by bisection on a scale factor
        ok0, s_lo, it, _, _ = _newton(0.0, u0.copy(), P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
        total_it += it
        lo = 0.0
        hi = 1.0
        if not ok0:
            s_lo = u0.copy()
        for _ in range(int(opt_f[OPT_BISECTIONS])):
            mid = 0.5 * (lo + hi)
            okm, sm, it, _, _ = _newton(mid, s_lo.copy(), P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
            total_it += it
            if okm:
                lo = mid
                s_lo = sm
            else:
                hi = mid
        scale = lo
        s = s_lo
        conv = ok0
        if hi == 1.0:  # every scale converged, up to 1 - 2^-bisections: continue from there to the full demand
            ok1, s1, it, V1, j1 = _newton(1.0, s_lo.copy(), P, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod)
            total_it += it
            if ok1:  # an operating point the starts above missed (no curtailment)
                scale, s, V_n, j_n, conv = 1.0, s1, V1, j1, True
    # ---------------------------------------------------------------- final injections and node voltages
    Ps = P.copy()
    for p in range(mt):
        if P[p] > 0.0:
            Ps[p] = P[p] * scale
    if scale == 1.0:  # s is the last attempt's: its last residual has the same inputs (Ps == P)
        V, jp = V_n, j_n
    else:
        F = np.empty(m)
        u = np.empty(m)
        jp = np.empty(m)
        du = np.empty(m)
        dj = np.empty(m)
        N = len(rhs0)
        _, V = _resid(s, Ps, kind, vmax, conv_f, sub_f, opt_f, mt, mp, nod, F, u, jp, du, dj, np.empty(N),
                      np.empty(N), np.empty(N))
    isub = np.empty(ns)
    limited = np.zeros(ns, np.bool_)
    conducting = np.zeros(ns, np.bool_)
    js = np.empty(ns)
    for k in range(ns):
        _, js_k, _, lim_k, con_k = sub_law(s[mp + k], sub_f, k)
        js[k] = js_k
        limited[k] = lim_k
        conducting[k] = con_k
    finite = True
    for i in range(len(V)):
        if not np.isfinite(V[i]):
            finite = False
    if not finite:
        V = _g_solve(nod, rhs0)
        conv = False
    # ---------------------------------------------------------------- per-load outputs
    volt = np.zeros(nl)
    cur = np.zeros(nl)
    clamped = np.zeros(nl, np.bool_)
    for q in range(mt):
        k = cidx[q]
        volt[k] = V[pnode[q]]
        cur[k] = -jp[q]
        clamped[k] = P[q] < 0.0 and s[q] > vmax[q]
    acc_w = volt * cur
    rheo = np.zeros(nl)
    curt = np.zeros(nl)
    for k in range(nl):
        if P_all[k] < 0.0:
            rheo[k] = max(-P_all[k] - max(-acc_w[k], 0.0), 0.0)
        elif P_all[k] > 0.0:
            curt[k] = max(P_all[k] - max(acc_w[k], 0.0), 0.0)
    # converters
    cvv = np.zeros(ncv)
    cvi = np.zeros(ncv)
    mode = np.zeros(ncv, np.int8)
    for r in range(mc):
        k = ccx[r]
        q = mt + r
        cvv[k] = V[pnode[q]]
        cvi[k] = -jp[q]
        sc = s[q]
        vc = conv_f[r, CONV_VC]
        vd = conv_f[r, CONV_VD]
        md = 0
        if sc > vc:
            md = 2 if sc - vc > conv_f[r, CONV_Q0C] else 1
        elif vd - sc > 0.0:
            md = -2 if vd - sc > conv_f[r, CONV_Q0D] else -1
        if not abs(cvi[k]) > 1e-6:
            md = 0
        mode[k] = md
    cvp = cvv * cvi
    # substations and energy figures
    Vb = np.empty(ns)
    src = 0.0
    grid = 0.0
    sub_loss = 0.0
    out_w = 0.0
    sub_on = np.zeros(ns, np.bool_)
    for k in range(ns):
        E = sub_f[k, SUB_EMF]
        R = sub_f[k, SUB_R]
        drop = sub_f[k, SUB_DROP]
        eff = sub_f[k, SUB_EFF]
        rev = sub_f[k, SUB_REVERSIBLE] != 0.0
        vb = V[sub_node[k]]
        Vb[k] = vb
        i = (E - vb) / R + js[k]
        if not rev:
            i = max(i, 0.0) if conducting[k] else 0.0
        isub[k] = i
        sub_on[k] = conducting[k] and (i > 0.0 or rev)
        emf_p = (vb + R * i + drop * (1.0 if i > 0.0 else 0.0)) * i
        into = max(-emf_p, 0.0)
        src += max(emf_p, 0.0)
        grid += eff * into
        sub_loss += R * i * i + drop * max(i, 0.0) + (1.0 - eff) * into
        out_w += vb * i
    line_loss = out_w - np.sum(acc_w) - np.sum(cvp)
    Vf = V[:n].copy()
    if has_inj:
        line_loss += np.dot(Vf, inj)
    fb = np.empty(6 * nl + 3 * ns + 3 * ncv + 7)
    fb[0:nl] = volt
    fb[nl:2 * nl] = cur
    fb[2 * nl:3 * nl] = acc_w
    fb[3 * nl:4 * nl] = rheo
    fb[4 * nl:5 * nl] = curt
    o = 5 * nl
    fb[o:o + ns] = Vb
    fb[o + ns:o + 2 * ns] = isub
    fb[o + 2 * ns:o + 3 * ns] = Vb * isub
    o += 3 * ns
    fb[o:o + ncv] = cvv
    fb[o + ncv:o + 2 * ncv] = cvi
    fb[o + 2 * ncv:o + 3 * ncv] = cvp
    o += 3 * ncv
    fb[o] = src
    fb[o + 1] = grid
    fb[o + 2] = sub_loss
    fb[o + 3] = line_loss
    fb[o + 4] = 1.0 if conv else 0.0
    fb[o + 5] = scale
    fb[o + 6] = total_it
    fb[o + 7:] = np.nan
    for q in range(mt):
        fb[o + 7 + cidx[q]] = s[q]
    ib = np.zeros(2 * nl + 2 * ns + 2 * ncv, np.int8)
    for k in range(nl):
        ib[k] = ok[k]
        ib[nl + k] = clamped[k]
    o = 2 * nl
    for k in range(ns):
        ib[o + k] = sub_on[k]
        ib[o + ns + k] = limited[k]
    o += 2 * ns
    for k in range(ncv):
        ib[o + k] = cok[k]
        ib[o + ncv + k] = mode[k]
    return fb, ib, Vf

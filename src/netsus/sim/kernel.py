"""The compiled closed-loop kernel of the networked quarter car (Fig. 1 and 3).

Plain arrays in, plain arrays out; compiled with numba (``cache=True``, so
the compilation is kept on disk). ``run_loops.py_func`` is the same
code run by the interpreter
(``run_loops.py_func``). The independent, readable reference
implementation is :mod:`netsus.sim.reference`; the tests compare the two.

Timing within one controller tick n (t_n = n Tc):

1. if t_n is a sensor instant l h: sample y_l = y(t_n^-) = C1 x_n + D1 u_f,{n-1}
   (the left limit, before the controller's update), store the controller
   state x_c(l h), run the trigger, and if it fires put the packet on the
   channel with arrival l h + tau_l (FIFO or drop-stale rule);
2. deliver every packet with arrival <= t_n to the hold (ZOH, eq. 9);
3. u_n = C x_c,n + D y~_n; x_c,n+1 = Ad x_c,n + Bd y~_n + Bdd x_c(t_n - eta_n)
   (exact ZOH discretisation, eq. 8);
4. u_f = rho_n u_n is held over the tick; the plant advances ``n_sub``
   exact steps x <- Phi x + Gu u_f + Gw w_i (w = zr' piecewise constant:
   exact for a piecewise-linear road between grid points).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..vehicle.full_car import _rhs_work, _write_outputs
from ._memory import float_block

__all__ = ["run_loops", "run_quarter_car", "TRIG_PARAMS", "compose_tick", "fill_substeps"]

# LLVM may fuse a multiply and an add into one FMA (rounded once instead of twice) and nothing else:
# no reassociation, and inf / NaN keep their meaning (the actuator limit may be inf). Measured in
# one process against the same kernel without it: full car 3 %, quarter-car sub-step fill 7 % faster.
CONTRACT = {"contract"}

# order of the float parameters of a trigger in the kernel's ``trig`` array
TRIG_PARAMS = ("kind", "eps2", "window_samples", "force_samples", "window_mode", "rhs_mode",
               "lam", "theta", "sample_period")


@njit(cache=True, error_model="numpy", inline="always")
def _deliver(c, n, t, atol, pkt, n_pkt, first_pending, done, arrival, Ys, held_y, held_idx, held_arr, applied):
    """Deliver loop c's packets with arrival <= t to its hold, in order of arrival; return the
    earliest arrival among the packets still undelivered (inf if none).

    A packet older (by sampling index) than the one held is discarded as
    stale (drop-stale rule; under FIFO it cannot happen).
    """
    while True:
        best = -1
        earliest = np.inf
        for k in range(first_pending[c], n_pkt[c]):
            if not done[c, k]:
                a = arrival[c, pkt[c, k]]
                if a <= t + atol and (best < 0 or a < arrival[c, pkt[c, best]]):
                    best = k
                if a < earliest:
                    earliest = a
        if best < 0:
            break
        done[c, best] = True
        lk = pkt[c, best]
        if lk > held_idx[c]:
            held_idx[c] = lk
            held_y[c] = Ys[c, lk]
            held_arr[c] = arrival[c, lk]
            applied[c, lk] = n
        else:
            applied[c, lk] = -2
            arrival[c, lk] = np.inf
    while first_pending[c] < n_pkt[c] and done[c, first_pending[c]]:
        first_pending[c] += 1
    return earliest


@njit(cache=True, error_model="numpy", fastmath=CONTRACT)
def run_loops(plant_mode, Phi, Gu, Gw, Cy, Dy, p_full, w, zr, rho_tick, x0, n_sub, ticks_per_sample, Tc,
              ctrl_on, Ad, Bd, Bdd, Cc, Dc, rho_idx, delay_mode, trig, tau, lost, reorder, OUT, X, U, UF, YH):
    """Simulate ``L`` networked loops (one per actuator) around one plant.

    ``plant_mode`` 0: linear plant, exact steps x <- Phi x + Gu u_f + Gw w_i
    with Gu (nx, L), Gw (nx, nw), w (n_steps, nw); measurements
    y_c = Cy[c] x + Dy[c] u_f (left limit). ``plant_mode`` 1: the non-linear
    7-DOF full car (:func:`netsus.vehicle.full_car._rhs_work`, packed parameters
    ``p_full``) with classical RK4 steps (``plant_mode`` 2: Kutta's three-stage
    third-order method), the road zr (n_steps + 1, 4)
    linear between grid points, and y_c the vertical body acceleration above
    wheel c (left limit).

    Per-loop arrays carry a leading loop index: rho_tick, rho_idx (L, n_ticks),
    tau, lost (L, n_samples), trig (L, 9). Controller tables are shared
    (rho_idx indexes them). ``ctrl_on`` (L,) bool. The large outputs are written into
    caller-allocated arrays (every entry is written; see :mod:`netsus.sim._memory` for why):
    X (n_steps+1, nx) the states, U, UF, YH (L, n_ticks) the command u, the applied force
    u_f = rho u and the held measurement y~ of each tick, and OUT (n_steps+1, OUT_WIDTH) the
    full car's outputs (plant_mode >= 1; unused otherwise). Returns X, U, UF, YH and
    Ys, sent, arrival, applied (L, n_samples).
    """
    L = rho_tick.shape[0]
    n_ticks = rho_tick.shape[1]
    nx = x0.shape[0]
    nc = Ad.shape[1]
    n_steps = n_ticks * n_sub
    n_samp = (n_ticks - 1) // ticks_per_sample + 1
    h = Tc * ticks_per_sample
    dt = Tc / n_sub
    Ys = np.zeros((L, n_samp))
    sent = np.zeros((L, n_samp), dtype=np.bool_)
    arrival = np.full((L, n_samp), np.inf)
    applied = np.full((L, n_samp), -1, dtype=np.int64)
    xc_snap = np.zeros((L, n_samp, nc))
    pkt = np.empty((L, n_samp), dtype=np.int64)
    done = np.zeros((L, n_samp), dtype=np.bool_)
    n_pkt = np.zeros(L, dtype=np.int64)
    first_pending = np.zeros(L, dtype=np.int64)
    Nw = 1
    for c in range(L):
        if int(trig[c, 2]) > Nw:
            Nw = int(trig[c, 2])
    E2 = np.zeros((L, Nw))
    Y2 = np.zeros((L, Nw))
    Z2 = np.zeros((L, Nw))
    ts = np.zeros((L, 4))
    xc = np.zeros((L, nc))
    xn = np.zeros(nc)
    held_y = np.zeros(L)
    held_idx = np.full(L, -1, dtype=np.int64)
    held_arr = np.zeros(L)
    last_arr = np.full(L, -np.inf)
    # earliest arrival among each loop's undelivered packets: the hold is scanned only when one is due
    next_arr = np.full(L, np.inf)
    uf_prev = np.zeros(L)
    uf = np.zeros(L)
    x = x0.copy()
    for k in range(nx):
        X[0, k] = x[k]
    xnew = np.empty(nx)
    # RK4 work arrays (plant_mode 1)
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xs = np.empty(nx)
    zr0 = np.empty(4)
    zrm = np.empty(4)
    zr1 = np.empty(4)
    zrd = np.empty(4)
    yfull = np.empty(nx)
    work = np.empty(12)
    atol = 1e-9 * Tc
    inv_dt = 1.0 / dt  # the road rate of each grid interval: a multiply, not a divide, per step
    for n in range(n_ticks):
        t = n * Tc
        # 1. sensor nodes
        if n % ticks_per_sample == 0:
            l = n // ticks_per_sample
            if plant_mode >= 1:
                i0 = n * n_sub
                for j in range(4):
                    zr0[j] = zr[i0, j]
                    if i0 > 0:
                        zrd[j] = (zr[i0, j] - zr[i0 - 1, j]) * inv_dt
                    else:
                        zrd[j] = 0.0
                _rhs_work(x, uf_prev, zr0, zrd, p_full, yfull, work)
            for c in range(L):
                if plant_mode == 0:
                    y = 0.0
                    for k in range(nx):
                        y += Cy[c, k] * x[k]
                    for j in range(L):
                        y += Dy[c, j] * uf_prev[j]
                else:
                    y = yfull[7] - p_full[12 + c] * yfull[8] + p_full[16 + c] * yfull[9]
                Ys[c, l] = y
                for k in range(nc):
                    xc_snap[c, l, k] = xc[c, k]
                # the sensor node's trigger decision (netsus.network.triggers): transmit y_l?
                # trig[c] holds TRIG_PARAMS; ts[c] is the node state [y_last, i_last, v_dyn,
                # has_sent]; E2, Y2, Z2[c] are ring buffers (window_samples long) of e_m^2, y_m^2,
                # zeta_m^2 for the integral trigger. Written out here, not called: an inlined
                # function with array arguments pays reference counting on every call (about
                # 40 ns per decision, 5 % of the full-car kernel).
                kind = int(trig[c, 0])
                eps2 = trig[c, 1]
                N = int(trig[c, 2])
                force = int(trig[c, 3])
                h_trig = trig[c, 8]
                first = ts[c, 3] == 0.0
                e = 0.0 if first else ts[c, 0] - y
                since = 0 if first else l - int(ts[c, 1])
                s = first
                slot = l % N
                if kind == 2:
                    E2[c, slot] = e * e
                    Y2[c, slot] = y * y
                    Z2[c, slot] = ts[c, 0] * ts[c, 0]
                if not first:
                    if kind == 0:
                        s = True
                    elif kind == 1:
                        s = e * e > eps2 * y * y
                    elif kind == 2:
                        if int(trig[c, 4]) == 0:
                            cnt = since if since < N else N
                        else:
                            cnt = l + 1 if l + 1 < N else N
                        se = 0.0
                        sy = 0.0
                        sz = 0.0
                        for k in range(cnt):
                            j = (l - k) % N
                            se += E2[c, j]
                            sy += Y2[c, j]
                            sz += Z2[c, j]
                        rhs_mode = int(trig[c, 5])
                        if rhs_mode == 0:
                            rhs = eps2 * sy
                        elif rhs_mode == 1:
                            rhs = eps2 * cnt * y * y
                        else:
                            rhs = eps2 * sz
                        s = se > rhs
                    elif kind == 3:
                        q = h_trig * (eps2 * y * y - e * e)
                        s = ts[c, 2] + trig[c, 7] * q < 0.0
                    if force > 0 and since >= force:
                        s = True
                if s:
                    ts[c, 0] = y
                    ts[c, 1] = l
                    ts[c, 3] = 1.0
                    e = 0.0
                    if kind == 2:
                        E2[c, slot] = 0.0
                        Z2[c, slot] = y * y
                if kind == 3:
                    v = trig[c, 6] * ts[c, 2] + h_trig * (eps2 * y * y - e * e)
                    ts[c, 2] = v if v > 0.0 else 0.0
                sent[c, l] = s
                if s and not lost[c, l]:
                    a = l * h + tau[c, l]
                    if reorder == 0:
                        if a < last_arr[c]:
                            a = last_arr[c]
                        last_arr[c] = a
                    arrival[c, l] = a
                    if a < next_arr[c]:
                        next_arr[c] = a
                    pkt[c, n_pkt[c]] = l
                    n_pkt[c] += 1
        # 2-3. holds and controller nodes
        for c in range(L):
            if next_arr[c] <= t + atol:  # a packet is due: deliver it (and any other due one)
                next_arr[c] = _deliver(c, n, t, atol, pkt, n_pkt, first_pending, done, arrival, Ys, held_y,
                                       held_idx, held_arr, applied)
            u = 0.0
            if ctrl_on[c]:
                # one exact controller tick (eq. 8), written out here: as a called (even inlined)
                # function it made the whole tick loop about 2x slower
                r = rho_idx[c, n]
                hy = held_y[c]
                u = Dc[r] * hy
                for k in range(nc):
                    u += Cc[r, k] * xc[c, k]
                for i in range(nc):
                    acc = Bd[r, i] * hy
                    for k in range(nc):
                        acc += Ad[r, i, k] * xc[c, k]
                    xn[i] = acc
                if delay_mode >= 0 and held_idx[c] >= 0:
                    j = held_idx[c]
                    if delay_mode == 1:  # sub-interval reading of eq. (12)
                        j = held_idx[c] + int((t - held_arr[c] + atol) / h)
                        jmax = n // ticks_per_sample
                        if j > jmax:
                            j = jmax
                    for i in range(nc):
                        acc = 0.0
                        for k in range(nc):
                            acc += Bdd[r, i, k] * xc_snap[c, j, k]
                        xn[i] += acc
                for i in range(nc):
                    xc[c, i] = xn[i]
            uf[c] = rho_tick[c, n] * u
            U[c, n] = u
            UF[c, n] = uf[c]
            YH[c, n] = held_y[c]
        # 4. plant
        for sidx in range(n_sub):
            i0 = n * n_sub + sidx
            if plant_mode == 0 and nx == 4:
                # the quarter car, written out on scalars (numba does not unroll the 4 x 4 loops)
                x0, x1, x2, x3 = x[0], x[1], x[2], x[3]
                for i in range(4):
                    acc = Phi[i, 0] * x0 + Phi[i, 1] * x1 + Phi[i, 2] * x2 + Phi[i, 3] * x3
                    for c in range(L):
                        acc += Gu[i, c] * uf[c]
                    for j in range(Gw.shape[1]):
                        acc += Gw[i, j] * w[i0, j]
                    x[i] = acc
            elif plant_mode == 0:
                for i in range(nx):
                    acc = 0.0
                    for c in range(L):
                        acc += Gu[i, c] * uf[c]
                    for j in range(Gw.shape[1]):
                        acc += Gw[i, j] * w[i0, j]
                    for k in range(nx):
                        acc += Phi[i, k] * x[k]
                    xnew[i] = acc
                for i in range(nx):
                    x[i] = xnew[i]
            else:
                for j in range(4):
                    zr0[j] = zr[i0, j]
                    zr1[j] = zr[i0 + 1, j]
                    zrm[j] = 0.5 * (zr0[j] + zr1[j])
                    zrd[j] = (zr1[j] - zr0[j]) * inv_dt
                _rhs_work(x, uf, zr0, zrd, p_full, k1, work)
                _write_outputs(x, uf, k1, work, p_full, OUT, i0)
                for i in range(nx):
                    xs[i] = x[i] + 0.5 * dt * k1[i]
                _rhs_work(xs, uf, zrm, zrd, p_full, k2, work)
                if plant_mode == 2:
                    # Kutta's third-order method (Hairer, Norsett, Wanner, Solving ODEs I, Table 1.1)
                    for i in range(nx):
                        xs[i] = x[i] - dt * k1[i] + 2.0 * dt * k2[i]
                    _rhs_work(xs, uf, zr1, zrd, p_full, k3, work)
                    for i in range(nx):
                        x[i] += dt / 6.0 * (k1[i] + 4.0 * k2[i] + k3[i])
                else:
                    # classical RK4
                    for i in range(nx):
                        xs[i] = x[i] + 0.5 * dt * k2[i]
                    _rhs_work(xs, uf, zrm, zrd, p_full, k3, work)
                    for i in range(nx):
                        xs[i] = x[i] + dt * k3[i]
                    _rhs_work(xs, uf, zr1, zrd, p_full, k4, work)
                    for i in range(nx):
                        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            for i in range(nx):
                X[i0 + 1, i] = x[i]
        for c in range(L):
            uf_prev[c] = uf[c]
    if plant_mode >= 1:
        i0 = n_steps
        for j in range(4):
            zr0[j] = zr[i0, j]
            zrd[j] = 0.0
        _rhs_work(x, uf, zr0, zrd, p_full, k1, work)
        _write_outputs(x, uf, k1, work, p_full, OUT, i0)
    return X, U, UF, YH, Ys, sent, arrival, applied


def compose_tick(Phi, Gu, Gw, n_sub):
    """The plant over one controller tick of ``n_sub`` exact sub-steps.

    With u_f held over the tick and w_s on sub-step s (Franklin, Powell, Workman sec. 4.3.3
    applied ``n_sub`` times): ``x_{n+1} = Phi^S x_n + (sum_{k<S} Phi^k Gu) u_f + sum_s
    Phi^{S-1-s} Gw w_s``. Returns ``(PhiT, GuT (nx,), GwT (nx, S))``, built from products of
    the sub-step matrix, so the tick states equal the sub-step recursion up to rounding.
    """
    P = [np.eye(Phi.shape[0])]
    for _ in range(n_sub):
        P.append(P[-1] @ Phi)
    GuT = sum(P[k] @ Gu for k in range(n_sub))
    GwT = np.column_stack([P[n_sub - 1 - s] @ Gw for s in range(n_sub)])
    return P[n_sub], GuT, GwT


@njit(cache=True, error_model="numpy", fastmath=CONTRACT)
def _fill_substeps(Xt, UF, w, Phi, Gu, Gw, C, Du, Dw, Y0, n_sub, X, Y):
    """Sub-step recursion of a 4-state plant inside every tick, written out on scalars (numba
    does not unroll the 4 x 4 loops; this runs about 3x faster than the loop form)."""
    n_ticks = UF.shape[0]
    m = C.shape[0]
    p00, p01, p02, p03 = Phi[0, 0], Phi[0, 1], Phi[0, 2], Phi[0, 3]
    p10, p11, p12, p13 = Phi[1, 0], Phi[1, 1], Phi[1, 2], Phi[1, 3]
    p20, p21, p22, p23 = Phi[2, 0], Phi[2, 1], Phi[2, 2], Phi[2, 3]
    p30, p31, p32, p33 = Phi[3, 0], Phi[3, 1], Phi[3, 2], Phi[3, 3]
    for n in range(n_ticks + 1):
        x0, x1, x2, x3 = Xt[n, 0], Xt[n, 1], Xt[n, 2], Xt[n, 3]
        last = n == n_ticks
        uf = UF[n - 1] if last else UF[n]
        for s in range(1 if last else n_sub):
            i = n * n_sub + s
            wi = w[i - 1] if last else w[i]
            X[i, 0] = x0
            X[i, 1] = x1
            X[i, 2] = x2
            X[i, 3] = x3
            for r in range(m):
                Y[i, r] = (Du[r] * uf + Dw[r] * wi + C[r, 0] * x0 + C[r, 1] * x1 + C[r, 2] * x2 + C[r, 3] * x3) + Y0[r]
            y0 = Gu[0] * uf + Gw[0] * wi + p00 * x0 + p01 * x1 + p02 * x2 + p03 * x3
            y1 = Gu[1] * uf + Gw[1] * wi + p10 * x0 + p11 * x1 + p12 * x2 + p13 * x3
            y2 = Gu[2] * uf + Gw[2] * wi + p20 * x0 + p21 * x1 + p22 * x2 + p23 * x3
            y3 = Gu[3] * uf + Gw[3] * wi + p30 * x0 + p31 * x1 + p32 * x2 + p33 * x3
            x0, x1, x2, x3 = y0, y1, y2, y3


def fill_substeps(Xt, UF, w, Phi, Gu, Gw, rows=(), compiled=True, out=None):
    """States (and linear outputs) on the sub-step grid from the tick-start states.

    Inside tick n the sub-step recursion ``x <- Phi x + Gu u_f,n + Gw w_i`` (the kernel
    docstring's step 4) restarts from the kernel's tick-start state x_n, so the grid states
    are those of the sub-step recursion up to rounding (no drift: each tick restarts).
    ``rows`` are outputs ``(c, d_u, d_w[, y_0])`` with ``y_i = (c x_i + d_u u_f,n + d_w w_i) + y_0``
    (y_0 a constant, default 0, added last; w_i of the
    sub-step starting at grid point i; the last grid point uses the last tick's u_f and the
    last w). Returns ``(X (n_steps+1, nx), Y (n_steps+1, len(rows)))``, written into ``out``
    (a pair of C-contiguous float arrays of those shapes) if given.
    """
    nx = Xt.shape[1]
    if nx != 4:
        raise ValueError(f"fill_substeps is written for the 4-state quarter car; got {nx} states")
    C = np.array([np.asarray(r[0], dtype=float).reshape(nx) for r in rows]).reshape(len(rows), nx)
    Du = np.array([float(r[1]) for r in rows])
    Dw = np.array([float(r[2]) for r in rows])
    Y0 = np.array([float(r[3]) if len(r) > 3 else 0.0 for r in rows])
    n_sub = w.size // UF.size
    fn = _fill_substeps if compiled else _fill_substeps.py_func
    if out is None:  # numpy-allocated (huge pages for large arrays; netsus.sim._memory)
        out = float_block((w.size + 1, nx), (w.size + 1, len(rows)))
    X, Y = out
    if X.shape != (w.size + 1, nx) or Y.shape != (w.size + 1, len(rows)):
        raise ValueError(f"fill_substeps: out must have shapes {(w.size + 1, nx)} and {(w.size + 1, len(rows))}")
    fn(np.ascontiguousarray(Xt), np.ascontiguousarray(UF), np.ascontiguousarray(w), Phi,
       np.ascontiguousarray(np.ravel(Gu)), np.ascontiguousarray(np.ravel(Gw)), C, Du, Dw, Y0, n_sub, X, Y)
    return X, Y


def run_quarter_car(Phi, Gu, Gw, C1, D1, w, rho_tick, x0, n_sub, ticks_per_sample, Tc,
                    ctrl_on, Ad, Bd, Bdd, Cc, Dc, rho_idx, delay_mode, trig, tau, lost, reorder,
                    compiled=True, rows=()):
    """The single-loop quarter car through :func:`run_loops` (plant_mode 0).

    Shapes as for one loop: Gu, Gw, C1 (nx,), w (n_steps,), rho_tick,
    rho_idx (n_ticks,), trig (9,), tau, lost (n_samples,). The kernel steps the plant
    once per controller tick with the composed tick matrices (:func:`compose_tick`;
    nothing in the loop needs the states inside a tick), and the sub-step states are
    filled in afterwards (:func:`fill_substeps`) with the outputs ``rows``. Returns X,
    U, UF, YH, Ys, sent, arrival, applied without the loop index, then Y (the rows).
    """
    fn = run_loops if compiled else run_loops.py_func
    PhiT, GuT, GwT = compose_tick(Phi, Gu, Gw, n_sub)
    n_ticks = rho_tick.shape[0]
    nx, n_grid = x0.shape[0], w.size + 1
    # every large array of the run in one allocation (netsus.sim._memory)
    Xt, U, UF, YH, X, Y = float_block((n_ticks + 1, nx), (1, n_ticks), (1, n_ticks), (1, n_ticks),
                                      (n_grid, nx), (n_grid, len(rows)))
    out = fn(0, PhiT, GuT.reshape(-1, 1), np.ascontiguousarray(GwT), C1.reshape(1, -1), np.array([[D1]]),
             np.zeros(1), np.ascontiguousarray(w.reshape(n_ticks, n_sub)), np.zeros((1, 4)),
             rho_tick.reshape(1, -1), x0, 1, ticks_per_sample, Tc, np.array([ctrl_on]), Ad, Bd, Bdd, Cc, Dc,
             rho_idx.reshape(1, -1), delay_mode, trig.reshape(1, -1), tau.reshape(1, -1), lost.reshape(1, -1),
             reorder, np.zeros((0, 1)), Xt, U, UF, YH)
    X, Y = fill_substeps(Xt, UF[0], w, Phi, Gu, Gw, rows, compiled=compiled, out=(X, Y))
    return (X,) + tuple(a[0] for a in out[1:]) + (Y,)

"""The sound certificate: an LMI analysis of a fixed DOFC on the real, discrete, networked loop.

What it proves (for the stated assumptions) -- exponential stability and an L2 gain
``gamma`` from the road velocity ``w = zr'`` to the objective output ``z`` (continuous
time), for every delay sequence in ``[tau_m, tau_M]`` without reordering (FIFO or
drop-stale), the static relative trigger ``|y_l - y_last|^2 <= sigma |y_l|^2`` (sigma =
``trigger.epsilon_squared``; periodic transmission is sigma = 0) and every actuator
effectiveness ``rho(t)`` in ``[rho_min, rho_max]``, constant or time-varying (held over a
controller tick), with one controller (no online rho). Plus energy-to-peak bounds of
the hard-limit channels (travel, tyre load, force).

**Model: the loop at the controller rate, no approximation.** The controller is the
standard continuous DOFC ``x_c' = A_c x_c + B_c y~``, ``u = C_c x_c`` (no feed-through,
no delayed controller-state term), run at 400 Hz as its exact ZOH discretisation
(``netsus.control.discretise_zoh``: exact because ``y~`` changes only at ticks). The
plant is discretised exactly over a tick with the force held (Franklin, Powell,
Workman, sec. 4.3.3). Sensor samples every ``N = h / T`` ticks, ``y_l = C1 x + D1
rho u_{lN-1}`` (the left limit: the force of the last tick is in it), packets used
from the first tick at or after their arrival, so a delay ``tau`` costs
``ceil(tau / T)`` ticks. With ``theta_k = [x_k; x_c[k]; u_{k-1}]``::

    theta_{k+1} = A0(rho_k) theta_k + A1(rho_s) theta_{k - d_k} + A2 e_k + A3 omega_k
    y_s         = Xi(rho_s) theta_s

This is the delay-system model of sampled, event-triggered transmission (Yue, Tian, Han,
IEEE TAC 58(2), 2013; Peng, Han, IEEE TAC 58(4), 2013) written at the tick rate:
splitting each hold interval at the (real or hypothetical) arrivals of the untransmitted
samples, ``y~_k = y_{s(k)} + e_k`` with ``d_k = k - s(k)`` in ``[d1, d2] = [ceil(tau_m/T),
N + ceil(tau_M/T) - 1]`` and ``e_k = y_last - y_{s(k)}`` obeying the trigger bound (a
skipped or stale packet gets an empty sub-interval, so FIFO ties and drop-stale
arrivals are covered; lost packets are not).

**Road input.** Over a tick, ``int e^{A(T-s)} B1 w(s) ds = W^{1/2} omega_k`` with ``W`` the
tick gramian and ``|omega_k| <= ||w||_{L2(tick)}`` (the map is a co-isometry), so
``sum |omega_k|^2 <= ||w||_2^2``. The output over a tick splits into the part driven by
``(x_k, f_k)``, whose energy is exactly ``[x_k; f_k]' M [x_k; f_k]`` (Van Loan gramian
``M``; ``z_k = L' [x_k; f_k]`` with ``M = L L'``), and the part driven by ``w`` inside the
tick, whose L2 gain is at most ``sqrt(c_T)`` (its Hilbert-Schmidt norm,
``c_T = B1' int_0^T (T - t) e^{A't} Cz' Cz e^{At} dt B1``). Hence (triangle inequality)
``||z||_2 <= (gamma_d + sqrt(c_T)) ||w||_2`` where ``gamma_d`` is the discrete level.

**LMI.** Lyapunov-Krasovskii functional of the discrete delay system (Fridman, *Introduction
to time-delay systems*, 2014, ch. 6)::

    V = th'P th + sum_{k-d1}^{k-1} th'Q1 th + sum_{k-d2}^{k-d1-1} th'Q2 th
        + d1 sum_{j=-d1}^{-1} sum_{i=k+j}^{k-1} dth'R1 dth + d12 sum_{j=-d2}^{-d1-1} sum_{i=k+j}^{k-1} dth'R2 dth

with the discrete Jensen inequality on the constant part and the reciprocally convex
combination (Park, Ko, Jeong, Automatica 47, 2011) on the time-varying part
(``[[R2, S], [S', R2]] >= 0``), the trigger bound as a pointwise S-procedure term
``lambda (sigma |Xi theta_{k-d}|^2 - |e_k|^2) >= 0`` and the H-infinity supply ``|z_k|^2 -
gamma_d^2 |omega_k|^2``, all Schur-complemented so that the matrix is **affine in
(rho_k, rho_s)**: with rho-independent controller and Lyapunov matrices, a convex
combination of negative definite matrices is negative definite, so the four corners of
``[rho_min, rho_max]^2`` cover every rho, constant or varying (``constant_rho=True``
imposes the two diagonal corners only: valid for constant rho).

Energy-to-peak: ``V_k <= gamma_d^2 ||w||^2`` and ``V_k >= theta_k' P theta_k`` give
``|r theta_k| <= gamma_d sqrt(r P^-1 r') ||w||_2`` at the ticks; between ticks, ``r(t) =
c [e^{At}, 0, Gamma(t) rho C_c]`` on a grid of ``peak_grid`` points per tick (maximised
over the rho ends: ``r P^-1 r'`` is convex in rho) plus the within-tick road term
``sqrt(int_0^T |c e^{As} B1|^2 ds) ||w||_2``.

Numerics: states balanced (diagonal similarity, LAPACK gebal), force in kN, strict
inequalities with a margin, Clarabel, every LMI re-checked in numpy
(``_sdp.recheck``); a point that fails is never a certificate.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..control import ControllerMatrices, discretise_zoh
from ._sdp import LmiCheck, recheck, solve_problem
from .closed_loop import state_balance
from .sound_objective import ObjectivePlant, objective_plant

__all__ = ["TickLoop", "tick_loop", "delay_range_ticks", "sound_analysis", "SoundCertificate"]


def _gramian(F: np.ndarray, Q: np.ndarray, t: float) -> np.ndarray:
    """int_0^t e^{F's} Q e^{Fs} ds (Van Loan 1978)."""
    from ..bound.model import van_loan_gramian

    return van_loan_gramian(F, Q, t)


_TRUNC = 0.0
_BAL = False


def _psd_sqrt(W: np.ndarray) -> np.ndarray:
    ev, U = np.linalg.eigh(0.5 * (W + W.T))
    return (U * np.sqrt(np.clip(ev, 0.0, None))) @ U.T


def delay_range_ticks(problem) -> tuple[int, int]:
    """``[d1, d2] = [ceil(tau_m / T), N + ceil(tau_M / T) - 1]`` (controller ticks; module docstring)."""
    net = problem.network
    T, N = net.controller_period, net.ticks_per_sample
    dm = int(np.ceil(net.delay_min / T - 1e-9))
    dM = int(np.ceil(net.delay_max / T - 1e-9))
    return dm, N + dM - 1


@dataclass(frozen=True)
class TickLoop:
    """Plant data of the tick model (independent of the controller)."""

    Phi: np.ndarray
    Gam: np.ndarray
    Wh: np.ndarray          # W^{1/2}
    L: np.ndarray           # M = L L'
    c_T: float
    C1: np.ndarray
    D1: np.ndarray
    peak_rows: dict         # name -> (list of (c e^{At}, c Gamma(t) + d) over the grid, within-tick road gain, limit)
    T: float
    plant: ObjectivePlant


def tick_loop(problem, peak_grid: int = 8) -> TickLoop:
    """Exact tick discretisation of the objective plant (module docstring)."""
    pl = objective_plant(problem, certificate=True)
    T = problem.network.controller_period
    A, B, B1 = pl.A, pl.B, pl.B1
    n, nu = A.shape[0], B.shape[1]
    F = np.block([[A, B], [np.zeros((nu, n + nu))]])
    E = sla.expm(F * T)
    Phi, Gam = E[:n, :n], E[:n, n:]
    W = _gramian(A.T, B1 @ B1.T, T)
    CD = np.hstack([pl.Cz, pl.Dz])
    M = _gramian(F, CD.T @ CD, T)
    ev, U = np.linalg.eigh(0.5 * (M + M.T))
    L = U * np.sqrt(np.clip(ev, 0.0, None))
    J = np.block([[A, np.eye(n)], [np.zeros((n, n)), A]])
    Qi = np.zeros((2 * n, 2 * n))
    Qi[:n, :n] = pl.Cz.T @ pl.Cz
    Wg = _gramian(J, Qi, T)
    N_ = T * Wg[:n, :n] - Wg[n:, :n].T if False else T * Wg[:n, :n] - Wg[:n, n:]
    c_T = float(np.trace(B1.T @ N_ @ B1))
    rows = {}
    for name, (c, d, lim) in pl.peaks.items():
        grid = []
        for t in np.linspace(0.0, T, int(peak_grid) + 1):
            Et = sla.expm(F * t)
            grid.append((c @ Et[:n, :n], c @ Et[:n, n:] + d))
        road = float(np.sqrt(max(0.0, (c @ W @ c.T).item())))
        rows[name] = (grid, road, lim)
    Wh = _psd_sqrt(W)
    if _TRUNC:
        U, sv, _ = np.linalg.svd(Wh); Wh = U[:, sv > _TRUNC * sv[0]] * sv[sv > _TRUNC * sv[0]]
        U, sv, _ = np.linalg.svd(L); L = U[:, sv > _TRUNC * sv[0]] * sv[sv > _TRUNC * sv[0]]
    return TickLoop(Phi, Gam, Wh, L, max(c_T, 0.0), pl.C1, pl.D1, rows, T, pl)


def loop_matrices(tl: TickLoop, ctrl: ControllerMatrices, rho_now: float, rho_s: float, force_unit: float = 1.0):
    """A0, A1, A2, A3, Cz, Xi of the tick model at (rho_k, rho_s); u in units of ``force_unit`` N."""
    if np.any(ctrl.D != 0) or ctrl.has_delay_term:
        raise ValueError("the sound analysis covers the standard DOFC (D = 0, no delayed controller-state term)")
    Ad, Bd, _ = discretise_zoh(ctrl, tl.T)
    Cd = ctrl.C * (1.0 / force_unit)            # u in force units
    Bd = Bd
    n, nc = tl.Phi.shape[0], Ad.shape[0]
    nt = n + nc + 1
    Gam = tl.Gam * force_unit
    D1 = tl.D1 * force_unit
    A0 = np.zeros((nt, nt))
    A0[:n, :n] = tl.Phi
    A0[:n, n:n + nc] = rho_now * Gam @ Cd
    A0[n:n + nc, n:n + nc] = Ad
    A0[n + nc:, n:n + nc] = Cd
    Xi = np.hstack([tl.C1, np.zeros((1, nc)), rho_s * D1])
    A1 = np.zeros((nt, nt))
    A1[n:n + nc] = Bd @ Xi
    A2 = np.zeros((nt, 1))
    A2[n:n + nc] = Bd
    nw = tl.Wh.shape[1]
    A3 = np.zeros((nt, nw))
    A3[:n] = tl.Wh
    Lx, Lu = tl.L[:n].T, tl.L[n:].T * force_unit
    Cz = np.hstack([Lx, rho_now * Lu @ Cd, np.zeros((Lx.shape[0], 1))])
    return A0, A1, A2, A3, Cz, Xi


def _passive_hinf(pl: ObjectivePlant) -> float:
    from .norms import hinf_norm

    g, _ = hinf_norm(pl.A, pl.B1, pl.Cz, np.zeros((pl.Cz.shape[0], pl.B1.shape[1])))
    return float(g)


def _scaling(m, G) -> np.ndarray:
    """Diagonal state scaling: unit variance of every state of the delay-free tick loop driven by omega
    (its discrete controllability gramian), else gebal balancing."""
    A0, A1, A2, A3 = m[:4]
    Acl = A0 + A1
    if np.max(np.abs(np.linalg.eigvals(Acl))) < 1.0 - 1e-9:
        Wc = sla.solve_discrete_lyapunov(Acl, A3 @ A3.T)
        d = np.sqrt(np.clip(np.diag(Wc), 0.0, None))
        if np.all(np.isfinite(d)) and d.max() > 0:
            d = np.maximum(d, 1e-3 * d.max())
            return np.diag(d / np.sqrt(np.mean(d * d)))
    return state_balance(G)


@dataclass
class SoundCertificate:
    """Outcome of :func:`sound_analysis` (plain data; ``to_dict`` for JSON)."""

    status: str                     # "certified", "infeasible", "solver_error", "recheck_failed"
    gamma: float | None = None      # continuous-time L2 gain bound w -> z
    gamma_discrete: float | None = None
    gamma_within_tick: float = 0.0
    margins: dict = field(default_factory=dict)
    peaks: dict = field(default_factory=dict)      # name -> {"gain", "bound", "limit", "met"}
    limits_met: bool | None = None
    delay_ticks: tuple = ()
    sigma: float = 0.0
    rho_corners: list = field(default_factory=list)
    message: str = ""
    solve_seconds: float = 0.0
    n_solves: int = 0
    build_seconds: float = 0.0
    n_variables: int = 0
    lmi_sizes: list = field(default_factory=list)

    @property
    def certified(self) -> bool:
        return self.status == "certified"

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("status", "gamma", "gamma_discrete", "gamma_within_tick", "margins",
                                              "peaks", "limits_met", "delay_ticks", "sigma", "rho_corners",
                                              "message", "solve_seconds", "n_solves", "build_seconds", "n_variables",
                                              "lmi_sizes")}


def sound_analysis(controller, problem, *, sigma: float | None = None, constant_rho: bool = False,
                   tl: TickLoop | None = None, margin: float = 1e-6, peak_grid: int = 8,
                   bound: float = 1e4, gamma_guess: float | None = None,
                   gamma_lower: float | None = None, rel_tol: float = 0.01, debug: bool = False) -> SoundCertificate:
    """Certify a fixed (non-scheduled) DOFC on ``problem`` (module docstring); minimise gamma_d^2.

    ``sigma``: trigger threshold (default ``problem.trigger.epsilon_squared``; 0 = periodic).
    Never raises for an infeasible LMI: the status says so.
    """
    import cvxpy as cp

    t0 = time.perf_counter()
    if getattr(controller, "scheduled", False):
        raise ValueError("the sound analysis certifies one controller for all rho (not a scheduled one)")
    ctrl = controller.at(1.0) if hasattr(controller, "at") else controller
    sigma = float(problem.trigger.epsilon_squared if sigma is None else sigma)
    tl = tl or tick_loop(problem, peak_grid)
    fu = problem.solver.force_unit if problem.solver.scale else 1.0
    lo, hi = problem.faults.effectiveness_min, problem.faults.effectiveness_max
    ends = [hi] if hi == lo else [hi, lo]
    corners = [(a, a) for a in ends] if constant_rho else [(a, b) for a in ends for b in ends]
    mats = [loop_matrices(tl, ctrl, a, b, fu) for a, b in corners]
    d1, d2 = delay_range_ticks(problem)
    d12 = d2 - d1
    # balancing similarity theta = D theta_s
    G = sum(np.abs(m[0] - np.eye(m[0].shape[0])) + np.abs(m[1]) for m in mats)
    D = (_scaling(mats[0], G) if not _BAL else state_balance(G)) if problem.solver.scale else np.eye(G.shape[0])
    Di = np.linalg.inv(D)
    # z scaled to order one: zs = z / zref (zref = the passive H-infinity norm of the objective), gamma_s = gamma / zref
    zref = _passive_hinf(tl.plant)
    # e and the trigger's y in units of ys (the measured output's size in the scaled coordinates)
    ys = float(np.sqrt(np.mean([float(np.sum((m[5] @ D) ** 2)) for m in mats]))) or 1.0
    mats = [(Di @ A0 @ D, Di @ A1 @ D, (Di @ A2) * ys, Di @ A3, (Cz @ D) / zref, (Xi @ D) / ys)
            for A0, A1, A2, A3, Cz, Xi in mats]
    nt = mats[0][0].shape[0]
    nw = mats[0][3].shape[1]
    nz = mats[0][4].shape[0]
    use1 = d1 > 0
    # block vector: th_k, th_{k-d1}, th_{k-d}, th_{k-d2}, e, omega
    sizes = [nt, nt, nt, nt, 1, nw]
    off = np.cumsum([0] + sizes)
    nx = int(off[-1])
    Es = [np.eye(nx)[off[i]:off[i + 1]] for i in range(6)]
    E0, E1, E2, E3, E4, E5 = Es
    if not use1:
        E1 = E0
    P = cp.Variable((nt, nt), symmetric=True)
    Q1 = cp.Variable((nt, nt), symmetric=True)
    Q2 = cp.Variable((nt, nt), symmetric=True)
    R1 = cp.Variable((nt, nt), symmetric=True)
    R2 = cp.Variable((nt, nt), symmetric=True)
    S = cp.Variable((nt, nt))
    lam = cp.Variable(nonneg=True)
    g2 = cp.Parameter(nonneg=True)
    tm = cp.Variable()
    It = np.eye(nt)

    def build(A0, A1, A2, A3, Cz, Xi, backend, V):
        P_, Q1_, Q2_, R1_, R2_, S_, lam_, g2_ = V
        Aa = A0 @ E0 + A1 @ E2 + A2 @ E4 + A3 @ E5
        H = Aa - E0
        nu_ = np.vstack([E1 - E2, E2 - E3])
        if backend == "cvxpy":
            RS = cp.bmat([[R2_, S_], [S_.T, R2_]])
        else:
            RS = np.block([[R2_, S_], [S_.T, R2_]])
        # theta_{k+1}' P theta_{k+1} - theta_k' P theta_k = sym(theta_k' P H xi) + (H xi)' P (H xi), H = Aa - E0:
        # the increment form keeps the LMI well conditioned (A0 is close to I at the tick rate)
        X = P_ + (d1 * d1) * R1_ + (d12 * d12) * R2_ if use1 else P_ + (d12 * d12) * R2_
        PH = E0.T @ P_ @ H
        Pi = (PH + PH.T + E1.T @ Q2_ @ E1 - E3.T @ Q2_ @ E3 - nu_.T @ RS @ nu_
              - g2_ * (E5.T @ E5) - lam_ * (E4.T @ E4))
        if use1:
            Pi = Pi + E0.T @ Q1_ @ E0 - E1.T @ Q1_ @ E1 - (E0 - E1).T @ R1_ @ (E0 - E1)
        cols = [(H.T @ X, -X)]
        cols.append((Cz @ np.eye(nt) @ E0 if False else (Cz @ E0).T, -np.eye(nz)))
        if sigma > 0:
            cols.append(((np.sqrt(sigma) * (Xi @ E2)).T * lam_ if backend == "numpy" else
                         (np.sqrt(sigma) * (Xi @ E2)).T @ cp.reshape(lam_, (1, 1), order="C"),
                         -lam_ * np.eye(1) if backend == "numpy" else -cp.reshape(lam_, (1, 1), order="C")))
        k = len(cols)
        rows = [[Pi] + [c for c, _ in cols]]
        for i, (c, dblk) in enumerate(cols):
            r = [c.T]
            for j in range(k):
                r.append(dblk if i == j else np.zeros((c.shape[1], cols[j][0].shape[1])))
            rows.append(r)
        return cp.bmat(rows) if backend == "cvxpy" else np.block(rows)

    V = (P, Q1, Q2, R1, R2, S, lam, g2)
    lmis = [build(*m, "cvxpy", V) for m in mats]
    cons = []
    for M in lmis:
        Ms = 0.5 * (M + M.T)
        cons.append(Ms << -tm * np.eye(M.shape[0]))
    cons += [P >> tm * It, Q2 >> 0, R2 >> 0, cp.bmat([[R2, S], [S.T, R2]]) >> 0]
    if use1:
        cons += [Q1 >> 0, R1 >> 0]
    # bounded variables (the margin would otherwise grow with them), fixed gamma^2: maximise the margin.
    # A fixed-gamma feasibility problem has an interior optimum and is far better conditioned than
    # minimising gamma^2 (Clarabel ends with NumericalError there); gamma^2 is bisected.
    cons += [P << bound * It, lam <= bound, tm <= 1.0]
    prob = cp.Problem(cp.Maximize(tm), cons)
    build_s = time.perf_counter() - t0
    so = problem.solver
    out = SoundCertificate(status="", delay_ticks=(d1, d2), sigma=sigma, rho_corners=[list(c) for c in corners],
                           build_seconds=build_s,
                           n_variables=int(sum(np.prod(x.shape) for x in prob.variables())),
                           lmi_sizes=[int(M.shape[0]) for M in lmis])

    def attempt(gs2: float):
        """Solve at gamma_s^2 = gs2; return (values, margins) of a re-checked point or None."""
        g2.value = float(gs2)
        status, secs = solve_problem(prob, so.solver, max(so.max_iters, 300), so.verbose, so.threads, so.tolerance)
        out.solve_seconds += secs
        out.n_solves += 1
        if debug:
            print("attempt", gs2, status, None if tm.value is None else float(tm.value))
        if status not in ("optimal", "optimal_inaccurate") or tm.value is None or not float(tm.value) > margin:
            return None, status
        vals = [np.array(x.value, dtype=float) if np.ndim(x.value) else float(x.value) for x in V]
        vals = [0.5 * (x + x.T) if isinstance(x, np.ndarray) and i != 5 else x for i, x in enumerate(vals)]
        vals[6] = max(float(vals[6]), 0.0)
        vals[7] = float(gs2)
        res = _checks(vals)
        if res[1]:
            return None, "recheck_failed: " + ", ".join(f"{n} by {x:.3g}" for n, x in res[1])
        return (vals, res[0]), status

    def _checks(vals):
        checks = [LmiCheck(f"sound LMI (rho_k={a:g}, rho_s={b:g}) < 0", build(*m, "numpy", vals), "neg")
                  for (a, b), m in zip(corners, mats)]
        checks.append(LmiCheck("P > 0", vals[0], "pos"))
        checks.append(LmiCheck("Q2 >= 0", vals[2], "psd"))
        checks.append(LmiCheck("[R2 S; S' R2] >= 0", np.block([[vals[4], vals[5]], [vals[5].T, vals[4]]]), "psd"))
        if use1:
            checks += [LmiCheck("Q1 >= 0", vals[1], "psd"), LmiCheck("R1 >= 0", vals[3], "psd")]
        if sigma > 0:
            checks.append(LmiCheck("lambda >= 0", np.atleast_2d(vals[6]), "psd"))
        return recheck(checks, so.recheck_tol)

    # bisection on gamma_s (scaled: passive = 1) in log space
    best, last = None, ""
    hi = float(gamma_guess) / zref if gamma_guess else 1.5
    hi = max(hi, 0.5)
    for _ in range(6):                       # find a feasible upper level
        r, last = attempt(hi * hi)
        if r is not None:
            best = (hi, r)
            break
        hi *= 2.0
    if best is None:
        out.status = "infeasible"
        out.message = (f"sound LMI not feasible for this controller up to gamma = {hi / 2.0 * zref:.4g} "
                       f"({last}); no certificate")
        return out
    lo = 0.0 if not gamma_lower else float(gamma_lower) / zref
    hi = best[0]
    while hi - lo > rel_tol * hi:
        mid = np.sqrt(max(lo, 0.25 * hi) * hi) if lo > 0 else 0.5 * hi
        r, _ = attempt(mid * mid)
        if r is None:
            lo = mid
        else:
            hi, best = mid, (mid, r)
    vals, margins = best[1]
    out.margins = margins
    gd = float(np.sqrt(vals[7])) * zref
    Pphys_scale = zref * zref          # V in physical z units = zref^2 V_s
    out.gamma_discrete = gd
    out.gamma_within_tick = float(np.sqrt(tl.c_T))
    out.gamma = gd + out.gamma_within_tick
    # energy-to-peak bounds (module docstring), in physical coordinates
    Pphys = Pphys_scale * (Di.T @ vals[0] @ Di)                    # theta_s' P theta_s = theta' Di' P Di theta
    Pinv = np.linalg.inv(Pphys)
    n = tl.Phi.shape[0]
    energy = float(problem.objective_spec.road_energy)
    ok = True
    for name, (grid, road, lim) in tl.peak_rows.items():
        worst = 0.0
        for cx, cu in grid:
            for r_ in ends:
                if name == "force":
                    r = np.hstack([np.zeros((1, n)), ctrl.C / fu, np.zeros((1, 1))]) * fu
                else:
                    r = np.hstack([cx, r_ * cu @ ctrl.C, np.zeros((1, 1))])
                worst = max(worst, (r @ Pinv @ r.T).item())
        gain = gd * np.sqrt(worst) + (0.0 if name == "force" else road)
        met = bool(gain * energy <= lim)
        ok &= met
        out.peaks[name] = {"gain": gain, "bound": gain * energy, "limit": lim, "met": met,
                           "units": "m" if name == "travel" else "N"}
    out.limits_met = ok if tl.peak_rows else None
    out.status = "certified"
    out.message = (f"certified: gamma <= {out.gamma:.6g} (discrete {gd:.6g} + within-tick {out.gamma_within_tick:.3g}); "
                   f"delays {d1}..{d2} ticks, sigma = {sigma:g}, rho corners {corners}")
    return out

"""Direct optimisation of a fixed-order DOFC on the exact sampled-data covariance cost.

The controller that the simulator (and ``switched.certify_switched``) runs is a continuous,
strictly proper DOFC ``x_c' = A x_c + B y~``, ``u = C x_c``, with the held accelerometer
``y~`` constant over each 400 Hz tick, executed as its exact ZOH discretisation
``x_c[k+1] = Ad x_c[k] + Bd y~[k]``, ``u_k = C x_c[k]``
(``netsus.control.discretise_zoh``). The map ``(A, B) -> (Ad, Bd)`` is the block matrix
exponential ``expm([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]]`` (Franklin, Powell, Workman,
*Digital Control of Dynamic Systems*, 3rd ed., 4.3.3), so **any** tick-rate LTI controller
``(Ad, Bd, C)`` whose block matrix ``[[Ad, Bd], [0, I]]`` has a real principal logarithm
(no eigenvalue of ``Ad`` on the closed negative real axis; Higham, *Functions of Matrices*,
2008, thm. 1.31) is exactly such a continuous DOFC: :func:`d2c` (``scipy.linalg.logm``).
The optimisation therefore runs on ``(Ad, Bd, C)`` directly (no matrix exponential per
evaluation) and the result is converted back once, exactly.

Cost (:class:`DirectCost`): the exact continuous-time mean squares of the 400 Hz loop
(``bound.lqg.closed_loop_mean_squares``: quarter car + road low-pass + Wk filter on the ISO
8608 road, held force, periodic transmission every ``h``, constant delay ``d`` ticks, plant
input ``rho u``; Van Loan per-tick integrals; the same model as ``sound_tune.CostModel``, which
the tests check it against), on a grid of delays ``d`` and effectiveness values ``rho``::

    J = softmax_d( E[a_wk^2](rho_max, d) / P_wk )                    (or the mean over d)
        + mu * sum_{rho, d} [ max(0, E[x1^2] / B_travel - 1)^2 + max(0, E[F^2] / B_tyre - 1)^2
                              + max(0, E[a_wk^2] / P_wk - 1)^2 ]       (never worse than passive)

``softmax_d(v) = (1/beta) log sum exp(beta v_d)`` (a smooth worst case over the delay grid;
``beta = inf`` gives the plain maximum). An unstable grid point (spectral radius of the
one-sample-period monodromy >= 1, the lifted stability of ``closed_loop.lifted_monodromy``)
returns ``inf``. Minimiser: L-BFGS-B with finite-difference gradients
(``scipy.optimize.minimize``; Byrd, Lu, Nocedal, Zhu, SIAM J. Sci. Comput. 16(5), 1995) on a
balanced realisation of the start (similarity leaves the cost unchanged; it only conditions
the parameters), optionally followed by Nelder-Mead polishing. The returned controller is the
best point ever evaluated, so it is never worse than the start on ``J``.

This gives performance, not a proof: the result has to be certified separately
(``switched.certify_switched``).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla
import scipy.optimize as so

from .. import _validate
from ..control import ControllerMatrices, discretise_zoh

__all__ = ["d2c", "c2d", "DirectCost", "direct_tune", "balanced_discrete", "augment", "realisable", "make_realisable", "d2c_modal", "lti_lqg", "truncate_discrete"]


def c2d(m: ControllerMatrices, T: float):
    """``(Ad, Bd, C)`` of the DOFC at the tick ``T`` (exact ZOH)."""
    Ad, Bd, _ = discretise_zoh(m, T)
    return Ad, Bd, np.array(m.C, float)


def realisable(Ad: np.ndarray, tol: float = 1e-6) -> bool:
    """True when ``Ad`` has no eigenvalue on (or within ``tol`` of) the closed negative real axis,
    so that :func:`d2c` (the principal logarithm) gives a real continuous DOFC. Conservative: a
    semisimple pair ``p I`` (``p < 0``) also has a real logarithm (:func:`d2c_modal`)."""
    ev = np.linalg.eigvals(Ad)
    return not np.any((np.abs(ev.imag) <= tol) & (ev.real <= tol))


def d2c(Ad: np.ndarray, Bd: np.ndarray, C: np.ndarray, T: float) -> ControllerMatrices:
    """The continuous DOFC whose exact ZOH discretisation at ``T`` is ``(Ad, Bd, C)``.

    ``logm([[Ad, Bd], [0, I]]) / T = [[A, B], [0, 0]]``. Raises ``ValueError`` when no real
    principal logarithm exists (an eigenvalue of ``Ad`` on the closed negative real axis).
    """
    n, ny = Bd.shape
    if not realisable(Ad, 0.0):
        raise ValueError("Ad has an eigenvalue on the closed negative real axis: no real continuous DOFC")
    M = np.zeros((n + ny, n + ny))
    M[:n, :n], M[:n, n:] = Ad, Bd
    M[n:, n:] = np.eye(ny)
    L = sla.logm(M)
    if np.iscomplexobj(L):
        if np.max(np.abs(L.imag)) > 1e-8 * max(1.0, np.max(np.abs(L.real))):
            raise ValueError("the matrix logarithm is not real")
        L = L.real
    L = L / T
    return ControllerMatrices(A=L[:n, :n], B=L[:n, n:], C=np.array(C, float).reshape(1, n))


def balanced_discrete(Ad, Bd, C):
    """Balanced realisation of a Schur-stable ``(Ad, Bd, C)`` (square root method); unchanged otherwise."""
    if np.max(np.abs(np.linalg.eigvals(Ad))) >= 1:
        return Ad, Bd, C
    Wc = sla.solve_discrete_lyapunov(Ad, Bd @ Bd.T)
    Wo = sla.solve_discrete_lyapunov(Ad.T, C.T @ C)
    n = Ad.shape[0]
    Lc = np.linalg.cholesky(0.5 * (Wc + Wc.T) + 1e-13 * np.trace(Wc) * np.eye(n))
    Lo = np.linalg.cholesky(0.5 * (Wo + Wo.T) + 1e-13 * np.trace(Wo) * np.eye(n))
    U, s, Vt = np.linalg.svd(Lo.T @ Lc)
    S = np.diag(s ** -0.5)
    Tl = S @ U.T @ Lo.T
    Tr = Lc @ Vt.T @ S
    return Tl @ Ad @ Tr, Tl @ Bd, C @ Tr


def augment(Ad, Bd, C, order: int, T: float, seed: int = 0, freqs_hz=(3.0, 12.0, 30.0, 60.0, 100.0)):
    """Raise the order with decoupled real poles (``exp(-2 pi f T)``) driven by ``y~`` with small gains, ``C = 0``.

    The transfer function is unchanged (the new states are unobservable), so the cost is the start's.
    """
    n = Ad.shape[0]
    k = int(order) - n
    if k <= 0:
        return Ad, Bd, C
    rng = np.random.default_rng(seed)
    poles = [math.exp(-2 * math.pi * freqs_hz[i % len(freqs_hz)] * T) for i in range(k)]
    A2 = sla.block_diag(Ad, np.diag(poles))
    sc = np.sqrt(np.mean(Bd ** 2)) if np.any(Bd) else 1.0
    B2 = np.vstack([Bd, 1e-2 * sc * rng.standard_normal((k, Bd.shape[1]))])
    C2 = np.hstack([C, np.zeros((C.shape[0], k))])
    return A2, B2, C2


class DirectCost:
    """Exact mean squares of a tick-rate LTI controller ``(Ad, Bd, C)`` on a (rho, delay) grid.

    ``delays=None``: every ``delay_step``-th controller tick between the two ends of the delay interval, the
    largest always included (default every tick)."""

    def __init__(self, problem, rhos=(1.0, 0.6, 0.2), delays=None, beta: float = 200.0, mu: float = 1e3,
                 margin: float = 1.0, mode: str = "softmax", continuous: bool = True, gain_limit=(),
                 pole_limit: float = 0.0, delay_step: int = 1, sensor_variance: float = 0.0):
        from .sound_tune import CostModel

        if isinstance(delay_step, bool) or int(delay_step) != delay_step or delay_step < 1:
            raise ValueError(f"delay_step = {delay_step!r} must be an integer >= 1 [controller ticks]")
        self.cm = CostModel(problem, rhos=rhos, delays=delays)
        if delays is None:   # every (delay_step-th) tick between the two ends
            lo, hi = min(self.cm.delays), max(self.cm.delays)
            grid = tuple(range(lo, hi + 1, int(delay_step)))
            self.cm.delays = grid if grid[-1] == hi else grid + (hi,)
        self.rhos, self.delays = self.cm.rhos, self.cm.delays
        self.T, self.N = self.cm.T, self.cm.N
        sp, pm = self.cm.spec, self.cm.passive
        self.pm = pm
        self.lim = {"travel": (margin * sp.travel_rms_budget) ** 2 * pm["travel"],
                    "tyre": (margin * sp.tyre_rms_budget) ** 2 * pm["tyre"], "wk": pm["wk"]}
        if sp.acceleration_rms_budget is not None and math.isfinite(sp.acceleration_rms_budget):
            self.lim["acc"] = (margin * sp.acceleration_rms_budget) ** 2 * pm["acc"]
        self.beta, self.mu, self.mode = float(beta), float(mu), mode
        self.continuous = bool(continuous)
        # ((f_hz, K_max), ...): |K(e^{j 2 pi f T})| <= K_max [N/(m/s^2)]; f = 0 is the DC gain C (I - Ad)^-1 Bd,
        # which equals the continuous K(0). The constant-delay periodic loop of the cost never feeds the
        # controller a constant, but the event trigger (h_M = 1 s) and random delays hold samples, and a
        # large low-frequency gain turns a held value into a force offset (docs/design-sound-direct.md).
        self.gain_limit = tuple((float(f), float(k)) for f, k in gain_limit)
        # pole_limit a [rad/s]: every controller pole inside the circle of radius exp(-a T) (a continuous pole
        # left of -a). A very slow controller pole (the LQG's near-integrator of the accelerometer, ~0.5 rad/s
        # under a large gain limit) is what the switched certificate cannot handle (docs/design-sound-direct.md,
        # "A slowly developing fault"); 0 = no limit.
        self.pole_limit = float(pole_limit)
        if not (math.isfinite(self.pole_limit) and self.pole_limit >= 0.0):
            raise ValueError(f"pole_limit = {pole_limit!r} must be a finite number >= 0 [rad/s]")
        # sensor_variance [(m/s^2)^2]: white noise added to every sample (bound.lqg.closed_loop_mean_squares);
        # 0 = the noise-free cost (the default)
        self.sensor_variance = _validate.nonnegative("sensor_variance", sensor_variance, "(m/s^2)^2")
        self.evaluations = 0

    def periodic(self, Ad, Bd, C, rho: float, d: int):
        from ..bound.lqg import PeriodicController

        N = self.N
        nc = Ad.shape[0]
        m = nc + 1
        A = np.zeros((N, m, m)); B = np.zeros((N, m, 1)); Cp = np.zeros((N, 1, m)); D = np.zeros((N, 1, 1))
        for p in range(N):
            Cp[p, 0, :nc] = rho * C[0]
            A[p, :nc, :nc] = Ad
            if (p - d) % N == 0:      # y~ = the new sample, stored
                B[p, :nc] = Bd
                B[p, nc, 0] = 1.0
            else:                     # y~ = the held value
                A[p, :nc, nc] = Bd[:, 0]
                A[p, nc, nc] = 1.0
        return PeriodicController(T=self.T, N=N, d=int(d), A=A, B=B, C=Cp, D=D,
                                  L=np.zeros((1, 1)), K=np.zeros((1, 1)))

    def mean_squares(self, Ad, Bd, C, rho: float, d: int) -> dict:
        """Exact mean squares (``bound.model.OUTPUTS``); ``ValueError`` if the loop is unstable."""
        from ..bound.lqg import closed_loop_mean_squares
        from ..bound.model import OUTPUTS

        self.evaluations += 1
        ms = closed_loop_mean_squares(self.cm.tick, self.periodic(Ad, Bd, C, rho, d), sensor_variance=self.sensor_variance)
        return dict(zip(OUTPUTS, (float(x) for x in ms)))

    def table(self, Ad, Bd, C, rhos=None, delays=None) -> list[dict]:
        rows = []
        for r in (rhos or self.rhos):
            for d in (delays or self.delays):
                try:
                    ms = self.mean_squares(Ad, Bd, C, r, d)
                except ValueError:
                    rows.append({"rho": r, "d": d, "stable": False})
                    continue
                rows.append({"rho": r, "d": d, "stable": True,
                             "wk_pct": 100 * (1 - math.sqrt(ms["wk"] / self.pm["wk"])),
                             **{f"{k}_ratio": math.sqrt(ms[k] / self.pm[k]) for k in ("travel", "tyre", "acc")}})
        return rows

    def gain_constraints(self, Ad, Bd, C) -> np.ndarray:
        """``1 - |K(f)|^2 / K_max^2`` for each entry of ``gain_limit`` (>= 0 when met)."""
        n = Ad.shape[0]
        out = []
        for f, k in self.gain_limit:
            z = np.exp(2j * math.pi * f * self.T)
            g = (C @ np.linalg.solve(z * np.eye(n) - Ad, Bd))[0, 0]
            out.append(1.0 - abs(g) ** 2 / k ** 2)
        return np.array(out)

    def pole_constraints(self, Ad) -> np.ndarray:
        """``1e3 (exp(-pole_limit T) - max |eig(Ad)|)`` (>= 0 when met); empty without a pole limit."""
        if self.pole_limit <= 0.0:
            return np.zeros(0)
        r = float(np.max(np.abs(np.linalg.eigvals(Ad)))) if Ad.size else 0.0
        return np.array([1e3 * (math.exp(-self.pole_limit * self.T) - r)])

    def shape_constraints(self, Ad, Bd, C) -> np.ndarray:
        """The controller-shape constraints (>= 0 when met): :meth:`gain_constraints`, :meth:`pole_constraints`."""
        return np.concatenate([self.gain_constraints(Ad, Bd, C), self.pole_constraints(Ad)])

    @property
    def n_shape(self) -> int:
        """How many entries :meth:`shape_constraints` returns."""
        return len(self.gain_limit) + (1 if self.pole_limit > 0.0 else 0)

    def __call__(self, Ad, Bd, C) -> float:
        if self.continuous and not realisable(Ad):
            return math.inf
        top = max(self.rhos)
        vals, pen = [], 0.0
        for x in self.shape_constraints(Ad, Bd, C):
            pen += min(0.0, x) ** 2
        for r in self.rhos:
            for d in self.delays:
                try:
                    ms = self.mean_squares(Ad, Bd, C, r, d)
                except (ValueError, np.linalg.LinAlgError):
                    return math.inf
                if not all(np.isfinite(x) and x >= 0 for x in ms.values()):
                    return math.inf
                if r == top:
                    vals.append(ms["wk"] / self.pm["wk"])
                for k, b in self.lim.items():
                    pen += max(0.0, ms[k] / b - 1.0) ** 2
        return self._aggregate(vals) + self.mu * pen

    def _aggregate(self, vals) -> float:
        """The objective over the delay grid: mean, max, or the soft maximum with sharpness beta."""
        v = np.array(vals)
        if self.mode == "mean":
            return float(v.mean())
        if self.mode == "max" or not math.isfinite(self.beta):
            return float(v.max())
        return float(v.max() + np.log(np.exp(self.beta * (v - v.max())).sum()) / self.beta)

    def vector(self, Ad, Bd, C):
        """``(objective, constraints)``: the objective of :meth:`__call__` without penalties, and
        ``g >= 0`` for every budget (``1 - E[c^2] / B_c``) and "not worse than passive" at every grid point."""
        top = max(self.rhos)
        vals, g = [], []
        for r in self.rhos:
            for d in self.delays:
                ms = self.mean_squares(Ad, Bd, C, r, d)
                if not all(np.isfinite(x) and x >= 0 for x in ms.values()):
                    raise ValueError("broken point")
                if r == top:
                    vals.append(ms["wk"] / self.pm["wk"])
                g.extend(1.0 - ms[k] / b for k, b in self.lim.items())
        g.extend(self.shape_constraints(Ad, Bd, C))
        return self._aggregate(vals), np.array(g)

    def summary(self, Ad, Bd, C) -> dict:
        rows = self.table(Ad, Bd, C)
        if not all(r["stable"] for r in rows):
            return {"stable": False, "rows": rows}
        top = max(self.rhos)
        return {"stable": True, "cost": self(Ad, Bd, C),
                "worst_wk_pct": min(r["wk_pct"] for r in rows if r["rho"] == top),
                "mean_wk_pct": float(np.mean([r["wk_pct"] for r in rows if r["rho"] == top])),
                "worst_wk_pct_all_rho": min(r["wk_pct"] for r in rows),
                "travel_ratio": max(r["travel_ratio"] for r in rows),
                "tyre_ratio": max(r["tyre_ratio"] for r in rows), "rows": rows}


def _balanced_continuous(m: ControllerMatrices) -> ControllerMatrices:
    """Balanced realisation of a stable continuous DOFC (unchanged if unstable)."""
    from .sound_lqg import balanced_truncation

    if np.max(np.linalg.eigvals(m.A).real) >= 0:
        return m
    return balanced_truncation(m, m.order)


def direct_tune(problem, start, order: int | None = None, *, cost: DirectCost | None = None,
                maxiter: int = 300, polish: int = 0, seed: int = 0, verbose: bool = False,
                method: str = "lbfgs", restarts: int = 3, **cost_kw):
    """Minimise :class:`DirectCost` over a fixed-order continuous DOFC; returns ``(ControllerMatrices, info)``.

    ``start``: a continuous ``ControllerMatrices`` (strictly proper, ``D = 0``) or a discrete
    triple ``(Ad, Bd, C)`` at the controller tick, converted exactly by :func:`d2c_modal` (a real
    eigenvalue ``p < 0`` of ``Ad`` costs one extra state). ``order``: the order (>= the start's;
    extra states by :func:`augment`, which leaves the transfer function unchanged). Parameters:
    every entry of ``A`` and of the scaled ``B`` and ``C`` of a balanced realisation; each
    evaluation discretises exactly (``discretise_zoh``), so every point is a realisable
    continuous DOFC. The result is the best evaluated point: never worse than the start on the
    cost. ``info``: discrete matrices, costs of start and result, evaluations.

    ``method``: ``"lbfgs"`` (L-BFGS-B on the penalised cost) or ``"slsqp"`` (SLSQP, Kraft 1988, on
    the unpenalised objective with the budgets and "not worse than passive" as explicit
    inequality constraints, finite-difference Jacobians; the best point is still judged by the
    penalised cost, so the result is never worse than the start on it).
    """
    cost = cost or DirectCost(problem, **cost_kw)
    T = cost.T
    if isinstance(start, ControllerMatrices):
        if np.any(start.D != 0) or np.any(start.B_delay != 0):
            raise ValueError("direct_tune needs a strictly proper DOFC without B_delay")
        m = start
    else:
        m = d2c_modal(*(np.array(x, float) for x in start), T)
    m = _balanced_continuous(m)
    if order is not None and order > m.order:
        Ad, Bd, Cd = augment(*c2d(m, T), order, T, seed=seed)
        m = d2c_modal(Ad, Bd, Cd, T)
    n = m.order
    sa = float(np.max(np.abs(np.linalg.eigvals(m.A)))) or 1.0
    sb = float(np.sqrt(np.mean(m.B ** 2))) or 1.0
    sc = float(np.sqrt(np.mean(m.C ** 2))) or 1.0
    th0 = np.concatenate([m.A.ravel() / sa, m.B.ravel() / sb, m.C.ravel() / sc])

    def unpack(th):
        return ControllerMatrices(A=th[:n * n].reshape(n, n) * sa, B=(th[n * n:n * n + n] * sb).reshape(n, 1),
                                  C=(th[n * n + n:] * sc).reshape(1, n))

    best = {"J": math.inf, "th": th0}

    def f(th):
        try:
            J = cost(*c2d(unpack(th), T))
        except (ValueError, np.linalg.LinAlgError, OverflowError):
            J = math.inf
        if J < best["J"]:
            best["J"], best["th"] = J, th.copy()
        return J if math.isfinite(J) else 1e6

    continuous, cost.continuous = cost.continuous, False     # every point is a continuous DOFC already
    try:
        J0 = f(th0)
        if not math.isfinite(J0):
            raise ValueError("the start is unstable at a grid point of the cost")
        if method == "slsqp":
            # SLSQP stops early ("positive directional derivative") from an infeasible start: then a
            # penalised L-BFGS-B phase first, and SLSQP restarted from the best point while it improves
            res = _slsqp(cost, unpack, th0, T, maxiter, best, verbose)
            for _ in range(int(restarts)):
                if res.nit >= int(maxiter):
                    break
                J_before = best["J"]
                so.minimize(f, best["th"], method="L-BFGS-B", options={"maxiter": 50, "eps": 1e-7})
                res = _slsqp(cost, unpack, best["th"].copy(), T, maxiter, best, verbose)
                if best["J"] > J_before - 1e-6 * abs(J_before):
                    break
        else:
            res = so.minimize(f, th0, method="L-BFGS-B", options={"maxiter": int(maxiter), "eps": 1e-7,
                                                                  "maxfun": 200 * int(maxiter)})
        if verbose:
            print(f"{method}: {res.message} J {J0:.6f} -> {best['J']:.6f}, {cost.evaluations} evaluations")
        if polish:
            so.minimize(f, best["th"], method="Nelder-Mead",
                        options={"maxiter": int(polish), "adaptive": True, "xatol": 1e-7, "fatol": 1e-10})
            if verbose:
                print(f"Nelder-Mead polish: J {best['J']:.6f}")
    finally:
        cost.continuous = continuous
    ctrl = unpack(best["th"])
    return ctrl, {"discrete": c2d(ctrl, T), "cost_start": J0, "cost": best["J"], "order": n,
                  "evaluations": cost.evaluations, "message": str(res.message)}


def lti_lqg(problem, delay_ticks: int, lam: dict | None = None, sensor_noise: float = 1e-3,
            force_weight: float = 1e-6):
    """A tick-rate **LTI** LQG controller ``(Ad, Bd, C)`` for a held measurement of age ``delay_ticks``.

    The measurement is modelled as arriving at every tick, ``y~_k = Cy xbar_{k-d} + Dy u_{k-d-1} + v_k``
    (``v`` white, variance ``sensor_noise * P_acc``, a design knob that also stands for the hold
    between samples, which an LTI controller cannot represent): state ``[xbar; u_{k-1}; delay line]``,
    LQR gain of the tick model for the weights ``wk / P_wk + sum_c lam_c c / B_c + force_weight u^2``
    (``bound.lqg.lqr_gain``: the per-tick integrals of the continuous cost; the delay states carry no
    cost and do not drive ``xbar``, so their gain is zero), one-step Kalman **predictor** (so that
    ``u_k`` does not use ``y~_k``: the structure of the held-input DOFC, ``u_k = C x_c[k]``)::

        x_c[k+1] = (Phi_a - Gamma_a K - Lp C_a) x_c[k] + Lp y~_k,    u_k = -K x_c[k]

    (Anderson and Moore, *Optimal Filtering*, 1979, ch. 3 and 5). Full order ``n + 1 + d``.
    """
    from ..bound.lqg import lqr_gain
    from ..bound.model import OUTPUTS, augmented_model, discretise

    spec = problem.objective_spec
    model = augmented_model(problem.plant, road_class=spec.road_class, speed=spec.speed)
    T = problem.network.controller_period
    tick = discretise(model, T)
    pm = model.passive_ms
    lam = {"travel": 1.0, "tyre": 0.0} if lam is None else lam
    w = np.zeros(len(OUTPUTS))
    w[OUTPUTS.index("wk")] = 1.0 / pm["wk"]
    budget = {"travel": spec.travel_rms_budget ** 2 * pm["travel"], "tyre": spec.tyre_rms_budget ** 2 * pm["tyre"]}
    for c, x in lam.items():
        w[OUTPUTS.index(c)] += float(x) / budget[c]
    w[OUTPUTS.index("force")] += float(force_weight) / 1e6
    L = lqr_gain(tick, w)
    n = tick.Phi.shape[0]
    d = max(int(delay_ticks), 1)
    ns = n + 1 + d
    Pa = np.zeros((ns, ns)); Ga = np.zeros((ns, 1)); Qa = np.zeros((ns, ns))
    Pa[:n, :n] = tick.Phi; Ga[:n] = tick.Gamma; Ga[n, 0] = 1.0
    Pa[n + 1, :n] = model.Cy[0]; Pa[n + 1, n] = model.Dy[0, 0]
    for j in range(1, d):
        Pa[n + 1 + j, n + j] = 1.0
    Qa[:n, :n] = tick.Qd
    Qa += 1e-12 * np.trace(tick.Qd) * np.eye(ns)
    Ca = np.zeros((1, ns)); Ca[0, -1] = 1.0
    V = np.atleast_2d(float(sensor_noise) * pm["acc"])
    P = sla.solve_discrete_are(Pa.T, Ca.T, Qa, V)
    Lp = Pa @ P @ Ca.T @ np.linalg.inv(Ca @ P @ Ca.T + V)
    K = np.hstack([L, np.zeros((1, 1 + d))])
    return Pa - Ga @ K - Lp @ Ca, Lp, -K


def truncate_discrete(Ad, Bd, C, order: int):
    """Discrete square-root balanced truncation (Moore 1981) to ``order`` states (Schur-stable start)."""
    Ab, Bb, Cb = balanced_discrete(Ad, Bd, C)
    if np.max(np.abs(np.linalg.eigvals(Ad))) >= 1:
        raise ValueError("balanced truncation needs a Schur-stable controller")
    k = int(order)
    return Ab[:k, :k], Bb[:k], Cb[:, :k]


def make_realisable(Ad, Bd, C, tol: float = 1e-9):
    """An equivalent ``(Ad, Bd, C)`` (same transfer function) that :func:`d2c` can convert.

    Real modal form (distinct eigenvalues assumed); every real eigenvalue ``p < 0`` (a mode at the
    400 Hz controller's Nyquist frequency, which a ZOH-discretised continuous DOFC of that order
    cannot have) is replaced by the 2x2 block ``p I``, driven and observed through its first state:
    ``p I = expm(T [[log|p|/T, pi/T], [-pi/T, log|p|/T]])`` has a real logarithm (a continuous
    oscillator at 1/(2T)), and the second state is neither reachable nor observable, so the
    transfer function is unchanged; the order grows by one per such eigenvalue.
    """
    ev, V = np.linalg.eig(Ad)
    cols, blocks, done = [], [], np.zeros(len(ev), bool)
    for i, lam in enumerate(ev):
        if done[i]:
            continue
        if abs(lam.imag) <= tol * max(1.0, abs(lam)):
            cols.append(V[:, i].real[:, None]); blocks.append(np.array([[lam.real]])); done[i] = True
        else:
            j = int(np.argmin(np.abs(ev - lam.conjugate()) + done * 1e9 + (np.arange(len(ev)) == i) * 1e9))
            done[i] = done[j] = True
            a, b = lam.real, abs(lam.imag)
            v = V[:, i] if lam.imag > 0 else V[:, j]
            cols.append(np.column_stack([v.real, v.imag])); blocks.append(np.array([[a, b], [-b, a]]))
    Tm = np.hstack(cols)
    Ti = np.linalg.inv(Tm)
    Bm, Cm = Ti @ Bd, C @ Tm
    nb_A, nb_B, nb_C = [], [], []
    r = 0
    for blk in blocks:
        k = blk.shape[0]
        if k == 1 and blk[0, 0] <= 0:
            nb_A.append(blk[0, 0] * np.eye(2)); nb_B.append(np.vstack([Bm[r:r + 1], np.zeros((1, Bm.shape[1]))]))
            nb_C.append(np.hstack([Cm[:, r:r + 1], np.zeros((Cm.shape[0], 1))]))
        else:
            nb_A.append(blk); nb_B.append(Bm[r:r + k]); nb_C.append(Cm[:, r:r + k])
        r += k
    return sla.block_diag(*nb_A), np.vstack(nb_B), np.hstack(nb_C)


def d2c_modal(Ad, Bd, C, T: float) -> ControllerMatrices:
    """Exact inverse of the ZOH discretisation, block by block in the real modal form of :func:`make_realisable`.

    Per block: ``A_i = log(Ad_i) / T`` (a real logarithm: positive real eigenvalue, complex pair,
    or ``p I`` with ``p < 0`` -> ``[[log|p|, pi], [-pi, log|p|]] / T``) and
    ``B_i = (Ad_i - I)^-1 A_i Bd_i`` (from ``Bd_i = A_i^-1 (Ad_i - I) B_i``; no eigenvalue at 1).
    Works where :func:`d2c` (the principal logarithm) does not: modes at the Nyquist frequency.
    """
    Am, Bm, Cm = make_realisable(Ad, Bd, C)
    n = Am.shape[0]
    Ac = np.zeros((n, n)); Bc = np.zeros_like(Bm)
    r = 0
    while r < n:
        k = 2 if r + 1 < n and (Am[r, r + 1] != 0 or Am[r + 1, r] != 0 or
                                (Am[r, r] < 0 and Am[r + 1, r + 1] == Am[r, r])) else 1
        blk = Am[r:r + k, r:r + k]
        if k == 1:
            if blk[0, 0] <= 0:
                raise ValueError("a negative real eigenvalue left unpaired")
            L = np.array([[math.log(blk[0, 0])]])
        elif blk[0, 1] == 0 and blk[1, 0] == 0:       # p I, p < 0
            a = math.log(-blk[0, 0])
            L = np.array([[a, math.pi], [-math.pi, a]])
        else:
            L = sla.logm(blk)
            L = np.real_if_close(L, tol=1e6)
            if np.iscomplexobj(L):
                raise ValueError("complex logarithm of a 2x2 block")
        Ac[r:r + k, r:r + k] = L / T
        Bc[r:r + k] = np.linalg.solve(blk - np.eye(k), (L / T) @ Bm[r:r + k])
        r += k
    return ControllerMatrices(A=Ac, B=Bc, C=Cm)


def _slsqp(cost, unpack, th0, T, maxiter, best, verbose, h: float = 1e-7):
    cache = {}

    def ev(th):
        key = th.tobytes()
        if key not in cache:
            try:
                M = c2d(unpack(th), T)
                J, g = cost.vector(*M)
                Jp = cost(*M)
            except (ValueError, np.linalg.LinAlgError, OverflowError):
                J, g, Jp = 1e3, -np.ones(len(cost.rhos) * len(cost.delays) * len(cost.lim) + cost.n_shape), math.inf
            if Jp < best["J"]:
                best["J"], best["th"] = Jp, th.copy()
            if len(cache) > 4:
                cache.clear()
            cache[key] = (J, g)
        return cache[key]

    jcache = {}

    def jac(th):
        key = th.tobytes()
        if key not in jcache:
            J0, g0 = ev(th)
            dJ = np.zeros(len(th)); dg = np.zeros((len(g0), len(th)))
            for i in range(len(th)):
                t2 = th.copy(); t2[i] += h * max(1.0, abs(th[i]))
                step = t2[i] - th[i]
                J1, g1 = ev(t2)
                dJ[i], dg[:, i] = (J1 - J0) / step, (g1 - g0) / step
            jcache.clear()
            jcache[key] = (dJ, dg)
        return jcache[key]

    res = so.minimize(lambda th: ev(th)[0], th0, jac=lambda th: jac(th)[0], method="SLSQP",
                      constraints=[{"type": "ineq", "fun": lambda th: ev(th)[1], "jac": lambda th: jac(th)[1]}],
                      options={"maxiter": int(maxiter), "ftol": 1e-9})
    if verbose:
        print(f"SLSQP: {res.message}, penalised best {best['J']:.6f}")
    return res

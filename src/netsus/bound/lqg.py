"""Optimal (LQG) control for the sampled, delayed measurement, and its exact cost.

Information pattern (``docs/bound.md``): the controller runs at the ticks
``t_k = k T``; the sensor samples ``y_l = Cy xbar(l h^-) + Dy u_{lN-1} + r_l``
at ``t = l h``, ``h = N T`` (left limit: the force held over the last
controller period is in it); ``y_l`` can be used from tick ``lN + d`` on
(``d`` = delay in controller periods). The force ``u_k`` is held over
``[kT, (k+1)T)``.

This is a classical (nested) information pattern, so the separation
principle holds (e.g. Astrom, *Introduction to Stochastic Control Theory*,
1970, ch. 8; Bertsekas, *Dynamic Programming*, vol. 1, sec. 5.2 for delayed
measurements): the optimal causal controller is ``u_k = -L E[xbar_k | I_k]``
with ``L`` the (time-invariant) LQR gain of the tick model, and the
conditional mean is the sample-rate Kalman filter followed by open-loop
prediction over the delay with the known forces.

Two independent ways to get the closed-loop mean squares are implemented:

* :func:`separation_mean_squares`: from the orthogonal split
  ``Cov xbar_k = X_k + E_k`` (estimate covariance + error covariance),
  valid for the optimal filter only, fast (used inside the dual ascent);
* :func:`closed_loop_mean_squares`: the full closed loop (plant, held force,
  network delay line, the controller as a periodic linear system) and its
  periodic Lyapunov equation, valid for any periodic linear controller.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .model import OUTPUTS, TickModel

__all__ = ["Estimator", "PeriodicController", "sample_kalman", "lqr_gain",
           "separation_mean_squares", "build_controller", "closed_loop_mean_squares",
           "measurement_matrices"]


def measurement_matrices(tick: TickModel, information: str = "output"):
    """``(Cy, Dy)`` of the measurement: the accelerometer (``"output"``) or the whole state (``"state"``)."""
    m = tick.model
    if information == "output":
        return m.Cy, m.Dy
    if information == "state":
        return np.eye(m.n), np.zeros((m.n, 1))
    raise ValueError(f"information = {information!r} is not allowed; use 'output' or 'state'")


@dataclass(frozen=True)
class Estimator:
    """Stationary sample-rate Kalman filter for the delayed measurement.

    ``P_prior = Cov(xbar_{lN} | y_0..y_{l-1})``, ``P_post`` after ``y_l``,
    ``K`` the gain, ``N`` ticks per sample, ``d`` delay ticks, ``R`` sensor
    noise covariance, ``E[j]`` the estimation-error covariance at tick
    ``lN + d + j`` (``j = 0..N-1``), ``S`` the covariance of the correction
    added to the running estimate when ``y_l`` arrives.
    """

    N: int
    d: int
    R: np.ndarray
    information: str
    P_prior: np.ndarray
    P_post: np.ndarray
    K: np.ndarray
    E: np.ndarray
    S: np.ndarray

    @property
    def corrections(self) -> np.ndarray:
        """Covariance of the correction the estimate receives at tick ``lN + d + j``: ``S`` at
        ``j = 0`` (the arrival), zero otherwise (the form :func:`separation_mean_squares` takes)."""
        C = np.zeros_like(self.E)
        C[0] = self.S
        return C


def _matrix_powers(Phi: np.ndarray, m: int) -> list[np.ndarray]:
    out = [np.eye(Phi.shape[0])]
    for _ in range(m):
        out.append(Phi @ out[-1])
    return out


def sample_kalman(tick: TickModel, N: int, d: int, sensor_variance: float = 0.0,
                  information: str = "output") -> Estimator:
    """Stationary Kalman filter at the sample rate with the delay-``d`` prediction.

    Sample-to-sample model ``xbar_{(l+1)N} = Phi^N xbar_{lN} + (known forces) + v``,
    ``Cov v = Q_h = sum_{i<N} Phi^i Qd Phi'^i``; measurement ``y_l = Cy xbar_{lN}
    + Dy u_{lN-1} + r_l``. The prior covariance solves the filter DARE
    (``scipy.linalg.solve_discrete_are`` on the dual pair); ``sensor_variance``
    is floored at ``(1e-6 m/s^2)^2`` so that the DARE is regular (a noise-free
    accelerometer is the limit). For ``information="state"`` the state is
    measured exactly: ``P_post = 0``.
    """
    Phi, Qd = tick.Phi, tick.Qd
    n = Phi.shape[0]
    pw = _matrix_powers(Phi, N + d + N)
    Qh = sum(pw[i] @ Qd @ pw[i].T for i in range(N))
    Phih = pw[N]
    Cy, _ = measurement_matrices(tick, information)
    if information == "state":
        P = Qh
        Ppost = np.zeros((n, n))
        K = np.eye(n)
        R = np.zeros((n, n))
    else:
        R = np.atleast_2d(max(float(sensor_variance), 1e-12))
        P = sla.solve_discrete_are(Phih.T, Cy.T, Qh, R)
        P = 0.5 * (P + P.T)
        Sy = Cy @ P @ Cy.T + R
        K = P @ Cy.T @ np.linalg.inv(Sy)
        Ppost = P - K @ Sy @ K.T
        Ppost = 0.5 * (Ppost + Ppost.T)
        # residual check of the filter Riccati equation
        Pn = Phih @ Ppost @ Phih.T + Qh
        res = np.linalg.norm(Pn - P) / max(np.linalg.norm(P), 1e-300)
        if not np.isfinite(res) or res > 1e-6:
            raise ValueError(f"the sample-rate Kalman filter Riccati equation is inaccurate "
                             f"(relative residual {res:.2e}); try a larger sensor noise")
    E = np.zeros((N, n, n))
    cur = Ppost.copy()
    for _ in range(d):
        cur = Phi @ cur @ Phi.T + Qd
    for j in range(N):
        E[j] = cur
        cur = Phi @ cur @ Phi.T + Qd
    Pd = pw[d]
    S = Pd @ (P - Ppost) @ Pd.T
    return Estimator(N=N, d=d, R=R, information=information, P_prior=P, P_post=Ppost,
                     K=K, E=E, S=0.5 * (S + S.T))


def lqr_gain(tick: TickModel, weights: np.ndarray) -> np.ndarray:
    """Gain ``L`` (``u = -L xbar``) minimising ``sum_k E[xi_k' M xi_k]``, ``M = sum_i w_i M_i``.

    The discrete Riccati equation with cross term
    (``scipy.linalg.solve_discrete_are(Phi, Gamma, Mxx, Muu, s=Mxu)``); this is
    the continuous-time cost integrated exactly over each controller period.
    """
    n = tick.Phi.shape[0]
    M = np.tensordot(np.asarray(weights, float), tick.M, axes=1)
    M = 0.5 * (M + M.T)
    Q, S, R = M[:n, :n], M[:n, n:], M[n:, n:]
    P = sla.solve_discrete_are(tick.Phi, tick.Gamma, Q, R, s=S)
    G = R + tick.Gamma.T @ P @ tick.Gamma
    L = np.linalg.solve(G, tick.Gamma.T @ P @ tick.Phi + S.T)
    # residual of the Riccati equation: an inaccurate L would over-state the dual function
    Pn = tick.Phi.T @ P @ tick.Phi + Q - (tick.Phi.T @ P @ tick.Gamma + S) @ L
    res = np.linalg.norm(Pn - P) / max(np.linalg.norm(P), 1e-300)
    if not np.isfinite(res) or res > 1e-8:
        raise ValueError(f"the LQR Riccati equation is inaccurate (relative residual {res:.2e})")
    rho = max(abs(np.linalg.eigvals(tick.Phi - tick.Gamma @ L)))
    if not rho < 1.0:
        raise ValueError(f"LQR closed loop not stable (spectral radius {rho:.6f})")
    return L


def separation_mean_squares(tick: TickModel, est, L: np.ndarray) -> np.ndarray:
    """Closed-loop continuous-time mean squares of :data:`OUTPUTS` (separation formula).

    With ``u_k = -L xhat_k`` and ``xhat_k`` the conditional mean,
    ``Cov xbar_k = X_j + E_j``, ``E[xbar u'] = -X_j L'``, ``E[u u'] = L X_j L'``
    where ``X_{j+1} = (Phi - Gamma L) X_j (.)' + C_{j+1}`` over the ``N`` phases of a
    sample period, ``C_j = est.corrections[j]`` the covariance of the new information
    (for a constant delay ``S`` at the arrival tick, zero otherwise:
    ``X_0 = A_cl^N X_0 A_cl'^N + S``; for a random delay the mean corrections of
    :mod:`netsus.bound.ages`). ``est`` is an :class:`Estimator` or an
    ``AgeEstimator`` (fields ``N``, ``E``, ``corrections``). The mean square of
    output ``i`` is ``(1/(N T)) sum_j tr(M_i Xi_j) + n_i / T``.
    """
    N = est.N
    C = est.corrections
    Acl = tick.Phi - tick.Gamma @ L
    AN = np.linalg.matrix_power(Acl, N)
    Y = np.zeros_like(Acl)
    for j in range(1, N + 1):          # what one period adds to X_0, the last term C_0
        Y = Acl @ Y @ Acl.T + C[j % N]
    X = sla.solve_discrete_lyapunov(AN, 0.5 * (Y + Y.T))
    n = Acl.shape[0]
    acc = np.zeros(len(OUTPUTS))
    for j in range(N):
        Xi = np.empty((n + 1, n + 1))
        Xi[:n, :n] = X + est.E[j]
        XL = -X @ L.T
        Xi[:n, n:] = XL
        Xi[n:, :n] = XL.T
        Xi[n:, n:] = L @ X @ L.T
        acc += np.einsum("kij,ji->k", tick.M, Xi)
        X = Acl @ X @ Acl.T + C[(j + 1) % N]
    return acc / (N * tick.T) + tick.noise_int / tick.T


@dataclass(frozen=True)
class PeriodicController:
    """The optimal controller as a periodic linear system at the controller rate.

    At tick ``k`` (phase ``p = k mod N``) with memory ``c_k`` and the
    measurement ``y`` arriving at this tick (zero when none arrives)::

        u_k     = C[p] c_k + D[p] y          [N]
        c_{k+1} = A[p] c_k + B[p] y

    A measurement arrives at the ticks with ``(k - d) mod N = 0``: it is the
    sample taken at tick ``k - d`` (left limit). Memory layout: running
    estimate prediction (n), posterior at the last sample (n), the last
    ``N + d`` forces. Built by :func:`build_controller` from the Kalman gain
    ``K`` and the LQR gain ``L``.
    """

    T: float
    N: int
    d: int
    A: np.ndarray  # (N, nc, nc)
    B: np.ndarray  # (N, nc, ny)
    C: np.ndarray  # (N, 1, nc)
    D: np.ndarray  # (N, 1, ny)
    L: np.ndarray
    K: np.ndarray

    @property
    def order(self) -> int:
        return self.A.shape[1]

    @property
    def arrival_phase(self) -> int:
        return self.d % self.N

    def arrives(self, k: int) -> bool:
        """True when a measurement reaches the controller at tick ``k``."""
        return (k - self.d) % self.N == 0 and k >= self.d

    def step(self, k: int, c: np.ndarray, y: np.ndarray | None = None):
        """One tick: returns ``(u_k, c_{k+1})``; ``c`` may hold several runs as columns."""
        p = k % self.N
        if y is None:
            y = np.zeros((self.B.shape[2],) + c.shape[1:])
        return self.C[p] @ c + self.D[p] @ y, self.A[p] @ c + self.B[p] @ y


def build_controller(tick: TickModel, est: Estimator, L: np.ndarray,
                     information: str = "output") -> PeriodicController:
    """Realise ``u_k = -L E[xbar_k | I_k]`` (delayed sample-rate Kalman filter) as a periodic linear system.

    The update written out (its linear maps are read off by applying it to unit vectors):
    at an arrival tick ``k = lN + d``::

        prior = Phi^N xs + sum_{i<N} Phi^{N-1-i} Gamma u_{(l-1)N+i}
        xs    = prior + K (y_l - Cy prior - Dy u_{lN-1})
        xhat  = Phi^d xs + sum_{i<d} Phi^{d-1-i} Gamma u_{lN+i}

    otherwise ``xhat = xpred``; then ``u_k = -L xhat``, ``xpred = Phi xhat + Gamma u_k``.
    """
    Phi, Gam = tick.Phi, tick.Gamma
    n = Phi.shape[0]
    N, d = est.N, est.d
    Cy, Dy = measurement_matrices(tick, information)
    ny = Cy.shape[0]
    nb = N + d
    nc = 2 * n + nb
    pw = _matrix_powers(Phi, max(N, d))
    K = est.K

    def logic(c: np.ndarray, y: np.ndarray, arrival: bool):
        xpred, xs, ub = c[:n], c[n:2 * n], c[2 * n:]
        if arrival:
            prior = pw[N] @ xs
            for i in range(N):
                prior = prior + pw[N - 1 - i] @ Gam @ ub[N + d - 1 - i:N + d - i]
            xs = prior + K @ (y - Cy @ prior - Dy @ ub[d:d + 1])
            xhat = pw[d] @ xs
            for i in range(d):
                xhat = xhat + pw[d - 1 - i] @ Gam @ ub[d - 1 - i:d - i]
        else:
            xhat = xpred
        u = -L @ xhat
        cn = np.vstack([Phi @ xhat + Gam @ u, xs, u, ub[:-1]])
        return u, cn

    A = np.zeros((N, nc, nc))
    B = np.zeros((N, nc, ny))
    C = np.zeros((N, 1, nc))
    D = np.zeros((N, 1, ny))
    Ic, Iy = np.eye(nc), np.eye(ny)
    for p in range(N):
        arrival = (p - d) % N == 0
        u, cn = logic(Ic, np.zeros((ny, nc)), arrival)
        C[p], A[p] = u, cn
        if arrival:
            u, cn = logic(np.zeros((nc, ny)), Iy, arrival)
            D[p], B[p] = u, cn
    return PeriodicController(T=tick.T, N=N, d=d, A=A, B=B, C=C, D=D, L=L, K=K)


def closed_loop_mean_squares(tick: TickModel, ctrl: PeriodicController, sensor_variance: float = 0.0,
                             information: str = "output") -> np.ndarray:
    """Exact mean squares of :data:`OUTPUTS` for any periodic linear controller.

    Closed-loop state at tick ``k``: ``z = [xbar; u_{k-1}; c; delay line of
    y (d slots)]``. Each tick: the sensor samples (phase 0)
    ``y = Cy xbar + Dy u_{k-1} + r``; the delay line delivers the sample taken
    ``d`` ticks ago; the controller computes ``u_k``; the plant advances with
    ``Phi, Gamma`` and noise ``v ~ N(0, Qd)``. The periodic steady-state
    covariance solves ``Sigma = Psi Sigma Psi' + W_acc`` (monodromy ``Psi``),
    and the cost uses the exact per-period integrals ``M_i``, ``n_i``.
    """
    Phi, Gam, Qd = tick.Phi, tick.Gamma, tick.Qd
    n = Phi.shape[0]
    N, d = ctrl.N, ctrl.d
    Cy, Dy = measurement_matrices(tick, information)
    ny = Cy.shape[0]
    nc = ctrl.order
    nz = n + 1 + nc + d * ny
    nv = n + ny
    Rv = np.eye(ny) * (float(sensor_variance) if information == "output" else 0.0)
    Wn = sla.block_diag(Qd, Rv)

    def tick_map(z, v, r, p):
        x, up = z[:n], z[n:n + 1]
        c = z[n + 1:n + 1 + nc]
        dl = z[n + 1 + nc:]
        ys = (Cy @ x + Dy @ up + r) if p == 0 else np.zeros_like(Cy @ x)
        if d == 0:
            yin, dln = ys, dl
        else:
            yin = dl[(d - 1) * ny:]
            dln = np.vstack([ys, dl[:(d - 1) * ny]])
        arrival = (p - d) % N == 0
        if not arrival:
            yin = np.zeros_like(yin)
        u = ctrl.C[p] @ c + ctrl.D[p] @ yin
        cn = ctrl.A[p] @ c + ctrl.B[p] @ yin
        xn = Phi @ x + Gam @ u + v
        return np.vstack([xn, u, cn, dln]), np.vstack([x, u])

    Iz = np.eye(nz)
    As, Gs, Ss, Ts = [], [], [], []
    for p in range(N):
        zn, xi = tick_map(Iz, np.zeros((n, nz)), np.zeros((ny, nz)), p)
        As.append(zn)
        Ss.append(xi)
        zn, xi = tick_map(np.zeros((nz, nv)), np.eye(n, nv), np.eye(nv)[n:], p)
        Gs.append(zn)
        Ts.append(xi)
    Psi = np.eye(nz)
    Wacc = np.zeros((nz, nz))
    for p in range(N):
        Psi = As[p] @ Psi
        Wacc = As[p] @ Wacc @ As[p].T + Gs[p] @ Wn @ Gs[p].T
    rho = max(abs(np.linalg.eigvals(Psi)))
    if not rho < 1.0:
        raise ValueError(f"closed loop not stable over one sample period (spectral radius {rho:.6f})")
    Sig = sla.solve_discrete_lyapunov(Psi, Wacc)
    acc = np.zeros(len(OUTPUTS))
    for p in range(N):
        Xi = Ss[p] @ Sig @ Ss[p].T + Ts[p] @ Wn @ Ts[p].T
        acc += np.einsum("kij,ji->k", tick.M, Xi)
        Sig = As[p] @ Sig @ As[p].T + Gs[p] @ Wn @ Gs[p].T
    ms = acc / (N * tick.T) + tick.noise_int / tick.T
    if not np.all(np.isfinite(ms)) or np.any(ms < -1e-9 * np.max(np.abs(ms))):
        raise ValueError(f"closed loop too close to instability for an accurate mean square (spectral radius "
                         f"{rho:.6f} over one sample period; a mean square came out negative)")
    return ms

"""H-infinity norm of a continuous-time state-space model.

Bisection-free two-step algorithm of Bruinsma and Steinbuch (Systems & Control Letters 14,
1990, 287-293; Boyd and Balakrishnan, same journal 15, 1990): for a level gamma above the
current lower bound, the imaginary-axis eigenvalues j w of the Hamiltonian

    H(gamma) = [[A - B R^-1 D' C,          -gamma B R^-1 B'          ],
                [gamma C' S^-1 C,          -(A - B R^-1 D' C)'       ]],
    R = D'D - gamma^2 I,  S = D D' - gamma^2 I,

are the frequencies where sigma_max(G(j w)) = gamma; the largest singular value at the
mid-points of those intervals gives a new lower bound. Converges quadratically. An
unstable A gives +inf.
"""
from __future__ import annotations

import numpy as np

__all__ = ["sigma_max", "hinf_norm"]


def sigma_max(A, B, C, D, w: float) -> float:
    """Largest singular value of G(j w) = C (j w I - A)^-1 B + D."""
    n = A.shape[0]
    G = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D
    return float(np.linalg.svd(G, compute_uv=False)[0])


def hinf_norm(A, B, C, D=None, rtol: float = 1e-9, max_iter: int = 60) -> tuple[float, float]:
    """Return ``(norm, peak_frequency_rad_s)`` of ``G(s) = C (sI - A)^-1 B + D``.

    ``norm`` is ``inf`` (and the frequency ``nan``) if A has an eigenvalue with real part >= 0.
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    C = np.atleast_2d(np.asarray(C, dtype=float))
    D = np.zeros((C.shape[0], B.shape[1])) if D is None else np.atleast_2d(np.asarray(D, dtype=float))
    lam = np.linalg.eigvals(A)
    if np.max(lam.real) >= 0.0:
        return float("inf"), float("nan")
    # initial lower bound: w = 0, w = inf (D), and the modal frequencies
    cands = [0.0] + [abs(z) for z in lam if abs(z) > 0]
    cands += [abs(z.imag) for z in lam if abs(z.imag) > 0]
    best_w, lb = 0.0, sigma_max(A, B, C, D, 0.0)
    for w in cands:
        s = sigma_max(A, B, C, D, w)
        if s > lb:
            lb, best_w = s, w
    sD = float(np.linalg.svd(D, compute_uv=False)[0]) if D.size else 0.0
    if sD > lb:
        lb, best_w = sD, float("inf")
    if lb == 0.0:
        return 0.0, 0.0
    nu, ny = B.shape[1], C.shape[0]
    for _ in range(max_iter):
        g = (1.0 + 2.0 * rtol) * lb
        R = D.T @ D - g * g * np.eye(nu)
        S = D @ D.T - g * g * np.eye(ny)
        Ri = np.linalg.inv(R)
        Ak = A - B @ Ri @ D.T @ C
        H = np.block([[Ak, -g * B @ Ri @ B.T], [g * C.T @ np.linalg.solve(S, C), -Ak.T]])
        ev = np.linalg.eigvals(H)
        scale = max(1.0, float(np.max(np.abs(ev))))
        on_axis = np.sort(np.unique(np.round(np.abs(ev[np.abs(ev.real) < 1e-8 * scale].imag), 12)))
        on_axis = on_axis[on_axis >= 0]
        if len(on_axis) == 0:
            return float(lb), float(best_w)
        if len(on_axis) == 1:
            mids = on_axis
        else:
            mids = 0.5 * (on_axis[:-1] + on_axis[1:])
        improved = False
        for w in mids:
            s = sigma_max(A, B, C, D, float(w))
            if s > lb:
                lb, best_w, improved = s, float(w), True
        if not improved:
            return float(lb), float(best_w)
    return float(lb), float(best_w)

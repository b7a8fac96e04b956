"""Symmetric matrix polynomials on an interval: fit one from its values, and check it is positive definite on the
whole interval (for the Lyapunov functions that move with a constant rho in
:func:`netsus.control.receiver_certificate.certify_receiver`, ``rho_lyapunov = "quadratic"``).

A symmetric ``M(s) = sum_j C_j s^j``, ``s`` in ``[-1, 1]`` (an interval mapped onto it), is positive definite on
the whole interval iff it is at one point and ``det M(s)`` has no real root in ``[-1, 1]``: the eigenvalues of
``M(s)`` move continuously, and the least can reach 0 only where ``M(s)`` is singular. Those ``s`` are the
eigenvalues of the polynomial eigenvalue problem ``M(s) v = 0``, i.e. of its first companion pencil
(Gohberg, Lancaster & Rodman, *Matrix Polynomials*, 1982, ch. 1; Higham, Mackey, Mackey & Tisseur, SIAM J.
Matrix Anal. Appl. 29(1), 2006)::

    s diag(C_d, I, ..., I) + [[C_(d-1), C_(d-2), ..., C_0], [-I, 0, ..., 0], ..., [0, ..., -I, 0]]

whose generalised eigenvalues (LAPACK ``ggev`` through :func:`scipy.linalg.eigvals`) are the roots of
``det M(s)`` (a singular ``C_d`` adds infinite ones). The check here counts a computed eigenvalue as a real root
in the interval when it lies within a tolerance of the segment (floating point, as every re-check in netsus:
no interval arithmetic), and also evaluates the least eigenvalue on a grid.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

__all__ = ["chebyshev_nodes", "fit", "evaluate", "positive_on_interval"]


def chebyshev_nodes(count: int) -> np.ndarray:
    """``count`` Chebyshev-Lobatto points of ``[-1, 1]`` (both ends included), ascending."""
    if count == 1:
        return np.zeros(1)
    return np.cos(np.pi * np.arange(count)[::-1] / (count - 1))


def fit(values: list, nodes: np.ndarray) -> list[np.ndarray]:
    """Coefficients ``C_0 .. C_d`` (``d = len(nodes) - 1``) of the matrix polynomial through ``values[i]`` at
    ``nodes[i]`` (a Vandermonde solve on every entry at once; exact for a polynomial of degree <= d)."""
    V = np.vander(np.asarray(nodes, float), increasing=True)
    Y = np.stack([np.asarray(v, float) for v in values])
    C = np.linalg.solve(V, Y.reshape(len(nodes), -1)).reshape(Y.shape)
    return [0.5 * (c + c.T) for c in C]


def evaluate(coeffs: list[np.ndarray], s: float) -> np.ndarray:
    """``sum_j C_j s^j`` (Horner)."""
    M = np.zeros_like(coeffs[-1])
    for c in reversed(coeffs):
        M = M * s + c
    return M


def positive_on_interval(coeffs: list[np.ndarray], grid: int = 201, imag_tol: float = 1e-6) -> tuple[bool, float, float]:
    """Whether ``M(s) = sum_j C_j s^j`` is positive definite for every ``s`` in ``[-1, 1]`` (module docstring).

    Returns ``(ok, s_worst, lam_worst)``: ``ok`` is True when ``M(-1)`` and every grid point (``grid`` evenly
    spaced) are positive definite and no eigenvalue of the companion pencil lies within ``imag_tol`` (relative)
    of the segment ``[-1, 1]``; ``s_worst`` is where the least eigenvalue of ``M`` is smallest (a pencil root in
    the segment if there is one, else the worst grid point) and ``lam_worst`` that eigenvalue."""
    cs = [np.asarray(c, float) for c in coeffs]
    scale = max(float(np.abs(c).max()) for c in cs) or 1.0
    while len(cs) > 1 and float(np.abs(cs[-1]).max()) <= 1e-14 * scale:
        cs.pop()                                        # a vanishing leading coefficient: a lower degree
    s_grid = np.linspace(-1.0, 1.0, grid)
    lam = np.array([np.linalg.eigvalsh(evaluate(cs, s))[0] for s in s_grid])
    i = int(np.argmin(lam))
    s_worst, lam_worst = float(s_grid[i]), float(lam[i])
    d, m = len(cs) - 1, cs[0].shape[0]
    if d == 0 or lam_worst <= 0.0:
        return lam_worst > 0.0, s_worst, lam_worst
    C1 = np.eye(d * m)
    C1[:m, :m] = cs[d]
    C0 = np.zeros((d * m, d * m))
    for j in range(d):
        C0[:m, j * m:(j + 1) * m] = cs[d - 1 - j]
    C0[m:, :-m] -= np.eye((d - 1) * m)
    w = sla.eigvals(-C0, C1)
    w = w[np.isfinite(w)]
    near = w[(np.abs(w.imag) <= imag_tol * np.maximum(1.0, np.abs(w))) & (np.abs(w.real) <= 1.0 + imag_tol)]
    if near.size:
        s_root = float(np.clip(near.real[np.argmin(np.abs(near.imag))], -1.0, 1.0))
        return False, s_root, float(np.linalg.eigvalsh(evaluate(cs, s_root))[0])
    return True, s_worst, lam_worst

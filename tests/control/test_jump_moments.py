"""Second moments of a Markov jump linear system against a Kronecker solve and a Monte Carlo."""
from __future__ import annotations

import numpy as np
import pytest

from netsus.control.jump_moments import JumpTransition, path_moments, quadratic_in_rho, stationary_moments


def random_system(rng, scale=0.5):
    """Three chain states of sizes 2, 3, 2; every transition with one noise input and a cost row."""
    dims = [2, 3, 2]
    P = np.array([[0.2, 0.8, 0.0], [0.0, 0.3, 0.7], [0.6, 0.0, 0.4]])
    trans = []
    for i in range(3):
        for j in range(3):
            if P[i, j] == 0:
                continue
            A = scale * rng.standard_normal((dims[j], dims[i] + 1)) / np.sqrt(dims[i])
            Q = np.diag(rng.uniform(0.1, 0.5, dims[j]))
            F = {"z": rng.standard_normal((2, dims[i] + 1))}
            trans.append(JumpTransition(i, j, float(P[i, j]), A, np.array([[0.7]]), Q, F, {"z": 0.3}))
    w, v = np.linalg.eig(P.T)
    pi = np.real(v[:, np.argmin(abs(w - 1))])
    return dims, trans, pi / pi.sum()


def kronecker_solution(dims, trans, pi):
    """vec X = (I - sum p kron(Ax, Ax))^-1 forcing, written out with numpy's dense solver."""
    offs = np.cumsum([0] + [d * d for d in dims])
    n = offs[-1]
    M = np.zeros((n, n))
    b = np.zeros(n)
    for t in trans:
        ds = dims[t.src]
        Ax, Ae = t.A[:, :ds], t.A[:, ds:]
        M[offs[t.dst]:offs[t.dst + 1], offs[t.src]:offs[t.src + 1]] += t.p * np.kron(Ax, Ax)
        b[offs[t.dst]:offs[t.dst + 1]] += t.p * pi[t.src] * (Ae @ t.Ce @ Ae.T + t.Q).ravel()
    x = np.linalg.solve(np.eye(n) - M, b)
    X = [x[offs[s]:offs[s + 1]].reshape(dims[s], dims[s]) for s in range(len(dims))]
    cost = 0.0
    for t in trans:
        ds = dims[t.src]
        F = t.F["z"]
        Z = np.zeros((ds + 1, ds + 1))
        Z[:ds, :ds], Z[ds:, ds:] = X[t.src], pi[t.src] * t.Ce
        cost += t.p * (np.trace(F @ Z @ F.T) + pi[t.src] * t.c["z"])
    return X, cost, max(abs(np.linalg.eigvals(M)))


def test_stationary_moments_match_a_kronecker_solve():
    dims, trans, pi = random_system(np.random.default_rng(0))
    res = stationary_moments(dims, trans, pi)
    X, cost, radius = kronecker_solution(dims, trans, pi)
    assert radius < 1
    for a, b in zip(res.X, X):
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12)
    assert res.cost["z"] == pytest.approx(cost, rel=1e-9)
    assert res.radius == pytest.approx(radius, rel=0.05)
    assert res.residual < 1e-10


def test_unstable_system_is_refused():
    dims, trans, pi = random_system(np.random.default_rng(0), scale=3.0)
    assert kronecker_solution(dims, trans, pi)[2] > 1
    with pytest.raises(ValueError, match="not mean-square stable"):
        stationary_moments(dims, trans, pi)


def test_path_moments_match_a_monte_carlo():
    """A scalar loop x+ = (a0 + rho a1) x + e on a two-state chain, rho changing every tick."""
    a = {0: (0.3, 0.4), 1: (-0.2, 0.6)}
    P = np.array([[0.3, 0.7], [0.5, 0.5]])

    def make(rho):
        return [JumpTransition(i, j, float(P[i, j]), np.array([[a[i][0] + rho * a[i][1], 1.0]]), np.eye(1),
                               np.zeros((1, 1)), {"x": np.array([[1.0 + rho, 0.0]])}, {})
                for i in range(2) for j in range(2)]

    path = 0.5 + 0.5 * np.sin(0.3 * np.arange(40))
    pi0 = np.array([1.0, 0.0])
    skel = make(0.0)
    coef = [quadratic_in_rho(lambda r, k=k: {"A": make(r)[k].A, "x": make(r)[k].F["x"]}) for k in range(4)]
    exact = path_moments([1, 1], skel, coef, pi0, [np.zeros((1, 1))] * 2, path, average_from=10)
    rng = np.random.default_rng(1)
    runs = 200_000
    s = np.zeros(runs, dtype=int)
    x = np.zeros(runs)
    tot = 0.0
    for n, rho in enumerate(path):
        if n >= 10:
            tot += np.mean(((1.0 + rho) * x) ** 2)
        gain = np.where(s == 0, a[0][0] + rho * a[0][1], a[1][0] + rho * a[1][1])
        x = gain * x + rng.standard_normal(runs)
        s = np.where(rng.random(runs) < P[s, 1], 1, 0)
    assert exact.cost["x"] == pytest.approx(tot / (len(path) - 10), rel=0.01)
    with pytest.raises(ValueError, match="average_from"):
        path_moments([1, 1], skel, coef, pi0, [np.zeros((1, 1))] * 2, path, average_from=40)


def test_quadratic_in_rho_refuses_a_cubic():
    c0, c1, c2 = quadratic_in_rho(lambda r: np.array([1.0 + 2 * r - r * r]))
    assert (c0[0], c1[0], c2[0]) == pytest.approx((1.0, 2.0, -1.0))
    with pytest.raises(ValueError, match="not quadratic"):
        quadratic_in_rho(lambda r: np.array([r ** 3]))

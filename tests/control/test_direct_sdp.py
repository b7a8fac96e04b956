"""The direct Clarabel assembly of congruence LMIs (``netsus.control._direct_sdp``) against numpy identities and
against cvxpy with Clarabel on the same problem."""
from __future__ import annotations

import cvxpy as cp
import pytest
import numpy as np

from netsus.control._direct_sdp import LmiProblem, _congruence, _svec, check_backend, evaluate, smat


def test_svec_conventions():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(5, 5))
    X = X + X.T
    Y = rng.normal(size=(5, 5))
    Y = Y + Y.T
    A = rng.normal(size=(5, 3))
    assert np.allclose(smat(_svec(X), 5), X)
    assert np.isclose(_svec(X) @ _svec(Y), np.trace(X @ Y))          # the inner product is kept
    assert np.allclose(_svec(A.T @ X @ A), _congruence(A) @ _svec(X))
    assert np.allclose(_svec(np.array([[1.0, 2.0], [2.0, 3.0]])), [1.0, 2.0 * 2 ** 0.5, 3.0])  # Clarabel's order
    C0 = rng.normal(size=(3, 3))
    assert np.allclose(evaluate(C0, [(0, A, 2.0), (1, None, -1.0)], [X, X[:3, :3]]),      # the re-checks' matrix
                       0.5 * (C0 + C0.T) + 2.0 * A.T @ X @ A - X[:3, :3])
    assert check_backend("cvxpy") == "cvxpy"
    with pytest.raises(ValueError, match="backend = 'mosek'"):
        check_backend("mosek")


def test_same_optimum_as_cvxpy():
    """Two coupled Lyapunov inequalities, minimise the larger trace: the direct assembly and cvxpy agree."""
    rng = np.random.default_rng(1)
    A1, B1 = 0.5 * rng.normal(size=(3, 3)), 0.5 * rng.normal(size=(4, 3)).T
    W0, W1 = np.diag([1.0, 2.0, 3.0]), np.eye(4)
    pr = LmiProblem([3, 4])
    pr.lmi(-np.eye(3), [(0, None, 1.0), (1, B1.T, -1.0)])            # X0 - B1 X1 B1' - I >= 0
    pr.lmi(-np.eye(4), [(1, None, 1.0), (0, A1 @ B1, -0.5)])         # X1 - 0.5 (A1 B1)' X0 (A1 B1) - I >= 0
    pr.lower(0, 1e-6)
    pr.lower(1, 1e-6)
    pr.bound_by_t([(0, W0)])
    pr.bound_by_t([(1, W1)])
    status, Xs, t, _secs = pr.solve({})
    X0, X1, tt = cp.Variable((3, 3), symmetric=True), cp.Variable((4, 4), symmetric=True), cp.Variable()
    prob = cp.Problem(cp.Minimize(tt), [X0 - B1 @ X1 @ B1.T - np.eye(3) >> 0,
                                        X1 - 0.5 * (A1 @ B1).T @ X0 @ (A1 @ B1) - np.eye(4) >> 0,
                                        X0 >> 1e-6 * np.eye(3), X1 >> 1e-6 * np.eye(4),
                                        tt >= cp.trace(W0 @ X0), tt >= cp.trace(W1 @ X1)])
    prob.solve(solver="CLARABEL")
    assert status == "optimal" and abs(t - prob.value) <= 1e-6 * abs(prob.value)
    assert np.allclose(Xs[0], X0.value, atol=1e-5)      # the binding one (X1 is not unique)
    # and the point satisfies the LMIs in numpy
    assert np.linalg.eigvalsh(Xs[0] - B1 @ Xs[1] @ B1.T - np.eye(3))[0] > -1e-7
    assert np.linalg.eigvalsh(Xs[1] - 0.5 * (A1 @ B1).T @ Xs[0] @ (A1 @ B1) - np.eye(4))[0] > -1e-7
    assert max(np.trace(W0 @ Xs[0]), np.trace(W1 @ Xs[1])) <= t * (1 + 1e-7)


def test_direct_and_cvxpy_backends_agree_on_a_random_problem():
    """The same LmiProblem through both backends (its own cvxpy formulation): the same optimum."""
    rng = np.random.default_rng(2)
    pr = LmiProblem([3, 3, 2])
    for v, w in ((0, 1), (1, 2), (2, 0)):
        A = 0.4 * rng.normal(size=(pr.dims[w], pr.dims[v]))
        C = rng.normal(size=(pr.dims[v], pr.dims[v]))
        pr.lmi(-np.eye(pr.dims[v]) - C @ C.T, [(v, None, 1.0), (w, A, -0.8)])
    for v in range(3):
        pr.lower(v, 1e-6)
        pr.bound_by_t([(v, np.eye(pr.dims[v]))])
    s1, _X1, t1, _ = pr.solve({})
    s2, _X2, t2, _ = pr.solve({}, backend="cvxpy")
    assert s1 == s2 == "optimal" and abs(t1 - t2) <= 1e-6 * abs(t1)


def test_infeasible_is_reported():
    pr = LmiProblem([2])
    pr.lmi(-np.eye(2), [(0, None, -1.0)])                              # -X - I >= 0 with X >= 0: infeasible
    pr.lower(0, 0.0)
    pr.bound_by_t([(0, np.eye(2))])
    assert pr.solve({})[0].startswith("infeasible")


def test_weighted_epigraphs_and_scalar_variables_against_cvxpy():
    """Two epigraph variables with weights, a 1 x 1 variable entering a bordered LMI through a row: the same
    optimum as the problem written by hand in cvxpy (the form of the triggered receiver certificate)."""
    rng = np.random.default_rng(3)
    A = 0.3 * rng.normal(size=(3, 4))                  # X0 is 3 x 3, the LMI 4 x 4: [x; e]
    y = rng.normal(size=(1, 4))
    E = np.hstack([np.eye(3), np.zeros((3, 1))])       # X0 in the top-left corner
    r = np.array([[0.0, 0.0, 0.0, 1.0]])               # tau in the bottom-right corner
    W0, W1 = np.diag([1.0, 2.0, 0.5]), np.eye(3)
    pr = LmiProblem([3, 1], weights=[0.5, 0.5])
    pr.lmi(-1e-3 * np.eye(4), [(0, E, 1.0), (1, r, 1.0), (1, y, -0.04), (0, A, -1.0)])
    pr.lower(0, 1e-6)
    pr.lower(1, 0.0)
    pr.bound_by_t([(0, W0)], k=0)
    pr.bound_by_t([(0, W1)], k=1)
    pr.bound_by_t([(0, 0.5 * W1)], k=1)
    status, Xs, obj, _ = pr.solve({})
    X, tau, t = cp.Variable((3, 3), symmetric=True), cp.Variable(nonneg=True), cp.Variable(2)
    M = E.T @ X @ E + tau * (r.T @ r) - 0.04 * tau * (y.T @ y) - A.T @ X @ A - 1e-3 * np.eye(4)
    prob = cp.Problem(cp.Minimize(0.5 * t[0] + 0.5 * t[1]),
                      [0.5 * (M + M.T) >> 0, X >> 1e-6 * np.eye(3), t[0] >= cp.trace(W0 @ X),
                       t[1] >= cp.trace(W1 @ X), t[1] >= 0.5 * cp.trace(W1 @ X)])
    prob.solve(solver="CLARABEL")
    assert status == "optimal" and abs(obj - prob.value) <= 1e-6 * abs(prob.value)
    assert Xs[1].shape == (1, 1) and Xs[1][0, 0] >= -1e-9
    s2, _X2, obj2, _ = pr.solve({}, backend="cvxpy")
    assert s2 == "optimal" and abs(obj2 - obj) <= 1e-6 * abs(obj)
    with pytest.raises(ValueError, match="k = 2"):
        pr.bound_by_t([(0, W0)], k=2)

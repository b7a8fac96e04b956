"""Linear matrix inequalities in congruence form, assembled straight into Clarabel's standard form.

Some certificates are a sum of many LMIs of the form ``C0 + sum_k c_k A_k' X_(v_k) A_k >= 0`` (``X_v`` symmetric
matrix variables). cvxpy's canonicalisation of such sums keeps expression trees and copies of the data: on
the rate-bounded receiver certificate (:mod:`netsus.control.rate_certificate`, fast network, two cells) it
costs 16 % more peak memory and 12 % more time than this module, on the proof behind the trigger
(:mod:`netsus.control.trigger_certificate`) 16 % more memory at the same time (``bench/bench_direct_sdp.py``);
on the whole fault interval of the rate proof (17.8 GB) that is the difference between fitting on the 23 GB
machine or not. This module writes the problem data directly: ``minimise sum_k w_k t_k`` subject to the
LMIs, ``X_v >= lower_v I`` and ``t_k >= <W_j, X>`` (linear forms), in Clarabel's form ``A x + s = b, s in K``
(Goulart & Chen, *Clarabel*, arXiv:2405.12762, 2024: the PSD cone is the upper triangle, column by column,
off-diagonal entries scaled by sqrt(2), so ``<svec(X), svec(Y)> = tr(X Y)``).

The test checks the optimum against cvxpy with Clarabel on small problems. As everywhere, the solver's point
proves nothing by itself: the caller re-checks every LMI in numpy.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["LmiProblem", "BACKENDS", "check_backend", "evaluate", "svec_index", "smat"]

_SQ2 = math.sqrt(2.0)

#: how :meth:`LmiProblem.solve` hands the problem to Clarabel: straight (this module) or through cvxpy
BACKENDS = ("direct", "cvxpy")


def check_backend(backend: str) -> str:
    """``backend`` if it is one of :data:`BACKENDS`, else a ``ValueError`` naming the allowed ones."""
    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r}: use 'direct' or 'cvxpy'")
    return backend


def evaluate(C0: np.ndarray, terms, X) -> np.ndarray:
    """The matrix ``C0 + sum c A' X_v A`` of an LMI in :meth:`LmiProblem.lmi`'s form at the values ``X``
    (indexable by ``v``), symmetrised: what the callers' numpy re-checks take the least eigenvalue of."""
    M = np.array(C0, dtype=float, copy=True)
    for v, A, c in terms:
        M = M + c * (X[v] if A is None else A.T @ X[v] @ A)
    return 0.5 * (M + M.T)


def svec_index(n: int):
    """``(rows, cols, scale)`` of the svec entries of an ``n x n`` symmetric matrix (upper triangle, column by
    column; ``scale`` sqrt(2) off the diagonal)."""
    cols, rows = np.tril_indices(n)                      # (j, i), i <= j, by j then i: the upper triangle by columns
    scale = np.where(rows == cols, 1.0, _SQ2)
    return rows, cols, scale


def _svec(M: np.ndarray) -> np.ndarray:
    r, c, s = svec_index(M.shape[0])
    return M[r, c] * s


def smat(v: np.ndarray, n: int) -> np.ndarray:
    """The symmetric ``n x n`` matrix of an svec vector."""
    r, c, s = svec_index(n)
    M = np.zeros((n, n))
    M[r, c] = v / s
    M[c, r] = v / s
    return M


def _congruence(A: np.ndarray) -> np.ndarray:
    """The matrix ``G`` with ``svec(A' X A) = G svec(X)`` (``X`` is ``A.shape[0]`` square)."""
    n_in, n_out = A.shape
    ri, ci, si = svec_index(n_in)
    ro, co, so = svec_index(n_out)
    # A' E A for the svec basis element E of (a, b): (A[a, i] A[b, j] + A[b, i] A[a, j]) / s for a != b
    Ga = A[ri][:, ro] * A[ci][:, co]                     # [basis, out]: A[a, i] A[b, j]
    Gb = A[ci][:, ro] * A[ri][:, co]                     # A[b, i] A[a, j]
    off = (ri != ci)[:, None]
    G = np.where(off, (Ga + Gb) / _SQ2, Ga)              # E = (e_a e_b' + e_b e_a') / sqrt(2) off the diagonal
    return (G * so[None, :]).T


@dataclass
class LmiProblem:
    """``minimise sum_k w_k t_k`` over symmetric ``X_v`` (sizes ``dims``) and ``t_k`` (``weights``, default one
    ``t`` of weight 1), subject to added LMIs and bounds. A scalar variable is a ``1 x 1`` ``X_v``."""

    dims: list
    weights: list = field(default_factory=lambda: [1.0])
    _lmis: list = field(default_factory=list)             # (size, C0, [(v, A or None, c)])
    _bounds: list = field(default_factory=list)           # (v, lower)
    _forms: list = field(default_factory=list)            # (k, [(v, W)]): t_k >= sum <W, X_v>

    def lmi(self, C0: np.ndarray, terms) -> None:
        """Ask ``C0 + sum c A' X_v A >= 0`` (``terms``: ``(v, A, c)``, ``A`` None for ``c X_v``)."""
        self._lmis.append((C0.shape[0], np.asarray(C0, float), list(terms)))

    def lower(self, v: int, value: float) -> None:
        """Ask ``X_v >= value I``."""
        self._bounds.append((v, float(value)))

    def bound_by_t(self, form, k: int = 0) -> None:
        """Ask ``t_k >= sum <W, X_v>`` (``form``: ``(v, W)`` pairs)."""
        if not (0 <= k < len(self.weights)):
            raise ValueError(f"k = {k!r}: this problem has {len(self.weights)} epigraph variables t_k")
        self._forms.append((int(k), list(form)))

    def to_cvxpy(self):
        """The same problem written in cvxpy: ``(problem, [X_v], t)`` (the baseline of
        ``bench/bench_direct_sdp.py`` and a second formulation for the test)."""
        import cvxpy as cp

        X = [cp.Variable((d, d), symmetric=True) for d in self.dims]
        t = cp.Variable(len(self.weights))
        cons = []
        for _size, C0, terms in self._lmis:
            M = C0
            for v, A, c in terms:
                M = M + c * (X[v] if A is None else A.T @ X[v] @ A)
            cons.append(M >> 0)
        cons += [X[v] >> lo * np.eye(self.dims[v]) for v, lo in self._bounds]
        cons += [t[k] >= sum(cp.trace(W @ X[v]) for v, W in form) for k, form in self._forms]
        return cp.Problem(cp.Minimize(np.asarray(self.weights, float) @ t), cons), X, t

    def solve(self, settings: dict, backend: str = "direct") -> tuple[str, list, float, float]:
        """Solve with Clarabel; ``(status, [X_v], objective, seconds)`` (the objective ``sum w_k t_k``). Status is
        cvxpy's word (``"optimal"``, ``"optimal_inaccurate"``, ``"infeasible"``, ...). ``backend = "cvxpy"``
        solves :meth:`to_cvxpy` instead (the same solver and settings; seconds include the canonicalisation)."""
        if check_backend(backend) == "cvxpy":
            return self._solve_cvxpy(settings)
        import clarabel
        from scipy import sparse

        nv = [d * (d + 1) // 2 for d in self.dims]
        off = np.concatenate([[0], np.cumsum(nv)]).astype(int)
        nt = len(self.weights)
        n = int(off[-1]) + nt                              # the last nt variables are t_k
        rows, cols, vals, b, cones, row = [], [], [], [], [], 0
        for size, C0, terms in self._lmis:
            m = size * (size + 1) // 2
            for v, A, c in terms:
                G = (np.eye(nv[v]) if A is None else _congruence(np.asarray(A, float))) * float(c)
                rr, cc = np.nonzero(G)
                rows.append(rr + row)
                cols.append(cc + off[v])
                vals.append(-G[rr, cc])                    # s = b - A x = svec(C0 + sum G x) -> A = -G
            b.append(_svec(C0))
            cones.append(clarabel.PSDTriangleConeT(size))
            row += m
        for v, lo in self._bounds:
            d = self.dims[v]
            rows.append(np.arange(nv[v]) + row)
            cols.append(np.arange(nv[v]) + off[v])
            vals.append(-np.ones(nv[v]))
            b.append(-lo * _svec(np.eye(d)))
            cones.append(clarabel.PSDTriangleConeT(d))
            row += nv[v]
        for k, form in self._forms:                        # s = t_k - sum <W, X> >= 0
            rows.append(np.array([row]))
            cols.append(np.array([off[-1] + k]))
            vals.append(np.array([-1.0]))
            for v, W in form:
                w = _svec(0.5 * (W + W.T))
                rows.append(np.full(nv[v], row))
                cols.append(np.arange(nv[v]) + off[v])
                vals.append(w)
            b.append(np.zeros(1))
            cones.append(clarabel.NonnegativeConeT(1))
            row += 1
        A = sparse.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(row, n))
        del rows, cols, vals
        q = np.zeros(n)
        q[off[-1]:] = np.asarray(self.weights, float)
        st = clarabel.DefaultSettings()
        st.verbose = False
        for k, v in settings.items():
            setattr(st, k, v)
        t0 = time.perf_counter()
        sol = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), q, A, np.concatenate(b), cones, st).solve()
        secs = time.perf_counter() - t0
        status = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate", "PrimalInfeasible": "infeasible",
                  "AlmostPrimalInfeasible": "infeasible_inaccurate", "DualInfeasible": "unbounded"}.get(
            str(sol.status), str(sol.status))
        x = np.asarray(sol.x)
        Xs = [smat(x[off[v]:off[v + 1]], d) for v, d in enumerate(self.dims)]
        return status, Xs, float(q @ x), secs

    def _solve_cvxpy(self, settings: dict):
        import warnings

        import cvxpy as cp

        prob, X, t = self.to_cvxpy()
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            try:
                prob.solve(solver="CLARABEL", **settings)
            except cp.error.SolverError:
                return "solver_error", [], float("nan"), time.perf_counter() - t0
        secs = time.perf_counter() - t0
        if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            return str(prob.status), [], float("nan"), secs
        return str(prob.status), [0.5 * (x.value + x.value.T) for x in X], float(prob.value), secs

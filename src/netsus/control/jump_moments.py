"""Exact second moments of a Markov jump linear system (a loop switched by a random channel).

A transition ``s -> s'`` of a finite Markov chain, taken with probability ``p`` from state ``s``, maps
``zeta = [xi; e]`` to ``xi' = A zeta + v`` and costs ``|F zeta|^2 + c`` over the tick, with ``xi`` the
state of the loop in mode ``s`` (its size may depend on ``s``), ``e`` noise entering on that tick
(covariance ``Ce``, independent of the past) and ``v`` noise added to the next state (covariance ``Q``).
With ``X_s = E[xi xi' 1{state = s}]`` and ``pi_s = P(state = s)`` (Costa, Fragoso & Marques,
*Discrete-Time Markov Jump Linear Systems*, Springer 2005, ch. 3: the second-moment recursion)::

    X_s'(n+1) = sum over transitions s -> s' of  p ( A [[X_s, 0], [0, pi_s Ce]] A' + pi_s Q )
    E cost(n) = sum over transitions of  p ( tr(F [[X_s, 0], [0, pi_s Ce]] F') + pi_s c )

which is linear and exact (no Gaussian assumption: only the independence of the noise and the chain
from the present state). The system is mean-square stable when the spectral radius of the linear part
(the map ``X -> sum p A X A'``) is below one; the stationary moments then solve the linear equation
``X = L(X) + forcing`` with ``pi`` the chain's stationary law (for a periodic chain, the law averaged
over the period: the long-run averages are the same).

:func:`stationary_moments` solves that equation by iterating the recursion from zero (the increments'
decay gives the radius, the tail left bounds the error; then the residual is checked; GMRES and ARPACK on
the stacked matrices were tried and were slower on these loops, whose slowest mode decays by about 2.5 %
per tick); :func:`path_moments` runs the recursion along a given effectiveness path, the maps being
polynomial (degree <= 2) in rho.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["JumpTransition", "JumpMoments", "PeriodicPathMoments", "stationary_moments", "path_moments",
           "periodic_path_moments", "quadratic_in_rho"]


@dataclass(frozen=True)
class JumpTransition:
    """One transition: ``src``, ``dst`` state indices, probability ``p`` (given ``src``), ``A``
    (dim dst x (dim src + n_e)), ``Ce`` (n_e x n_e), ``Q`` (dim dst x dim dst), costs ``F`` (a dict of
    output name -> rows on zeta) and constants ``c`` (output name -> float)."""

    src: int
    dst: int
    p: float
    A: np.ndarray
    Ce: np.ndarray
    Q: np.ndarray
    F: dict
    c: dict


@dataclass(frozen=True)
class JumpMoments:
    """Stationary (or path-averaged) result: mean cost per tick by output, the moments ``X`` per state,
    the mean-square radius per tick (None along a path) and the relative residual of the solve."""

    cost: dict
    X: tuple
    radius: float | None
    residual: float


class _Plan:
    """The transitions grouped by (source size, destination size, noise size) and stacked, so that one
    step of the recursion is a few batched matrix products (``np.matmul`` over a leading axis)."""

    def __init__(self, dims, trans):
        self.dims = [int(d) for d in dims]
        self.sizes = sorted(set(self.dims))
        self.where = [(self.sizes.index(d), sum(1 for e in self.dims[:s] if e == d)) for s, d in enumerate(self.dims)]
        self.count = {c: sum(1 for d in self.dims if d == size) for c, size in enumerate(self.sizes)}
        self.names = sorted({k for t in trans for k in t.F})
        groups: dict = {}
        for i, t in enumerate(trans):
            key = (self.where[t.src][0], self.where[t.dst][0], t.Ce.shape[0])
            groups.setdefault(key, []).append(i)
        self.groups = []
        for (cs, cd, ne), idx in groups.items():
            ts = [trans[i] for i in idx]
            self.groups.append({
                "cs": cs, "cd": cd, "ne": ne, "ds": self.sizes[cs], "idx": np.array(idx),
                "src": np.array([self.where[t.src][1] for t in ts]),
                "dst": np.array([self.where[t.dst][1] for t in ts]),
                "gsrc": np.array([t.src for t in ts]), "gdst": np.array([t.dst for t in ts]),
                "p": np.array([t.p for t in ts]),
                "Ce": np.stack([t.Ce for t in ts]) if ne else None, "Q": np.stack([t.Q for t in ts]),
                "c": {k: np.array([t.c.get(k, 0.0) for t in ts]) for k in self.names}})
        self.set_maps([t.A for t in trans], [t.F for t in trans])

    def set_maps(self, As, Fs):
        """Install the transitions' ``A`` and ``F`` (lists in the original order)."""
        for g in self.groups:
            g["A"] = np.stack([As[i] for i in g["idx"]])
            g["F"] = {k: np.stack([Fs[i][k] for i in g["idx"]]) for k in self.names}

    def zeros(self):
        return [np.zeros((self.count[c], s, s)) for c, s in enumerate(self.sizes)]

    def apply(self, X, pi=None):
        """``L(X)`` (pi None) or ``L(X) + forcing``; ``X`` a list of stacks, one per state size."""
        out = self.zeros()
        for g in self.groups:
            Ax = g["A"][:, :, :g["ds"]]
            Y = Ax @ X[g["cs"]][g["src"]] @ Ax.transpose(0, 2, 1)
            if pi is not None:
                w = pi[g["gsrc"]][:, None, None]
                if g["ne"]:
                    Ae = g["A"][:, :, g["ds"]:]
                    Y = Y + w * (Ae @ g["Ce"] @ Ae.transpose(0, 2, 1))
                Y = Y + w * g["Q"]
            np.add.at(out[g["cd"]], g["dst"], g["p"][:, None, None] * Y)
        return out

    def costs(self, X, pi) -> dict:
        tot = {k: 0.0 for k in self.names}
        for g in self.groups:
            w = pi[g["gsrc"]]
            for k in self.names:
                F = g["F"][k]
                Fx = F[:, :, :g["ds"]]
                v = np.einsum("gij,gij->g", Fx @ X[g["cs"]][g["src"]], Fx)
                if g["ne"]:
                    Fe = F[:, :, g["ds"]:]
                    v = v + w * np.einsum("gij,gij->g", Fe @ g["Ce"], Fe)
                v = v + w * g["c"][k]
                tot[k] += float(g["p"] @ v)
        return tot

    def law(self, pi):
        """The chain's law one tick later."""
        out = np.zeros_like(pi)
        for g in self.groups:
            np.add.at(out, g["gdst"], g["p"] * pi[g["gsrc"]])
        return out

    def to_states(self, X):
        return tuple(X[c][j] for (c, j) in self.where)

    def from_states(self, Xs):
        out = self.zeros()
        for s, (c, j) in enumerate(self.where):
            out[c][j] = Xs[s]
        return out


def _norm(X) -> float:
    return math.sqrt(sum(float(np.sum(x * x)) for x in X))


def stationary_moments(dims, trans, pi, rtol: float = 1e-12, max_ticks: int = 2_000_000,
                       period: int = 1) -> JumpMoments:
    """Stationary second moments (module docstring). ``dims[s]`` the state size of chain state ``s``,
    ``trans`` a list of :class:`JumpTransition`, ``pi`` the chain's stationary law, ``period`` the
    chain's period in ticks (the radius is measured over whole periods: a periodic chain has
    eigenvalues of equal modulus spread round the circle).

    The affine recursion ``X <- L(X) + forcing`` is iterated from zero; its increments are ``L^n`` of the
    first one, so their decay over a period measures the second-moment spectral radius, and the
    iteration stops when the remaining tail (increment x r / (1 - r)) is below ``rtol`` of ``X``.
    Raises ``ValueError`` when the loop is not mean-square stable (the increments grow by eight orders of
    magnitude, or do not die out within ``max_ticks``): its moments grow without bound and there is no
    stationary value.
    """
    plan = _Plan(dims, trans)
    pi = np.asarray(pi, float)
    X = plan.zeros()
    hist = []
    radius = None
    P = max(int(period), 1)
    for n in range(max_ticks):
        Xn = plan.apply(X, pi)
        d = _norm([a - b for a, b in zip(Xn, X)])
        X = Xn
        hist.append(d)
        if n >= 4 * P and n % P == 0 and hist[-1 - P] > 0:
            r = (hist[-1] / hist[-1 - P]) ** (1.0 / P)
            if hist[-1] > 1e-200 and r < 1.0:
                radius = r
            size = _norm(X)
            if hist[-1] > 1e8 * max(hist[:P]):
                raise ValueError(f"the jump linear system is not mean-square stable (the second moments grow "
                                 f"without bound: ratio {r:.6f} per tick): no stationary mean square")
            if r < 1.0 and hist[-1] * r / (1.0 - r) <= rtol * size:
                break
    else:
        raise ValueError(f"the second-moment recursion did not converge in {max_ticks} ticks "
                         f"(radius {radius}); the loop is at best marginally mean-square stable")
    if radius is None or not radius < 1.0:
        raise ValueError("the jump linear system is not mean-square stable: no stationary mean square")
    res = _norm([a - b for a, b in zip(plan.apply(X, pi), X)]) / max(_norm(X), 1e-300)
    Xs = tuple(0.5 * (m + m.T) for m in plan.to_states(X))
    return JumpMoments(cost=plan.costs(X, pi), X=Xs, radius=radius, residual=res)


def quadratic_in_rho(make, rhos=(0.0, 0.5, 1.0), check: float = 0.3):
    """Coefficients ``(C0, C1, C2)`` with ``make(rho) = C0 + rho C1 + rho^2 C2`` for a map that is a
    polynomial of degree <= 2 in rho (``make`` returns an array or a dict of arrays); verified at
    ``check``, a ``ValueError`` if it is not."""
    r0, r1, r2 = rhos
    m0, m1, m2 = make(r0), make(r1), make(r2)

    def fit(a0, a1, a2):
        # Lagrange on three points, then the monomial coefficients
        d0, d1, d2 = (r0 - r1) * (r0 - r2), (r1 - r0) * (r1 - r2), (r2 - r0) * (r2 - r1)
        c2 = a0 / d0 + a1 / d1 + a2 / d2
        c1 = -(a0 * (r1 + r2) / d0 + a1 * (r0 + r2) / d1 + a2 * (r0 + r1) / d2)
        c0 = a0 * r1 * r2 / d0 + a1 * r0 * r2 / d1 + a2 * r0 * r1 / d2
        return c0, c1, c2

    if isinstance(m0, dict):
        coef = {k: fit(m0[k], m1[k], m2[k]) for k in m0}
        mc = make(check)
        for k, (c0, c1, c2) in coef.items():
            if not np.allclose(c0 + check * c1 + check ** 2 * c2, mc[k], rtol=1e-9, atol=1e-12):
                raise ValueError(f"the map {k!r} is not quadratic in rho")
        return coef
    c = fit(m0, m1, m2)
    if not np.allclose(c[0] + check * c[1] + check ** 2 * c[2], make(check), rtol=1e-9, atol=1e-12):
        raise ValueError("the map is not quadratic in rho")
    return c


def _stacked(plan, coef):
    """The :func:`quadratic_in_rho` coefficients of every transition, stacked like ``plan``'s groups."""
    return [{"A": [np.stack([coef[i]["A"][q] for i in g["idx"]]) for q in range(3)],
             "F": {k: [np.stack([coef[i][k][q] for i in g["idx"]]) for q in range(3)] for k in plan.names}}
            for g in plan.groups]


def _install(plan, stk, rho: float) -> None:
    """Put the maps at ``rho`` into ``plan`` (``C0 + rho C1 + rho^2 C2``)."""
    r2 = rho * rho
    for g, c in zip(plan.groups, stk):
        g["A"] = c["A"][0] + rho * c["A"][1] + r2 * c["A"][2]
        g["F"] = {k: v[0] + rho * v[1] + r2 * v[2] for k, v in c["F"].items()}


def path_moments(dims, skeleton, coef, pi0, X0, rho_per_tick, average_from: int = 0) -> JumpMoments:
    """Run the second-moment recursion along ``rho_per_tick`` and average the cost per tick from tick
    ``average_from`` on.

    ``skeleton`` the transitions at any rho (their ``src``, ``dst``, ``p``, ``Ce``, ``Q``, ``c`` are used),
    ``coef[i]`` the :func:`quadratic_in_rho` coefficients of transition ``i``'s ``{"A": .., output: F}``,
    ``pi0`` / ``X0`` the chain's law and the moments (per state) at tick 0 (e.g. the stationary ones at
    the path's first rho). Exact for the given path (no averaging over rho).
    """
    path = np.asarray(rho_per_tick, float)
    if not 0 <= average_from < path.size:
        raise ValueError(f"average_from = {average_from} must lie in [0, {path.size}) (the path's ticks)")
    plan = _Plan(dims, skeleton)
    stk = _stacked(plan, coef)
    X = plan.from_states(X0)
    pi = np.asarray(pi0, float).copy()
    tot = {k: 0.0 for k in plan.names}
    for n, rho in enumerate(path):
        _install(plan, stk, float(rho))
        if n >= average_from:
            for k, v in plan.costs(X, pi).items():
                tot[k] += v
        X = plan.apply(X, pi)
        pi = plan.law(pi)
    count = path.size - average_from
    return JumpMoments(cost={k: v / count for k, v in tot.items()}, X=plan.to_states(X), radius=None, residual=0.0)


def _spectral(X) -> float:
    """``max_s |X_s|_2`` of a tuple of symmetric matrices (stacks per size)."""
    return max((float(np.abs(np.linalg.eigvalsh(0.5 * (x + x.transpose(0, 2, 1)))).max()) if x.size else 0.0)
               for x in X)


@dataclass(frozen=True)
class PeriodicPathMoments:
    """:func:`periodic_path_moments`' result: ``cost`` the long-run mean cost per tick by output along the
    periodic path, ``error`` a bound on its error by output, ``contraction`` the factor ``c < 1`` the
    second moments are proven to shrink by over ``periods`` periods (mean-square exponential stability),
    ``X`` the moments at the start of a period, ``ticks`` per period."""

    cost: dict
    error: dict
    contraction: float
    periods: int
    X: tuple
    ticks: int


def periodic_path_moments(dims, skeleton, coef, pi, rho_per_tick, rtol: float = 1e-8,
                          max_ticks: int = 2_000_000) -> PeriodicPathMoments:
    """The long-run mean cost along a *periodic* effectiveness path, with a proof of stability.

    ``rho_per_tick`` is one period of the path (it repeats for ever); the other arguments are those of
    :func:`path_moments`, ``pi`` the chain's stationary law. The second-moment map over one period, ``M``,
    is linear and positive (it maps tuples of positive semidefinite matrices to such tuples), so for any
    symmetric tuple ``Z``, ``-|Z| I <= Z <= |Z| I`` gives ``|M^K(Z)| <= c |Z|`` with ``c = |M^K(I)|`` (``|.|``
    the largest spectral norm over the chain states; ``K`` the fewest periods with ``c < 1``, transients can
    make ``M(I)`` larger than ``I``): ``c < 1`` proves mean-square exponential stability along the path
    (Costa, Fragoso & Marques 2005, ch. 3, for the positive-operator view; Bittanti & Colaneri, *Periodic
    Systems*, Springer 2009, for the periodic steady state). The forced recursion then has one periodic
    solution ``X*`` and every solution tends to it. From zero moments, blocks of ``K`` periods are run (at
    most 64, until ``error`` is below ``rtol`` of the cost or stops falling): a block starts at ``X1``, gives
    the mean cost over the period from ``X1`` and ends at ``X2``;
    ``|X1 - X*| <= |X2 - X1| + c |X1 - X*|``, so ``|X1 - X*| <= |X2 - X1| / (1 - c)``, and an error ``E`` at
    the start of a period moves the period's mean cost by at most ``|E|`` times the mean cost of the
    noise-free recursion over one period started from ``I`` (also run): that product is ``error``. Raises
    ``ValueError`` when no ``K`` within ``max_ticks`` gives ``c < 1`` (nothing is proven: the path may be
    mean-square unstable).
    """
    path = np.asarray(rho_per_tick, float)
    if path.ndim != 1 or path.size < 1:
        raise ValueError("rho_per_tick: give one period of the path, one value per tick")
    plan = _Plan(dims, skeleton)
    stk = _stacked(plan, coef)
    pi = np.asarray(pi, float)
    moved = float(np.abs(plan.law(pi) - pi).max())
    if moved > 1e-12:
        raise ValueError(f"pi is not the chain's stationary law (one tick moves it by {moved:.3g})")
    zero = np.zeros_like(pi)
    eye = [np.broadcast_to(np.eye(s), (plan.count[c], s, s)).copy() for c, s in enumerate(plan.sizes)]
    X, Z = plan.zeros(), eye
    free = {k: 0.0 for k in plan.names}
    periods, c = 0, math.inf
    while not c < 1.0:                                 # forced from zero, noise-free from I, until M^K(I) < I
        for rho in path:
            _install(plan, stk, float(rho))
            if periods == 0:
                for k, v in plan.costs(Z, zero).items():
                    free[k] += v / path.size
            X, Z = plan.apply(X, pi), plan.apply(Z)
        periods += 1
        c = _spectral(Z)
        if not c < 1.0 and (periods * path.size >= max_ticks or not c < 1e12):
            raise ValueError(f"the second-moment map over {periods} periods of the path grows I by {c:.6g} >= 1: "
                             f"mean-square stability along this path is not proven")
    last = math.inf
    for _block in range(64):                           # blocks of K periods until the bound is tight
        X1 = X
        tot = {k: 0.0 for k in plan.names}
        for m in range(periods):                       # the mean cost over the block's first period
            for rho in path:
                _install(plan, stk, float(rho))
                if m == 0:
                    for k, v in plan.costs(X, pi).items():
                        tot[k] += v / path.size
                X = plan.apply(X, pi)
        e = _spectral([a - b for a, b in zip(X, X1)]) / (1.0 - c)
        if all(e * free[k] <= rtol * abs(tot[k]) for k in plan.names) or e > 0.5 * last:
            break                                      # tight enough, or at the rounding floor
        last = e
    return PeriodicPathMoments(cost=tot, error={k: e * free[k] for k in plan.names}, contraction=c, periods=periods,
                               X=tuple(0.5 * (x + x.T) for x in plan.to_states(X1)), ticks=int(path.size))

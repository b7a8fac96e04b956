"""Budgets by Lagrange duality: the dual bound and the primal values it comes with.

Primal problem (over *all* causal controllers with the given information)::

    minimise   E[o^2] / E[o^2]_passive
    subject to E[x1^2]  <= (b_travel RMS_travel,passive)^2
               E[F^2]   <= (b_tyre   RMS_tyre,passive)^2
               E[u^2]   <= U^2                                (force budget)
               E[zs''^2] <= (b_acc RMS_acc,passive)^2         (optional, objective wk)
               E[a_we^2] <= (b_we RMS_we,passive)^2           (optional: ISO 2631-1 We-weighted zs'')

with ``o`` the objective output (``wk`` or ``acc``) and all expectations
continuous-time averages. For multipliers ``lambda >= 0`` the dual function::

    g(lambda) = min_K  E[o^2]/o_p^2 + sum_c lambda_c (E[c^2]/B_c - 1)

is an LQG problem (Gaussian noise, quadratic cost: the linear controller of
:mod:`netsus.bound.lqg` is optimal among all causal, also non-linear,
controllers). Weak duality: ``g(lambda) <= primal optimum`` for every
``lambda >= 0``, so ``max g`` is a valid lower bound. ``g`` is concave; its
gradient is ``E[c^2]/B_c - 1`` at the minimiser (Danskin). The maximisation
is done by L-BFGS-B with the bounds ``lambda >= 0``; the force
multiplier is kept at or above ``lambda_force_min`` (which makes the Riccati
equations regular; the bound stays valid for any ``lambda >= 0``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize as sopt

from .lqg import Estimator, lqr_gain, separation_mean_squares
from .model import OUTPUTS, TickModel

__all__ = ["DualSolution", "dual_function", "maximise_dual", "lqr_weights"]

#: constraint outputs in multiplier order; a problem uses those present in its budgets
_CONSTRAINTS = ("travel", "tyre", "force", "acc", "we")
#: each constraint's name in the problem file's ``[budget]`` table and in reports (force: ``force_rms`` there)
BUDGET_NAMES = {"travel": "travel", "tyre": "tyre_load", "force": "force", "acc": "acceleration", "we": "we"}
_START = {"travel": 0.5, "tyre": 0.5, "force": None, "acc": 0.1, "we": 0.1}


def _constraints(objective: str, budgets_ms: dict) -> tuple:
    return tuple(c for c in _CONSTRAINTS if c in budgets_ms and c != objective)


@dataclass(frozen=True)
class DualSolution:
    """Result of the dual maximisation for one objective.

    ``dual`` is the bound on ``E[o^2]/o_p^2`` (normalised by passive);
    ``primal`` the normalised objective the LQG controller at ``lam`` attains;
    ``ms`` its mean squares of all :data:`OUTPUTS`; ``violation`` the relative
    excess over each budget (0 when met); ``L`` its LQR gain.
    """

    objective: str
    lam: dict
    dual: float
    primal: float
    ms: dict
    budgets_ms: dict
    violation: dict
    L: np.ndarray
    evaluations: int
    converged: bool
    message: str = ""
    extra: dict = field(default_factory=dict)


def lqr_weights(objective: str, lam: np.ndarray, ref_ms: float, budgets_ms: dict) -> np.ndarray:
    """The Lagrangian's weights on the mean squares of :data:`netsus.bound.model.OUTPUTS`: ``1 / ref_ms``
    on the objective plus ``lam_c / budget_c`` on each budgeted output (``lam`` in the order travel, tyre,
    force, acc, we of those present in ``budgets_ms``; normalised units, passive objective = 1)."""
    w = np.zeros(len(OUTPUTS))
    w[OUTPUTS.index(objective)] += 1.0 / ref_ms
    for lc, c in zip(lam, _constraints(objective, budgets_ms)):
        w[OUTPUTS.index(c)] += lc / budgets_ms[c]
    return w


_weights = lqr_weights                             # the name used inside the package


def dual_function(tick: TickModel, est: Estimator, objective: str, lam, ref_ms: float,
                  budgets_ms: dict):
    """``(g(lambda), gradient, mean squares, L)``; ``lam`` in the order of the budgets used
    (travel, tyre, force, acc, we; those present in ``budgets_ms``)."""
    lam = np.asarray(lam, float)
    w = _weights(objective, lam, ref_ms, budgets_ms)
    L = lqr_gain(tick, w)
    ms = separation_mean_squares(tick, est, L)
    g = float(w @ ms - lam.sum())
    grad = np.array([ms[OUTPUTS.index(c)] / budgets_ms[c] - 1.0
                     for c in _constraints(objective, budgets_ms)])
    return g, grad, ms, L


def maximise_dual(tick: TickModel, est: Estimator, objective: str, ref_ms: float,
                  budgets_ms: dict, lambda_force_min: float = 1e-6,
                  fixed: dict | None = None, tol: float = 1e-10) -> DualSolution:
    """Maximise the concave dual function over ``lambda >= 0``.

    ``fixed`` pins multipliers (``{"force": 1e3}``, say) instead of optimising
    them. Every iterate's ``g`` is a valid bound; the best one is returned.
    """
    if objective not in ("wk", "acc"):
        raise ValueError(f"objective = {objective!r}; allowed: 'wk', 'acc'")
    fixed = dict(fixed or {})
    cons = _constraints(objective, budgets_ms)
    if "force" not in cons:
        raise ValueError("a force budget is required (it keeps the LQG problems regular)")
    free = [i for i, c in enumerate(cons) if c not in fixed]
    lo = np.array([lambda_force_min if c == "force" else 0.0 for c in cons])
    base = np.array([fixed.get(c, 0.0) for c in cons], float)
    best = {"g": -math.inf}
    count = [0]

    def full(z):
        lam = base.copy()
        lam[free] = z
        return lam

    def fun(z):
        lam = full(z)
        try:
            g, grad, ms, L = dual_function(tick, est, objective, lam, ref_ms, budgets_ms)
        except (np.linalg.LinAlgError, ValueError) as err:
            # the multipliers grew until the weighted LQR problem broke down
            best_g = best["g"]
            why = (f"the dual value had grown to {best_g:.3g} x the passive mean square, so by weak duality no "
                   f"controller with this information meets the budgets" if best_g > 1e6 else
                   "the weighted LQR problem became ill-conditioned; the budgets may be infeasible")
            raise ValueError(
                f"the dual ascent for {objective!r} broke down at multipliers "
                f"{dict(zip(cons, np.round(lam, 6).tolist()))} (the LQR step failed: {err}): {why}; "
                f"budgets (mean squares) { {c: budgets_ms[c] for c in cons} }: loosen "
                f"{' / '.join('budget.' + BUDGET_NAMES[c] for c in cons if c != 'force')} (multiples of passive RMS)") from err
        count[0] += 1
        if g > best["g"]:
            best.update(g=g, lam=lam.copy(), ms=ms, L=L)
        return -g, -grad[free]

    if free:
        start = np.array([10 * lambda_force_min if c == "force" else _START[c] for c in cons])
        z0 = np.maximum(start[free], lo[free])
        res = sopt.minimize(fun, z0, jac=True, method="L-BFGS-B",
                            bounds=[(lo[i], None) for i in free],
                            options={"ftol": tol, "gtol": 1e-9, "maxiter": 200})
        converged, message = bool(res.success), str(res.message)
    else:
        fun(np.zeros(0))
        converged, message = True, "all multipliers fixed"
    lam, ms = best["lam"], best["ms"]
    primal = float(ms[OUTPUTS.index(objective)] / ref_ms)
    msd = {k: float(ms[i]) for i, k in enumerate(OUTPUTS)}
    viol = {c: max(0.0, math.sqrt(msd[c] / budgets_ms[c]) - 1.0) for c in cons}
    return DualSolution(
        objective=objective, lam={c: float(x) for c, x in zip(cons, lam)},
        dual=float(best["g"]), primal=primal, ms=msd, budgets_ms=dict(budgets_ms),
        violation=viol, L=best["L"], evaluations=count[0], converged=converged, message=message)

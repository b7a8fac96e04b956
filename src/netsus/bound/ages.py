"""The limit for a random delay: the age of the newest usable sample, and what it costs.

``netsus.bound.core`` takes the bound at the constant minimum delay (valid
for every delay pattern) and the LQG value at the constant maximum delay
(achievable with a play-out buffer). When the delays are random, independent
per packet and independent of the road (the simulator's ``UniformDelay``),
both ends are loose; this module gives the value for the random delay itself.

Timing (``docs/bound.md`` section 3): sample ``l`` is taken at tick ``lN``
and is usable from tick ``lN + d_l``, ``d_l = ceil(tau_l / T)`` i.i.d. with
CDF ``F(j) = P(d <= j)``. At tick ``k = mN + p`` (phase ``p``) the sample
``m - i`` has age ``p + iN`` ticks. Two information patterns, both nested
and independent of the controller's policy:

* ``"newest"`` (a bound): the controller knows every sample up to the newest
  one that has arrived, and the delays. This is more than any controller on
  the real channel has (FIFO or drop-stale, with or without time stamps),
  so its optimal cost is a lower limit for all of them.
  ``P(age > p + iN) = prod_{j=0..i} (1 - F(p + jN))``.
* ``"fifo"`` (achievable): in-order delivery, ``D_l = max(D_(l-1), lN + d_l)``
  (the simulator's default channel, or any channel behind a reorder buffer
  with the packets' sample indices); the information is every sample up to
  the newest delivered one, so a time-varying Kalman filter that knows each
  packet's sample index reaches this cost exactly.
  ``P(age <= p + iN) = prod_{j>=i} F(p + jN)``.

For either pattern the separation principle holds (nested information,
exogenous arrivals: Schenato, Sinopoli, Franceschetti, Poolla & Sastry,
Proc. IEEE 95(1), 2007, the "TCP-like" case; Astrom 1970, ch. 8): the optimal
force is ``u_k = -L E[xbar_k | I_k]`` with the LQR gain ``L`` of
:func:`netsus.bound.lqg.lqr_gain`, and the estimation error at a tick whose
newest sample has age ``a`` has the covariance ``E(a)``, ``E(0) = P+`` (the
sample-rate filter's posterior), ``E(a+1) = Phi E(a) Phi' + Qd``. Averaged
over the age distribution of each phase, ``Ebar_p = sum_a pi_p(a) E(a)``;
the estimate's covariance follows
``X_(p+1) = (Phi - Gamma L) X_p (.)' + C_(p+1)`` with the mean correction
``C_p = Phi Ebar_(p-1) Phi' + Qd - Ebar_p`` (the new information's
covariance, orthogonal to the estimate), which is linear in the covariances,
so the average is exact. :func:`netsus.bound.lqg.separation_mean_squares`
evaluates both the constant-delay estimator and this one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lqg import sample_kalman
from .model import TickModel

__all__ = ["AGE_PATTERNS", "AgeEstimator", "uniform_delay_cdf", "age_pmf", "age_estimator"]

#: information patterns of a random delay: the bound and the achievable value
AGE_PATTERNS = ("newest", "fifo")


def uniform_delay_cdf(controller_period: float, delay_min: float, delay_max: float) -> np.ndarray:
    """``F[j] = P(ceil(tau / T) <= j)`` for ``tau`` uniform on ``[delay_min, delay_max]`` [s], ``j = 0..d_max``.

    ``T = controller_period`` [s]. A zero-width interval is a constant delay (a step at
    ``ceil(delay_min / T)``). The last entry is 1.
    """
    T, lo, hi = float(controller_period), float(delay_min), float(delay_max)
    if not T > 0:
        raise ValueError(f"controller_period = {T!r} s must be > 0")
    if not 0 <= lo <= hi:
        raise ValueError(f"delays [{lo!r}, {hi!r}] s: need 0 <= delay_min <= delay_max")
    dmax = int(math.ceil(hi / T - 1e-9))
    j = np.arange(dmax + 1)
    if hi - lo <= 1e-12:
        return (j >= int(math.ceil(lo / T - 1e-9))).astype(float)
    F = np.clip((j * T - lo) / (hi - lo), 0.0, 1.0)
    F[-1] = 1.0
    return F


def age_pmf(N: int, cdf, pattern: str = "newest") -> np.ndarray:
    """``pi[p, a]``: probability that at phase ``p`` the newest usable sample is ``a`` ticks old.

    ``N`` controller ticks per sample; ``cdf[j] = P(d <= j)`` for ``j = 0..d_max`` (1 from
    ``d_max`` on); ``pattern`` one of :data:`AGE_PATTERNS` (module docstring). Ages run
    ``0..d_max + N - 1``; every row sums to 1.
    """
    if pattern not in AGE_PATTERNS:
        raise ValueError(f"pattern = {pattern!r}; allowed: {list(AGE_PATTERNS)}")
    N = int(N)
    if N < 1:
        raise ValueError(f"N = {N!r} ticks per sample must be >= 1")
    F = np.asarray(cdf, float).ravel()
    if F.size == 0 or abs(F[-1] - 1.0) > 1e-12 or np.any(np.diff(F) < -1e-12) or np.any(F < 0):
        raise ValueError("cdf must be non-decreasing, in [0, 1] and end at 1")
    dmax = F.size - 1
    amax = dmax + N - 1

    def Fa(a: int) -> float:
        return 1.0 if a >= dmax else float(F[a])

    pi = np.zeros((N, amax + 1))
    levels = dmax // N + 2
    for p in range(N):
        ages = [p + i * N for i in range(levels) if p + i * N <= amax]
        if pattern == "newest":
            survive = 1.0
            for a in ages:
                pi[p, a] = survive * Fa(a)
                survive *= 1.0 - Fa(a)
        else:
            below = 0.0
            for i, a in enumerate(ages):
                at_most = math.prod(Fa(p + j * N) for j in range(i, levels + 1))
                pi[p, a] = at_most - below
                below = at_most
    if np.any(np.abs(pi.sum(axis=1) - 1.0) > 1e-9):
        raise AssertionError("age distribution does not sum to one")
    return pi


@dataclass(frozen=True)
class AgeEstimator:
    """Error covariances of the optimal estimate under a random age of information.

    ``E[p]`` the mean estimation-error covariance at phase ``p`` (``p = 0`` is the
    sample tick), ``corrections[p]`` the mean covariance of the correction the
    estimate receives at phase ``p`` (module docstring), ``pmf`` the age
    distribution per phase, ``P_post`` the sample-rate filter's posterior.
    """

    N: int
    pattern: str
    pmf: np.ndarray
    P_post: np.ndarray
    E: np.ndarray
    corrections: np.ndarray

    @property
    def mean_age_ticks(self) -> float:
        """Mean age of the newest usable sample over the ticks [controller periods]."""
        return float((self.pmf * np.arange(self.pmf.shape[1])).sum() / self.N)


def age_estimator(tick: TickModel, N: int, pmf: np.ndarray, sensor_variance: float = 0.0,
                  information: str = "output", pattern: str = "newest") -> AgeEstimator:
    """:class:`AgeEstimator` for the tick model, ``N`` ticks per sample and the age law ``pmf``.

    The sample-rate Kalman filter (``sample_kalman``; its posterior does not depend on the
    delay) gives ``E(0) = P+``; ``E(a+1) = Phi E(a) Phi' + Qd``.
    """
    pmf = np.asarray(pmf, float)
    if pmf.ndim != 2 or pmf.shape[0] != N:
        raise ValueError(f"pmf must have shape (N = {N}, ages); got {pmf.shape}")
    Ppost = sample_kalman(tick, N, 0, sensor_variance, information).P_post
    Phi, Qd = tick.Phi, tick.Qd
    Ea = np.empty((pmf.shape[1],) + Phi.shape)
    Ea[0] = Ppost
    for a in range(1, pmf.shape[1]):
        Ea[a] = Phi @ Ea[a - 1] @ Phi.T + Qd
    Ebar = np.einsum("pa,aij->pij", pmf, Ea)
    C = np.array([Phi @ Ebar[p - 1] @ Phi.T + Qd - Ebar[p] for p in range(N)])
    C = 0.5 * (C + np.swapaxes(C, 1, 2))
    return AgeEstimator(N=N, pattern=pattern, pmf=pmf, P_post=Ppost, E=Ebar, corrections=C)

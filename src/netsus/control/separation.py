"""The separation certificate of the fixed-gain time-stamped receiver at its own effectiveness.

For :class:`netsus.control.timestamped.TimeStampedLQG` with ``gain = "stationary"``, every sample sent
(no ``silence``), a FIFO channel with delays in ``[tau_m, tau_M]`` and the actuator at the
effectiveness the filter assumes (``rho = rho_f``), the worst case over **every** delivery pattern is
the worst **constant** delay, and the long-run mean square of any pattern is exactly the average of the
constant-delay mean squares over its samples' delays. No LMI is needed, so this holds on the paper's
network, where the guaranteed-cost LMI of :mod:`netsus.control.receiver_certificate` is not solved.

Derivation (the separation principle of LQG control with time-stamped measurements; Kalman 1960;
Schenato, Sinopoli, Franceschetti, Poolla & Sastry, Proc. IEEE 95(1), 2007, sec. IV; the
cost-decomposition argument of Astrom, *Introduction to Stochastic Control Theory*, 1970, ch. 8):

* FIFO: at tick ``n`` the delivered samples are ``0 .. l(n)``; with the forces (known to the receiver)
  they are the information ``I_n``. Sample ``l`` is taken at tick ``lN`` and delivered at
  ``lN + d_l``, ``d_l`` in ``[d_m, d_M] = [ceil(tau_m / T), ceil(tau_M / T)]`` (a packet overtaken by
  nothing, so ``d_(l+1) >= d_l - N``).
* With the filter's model equal to the plant's (``rho = rho_f``), ``K`` the stationary Kalman gain
  and Gaussian noise, the receiver's estimate is ``xhat_n = E[xbar_n | I_n]`` in steady state: the
  time-stamped update (process sample ``l`` at any later tick, then predict with the known forces) is
  the filter run at the sample instant, because the model is linear. Then ``u_n = -L xhat_n`` and
  ``u_(n-1)`` are functions of ``I_n``, and the error ``e_n = xbar_n - xhat_n`` is orthogonal to every
  function of ``I_n``. Its covariance ``Sigma_a`` depends only on the age ``a = n - l(n) N`` of the newest
  sample.
* The cost of a tick, ``E [xbar; rho u]' M [xbar; rho u]`` (:func:`netsus.bound.model.discretise`), is
  therefore ``E [xhat; rho u]' M [xhat; rho u] + E(a_n)``, ``E(a) = tr(M_xx Sigma_a)``, with no cross term.
* ``xhat`` evolves as ``xhat_(n+1) = (Phi - Gamma_f L) xhat_n`` plus, at the tick sample ``l`` is
  delivered, ``Phi^(d_l) K nu_l``: the innovations ``nu_l`` are white (variance ``S``) whatever the
  pattern, so the ``xhat`` part of the summed cost is ``sum_l H(d_l)``, ``H(d) = S K' Phi'^d X Phi^d K``
  with ``X`` the closed loop's cost Gramian.
* Sample ``l`` is the newest from tick ``lN + d_l`` to ``(l+1)N + d_(l+1) - 1``: the error part is
  ``sum_l (c(N + d_(l+1)) - c(d_l))``, ``c(a) = sum_(b < a) E(b)``, which re-indexed is
  ``sum_l (c(N + d_l) - c(d_l))``.

So the cost summed over a pattern is ``sum_l f(d_l)``, ``f(d) = H(d) + c(N + d) - c(d)`` the cost per
sample period at the constant delay ``d``: **the pattern's mean square is the average of the
constant-delay mean squares over its samples**, and its maximum over all patterns is the worst constant
delay, reached by that constant delay (exact, not a bound). The loop is exponentially stable for every
pattern because it is a cascade of two stable systems whatever the pattern (the sample-rate filter
error, ``Phi^N (I - K Cy)``, and ``Phi - Gamma_f L`` driven by the bounded injections); both spectral
radii are checked. The constant-delay mean squares are the exact periodic Lyapunov solutions of
:func:`netsus.control.timestamped.constant_delay_mean_squares`. The tests compare the theorem with
the exact second moments of the switched model along periodic and random FIFO patterns
(``tests/control/test_separation.py``).

Scope, and what is **not** covered: one effectiveness, ``rho = rho_f`` (with ``rho != rho_f`` the
estimate is no longer the conditional mean, and the theorem fails: the switched model's mean square along
an alternating pattern then differs from the average, by 0.9 % on a 10 ms network); every sample sent
(an event trigger's unsent samples leave the information a non-prefix set, and ``silence`` is a
heuristic measurement); the linear tick model of :mod:`netsus.bound` (no lift-off, no saturation).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SeparationCertificate", "certify_separation", "separation_report", "uniform_delay_pmf", "fifo_delay_pmf"]


def uniform_delay_pmf(problem) -> dict[int, float]:
    """Tick delays ``d = ceil(tau / T)`` of a delay ``tau`` uniform on ``[delay_min, delay_max]`` [s]:
    ``{d: probability}`` (the simulator's random delays, :class:`netsus.network.Network`)."""
    lo, hi = float(problem.delay_min), float(problem.delay_max)
    d_lo, d_hi = problem.delay_ticks(lo), problem.delay_ticks(hi)
    if hi - lo <= 1e-12 * max(hi, 1e-300):
        return {d_lo: 1.0}
    T = 1.0 / problem.controller_rate
    pmf = {}
    for d in range(d_lo, d_hi + 1):
        w = min(hi, d * T) - max(lo, (d - 1) * T)
        if w > 1e-12 * T:
            pmf[d] = w / (hi - lo)
    s = sum(pmf.values())
    return {d: p / s for d, p in pmf.items()}


def fifo_delay_pmf(N: int, raw: dict[int, float]) -> dict[int, float]:
    """The stationary distribution of the delays a FIFO channel delivers with (``{ticks: probability}``).

    Independent raw delays ``raw`` [ticks] per sample; FIFO holds a packet behind the one before it,
    ``d_l = max(raw_l, d_(l-1) - N)`` (``N`` ticks per sample): a Markov chain on ``d``, whose
    stationary distribution is the left eigenvector of eigenvalue 1.
    """
    if not raw or any(p < 0 for p in raw.values()) or abs(sum(raw.values()) - 1.0) > 1e-9:
        raise ValueError(f"raw = {raw!r} must be a probability mass function over delays in ticks")
    states = list(range(min(raw), max(raw) + 1))
    idx = {d: i for i, d in enumerate(states)}
    Pm = np.zeros((len(states), len(states)))
    for prev in states:
        for r, p in raw.items():
            Pm[idx[prev], idx[max(r, prev - N)]] += p
    w, V = np.linalg.eig(Pm.T)
    v = np.real(V[:, int(np.argmin(np.abs(w - 1.0)))])
    v = np.clip(v / v.sum(), 0.0, None)
    v /= v.sum()
    return {d: float(v[idx[d]]) for d in states if v[idx[d]] > 0}


@dataclass(frozen=True)
class SeparationCertificate:
    """What :func:`certify_separation` proved.

    ``rho`` the one effectiveness covered (the filter's ``rho_f``); ``delay_ticks`` the delays covered
    [ticks]; ``passive_rms`` per output (SI); ``per_delay`` one row per constant delay with the RMS of
    each output (SI); ``worst`` per output: the exact worst case over every FIFO pattern (``rms`` SI,
    ``ratio`` over passive, None for the force, zero when passive) and the delay that reaches it;
    ``uniform`` per output: the exact ``rms`` and ``ratio`` for independent delays uniform on
    ``[tau_m, tau_M]`` delivered FIFO; ``checks``: the two spectral radii
    and the largest relative mismatch between the receiver's model and the problem's.
    """

    proven: bool
    rho: float
    delay_ticks: tuple
    passive_rms: dict
    per_delay: list
    worst: dict
    uniform: dict
    claim: str
    checks: dict = field(default_factory=dict)

    def never_worse_than_passive(self, output: str = "wk") -> bool:
        r = self.worst[output]["ratio"]
        return self.proven and r is not None and r <= 1.0

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("proven", "rho", "passive_rms", "worst", "uniform", "claim", "checks")}
        d["delay_ticks"] = list(self.delay_ticks)
        d["improvement_guaranteed_pct"] = {o: 100.0 * (1.0 - w["ratio"]) for o, w in self.worst.items()
                                           if w["ratio"] is not None}
        d["improvement_uniform_pct"] = {o: 100.0 * (1.0 - u["ratio"]) for o, u in self.uniform.items()
                                        if u["ratio"] is not None}
        d["per_delay"] = self.per_delay
        return d


def _model_mismatch(ctrl, problem, model, tick) -> float:
    """The largest relative difference between the receiver's matrices and those of ``problem`` (its
    ``model`` and ``tick`` model) at the receiver's own ``rho_f`` (its filter model, accelerometer and
    stationary Kalman gain)."""
    from ..bound.lqg import measurement_matrices, sample_kalman
    from ..bound.model import discretise, with_effectiveness

    rho_f = float(ctrl.info.get("filter_effectiveness", 1.0))
    ft = tick if rho_f == 1.0 else discretise(with_effectiveness(model, rho_f), tick.T)
    kal = sample_kalman(ft, problem.ticks_per_sample, 0, problem.sensor_noise_rms ** 2)
    Cy, Dy = measurement_matrices(ft)
    pairs = [(ctrl.Phi, ft.Phi), (ctrl.Gamma, ft.Gamma[:, 0]), (ctrl.Qd, ft.Qd), (ctrl.Cy, Cy[0]),
             (ctrl.Dy, Dy[0]), (ctrl.K, kal.K[:, 0]), (np.atleast_1d(ctrl.R), np.atleast_1d(kal.R[0, 0]))]
    return max(float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) / max(float(np.max(np.abs(b))), 1e-300)
               for a, b in pairs)


def _fmt(v: dict) -> str:
    return f"{v['ratio']:.4f}" if v["ratio"] is not None else f"{v['rms']:.4g} (SI, passive 0)"


def certify_separation(ctrl, problem, outputs=("wk", "travel", "tyre", "force")) -> SeparationCertificate:
    """Prove the worst case over every FIFO delay pattern of ``ctrl`` on ``problem`` at ``rho = rho_f``.

    ``ctrl``: a :class:`netsus.control.timestamped.TimeStampedLQG` with ``gain = "stationary"`` and no
    ``silence``, built for ``problem`` (:meth:`TimeStampedLQG.from_bound`, any design budgets: only
    ``L`` may differ); ``problem``: the :class:`netsus.bound.BoundProblem` it runs on; ``outputs``: names
    of :data:`netsus.bound.model.OUTPUTS`. Raises ``ValueError`` when the theorem's hypotheses do not
    hold (module docstring) and :class:`netsus.design.errors.InfeasibleError` when the loop is not
    stable (nothing is then proven).
    """
    from ..bound.core import _setup
    from ..bound.model import OUTPUTS
    from ..design.errors import InfeasibleError
    from .timestamped import constant_delay_mean_squares

    if ctrl.gain != "stationary":
        raise ValueError(f"gain = {ctrl.gain!r}: the separation certificate covers the fixed-gain receiver "
                         f"(gain = 'stationary') only")
    if ctrl.silence is not None:
        raise ValueError(f"silence = {ctrl.silence!r}: the separation certificate needs every sample sent "
                         f"(unsent samples used as y_ref make the estimate differ from the conditional mean)")
    bad = [o for o in outputs if o not in OUTPUTS]
    if bad or not outputs:
        raise ValueError(f"outputs = {outputs!r}: each must be one of {OUTPUTS}")
    if problem.information != "output" or problem.ticks_per_sample != ctrl.N \
            or abs(1.0 / problem.controller_rate - ctrl.T) > 1e-12:
        raise ValueError(f"the controller (T = {ctrl.T:g} s, N = {ctrl.N}) does not match the problem "
                         f"(T = {1.0 / problem.controller_rate:g} s, N = {problem.ticks_per_sample}, "
                         f"information {problem.information!r})")
    model, tick = _setup(problem)
    mismatch = _model_mismatch(ctrl, problem, model, tick)
    if mismatch > 1e-9:
        raise ValueError(f"the receiver's model, accelerometer or Kalman gain differs from the problem's "
                         f"at its own rho_f by {mismatch:.3g} (relative; at most 1e-9 allowed): the "
                         f"estimate would not be the conditional mean, and the theorem does not apply")
    rho = float(ctrl.info.get("filter_effectiveness", 1.0))
    N = ctrl.N
    pw = np.linalg.matrix_power
    rad_ctrl = float(max(abs(np.linalg.eigvals(ctrl.Phi - np.outer(ctrl.Gamma, ctrl.L)))))
    rad_filt = float(max(abs(np.linalg.eigvals(pw(ctrl.Phi, N) @ (np.eye(ctrl.n) - np.outer(ctrl.K, ctrl.Cy))))))
    d_min, d_max = problem.delay_ticks(problem.delay_min), problem.delay_ticks(problem.delay_max)
    ds = tuple(range(d_min, d_max + 1))
    table = constant_delay_mean_squares(ctrl, problem, ds, (rho,))
    unstable = [d for d in ds if table[(d, rho)] is None]
    if rad_ctrl >= 1.0 or rad_filt >= 1.0 or unstable:
        raise InfeasibleError(f"separation certificate: the loop is not stable, or too close to instability "
                              f"for an accurate mean square (spectral radius of Phi - Gamma_f L {rad_ctrl:.6g}, of "
                              f"the sample-rate filter error {rad_filt:.6g}; failing constant delays {unstable} "
                              f"ticks); nothing is proven")
    pas = model.passive_ms
    rows, worst = [], {}
    for d in ds:
        ms = table[(d, rho)]
        row = {"delay_ticks": d, "delay_s": d * ctrl.T}
        for o in outputs:
            row[o] = math.sqrt(ms[OUTPUTS.index(o)])
        rows.append(row)

    def ratio(o, rms):
        return rms / math.sqrt(pas[o]) if pas[o] > 0 else None       # the passive force is zero

    for o in outputs:
        r = max(rows, key=lambda row: row[o])
        worst[o] = {"rms": r[o], "ratio": ratio(o, r[o]), "delay_ticks": r["delay_ticks"]}
    pmf = fifo_delay_pmf(N, uniform_delay_pmf(problem))
    uniform = {}
    for o in outputs:
        rms = math.sqrt(sum(p * table[(d, rho)][OUTPUTS.index(o)] for d, p in pmf.items()))
        uniform[o] = {"rms": rms, "ratio": ratio(o, rms)}
    claim = (f"at rho = {rho:g} (the filter's own effectiveness), every sample sent, for every FIFO delivery "
             f"pattern with delays in [{problem.delay_min:g}, {problem.delay_max:g}] s ({d_min}..{d_max} ticks "
             f"of {ctrl.T:g} s): exponentially stable, and the long-run RMS over passive is at most "
             + ", ".join(f"{o} {_fmt(worst[o])} (reached at a constant {worst[o]['delay_ticks']} ticks)"
                         for o in outputs)
             + "; with independent delays uniform in the interval it is exactly "
             + ", ".join(f"{o} {_fmt(uniform[o])}" for o in outputs))
    return SeparationCertificate(proven=True, rho=rho, delay_ticks=ds,
                                 passive_rms={o: math.sqrt(pas[o]) for o in outputs}, per_delay=rows,
                                 worst=worst, uniform=uniform, claim=claim,
                                 checks={"spectral_radius_control": rad_ctrl, "spectral_radius_filter": rad_filt,
                                         "model_mismatch": mismatch, "fifo_delay_pmf": pmf})


def separation_report(ctrl, problem, outputs=("wk", "travel", "tyre", "force")) -> dict:
    """:func:`certify_separation` as plain data, or ``{"not_applicable": reason}`` when its hypotheses
    do not hold for ``ctrl`` (its ``ValueError``: e.g. a filter regularised by ``force_noise`` or
    ``filter_sensor_noise`` is not the plant's optimal filter). An unstable loop still raises
    :class:`netsus.design.errors.InfeasibleError`."""
    try:
        return certify_separation(ctrl, problem, outputs).to_dict()
    except ValueError as err:
        return {"not_applicable": str(err)}

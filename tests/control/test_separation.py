"""The separation certificate (netsus.control.separation) against independent computations.

* the theorem itself: along periodic FIFO delay patterns, the exact mean square of the switched model of
  :mod:`netsus.control.receiver_certificate` (itself checked against the production receiver tick by
  tick), computed here by a periodic Lyapunov equation on the pattern's monodromy (scipy), equals the
  average over the samples of the constant-delay mean squares (netsus.bound.lqg's periodic controller);
  at a filter effectiveness different from the actuator's it does not (the hypothesis matters);
* the figure for independent uniform delays equals the random-delay achievable figure of
  :mod:`netsus.bound.ages` (an averaged covariance formula, a different derivation);
* the FIFO delay distribution against a brute-force run of the channel; bad input and an unstable loop
  are refused.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla

from netsus.bound import BoundProblem
from netsus.bound.core import _setup
from netsus.bound.model import OUTPUTS
from netsus.control import receiver_certificate as rc
from netsus.control.separation import certify_separation, fifo_delay_pmf, uniform_delay_pmf
from netsus.control.timestamped import TimeStampedLQG, constant_delay_mean_squares
from netsus.design.errors import InfeasibleError

SMALL = BoundProblem(sample_period=0.01, delay_min=0.005, delay_max=0.0075)     # N = 4, 2..3 ticks
WIDE = BoundProblem(sample_period=0.01, delay_min=0.005, delay_max=0.025)       # N = 4, 2..10 ticks


def pattern_transitions(N: int, delays) -> list:
    """The transitions of one period of the FIFO pattern ``d_l = delays[l mod P]`` in steady state."""
    P = len(delays)
    reps = 2 + (max(delays) // (P * N) + 1)
    arrive = [l * N + delays[l % P] for l in range(P * (reps + 2))]
    assert all(b >= a for a, b in zip(arrive, arrive[1:])), "the pattern is not FIFO"
    mode, trs = rc.Mode(0, ()), []
    for n in range(P * N * (reps + 1)):
        trs.append(rc.Transition.step(mode, False if n % N == 0 else None, arrive.count(n), N))
        mode = trs[-1].dst
    one = trs[-P * N:]
    assert one[0].src == one[-1].dst                     # a cycle of the switched system
    return one


def pattern_mean_square(lp, trs, rho: float) -> float:
    """Exact long-run mean square of the loop's cost along a cycle of transitions: the periodic steady
    state ``S = Psi S Psi' + W`` of the monodromy (scipy's discrete Lyapunov solver), then one cycle."""
    G = rc.noise_factor(lp.Qd)
    maps = [rc.tick_map(lp, t, rho, rho) for t in trs]

    def step(S, A, extra, src):
        Z = np.zeros((A.shape[1],) * 2)
        Z[:S.shape[0], :S.shape[0]] = S
        if "noise" in extra:
            i = S.shape[0] + extra.index("noise")
            Z[i, i] = lp.R
        S2 = A @ Z @ A.T
        S2[:lp.n, :lp.n] += G @ G.T
        return Z, S2

    d0 = lp.dim(trs[0].src)
    Psi, W = np.eye(d0), np.zeros((d0, d0))
    for (A, _F, _y, extra, _u), t in zip(maps, trs):      # the monodromy and the noise it accumulates
        Ax = A[:, :lp.dim(t.src)]
        Psi = Ax @ Psi
        W = step(W, A, extra, t.src)[1]
    assert max(abs(np.linalg.eigvals(Psi))) < 1.0
    S = sla.solve_discrete_lyapunov(Psi, W)
    cost = 0.0
    for (A, F, _y, extra, _u), t in zip(maps, trs):
        Z, S = step(S, A, extra, t.src)
        cost += float(np.trace(F @ Z @ F.T))
    return cost / (len(trs) * lp.T) + lp.noise_int / lp.T


@pytest.mark.parametrize("problem, rho_f, pattern", [
    (SMALL, 1.0, [2, 3]), (SMALL, 0.8, [3, 2, 2]), (WIDE, 1.0, [10, 6, 2, 7]), (WIDE, 0.6, [4, 10, 9, 5, 8])])
def test_pattern_mean_square_is_the_average_of_constant_delays(problem, rho_f, pattern):
    ctrl = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=rho_f)
    lp = rc.closed_loop(ctrl, problem, "wk")
    table = constant_delay_mean_squares(ctrl, problem, pattern, (rho_f,))
    average = np.mean([table[(d, rho_f)][OUTPUTS.index("wk")] for d in pattern])
    exact = pattern_mean_square(lp, pattern_transitions(lp.N, pattern), rho_f)
    assert exact == pytest.approx(average, rel=1e-7)
    cert = certify_separation(ctrl, problem)
    assert exact <= cert.worst["wk"]["rms"] ** 2 * (1 + 1e-9)


def test_the_hypothesis_rho_equal_rho_f_matters():
    """Filter at rho_f = 0.8, actuator at 1: the pattern's mean square is no longer the average."""
    ctrl = TimeStampedLQG.from_bound(SMALL, gain="stationary", filter_effectiveness=0.8)
    lp = rc.closed_loop(ctrl, SMALL, "wk")
    table = constant_delay_mean_squares(ctrl, SMALL, (2, 3), (1.0,))
    average = np.mean([table[(d, 1.0)][OUTPUTS.index("wk")] for d in (2, 3)])
    exact = pattern_mean_square(lp, pattern_transitions(lp.N, [2, 3]), 1.0)
    assert abs(exact / average - 1.0) > 1e-3


def test_uniform_delay_figure_is_the_random_delay_achievable():
    """netsus.bound.ages' averaged covariance formula (the dual's attained mean squares) = the theorem's
    average over the FIFO delay distribution; every output; and the worst case is the worst constant delay."""
    problem = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05)
    ctrl = TimeStampedLQG.from_bound(problem, gain="stationary")
    cert = certify_separation(ctrl, problem)
    for o in ("wk", "travel", "tyre", "force"):
        assert cert.uniform[o]["rms"] ** 2 == pytest.approx(ctrl.info["attained_ms"][o], rel=1e-6)
    assert cert.delay_ticks == tuple(range(4, 21))
    assert cert.worst["wk"]["rms"] == max(r["wk"] for r in cert.per_delay)
    assert cert.uniform["wk"]["ratio"] < cert.worst["wk"]["ratio"] < 1.0 and cert.never_worse_than_passive("wk")
    assert cert.worst["force"]["ratio"] is None and not cert.never_worse_than_passive("force")
    d = cert.to_dict()
    assert d["improvement_guaranteed_pct"]["wk"] == pytest.approx(100 * (1 - cert.worst["wk"]["ratio"]))
    assert "force" not in d["improvement_guaranteed_pct"] and "every FIFO delivery pattern" in d["claim"]


def test_fifo_delay_distribution_against_the_channel():
    rng = np.random.default_rng(3)
    problem = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05)
    raw = uniform_delay_pmf(problem)
    taus = rng.uniform(problem.delay_min, problem.delay_max, 200_000)
    ticks = np.ceil(taus * problem.controller_rate - 1e-9).astype(int)
    assert set(raw) == set(np.unique(ticks)) and sum(raw.values()) == pytest.approx(1.0)
    for d, p in raw.items():
        assert p == pytest.approx(np.mean(ticks == d), abs=4e-3)
    N, last, eff = problem.ticks_per_sample, -1, []
    for l, d in enumerate(ticks):                           # FIFO: held behind the packet before
        last = max(last, l * N + d)
        eff.append(last - l * N)
    eff = np.array(eff[1000:])
    for d, p in fifo_delay_pmf(N, raw).items():
        assert p == pytest.approx(np.mean(eff == d), abs=4e-3)
    assert uniform_delay_pmf(dataclasses.replace(problem, delay_max=0.01)) == {4: 1.0}
    with pytest.raises(ValueError, match="probability"):
        fifo_delay_pmf(8, {4: 0.5})


def test_bad_input_and_unstable_loop_are_refused():
    with pytest.raises(ValueError, match="stationary"):
        certify_separation(TimeStampedLQG.from_bound(SMALL), SMALL)
    with pytest.raises(ValueError, match="silence"):
        certify_separation(TimeStampedLQG.from_bound(SMALL, gain="stationary", silence=0.3), SMALL)
    ctrl = TimeStampedLQG.from_bound(SMALL, gain="stationary")
    with pytest.raises(ValueError, match="outputs"):
        certify_separation(ctrl, SMALL, outputs=("comfort",))
    with pytest.raises(ValueError, match="does not match"):
        certify_separation(ctrl, BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05))
    with pytest.raises(ValueError, match="Kalman gain differs"):
        certify_separation(dataclasses.replace(ctrl, K=1.1 * ctrl.K), SMALL)
    with pytest.raises(ValueError, match="Kalman gain differs"):       # a problem with another road
        certify_separation(ctrl, dataclasses.replace(SMALL, speed=30.0))
    with pytest.raises(InfeasibleError, match="not stable"):
        certify_separation(dataclasses.replace(ctrl, L=40.0 * ctrl.L), SMALL)
    assert _setup(SMALL)[0].passive_ms["force"] == 0.0


def test_a_near_marginal_loop_is_refused_not_given_a_negative_mean_square():
    """No weight on travel: the LQR leaves a mode at spectral radius 0.99993 per tick, and the periodic
    Lyapunov solution of one constant delay loses its accuracy (a negative mean square): refused."""
    from netsus.bound.core import _budgets
    from netsus.bound.dual import _weights
    from netsus.bound.lqg import lqr_gain

    fast = BoundProblem(sample_period=0.005, delay_min=0.002, delay_max=0.010)
    model, tick = _setup(fast)
    pm = model.passive_ms
    L = lqr_gain(tick, _weights("wk", np.array([0.0, 10.0, 1e-6]), pm["wk"], _budgets(fast, pm)))
    ctrl = dataclasses.replace(TimeStampedLQG.from_bound(fast, gain="stationary"), L=L[0])
    with pytest.raises(InfeasibleError, match="too close to instability"):
        certify_separation(ctrl, fast)

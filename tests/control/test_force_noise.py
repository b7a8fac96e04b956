"""The receiver's filter force noise (``TimeStampedLQG.from_bound(force_noise=...)``).

* the filter is the stationary Kalman filter of the model with the extra process noise
  ``f_e^2 Gamma_1 Gamma_1'`` per tick: checked against a plain Riccati-recursion iteration in numpy
  at the sample rate (not scipy's DARE, which ``sample_kalman`` uses);
* on the fast network the filter at rho_f = 0.7 with the force scale 800 N is unstable at a constant
  7.5 ms delay and rho = 0.2, and stable there with 7 N: the exact constant-delay loops say so, and the
  production receiver in the simulator (flat road, an initial travel offset) grows slowly without it
  and decays with it (an independent check);
* bad input is refused, and the separation certificate refuses a filter that is not the plant's own.
"""
from __future__ import annotations

import numpy as np
import pytest

from netsus.bound import BoundProblem
from netsus.bound.core import _setup
from netsus.bound.model import discretise, with_effectiveness
from netsus.control.separation import certify_separation, separation_report
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check, simulate_timestamped
from netsus.network import ConstantDelay, Network, PeriodicTrigger
from netsus.road import ProfileRoad

FAST = BoundProblem(sample_period=0.005, delay_min=0.002, delay_max=0.010)
PAPER = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05)


def _riccati_iteration(Phi, Qd, Cy, R, N, iters=20000):
    """Stationary prior covariance and gain of the sample-rate filter by iterating the recursion."""
    PhiN = np.linalg.matrix_power(Phi, N)
    Qh = sum(np.linalg.matrix_power(Phi, i) @ Qd @ np.linalg.matrix_power(Phi, i).T for i in range(N))
    P = Qh.copy()
    for _ in range(iters):
        S = float(Cy @ P @ Cy) + R
        K = P @ Cy / S
        Pn = PhiN @ (P - np.outer(K, Cy @ P)) @ PhiN.T + Qh
        Pn = 0.5 * (Pn + Pn.T)
        done = np.linalg.norm(Pn - P) <= 1e-13 * np.linalg.norm(P)
        P = Pn
        if done:
            break
    return P, P @ Cy / (float(Cy @ P @ Cy) + R)


@pytest.mark.parametrize("problem, rho_f, fe", [(PAPER, 0.8, 200.0), (FAST, 0.7, 7.0)])
def test_force_noise_is_a_process_noise_on_the_applied_force(problem, rho_f, fe):
    base = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=rho_f)
    noisy = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=rho_f, force_noise=fe)
    zero = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=rho_f, force_noise=0.0)
    g = discretise(_setup(problem)[0], base.T).Gamma[:, 0]           # the force input at rho = 1
    np.testing.assert_allclose(noisy.Qd, base.Qd + fe ** 2 * np.outer(g, g), rtol=1e-12, atol=0.0)
    np.testing.assert_array_equal(noisy.L, base.L)                   # the gain is not touched
    np.testing.assert_allclose(zero.K, base.K, rtol=1e-12)
    # the filter's own model: force input rho_f Gamma_1 (with_effectiveness), as the receiver holds it
    ftick = discretise(with_effectiveness(_setup(problem)[0], rho_f), base.T)
    np.testing.assert_allclose(noisy.Gamma, ftick.Gamma[:, 0], rtol=1e-12)
    P, K = _riccati_iteration(noisy.Phi, noisy.Qd, noisy.Cy, noisy.R, noisy.N)
    np.testing.assert_allclose(noisy.K, K, rtol=1e-6, atol=1e-9 * np.abs(K).max())
    np.testing.assert_allclose(noisy.P_prior, P, rtol=1e-6, atol=1e-9 * np.abs(P).max())
    assert not np.allclose(noisy.K, base.K, rtol=1e-3)
    assert noisy.info["force_noise"] == fe


def _growth(ctrl, tau, rho, duration=60.0):
    """Peak |travel| over [50, 60) s over that over [20, 30) s, flat road, 10 mm initial travel offset."""
    flat = ProfileRoad(t=[0.0, duration], z=[0.0, 0.0])
    x0 = np.zeros(4)
    x0[0] = 0.01
    net = Network(sample_period=FAST.sample_period, delay=ConstantDelay(tau), seed=1)
    run = simulate_timestamped(ctrl, FAST.vehicle(), flat, duration, network=net, trigger=PeriodicTrigger(),
                               fault=rho, x0=x0).result
    x, t = np.abs(run.x[:, 0]), run.t
    return float(x[(t >= 50.0) & (t < 60.0)].max() / x[(t >= 20.0) & (t < 30.0)].max())


def test_force_noise_keeps_the_weak_actuator_loop_stable_on_the_fast_network():
    plain = TimeStampedLQG.from_bound(FAST, gain="stationary", filter_effectiveness=0.7, force_scale=800.0)
    noisy = TimeStampedLQG.from_bound(FAST, gain="stationary", filter_effectiveness=0.7, force_scale=800.0,
                                      force_noise=7.0)
    # 7 ms is 3 ticks of 2.5 ms (the hold applies a sample at the first tick after it arrived)
    by_plain = {(r["delay_ticks"], r["rho"]): r for r in constant_delay_check(plain, FAST, rhos=(1.0, 0.2))}
    by_noisy = {(r["delay_ticks"], r["rho"]): r for r in constant_delay_check(noisy, FAST, rhos=(1.0, 0.2))}
    assert not by_plain[(3, 0.2)]["stable"]
    assert all(r["stable"] and r["wk_improvement_pct"] > 0 for r in by_noisy.values())
    # the unstable loop's spectral radius is 1.000213 per 5 ms sample, i.e. growth e^(0.0426 t): x 3.6
    # over 30 s; with the force noise the slowest mode decays (about x 0.5 over 30 s)
    assert _growth(plain, 0.007, 0.2) > 2.5
    assert _growth(noisy, 0.007, 0.2) < 0.7


def test_force_noise_is_validated_and_separation_refuses_it():
    with pytest.raises(ValueError, match="force_noise"):
        TimeStampedLQG.from_bound(PAPER, force_noise=-1.0)
    with pytest.raises(ValueError, match="force_noise"):
        TimeStampedLQG.from_bound(PAPER, force_noise=float("nan"))
    noisy = TimeStampedLQG.from_bound(PAPER, gain="stationary", force_noise=50.0)
    with pytest.raises(ValueError, match="differs"):
        certify_separation(noisy, PAPER)
    assert "differs" in separation_report(noisy, PAPER)["not_applicable"]


def test_filter_sensor_noise_changes_the_filter_only():
    # the filter's R is the given noise (K against the numpy Riccati iteration); the loop's exact mean
    # squares at a constant delay agree between the Markov-jump chain (netsus.control.random_delay) and
    # the periodic Lyapunov solution of netsus.bound.lqg (two formulations), both with the plant's
    # noise-free accelerometer
    import dataclasses

    from netsus.bound.model import OUTPUTS
    from netsus.control.random_delay import receiver_mean_squares
    from netsus.control.timestamped import constant_delay_mean_squares

    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary", filter_effectiveness=0.8, force_scale=1000.0,
                                     filter_sensor_noise=0.5)
    assert ctrl.R == pytest.approx(0.25)
    P, K = _riccati_iteration(ctrl.Phi, ctrl.Qd, ctrl.Cy, ctrl.R, ctrl.N)
    np.testing.assert_allclose(ctrl.K, K, rtol=1e-6, atol=1e-9 * np.abs(K).max())
    prob = dataclasses.replace(PAPER, delay_min=0.0299, delay_max=0.0299)           # 12 ticks
    ms = constant_delay_mean_squares(ctrl, prob, [12], [0.4])[(12, 0.4)]
    r = receiver_mean_squares(ctrl, prob, 0.4)
    for o in ("wk", "travel", "tyre"):
        assert r["ms"][o] == pytest.approx(float(ms[OUTPUTS.index(o)]), rel=1e-7)
    with pytest.raises(ValueError, match="filter_sensor_noise"):
        TimeStampedLQG.from_bound(PAPER, filter_sensor_noise=-0.1)
    with pytest.raises(ValueError, match="differs"):
        certify_separation(ctrl, PAPER)

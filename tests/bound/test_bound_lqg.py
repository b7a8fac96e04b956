"""The LQG machinery: two cost formulations, optimality, continuous-time limit."""
import numpy as np
import pytest
import control

from netsus.bound.dual import maximise_dual
from netsus.bound.lqg import (build_controller, closed_loop_mean_squares, lqr_gain, sample_kalman,
                              separation_mean_squares)
from netsus.bound.model import OUTPUTS, augmented_model, discretise


@pytest.fixture(scope="module")
def setup():
    m = augmented_model()
    pm = m.passive_ms
    tick = discretise(m, 1 / 400)
    w = np.array([0.0, 1 / pm["wk"], 0.8 / pm["travel"], 0.3 / pm["tyre"], 1e-10, 0.0])   # over OUTPUTS
    return m, pm, tick, w


@pytest.mark.parametrize("N,d,info", [(8, 4, "output"), (8, 20, "output"), (1, 0, "output"),
                                      (2, 3, "output"), (4, 2, "state")])
def test_separation_formula_equals_full_closed_loop(setup, N, d, info):
    # fast formula (orthogonal split estimate / error) vs the periodic Lyapunov equation of the
    # whole loop: plant, held force, delay line and the controller as a periodic linear system
    m, pm, tick, w = setup
    est = sample_kalman(tick, N, d, 1e-6, info)
    L = lqr_gain(tick, w)
    fast = separation_mean_squares(tick, est, L)
    ctrl = build_controller(tick, est, L, info)
    full = closed_loop_mean_squares(tick, ctrl, 1e-6, info)
    np.testing.assert_allclose(fast, full, rtol=1e-5)


def test_passive_through_the_discrete_machinery(setup):
    m, pm, tick, w = setup
    est = sample_kalman(tick, 8, 4)
    ms = separation_mean_squares(tick, est, np.zeros((1, m.n)))
    for i, k in enumerate(OUTPUTS):
        assert ms[i] == pytest.approx(pm[k], rel=1e-8, abs=1e-12), k


def test_perturbed_controllers_are_worse(setup):
    # the LQG controller minimises the weighted cost: random perturbations of its Kalman and
    # LQR gains (evaluated exactly with the general closed-loop formula) never do better
    m, pm, tick, w = setup
    N, d = 8, 4
    est = sample_kalman(tick, N, d, 1e-6)
    L = lqr_gain(tick, w)
    best = w @ closed_loop_mean_squares(tick, build_controller(tick, est, L), 1e-6)
    rng = np.random.default_rng(3)
    for _ in range(6):
        Lp = L * (1 + 0.05 * rng.standard_normal(L.shape))
        Kp = est.K * (1 + 0.05 * rng.standard_normal(est.K.shape))
        estp = type(est)(**{**est.__dict__, "K": Kp})
        for ctrl in (build_controller(tick, est, Lp), build_controller(tick, estp, L)):
            assert w @ closed_loop_mean_squares(tick, ctrl, 1e-6) > best


def test_continuous_time_limit_matches_python_control_lqg():
    # h = T -> 0, no delay, measurement noise of intensity V (per-sample variance V/T):
    # the sampled LQG cost converges to the continuous LQG (python-control lqr + lqe)
    m = augmented_model()
    pm = m.passive_ms
    w = np.array([0.2 / pm["acc"], 1 / pm["wk"], 1 / pm["travel"], 0.3 / pm["tyre"], 1e-8, 0.0])
    Q = sum(w[i] * np.outer(m.Cz[i], m.Cz[i]) for i in range(5))
    S = sum(w[i] * m.Cz[i][:, None] * m.Dz[i][0] for i in range(5))
    R = np.atleast_2d(sum(w[i] * m.Dz[i][0] ** 2 for i in range(5)))
    V = 1e-6
    W = m.q * m.G @ m.G.T
    Kc, Pc, _ = control.lqr(m.A, m.B, Q, R, S)
    Lf, Pf, _ = control.lqe(m.A, m.G, m.Cy, m.q * np.eye(1), V * np.eye(1))
    Jc = np.trace(Pc @ W) + np.trace(Pf @ Kc.T @ R @ Kc)
    errs = []
    for rate in (1000, 4000):
        T = 1 / rate
        tick = discretise(m, T)
        est = sample_kalman(tick, 1, 0, V / T)
        Jd = w @ separation_mean_squares(tick, est, lqr_gain(tick, w))
        errs.append(abs(Jd / Jc - 1))
    assert errs[1] < 2e-3
    assert errs[1] < errs[0]  # converging
    # full state: continuous LQR cost tr(Pc W)
    tick = discretise(m, 1 / 4000)
    est = sample_kalman(tick, 1, 0, information="state")
    Jd = w @ separation_mean_squares(tick, est, lqr_gain(tick, w))
    assert Jd == pytest.approx(np.trace(Pc @ W), rel=2e-3)


def test_huge_force_penalty_gives_passive(setup):
    # a fixed, huge force multiplier is a force penalty: the penalised optimum is passive
    m, pm, tick, w = setup
    est = sample_kalman(tick, 8, 4)
    B = {"travel": pm["travel"], "tyre": pm["tyre"], "force": 1.0}
    rho = 1e10
    sol = maximise_dual(tick, est, "wk", pm["wk"], B, fixed={"force": rho})
    penalised = sol.dual + rho  # min_K E[wk^2]/passive + rho E[u^2] + lambda (budgets)
    assert penalised <= 1.0 + 1e-9  # passive is one of the controllers
    assert penalised == pytest.approx(1.0, abs=1e-6)
    assert sol.primal == pytest.approx(1.0, abs=1e-6)
    assert np.sqrt(sol.ms["force"]) < 1e-3  # newtons

"""sound_direct: exact d2c / c2d, the direct cost against sound_tune.CostModel, and the optimiser's guarantee."""
import math

import numpy as np
import pytest

from netsus.control import ControllerMatrices
from netsus.design import load_problem
from netsus.design.sound_direct import (DirectCost, c2d, d2c, d2c_modal, direct_tune, lti_lqg,
                                        make_realisable, realisable, truncate_discrete)
from netsus.design.sound_tune import CostModel

T = 0.0025


def band(c=500.0, a=2 * np.pi * 1.0, w=2 * np.pi * 8.0):
    """Order 3: a band-limited velocity feedback with a second-order roll-off."""
    A = np.array([[-a, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, -w * w, -1.4 * w]])
    return ControllerMatrices(A=A, B=np.array([[1.0], [0.0], [0.0]]), C=np.array([[0.0, -c, 0.0]]))


@pytest.fixture(scope="module")
def problem():
    return load_problem("examples/sound/fast_problem.toml").replace(objective="comfort")


def test_c2d_matches_scipy_and_control():
    import control
    import scipy.signal as sg

    m = band()
    Ad, Bd, C = c2d(m, T)
    sA, sB, sC, _, _ = sg.cont2discrete((m.A, m.B, m.C, np.zeros((1, 1))), T, method="zoh")
    np.testing.assert_allclose(Ad, sA, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Bd, sB, rtol=1e-12, atol=1e-14)
    sysd = control.c2d(control.ss(m.A, m.B, m.C, 0), T, method="zoh")
    np.testing.assert_allclose(Ad, sysd.A, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(Bd, sysd.B, rtol=1e-10, atol=1e-14)


def test_d2c_round_trip_exact():
    m = band()
    back = d2c(*c2d(m, T), T)
    np.testing.assert_allclose(back.A, m.A, rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(back.B, m.B, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(back.C, m.C)


def test_d2c_modal_nyquist_mode_same_transfer_function():
    # a discrete controller with a real eigenvalue p < 0: no real principal logarithm
    Ad = np.array([[0.9, 0.1, 0.0], [-0.1, 0.9, 0.0], [0.0, 0.0, -0.7]])
    Bd = np.array([[1.0], [0.5], [2.0]])
    C = np.array([[0.3, -0.2, 1.0]])
    assert not realisable(Ad)
    with pytest.raises(ValueError):
        d2c(Ad, Bd, C, T)
    m = d2c_modal(Ad, Bd, C, T)
    assert m.order == 4 and np.isrealobj(m.A)
    A2, B2, C2 = c2d(m, T)
    for z in np.exp(1j * np.array([0.01, 0.3, 1.0, 2.5, 3.1])):
        g1 = (C @ np.linalg.solve(z * np.eye(3) - Ad, Bd))[0, 0]
        g2 = (C2 @ np.linalg.solve(z * np.eye(4) - A2, B2))[0, 0]
        assert abs(g1 - g2) <= 1e-9 * max(1.0, abs(g1))
    Am, Bm, Cm = make_realisable(Ad, Bd, C)
    assert Am.shape == (4, 4)


def test_direct_cost_equals_cost_model(problem):
    m = band()
    cm = CostModel(problem, rhos=(1.0, 0.2), delays=(1, 4))
    dc = DirectCost(problem, rhos=(1.0, 0.2), delays=(1, 4))
    Ad, Bd, C = c2d(m, T)
    for r in (1.0, 0.2):
        for d in (1, 4):
            a, b = cm.mean_squares(m, r, d), dc.mean_squares(Ad, Bd, C, r, d)
            for k in ("wk", "travel", "tyre", "acc"):
                assert math.isclose(a[k], b[k], rel_tol=1e-10)


@pytest.mark.parametrize("method", ["lbfgs", "slsqp"])
def test_direct_tune_never_worse_than_start(problem, method):
    dc = DirectCost(problem, rhos=(1.0, 0.2), delays=(1, 4))
    start = truncate_discrete(*lti_lqg(problem, 1, {"travel": 1.13, "tyre": 0.0}, 0.2), 3)
    # the start as the continuous DOFC the optimiser uses (d2c_modal: exact, the same transfer function)
    J0 = DirectCost(problem, rhos=(1.0, 0.2), delays=(1, 4), continuous=False)(*c2d(d2c_modal(*start, T), T))
    ctrl, info = direct_tune(problem, start, cost=dc, maxiter=2, method=method)
    assert math.isclose(info["cost_start"], J0, rel_tol=1e-6)
    assert info["cost"] <= info["cost_start"]
    dc.continuous = False        # the result's Nyquist block p I is a real continuous DOFC (d2c_modal)
    assert math.isclose(dc(*c2d(ctrl, T)), info["cost"], rel_tol=1e-9)


def test_tune_noise_stands_for_the_random_delay_jitter(problem):
    """``DirectCost(sensor_variance=0.17)``, averaged over the constant delays, gives the RMS travel that the
    exact Markov-jump model of independent uniform delays (``control.random_delay``, a different model: the
    FIFO channel as a chain, the switched sub-step plant) gives for the K_max 1000 controller, within 0.5 %;
    noise-free it misses the jitter's 5 % (docs/design-sound-direct.md, "Random delays, exactly")."""
    from netsus.control import DOFController
    from netsus.control.random_delay import held_loop_mean_squares

    ctrl = DOFController.load("examples/sound/fast_slowfault_k1000.json").vertices[0]
    exact = held_loop_mean_squares(problem, ctrl, 1.0)["ratio"]["travel"]

    def mean_travel(noise):
        dc = DirectCost(problem, rhos=(1.0,), sensor_variance=noise)
        M = c2d(ctrl, dc.T)
        return np.mean([math.sqrt(dc.mean_squares(*M, 1.0, d)["travel"] / dc.pm["travel"]) for d in dc.delays])

    assert exact > 1.04
    assert abs(mean_travel(0.17) / exact - 1.0) < 5e-3
    assert mean_travel(0.0) < exact - 0.05
    with pytest.raises(ValueError, match="sensor_variance = -1"):
        DirectCost(problem, sensor_variance=-1.0)

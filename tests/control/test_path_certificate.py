"""Periodic-path mean squares with a stability proof, against a closed form, the stationary solve and a Monte Carlo."""
from __future__ import annotations

import math

import numpy as np
import pytest

from netsus.control import DOFController
from netsus.control.jump_moments import JumpTransition, periodic_path_moments
from netsus.control.random_delay import (held_loop_mean_squares, held_loop_path_certificate,
                                         receiver_mean_squares, receiver_path_certificate)
from netsus.control.timestamped import TimeStampedLQG
from netsus.design import load_problem
from netsus.design.switched import run_modes, switched_model
from netsus.faults.effectiveness import Constant, Sinusoid

from netsus.bound import BoundProblem

PAPER = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05)
SOUND = "tests/estimation/fast_sound_controller.json"
FAST = "examples/sound/fast_problem.toml"


def scalar(a0, a1, q, f):
    """One chain state, x' = (a0 + a1 rho) x + v, var v = q, cost (f x)^2."""
    skel = [JumpTransition(0, 0, 1.0, np.array([[a0]]), np.zeros((0, 0)), np.array([[q]]), {"y": np.array([[f]])},
                           {"y": 0.0})]
    coef = [{"A": (np.array([[a0]]), np.array([[a1]]), np.zeros((1, 1))),
             "y": (np.array([[f]]), np.zeros((1, 1)), np.zeros((1, 1)))}]
    return skel, coef


def test_scalar_periodic_path_matches_the_closed_form():
    a0, a1, q, f = 0.5, 0.45, 0.3, 2.0
    path = 0.5 + 0.5 * np.sin(2 * np.pi * np.arange(37) / 37)
    skel, coef = scalar(a0, a1, q, f)
    res = periodic_path_moments([1], skel, coef, np.array([1.0]), path)
    a2 = (a0 + a1 * path) ** 2
    # X*_0 = sum_k q prod_{j>k} a_j^2 / (1 - prod a_j^2), then X_{n+1} = a_n^2 X_n + q
    X0 = sum(q * np.prod(a2[k + 1:]) for k in range(path.size)) / (1.0 - np.prod(a2))
    X = [X0]
    for n in range(path.size - 1):
        X.append(a2[n] * X[-1] + q)
    exact = f * f * np.mean(X)
    assert res.cost["y"] == pytest.approx(exact, rel=1e-12)
    assert res.contraction == pytest.approx(np.prod(a2), rel=1e-12)
    assert abs(res.cost["y"] - exact) <= res.error["y"] + 1e-15


def test_a_path_that_is_not_mean_square_stable_is_refused():
    skel, coef = scalar(0.9, 0.3, 1.0, 1.0)                          # a = 1.2 at rho = 1
    with pytest.raises(ValueError, match="not proven"):
        periodic_path_moments([1], skel, coef, np.array([1.0]), np.full(10, 1.0))


def test_receiver_on_a_constant_path_is_its_stationary_mean_square():
    """A constant 'path' through the periodic proof must give the stationary solve's figures (another
    algorithm: the recursion iterated to convergence at one rho)."""
    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary", filter_effectiveness=0.6, force_scale=600.0)
    st = receiver_mean_squares(ctrl, PAPER, 0.45)
    cert = receiver_path_certificate(ctrl, PAPER, Constant(0.45), period=5.0)
    assert cert["proven"] and cert["contraction"] < 1
    for o in ("wk", "travel", "tyre"):
        assert cert["ms"][o] == pytest.approx(st["ms"][o], rel=1e-9)
        assert 0 <= cert["ms_error"][o] <= 1e-8 * cert["ms"][o]
    assert "rho in [0.45, 0.45]" in cert["claim"]


def test_held_loop_along_a_sine_matches_a_monte_carlo():
    """Brute force: the switched model run with random FIFO delays along the same periodic rho (one sine every
    0.5 s, 200 ticks) against the exact periodic second moments."""
    problem = load_problem(FAST)
    ctrl = DOFController.load(SOUND).at(1.0)
    fault = Sinusoid(0.6, 0.3, 2 * math.pi / 0.5)
    cert = held_loop_path_certificate(problem, ctrl, fault)
    assert cert["proven"] and cert["ticks"] == 200 and cert["rho_min"] == pytest.approx(0.3, abs=1e-9)
    net, model = problem.network, switched_model(problem, ctrl, output="wk")
    rng = np.random.default_rng(11)
    ticks, N, T = 200_000, model.N, model.T
    L = ticks // N + 2
    d = np.ceil(rng.uniform(net.delay_min, net.delay_max, L) / T - 1e-9).astype(int)
    D = np.maximum.accumulate(np.arange(L) * N + d)
    n = np.arange(ticks)
    held = np.searchsorted(D, n, side="right") - 1
    ages = np.where(held >= 0, n - N * held, model.age_max - ((model.age_max - n) % N))
    rho = fault.effectiveness((n % 200) * T)
    _, E = run_modes(model, ages // N, rho, rng.standard_normal((ticks, model.S)))
    assert cert["ms"]["wk"] == pytest.approx(E[2000:].mean() / T, rel=0.02)
    ends = [held_loop_mean_squares(problem, ctrl, r)["ms"]["wk"] for r in (0.9, 0.3)]
    assert ends[0] < cert["ms"]["wk"] < ends[1]                      # between the constant loops at its extremes


def test_bad_period_and_path_are_refused():
    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary")
    with pytest.raises(ValueError, match="period"):
        receiver_path_certificate(ctrl, PAPER, Constant(0.5))
    with pytest.raises(ValueError, match="period"):
        receiver_path_certificate(ctrl, PAPER, None, period=-1.0)
    with pytest.raises(ValueError, match="effectiveness"):
        receiver_path_certificate(ctrl, PAPER, Sinusoid(1.0, 0.9, 1.0))


def test_analyze_cli_reports_the_path(capsys):
    import json

    from netsus.cli import main

    assert main(["analyze", SOUND, "--problem", FAST, "--json", "--no-theorem1", "--path"]) == 0
    out = json.loads(capsys.readouterr().out)["random_delay_path"]
    assert out["proven"] and out["contraction"] < 1 and out["period_s"] == pytest.approx(2 * math.pi / 0.2, abs=0.01)
    assert (out["rho_min"], out["rho_max"]) == pytest.approx((0.3, 0.9), abs=1e-6)
    assert out["ratio"]["wk"] <= out["ratio_upper"]["wk"] < 1.0

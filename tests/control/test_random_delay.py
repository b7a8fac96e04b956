"""Exact random-delay mean squares against separation, periodic Lyapunov equations and a Monte Carlo."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from netsus.bound import BoundProblem
from netsus.control import DOFController
from netsus.control.random_delay import held_loop_mean_squares, receiver_mean_squares
from netsus.control.separation import certify_separation
from netsus.control.timestamped import TimeStampedLQG, constant_delay_mean_squares
from netsus.bound.model import OUTPUTS
from netsus.bound.core import _setup
from netsus.design import load_problem
from netsus.design.sound_direct import DirectCost, c2d
from netsus.design.switched import constant_delay_modes, run_modes, switched_model

PAPER = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05)
SOUND = "tests/estimation/fast_sound_controller.json"
FAST = "examples/sound/fast_problem.toml"


def test_receiver_at_its_own_effectiveness_is_the_separation_average():
    """At rho = rho_f with every sample sent the mean square is the FIFO-weighted average of constant-delay
    covariances (netsus.control.separation, a different formula): the chain must give the same."""
    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary")
    sep = certify_separation(ctrl, PAPER, outputs=("wk", "travel", "tyre"))
    r = receiver_mean_squares(ctrl, PAPER, 1.0)
    for o in ("wk", "travel", "tyre"):
        assert r["ratio"][o] == pytest.approx(sep.uniform[o]["ratio"], rel=1e-6)
    assert r["radius"] < 1


def test_receiver_at_a_constant_delay_is_the_periodic_lyapunov_solution():
    """A zero-width delay interval: one cycle of modes; compare with bound.lqg's periodic Lyapunov
    equation at an effectiveness away from the filter's (where separation does not apply)."""
    prob = dataclasses.replace(PAPER, delay_min=0.0299, delay_max=0.0299)           # 12 ticks
    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary", filter_effectiveness=0.6, force_scale=600.0)
    ref = constant_delay_mean_squares(ctrl, prob, [prob.delay_ticks(0.0299)], [0.5])
    ms = ref[(12, 0.5)]
    r = receiver_mean_squares(ctrl, prob, 0.5)
    for o in ("wk", "travel", "tyre"):
        assert r["ms"][o] == pytest.approx(float(ms[OUTPUTS.index(o)]), rel=1e-7)
    assert r["passive_ms"]["wk"] == pytest.approx(_setup(prob)[0].passive_ms["wk"])


def periodic_wk(model, d, rho):
    """Mean Wk square of the switched model at a constant delay: the monodromy's Lyapunov equation."""
    N = model.N
    slots = constant_delay_modes(model, d, 4 * N)[2 * N:3 * N]                     # steady phase 0..N-1
    mats = [model.mode_matrices(k, int(slots[k]), rho) for k in range(N)]
    n = model.n
    Phi, S = np.eye(n), np.zeros((n, n))
    for A, _ in mats:
        Phi, S = A @ Phi, A @ S @ A.T + model.Bw @ model.Bw.T
    X = scipy.linalg.solve_discrete_lyapunov(Phi, S)
    cost = 0.0
    for A, Lx in mats:
        cost += np.trace(Lx @ X @ Lx.T) + np.trace(model.Lw @ model.Lw.T)
        X = A @ X @ A.T + model.Bw @ model.Bw.T
    return cost / N / model.T


def test_held_loop_at_constant_delays_matches_two_other_computations():
    problem = load_problem(FAST).replace(objective="comfort")
    ctrl = DOFController.load(SOUND).at(1.0)
    T = problem.network.controller_period
    dc = DirectCost(problem, rhos=(1.0,))
    Ad, Bd, C = c2d(ctrl, dc.T)
    table = {r["d"]: r for r in dc.table(Ad, Bd, C)}
    for d in (1, 4):
        net = dataclasses.replace(problem.network, delay_min=d * T - 1e-4, delay_max=d * T - 1e-4)
        p = problem.replace(network=net)
        r = held_loop_mean_squares(p, ctrl, 1.0)
        # the same switched model, solved as a periodic system (no chain, no moment recursion)
        assert r["ms"]["wk"] == pytest.approx(periodic_wk(switched_model(p, ctrl, output="wk"), d, 1.0), rel=1e-8)
        # DirectCost: the bound's tick model (its own road and sensor-noise model), a separate code path
        assert r["ratio"]["travel"] == pytest.approx(table[d]["travel_ratio"], abs=3e-3)
        assert r["ratio"]["tyre"] == pytest.approx(table[d]["tyre_ratio"], abs=3e-3)
        assert r["wk_improvement_pct"] == pytest.approx(table[d]["wk_pct"], abs=0.05)


def test_held_loop_with_random_delays_matches_a_monte_carlo():
    problem = load_problem(FAST)
    ctrl = DOFController.load(SOUND).at(1.0)
    net = problem.network
    model = switched_model(problem, ctrl, output="wk")
    rng = np.random.default_rng(7)
    ticks, N, T = 200_000, model.N, model.T
    L = ticks // N + 2
    d = np.ceil(rng.uniform(net.delay_min, net.delay_max, L) / T - 1e-9).astype(int)
    D = np.maximum.accumulate(np.arange(L) * N + d)                                # FIFO, written out
    n = np.arange(ticks)
    held = np.searchsorted(D, n, side="right") - 1
    ages = np.where(held >= 0, n - N * held, model.age_max - ((model.age_max - n) % N))
    w = rng.standard_normal((ticks, model.S))
    _, E = run_modes(model, ages // N, np.ones(ticks), w)
    mc = E[2000:].mean() / T
    r = held_loop_mean_squares(problem, ctrl, 1.0)
    assert r["ms"]["wk"] == pytest.approx(mc, rel=0.02)


def test_bad_effectiveness_is_refused():
    problem = load_problem(FAST)
    ctrl = DOFController.load(SOUND).at(1.0)
    with pytest.raises(ValueError, match="effectiveness"):
        held_loop_mean_squares(problem, ctrl, -0.1)
    with pytest.raises(ValueError, match="effectiveness"):
        held_loop_mean_squares(problem, ctrl, lambda t: math.nan)


def test_analyze_cli_reports_the_random_delay_rows(capsys):
    import json

    from netsus.cli import main

    assert main(["analyze", SOUND, "--problem", FAST, "--json", "--no-theorem1", "--random-delay"]) == 0
    rows = json.loads(capsys.readouterr().out)["random_delay"]
    assert [r["rho"] for r in rows] == [1.0, 0.2]
    direct = held_loop_mean_squares(load_problem(FAST), DOFController.load(SOUND).vertices[0], 0.2)
    assert rows[1]["wk_improvement_pct"] == pytest.approx(direct["wk_improvement_pct"], rel=1e-9)
    assert rows[0]["radius_per_tick"] < 1
    printed = "examples/paper/printed_controller.json"                # scheduled on rho: refused, clearly
    assert main(["analyze", printed, "--problem", "examples/paper/problem.toml", "--no-theorem1",
                 "--random-delay"]) != 0
    assert "fixed controller" in capsys.readouterr().err

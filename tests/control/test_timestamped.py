"""The time-stamped LQG receiver (netsus.control.timestamped) against independent formulations.

* at a constant delay it is the bound's periodic controller (netsus.bound.lqg.build_controller,
  a periodic linear system read off unit vectors), tick by tick;
* in the simulator (netsus.sim.node_loop: sensor, FIFO channel, hold, exact plant) on a road that
  is the bound's own road model, its ride agrees with the random-delay achievable figure
  (the averaged covariance formula of netsus.bound.ages);
* its time-varying Kalman gain settles to the stationary one; bad input gets a clear error.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from netsus.bound import BoundProblem
from netsus.bound.lqg import build_controller, sample_kalman
from netsus.bound.model import discretise, with_effectiveness
from netsus.control.timestamped import (TimeStampedLQG, constant_delay_check, constant_delay_summary,
                                       simulate_timestamped)
from netsus.network import ConstantDelay, Network, PeriodicTrigger, UniformDelay
from netsus.road import ProfileRoad
from netsus.sim import simulate
from netsus.sim.reference import Packet

PAPER = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05)


@pytest.fixture(scope="module")
def paper_ctrl():
    return TimeStampedLQG.from_bound(PAPER, gain="stationary")


@pytest.mark.parametrize("delay, rho_f", [(0.03, 1.0), (0.0125, 0.8)])
def test_constant_delay_receiver_is_the_periodic_controller(delay, rho_f):
    problem = dataclasses.replace(PAPER, delay_min=delay, delay_max=delay)
    ctrl = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=rho_f)
    N, d = ctrl.N, problem.delay_ticks(delay)
    ftick = discretise(with_effectiveness(ctrl_model(problem), rho_f), ctrl.T)
    periodic = build_controller(ftick, sample_kalman(ftick, N, d, ctrl.R), ctrl.L[None, :])
    node = ctrl.node()
    rng = np.random.default_rng(3)
    ys = rng.standard_normal(200)
    c = np.zeros((periodic.order, 1))
    u_node, u_periodic = [], []
    for k in range(200 * N):
        arrived = periodic.arrives(k)
        l = (k - d) // N
        u_node.append(node.command(k, [Packet(index=l, value=ys[l], send_time=l * 0.02)] if arrived else []))
        u, c = periodic.step(k, c, np.array([[ys[l]]]) if arrived else None)
        u_periodic.append(float(u[0, 0]))
    u_node, u_periodic = np.array(u_node), np.array(u_periodic)
    assert np.max(np.abs(u_node - u_periodic)) < 1e-9 * np.max(np.abs(u_periodic))


def ctrl_model(problem):
    from netsus.bound.core import _setup

    return _setup(problem)[0]


def test_time_varying_gain_differs_after_a_gap_and_settles_again():
    # the filter starts at the stationary prior, so with every sample delivered the two gains agree;
    # a run of untransmitted samples (30..39) makes the time-varying filter trust the next one more,
    # and the difference dies out once the samples are periodic again
    stat = TimeStampedLQG.from_bound(PAPER, gain="stationary")
    tv = dataclasses.replace(stat, gain="time_varying")
    a, b = stat.node(), tv.node()
    ys = np.random.default_rng(5).standard_normal(400)
    ua, ub = [], []
    for k in range(400 * stat.N):
        l = k // 8 - 2
        acc = [Packet(index=l, value=ys[l], send_time=0.0)] if k % 8 == 0 and l >= 0 and not 30 <= l < 40 else []
        ua.append(a.command(k, acc))
        ub.append(b.command(k, acc))
    ua, ub = np.array(ua), np.array(ub)
    scale = np.max(np.abs(ua))
    assert np.max(np.abs(ua[:(40 + 2) * 8] - ub[:(40 + 2) * 8])) < 1e-9 * scale      # same before the gap
    assert np.max(np.abs(ua[(40 + 2) * 8:(60 + 2) * 8] - ub[(40 + 2) * 8:(60 + 2) * 8])) > 1e-3 * scale
    # the gain settles again: the posterior covariance returns to the periodic filter's
    s_y = stat.Cy @ stat.P_prior @ stat.Cy + stat.R
    post = stat.P_prior - np.outer(stat.K, stat.K) * s_y
    assert np.linalg.norm(b.P - post) < 1e-8 * np.linalg.norm(post)
    gap = np.max(np.abs(ua[(40 + 2) * 8:(60 + 2) * 8] - ub[(40 + 2) * 8:(60 + 2) * 8]))
    assert np.max(np.abs(ua[-800:] - ub[-800:])) < 0.01 * gap


def _model_road(problem, duration, dt, seed):
    """A road whose velocity is the bound's road model: w' = -a w + a xi (first-order low-pass of
    white noise of intensity q), drawn exactly at the step dt; elevation its integral."""
    m = ctrl_model(problem)
    q, a = m.road["intensity_q"], 2 * math.pi * m.road["cutoff_high"] * m.road["speed"]
    n = int(round(duration / dt))
    phi = math.exp(-a * dt)
    sd = math.sqrt(a * q / 2 * (1 - phi * phi))
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n)
    w = np.empty(n)
    w[0] = math.sqrt(a * q / 2) * e[0]
    for i in range(1, n):
        w[i] = phi * w[i - 1] + sd * e[i]
    z = np.concatenate([[0.0], np.cumsum(w) * dt])
    return ProfileRoad(t=np.arange(n + 1) * dt, z=z)


def test_simulated_ride_agrees_with_the_achievable_figure(paper_ctrl):
    # Monte Carlo (seeded) of the receiver in the simulator: periodic transmission, delays uniform on
    # [10, 50] ms i.i.d. per packet, FIFO; RMS travel and Wk-weighted acceleration over passive on the
    # same roads against the formula's figures (which the bound reports as random_delay.achievable)
    from netsus.bound.model import OUTPUTS

    ms = paper_ctrl.info["attained_ms"]
    pm = ctrl_model(PAPER).passive_ms
    expect = {k: math.sqrt(ms[k] / pm[k]) for k in ("wk", "travel")}
    vehicle = PAPER.vehicle()
    ratios = {"wk": [], "travel": []}
    for seed in range(6):
        road = _model_road(PAPER, 40.0, 1 / 1600, seed)
        net = Network(sample_period=0.02, delay=UniformDelay(0.01, 0.05), seed=100 + seed)
        pas = simulate(vehicle, road, 40.0, network=net, trigger=PeriodicTrigger())
        act = simulate_timestamped(paper_ctrl, vehicle, road, 40.0, network=net, trigger=PeriodicTrigger()).result
        keep = pas.t >= 2.0
        ratios["travel"].append(np.sqrt(np.mean(act.x[keep, 0] ** 2) / np.mean(pas.x[keep, 0] ** 2)))
        mp, ma = pas.metrics(settle=2.0), act.metrics(settle=2.0)
        key = [k for k in mp if "wk" in k.lower() and "rms" in k.lower()][0]
        ratios["wk"].append(ma[key] / mp[key])
    assert set(OUTPUTS) >= set(expect)
    for k, r in ratios.items():
        r = np.array(r)
        se = r.std(ddof=1) / math.sqrt(r.size)
        # within 4 standard errors and 0.2 % of the ratio (the Wk filter of netsus.metrics is a
        # digital version of the bound's analog one; the road velocity is constant on each step)
        assert abs(r.mean() - expect[k]) < 4 * se + 0.002, (k, r.mean(), expect[k], se)
    # and the receiver does improve comfort by about the figure, not by chance
    assert np.mean(ratios["wk"]) < 1 - 0.5 * (1 - expect["wk"])


def test_constant_delay_check_finds_the_weak_actuator_instability(paper_ctrl):
    # the bound's own controller (rho_f = 1) loses stability at a weak actuator and the shortest delay
    # (its filter inverts the force's direct term in the accelerometer)
    rows = constant_delay_check(paper_ctrl, PAPER, rhos=(1.0, 0.2), delays=(0.01, 0.05))
    by = {(r["delay_ticks"], r["rho"]): r for r in rows}
    assert by[(4, 1.0)]["stable"] and not by[(4, 0.2)]["stable"]


def test_rho_f_08_receiver_is_unstable_at_15_ms_and_full_effectiveness():
    # A filter that assumes rho_f = 0.8 keeps every loop at 10, 30 and 50 ms stable and better than
    # passive, yet the default grid (every tick) finds the loop at 6 ticks (15 ms) and rho = 1 unstable;
    # the production receiver in the simulator, on a flat road from an initial sprung-mass offset,
    # diverges there and settles one tick later and at rho = 0.8 (an independent check).
    robust = TimeStampedLQG.from_bound(PAPER, gain="stationary", filter_effectiveness=0.8)
    sparse = constant_delay_check(robust, PAPER, rhos=(1.0, 0.6, 0.2), delays=(0.01, 0.03, 0.05))
    assert all(r["stable"] and r["wk_improvement_pct"] > 0 for r in sparse)
    rows = constant_delay_check(robust, PAPER)
    summary = constant_delay_summary(rows)
    assert not summary["all_stable"] and summary["worst_wk_improvement_pct"] == -math.inf
    by = {(r["delay_ticks"], r["rho"]): r for r in rows}
    assert len(by) == 17 * 9
    assert not by[(6, 1.0)]["stable"] and by[(6, 0.8)]["stable"] and by[(7, 1.0)]["stable"]
    flat = ProfileRoad(t=[0.0, 10.0], z=[0.0, 0.0])
    x0 = np.zeros(4)
    x0[0] = 0.01                                    # 10 mm of suspension travel
    peak = {}
    for tau, rho in ((0.014, 1.0), (0.014, 0.8), (0.0165, 1.0)):   # 6, 6 and 7 ticks of 2.5 ms
        net = Network(sample_period=PAPER.sample_period, delay=ConstantDelay(tau), seed=1)
        with np.errstate(over="ignore", invalid="ignore"):
            try:
                run = simulate_timestamped(robust, PAPER.vehicle(), flat, 10.0, network=net,
                                           trigger=PeriodicTrigger(), fault=rho, x0=x0).result
                x = np.abs(run.x[:, 0])
                peak[(tau, rho)] = float(x[-x.size // 5:].max())      # the last 2 s
            except ValueError as err:                                  # the force overflowed
                assert "must be finite" in str(err)
                peak[(tau, rho)] = math.inf
    assert peak[(0.014, 1.0)] > 1.0
    assert peak[(0.014, 0.8)] < 1e-3 and peak[(0.0165, 1.0)] < 1e-3


def test_force_scale_gives_a_gentler_receiver_whose_figure_is_exact(paper_ctrl):
    # the robust variant's info["attained_ms"] (the random-delay formula of netsus.bound.ages on its
    # gain) equals the separation certificate's exact figure for uniform delays (the FIFO delay chain's
    # stationary law and the constant-delay loops: a different derivation); the force penalty lowers
    # the RMS force, and the receiver is stable at every constant delay and rho on the default grid
    from netsus.control.separation import certify_separation

    gentle = TimeStampedLQG.from_bound(PAPER, gain="stationary", force_scale=600.0)
    assert gentle.info["force_scale"] == 600.0
    uniform = certify_separation(gentle, PAPER).uniform
    for o in ("wk", "travel", "tyre"):
        assert uniform[o]["rms"] == pytest.approx(math.sqrt(gentle.info["attained_ms"][o]), rel=1e-5), o
    assert gentle.info["attained_ms"]["force"] < 0.5 * paper_ctrl.info["attained_ms"]["force"]
    robust = TimeStampedLQG.from_bound(PAPER, gain="stationary", filter_effectiveness=0.6, force_scale=600.0)
    assert all(r["stable"] and r["wk_improvement_pct"] > 0 for r in constant_delay_check(robust, PAPER))
    rms = TimeStampedLQG.from_bound(PAPER, objective="rms", gain="stationary", force_scale=600.0)
    assert rms.info["attained_ms"]["force"] < paper_ctrl.info["attained_ms"]["force"]
    with pytest.raises(ValueError, match="force_scale"):
        TimeStampedLQG.from_bound(PAPER, force_scale=-1.0)


def test_bad_input_is_refused(paper_ctrl):
    with pytest.raises(ValueError, match="gain"):
        dataclasses.replace(paper_ctrl, gain="optimal")
    with pytest.raises(ValueError, match="filter_effectiveness"):
        TimeStampedLQG.from_bound(PAPER, filter_effectiveness=0.0)
    with pytest.raises(ValueError, match="accelerometer"):
        TimeStampedLQG.from_bound(dataclasses.replace(PAPER, information="state"))
    with pytest.raises(ValueError, match="sample period"):
        simulate_timestamped(paper_ctrl, PAPER.vehicle(), ProfileRoad(t=[0.0, 1.0], z=[0.0, 0.0]), 1.0,
                             network=Network(sample_period=0.01))


def test_a_perfect_rho_estimate_restores_the_full_effectiveness_loop(paper_ctrl):
    # u = -L xhat / rho_hat with rho_hat = rho(t): the applied force is the rho = 1 loop's, exactly, for
    # any rho(t) (gain compensation), with the integral trigger and random delays
    from netsus.estimation import OracleEstimate
    from netsus.faults import Sinusoid
    from netsus.network import IntegralTrigger
    from netsus.road import ISO8608Road

    road = ISO8608Road(road_class="B", speed=20.0, duration=6.0, seed=2)
    net = Network(sample_period=0.02, delay=UniformDelay(0.01, 0.05), seed=3)
    fault = Sinusoid(0.6, 0.3, 0.2)
    full = simulate_timestamped(paper_ctrl, PAPER.vehicle(), road, 6.0, network=net, trigger=IntegralTrigger())
    comp = simulate_timestamped(paper_ctrl, PAPER.vehicle(), road, 6.0, network=net, trigger=IntegralTrigger(),
                                fault=fault, estimator=OracleEstimate(fault, paper_ctrl.T))
    a, b = full.result, comp.result
    np.testing.assert_allclose(b.force, a.force, rtol=0, atol=1e-9 * np.max(np.abs(a.force)))
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-9 * np.max(np.abs(a.x)))
    np.testing.assert_array_equal(b.sent, a.sent)
    np.testing.assert_allclose(comp.rho_hat, comp.rho, rtol=1e-12)
    assert np.all(full.rho_hat == 1.0)


def test_silence_uses_exactly_the_unsent_samples():
    # with a FIFO channel every sent sample is in by lN + ceil(tau_M / T): the receiver must take as
    # silent exactly the samples the trigger did not send (after the first packet), and with periodic
    # transmission nothing changes at all
    from netsus.network import RelativeTrigger
    from netsus.road import ISO8608Road
    from netsus.sim.node_loop import run_node_loop

    ctrl = TimeStampedLQG.from_bound(PAPER, silence=0.3)
    plain = dataclasses.replace(ctrl, silence=None)
    road = ISO8608Road(road_class="B", speed=20.0, duration=8.0, seed=4)
    net = Network(sample_period=0.02, delay=UniformDelay(0.01, 0.05), seed=6)
    v = PAPER.vehicle()
    runs = {}
    for name, c in (("silence", ctrl), ("plain", plain)):
        for tname, trig in (("periodic", PeriodicTrigger()), ("relative", RelativeTrigger())):
            node = c.node()
            res = run_node_loop(v, road, 8.0, node, network=net, trigger=trig, controller_rate=400.0)
            runs[(name, tname)] = (node, res)
    a, b = runs[("silence", "periodic")], runs[("plain", "periodic")]
    assert a[0].silent_updates == 0
    np.testing.assert_array_equal(a[1].force, b[1].force)
    node, res = runs[("silence", "relative")]
    n_ticks = res.tick_force.size
    due = np.arange(res.sent.size) * ctrl.N + ctrl.deadline_ticks <= n_ticks - 1
    first = np.flatnonzero(res.sent)[0]
    unsent = np.flatnonzero(~res.sent & due)
    assert 0 < unsent.size < res.sent.size
    assert node.silent_updates == np.sum(unsent > first)
    assert not np.allclose(res.force, runs[("plain", "relative")][1].force)


def test_silence_is_validated(paper_ctrl):
    with pytest.raises(ValueError, match="silence"):
        TimeStampedLQG.from_bound(PAPER, silence=1.5)
    with pytest.raises(ValueError, match="K_silence"):
        dataclasses.replace(paper_ctrl, silence=0.3, deadline_ticks=20)
    tv = dataclasses.replace(paper_ctrl, gain="time_varying")
    with pytest.raises(ValueError, match="deadline_ticks"):
        dataclasses.replace(tv, silence=0.3, deadline_ticks=None)


def test_stationary_silence_gain_is_the_kalman_gain_of_the_inflated_noise():
    # K_silence = P_prior Cy' / (Cy P_prior Cy' + R + eps^2 E[y^2] / 3), E[y^2] the passive
    # accelerometer mean square, here from scipy's continuous Lyapunov solver on the bare model
    import scipy.linalg as sla

    eps = 0.316
    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary", silence=eps)
    m = ctrl_model(PAPER)
    X = sla.solve_continuous_lyapunov(m.A, -m.q * (m.G @ m.G.T))
    ms_acc = float(m.Cy[0] @ X @ m.Cy[0])
    PC = ctrl.P_prior @ ctrl.Cy
    expect = PC / (float(ctrl.Cy @ PC) + ctrl.R + eps ** 2 * ms_acc / 3.0)
    np.testing.assert_allclose(ctrl.K_silence, expect, rtol=1e-9)
    assert np.linalg.norm(ctrl.K_silence) < np.linalg.norm(ctrl.K)      # an unsent sample is trusted less
    # and the receiver applies it to an unsent sample only: sample 1 is skipped, sample 2 arrives
    node = ctrl.node()
    from netsus.sim.reference import Packet
    for k in range(2 * ctrl.N + 7):                         # packets 0 and 2 arrive at ticks 6 and 22
        l = (k - 6) // ctrl.N
        pk = [Packet(index=l, value=0.5 * l + 1.0, send_time=l * 0.02)] if (k - 6) % ctrl.N == 0 and l != 1 else []
        node.command(k, pk)
    assert node.updates == 3 and node.silent_updates == 1


def test_regularised_receiver_away_from_its_filter_agrees_with_the_exact_random_delay_figure():
    # the receiver with a regularised filter (docs/bound.md section 13) at rho = 0.5, away from its
    # filter's rho_f = 0.8, where no separation formula applies: the production receiver in the
    # simulator (sensor, i.i.d. uniform delays, FIFO, hold, exact plant; seeded Monte Carlo on the
    # bound's own road model) against the exact Markov-jump mean squares of netsus.control.random_delay
    from netsus.control.random_delay import receiver_mean_squares

    design = dataclasses.replace(PAPER, budget_travel=0.995)
    ctrl = TimeStampedLQG.from_bound(design, gain="stationary", filter_effectiveness=0.8, force_scale=1000.0,
                                     filter_sensor_noise=0.5)
    exact = receiver_mean_squares(ctrl, PAPER, 0.5)["ratio"]
    vehicle = PAPER.vehicle()
    ratios = {"wk": [], "travel": []}
    for seed in range(6):
        road = _model_road(PAPER, 40.0, 1 / 1600, 20 + seed)
        net = Network(sample_period=0.02, delay=UniformDelay(0.01, 0.05), seed=200 + seed)
        pas = simulate(vehicle, road, 40.0, network=net, trigger=PeriodicTrigger())
        act = simulate_timestamped(ctrl, vehicle, road, 40.0, network=net, trigger=PeriodicTrigger(),
                                   fault=0.5).result
        keep = pas.t >= 2.0
        ratios["travel"].append(np.sqrt(np.mean(act.x[keep, 0] ** 2) / np.mean(pas.x[keep, 0] ** 2)))
        mp, ma = pas.metrics(settle=2.0), act.metrics(settle=2.0)
        key = [k for k in mp if "wk" in k.lower() and "rms" in k.lower()][0]
        ratios["wk"].append(ma[key] / mp[key])
    for k, r in ratios.items():
        r = np.array(r)
        se = r.std(ddof=1) / math.sqrt(r.size)
        assert abs(r.mean() - exact[k]) < 4 * se + 0.002, (k, r.mean(), exact[k], se)
    assert exact["wk"] < 0.985                                  # it does improve comfort at rho = 0.5

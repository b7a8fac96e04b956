"""A budget on the ISO 2631-1 We-weighted acceleration (``budget.we``, ``[objective] we_rms_budget``).

The receiver built at a We budget is checked three ways: its long-run We mean square from the Markov-jump
moment recursion (``receiver_mean_squares``) against the bound's separation formula it was designed with,
and against a simulation whose We RMS is measured by ``netsus.metrics`` (a digital filter of its own, not the
model's two-state branch). Mismatched models and misplaced options are clear errors.
"""
from __future__ import annotations

import dataclasses as dc

import numpy as np
import pytest

from netsus.bound import BoundProblem
from netsus.bound.core import random_delay_solution
from netsus.control.random_delay import receiver_mean_squares
from netsus.control.receiver_certificate import closed_loop
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check, simulate_timestamped
from netsus.design import design, load_problem
from netsus.metrics.comfort import weighted_rms
from netsus.network import Network, PeriodicTrigger, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate

SHORT = dict(sample_period=0.005, delay_min=0.002, delay_max=0.005)


@pytest.fixture(scope="module")
def receiver():
    bp = BoundProblem(**SHORT, budget_we=0.95)
    sol = random_delay_solution(bp, "wk", "fifo")
    return bp, sol, TimeStampedLQG.from_bound(bp, gain="stationary", solution=sol)


def test_we_receiver_meets_its_budget_two_ways_and_in_simulation(receiver):
    bp, (_tick, _est, sol), ctrl = receiver
    assert ctrl.n == 15
    ex = receiver_mean_squares(ctrl, bp, 1.0, ("wk", "we", "travel"))
    for k in ("wk", "we", "travel"):
        assert ex["ms"][k] == pytest.approx(sol.ms[k], rel=1e-7), k
    assert ex["ratio"]["we"] <= 0.95 * (1 + 1e-6) and ex["ratio"]["travel"] <= 1 + 1e-6
    veh = bp.vehicle()
    road = ISO8608Road(road_class="B", speed=20.0, duration=60.0, seed=1)
    net = Network(sample_period=0.005, delay=UniformDelay(0.002, 0.005), seed=1)
    pas = simulate(veh, road, 60.0, network=net, trigger=PeriodicTrigger())
    rx = simulate_timestamped(ctrl, veh, road, 60.0, network=net, trigger=PeriodicTrigger(), fault=1.0).result
    fs = 1.0 / (rx.t[1] - rx.t[0])

    def ratio(w):
        a, b = (np.asarray(r.sprung_acceleration)[np.asarray(r.t) >= 2.0] for r in (rx, pas))
        return weighted_rms(a, fs, w) / weighted_rms(b, fs, w)

    assert ratio("We") == pytest.approx(ex["ratio"]["we"], rel=0.01)
    assert ratio("Wk") == pytest.approx(ex["ratio"]["wk"], rel=0.01)


def test_models_with_and_without_the_we_branch_do_not_mix(receiver):
    _bp, _sol, ctrl = receiver
    with pytest.raises(ValueError, match="15 states and the problem's 13"):
        closed_loop(ctrl, BoundProblem(**SHORT))
    with pytest.raises(ValueError, match="15 states and the problem's 13"):
        constant_delay_check(ctrl, BoundProblem(**SHORT), rhos=[1.0])
    plain = TimeStampedLQG.from_bound(BoundProblem(**SHORT), gain="stationary")
    with pytest.raises(ValueError, match="output = 'we' needs the model's We branch"):
        closed_loop(plain, BoundProblem(**SHORT), "we")


def test_we_options_out_of_place_are_refused():
    p = load_problem("examples/sound/fast_problem_receiver.toml")
    with pytest.raises(ValueError, match="design_we_budget = 0.95 needs \\[objective\\] we_rms_budget"):
        design(p.replace(sound=dc.replace(p.sound, design_we_budget=0.95)))
    d = load_problem("examples/sound/fast_problem_direct.toml")
    with pytest.raises(ValueError, match="we_rms_budget = 1 is used by the receiver route only"):
        design(d.replace(objective_spec=dc.replace(d.objective_spec, we_rms_budget=1.0)))
    with pytest.raises(ValueError, match="objective.we_rms_budget"):
        dc.replace(p.objective_spec, we_rms_budget=-1.0)

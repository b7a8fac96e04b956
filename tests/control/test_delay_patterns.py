"""Periodic FIFO delay patterns: exact cost against the constant-delay solution and a brute-force simulation."""
from __future__ import annotations

import itertools

import pytest

from netsus.bound import BoundProblem
from netsus.control import receiver_certificate as rc
from netsus.control.delay_patterns import adversary_ratio, pattern_ratio, pattern_schedule, worst_periodic_pattern
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check

FAST = BoundProblem(sample_period=0.005, delay_min=0.002, delay_max=0.01, controller_rate=400.0)


@pytest.fixture(scope="module")
def receiver():
    return TimeStampedLQG.from_bound(FAST, gain="stationary", filter_effectiveness=0.7, force_scale=800.0,
                                     force_noise=14.0)


def test_constant_patterns_are_the_constant_delay_loops(receiver):
    rows = constant_delay_check(receiver, FAST, rhos=[0.6])
    for r in rows:
        d = FAST.delay_ticks(r["delay_s"])
        assert pattern_ratio(receiver, FAST, [d], 0.6)["ratio"] == pytest.approx(1 - r["wk_improvement_pct"] / 100,
                                                                                 rel=1e-9)


def test_a_period_two_pattern_matches_a_brute_force_simulation(receiver):
    """The schedule driven through the switched system with the plant noise (simulate_switched) for 400 s."""
    lp = rc.closed_loop(receiver, FAST, "wk")
    d_min, d_max = FAST.delay_ticks(FAST.delay_min), FAST.delay_ticks(FAST.delay_max)
    seq = pattern_schedule([4, 1], lp.N, d_min, d_max, repeats=80_000)
    it = itertools.count()
    mt = rc.automaton(lp.N, d_min, d_max, silence=False)
    ms = rc.simulate_switched(lp, mt, len(seq), lambda k: 1.0, lambda g, opts: seq[next(it)], seed=2)[2]
    exact = pattern_ratio(receiver, FAST, [4, 1], 1.0)
    assert exact["radius"] < 1 and exact["ms"] == pytest.approx(ms, rel=0.03)


def test_the_search_reports_the_worst_it_found_and_bad_delays_are_refused(receiver):
    out = worst_periodic_pattern(receiver, FAST, 1.0, random_per_period=5, periods=(3,), seed=1)
    assert out["searched"] >= 4 + 16
    assert out["worst"]["ratio"] >= max(c["ratio"] for c in out["constant"])
    with pytest.raises(ValueError, match=r"delays = \[9\]"):
        pattern_ratio(receiver, FAST, [9])
    with pytest.raises(ValueError, match="effectiveness"):
        pattern_ratio(receiver, FAST, [2], rho=-0.5)
    with pytest.raises(ValueError, match="output"):
        pattern_ratio(receiver, FAST, [2], output="comfort")
    with pytest.raises(ValueError, match="ticks"):
        adversary_ratio(receiver, FAST, None, policy="latest", ticks=100)


def test_the_latest_delivery_adversary_is_the_longest_constant_delay(receiver):
    """Always delivering as late as FIFO allows is the constant maximum delay: the Monte Carlo of the
    adversary loop against the exact periodic figure."""
    out = adversary_ratio(receiver, FAST, None, 1.0, policy="latest", ticks=200_000, seed=3)
    exact = pattern_ratio(receiver, FAST, [FAST.delay_ticks(FAST.delay_max)], 1.0)
    assert out["ms"] == pytest.approx(exact["ms"], rel=0.05)               # seeds 1-4: -3.3 % to +0.5 %
    with pytest.raises(ValueError, match="needs the Lyapunov matrices"):
        adversary_ratio(receiver, FAST, None, policy="greedy")

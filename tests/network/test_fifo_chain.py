"""The FIFO channel's Markov chain against the age law of netsus.bound.ages and a brute-force channel."""
from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from netsus.bound.ages import age_pmf, uniform_delay_cdf
from netsus.network.fifo_chain import fifo_chain

NETWORKS = [(0.0025, 0.02, 0.010, 0.050), (0.0025, 0.005, 0.002, 0.010), (0.0025, 0.005, 0.0, 0.012)]


@pytest.mark.parametrize("T,h,lo,hi", NETWORKS)
def test_held_age_law_is_the_fifo_pattern_of_ages(T, h, lo, hi):
    N = round(h / T)
    F = uniform_delay_cdf(T, lo, hi)
    chain = fifo_chain(N, F)
    a, b = chain.age_pmf(), age_pmf(N, F, "fifo")          # ages.py: a product formula, no chain
    m = max(a.shape[1], b.shape[1])
    pa, pb = np.zeros((N, m)), np.zeros((N, m))
    pa[:, :a.shape[1]], pb[:, :b.shape[1]] = a, b
    assert np.allclose(pa, pb, atol=1e-12)
    assert abs(chain.pi.sum() - 1.0) < 1e-12


def brute_force_ages(rng, T, N, lo, hi, ticks):
    """Held age per tick of a FIFO channel, written out: D_l = max(D_(l-1), lN + ceil(tau_l / T))."""
    L = ticks // N + 2
    d = np.ceil(rng.uniform(lo, hi, L) / T - 1e-9).astype(int)
    D = np.maximum.accumulate(np.arange(L) * N + d)
    n = np.arange(ticks)
    held = np.searchsorted(D, n, side="right") - 1
    return n - N * held


def test_consecutive_ages_follow_the_chain():
    """The chain is Markov in (phase, waiting packets): the law of two consecutive held ages it gives is
    what a simulated channel shows (the age alone is not Markov, so this checks more than the marginal)."""
    T, N, lo, hi = 0.0025, 8, 0.010, 0.050
    chain = fifo_chain(N, uniform_delay_cdf(T, lo, hi))
    ticks = 400_000
    ages = brute_force_ages(np.random.default_rng(5), T, N, lo, hi, ticks)[1000:]
    emp = Counter(zip(ages[:-1].tolist(), ages[1:].tolist()))
    out_of = {}
    for t in chain.transitions:
        out_of.setdefault(t[0], []).append(t)
    joint = Counter()
    for t1 in chain.transitions:
        for t2 in out_of[t1[1]]:
            joint[(chain.held_age(t1), chain.held_age(t2))] += chain.pi[t1[0]] * t1[3] * t2[3]
    n = len(ages) - 1
    assert set(emp) <= {k for k, v in joint.items() if v > 0}
    for key, p in joint.items():
        sigma = math.sqrt(max(p * (1 - p), 1e-12) / n) * 8          # consecutive ticks are correlated
        assert abs(emp.get(key, 0) / n - p) < 5 * sigma + 1e-5, key


def test_constant_delay_is_one_cycle():
    chain = fifo_chain(2, uniform_delay_cdf(0.0025, 0.0074, 0.0074))     # 3 ticks
    assert len(chain.states) == 2 and all(t[3] == 1.0 for t in chain.transitions)
    assert sorted(chain.held_age(t) for t in chain.transitions) == [3, 4]


@pytest.mark.parametrize("N,cdf", [(0, [1.0]), (2.5, [1.0]), (2, [0.5, 0.4, 1.0]), (2, [0.2, 0.9]), (2, [])])
def test_bad_input_is_refused(N, cdf):
    with pytest.raises(ValueError):
        fifo_chain(N, cdf)

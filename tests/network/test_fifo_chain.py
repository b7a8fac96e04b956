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


# --------------------------------------------------------------------------- behind an event trigger
def _receiver_run(rng, T, N, lo, hi, ticks, p_send):
    """The time-stamped receiver's own processing (TimeStampedNode with the silence rule) behind a random
    send pattern and a FIFO channel written out: per tick, the statuses of the unprocessed samples before
    and after it, the trigger's action and the number of samples the receiver processed."""
    from types import SimpleNamespace

    from netsus.control.timestamped import TimeStampedLQG
    from netsus.network.fifo_chain import ARRIVED, ON_WAY, UNSENT

    n_s = 1
    ctrl = TimeStampedLQG(T=T, N=N, Phi=np.eye(n_s) * 0.9, Gamma=np.ones(n_s), Cy=np.ones(n_s), Dy=np.zeros(1),
                          Qd=np.eye(n_s), R=1.0, P_prior=np.eye(n_s), L=np.zeros(n_s), K=np.ones(n_s) * 0.1,
                          gain="stationary", silence=0.3, K_silence=np.ones(n_s) * 0.05,
                          deadline_ticks=int(math.ceil(hi / T - 1e-9)))
    node = ctrl.node()
    L = ticks // N + 2
    sent = rng.random(L) < p_send
    sent[0] = True                                          # the trigger always sends the first sample
    d = np.ceil(rng.uniform(lo, hi, L) / T - 1e-9).astype(int)
    own = np.arange(L) * N + d                              # when each sent sample reaches the exit
    D = np.full(L, np.inf)
    last = -np.inf
    for l in range(L):
        if sent[l]:
            last = max(last, own[l])
            D[l] = last                                     # FIFO delivery among the sent ones
    rows = []

    def status(n, upto):
        return tuple((UNSENT if not sent[l] else ARRIVED if own[l] <= n else ON_WAY)
                     for l in range(upto - 1, node.next_l - 1, -1))   # newest first

    for n in range(ticks):
        newest = n // N + 1                                 # samples taken so far
        before = tuple((UNSENT if not sent[l] else ARRIVED if own[l] <= n - 1 else ON_WAY)
                       for l in range(newest - 1 - (n % N == 0), node.next_l - 1, -1))
        action = (not sent[n // N]) if n % N == 0 else None
        accepted = [SimpleNamespace(index=l, value=1.0) for l in range(node.next_l, newest) if sent[l] and D[l] == n]
        k0 = node.next_l
        node.command(n, accepted)
        rows.append((n % N, before, action, status(n, newest), node.next_l - k0))
    return rows


def test_triggered_chain_is_what_the_receiver_does():
    """Every tick of the receiver's own run (its silence rule, a random send pattern, a FIFO channel with
    uniform delays) is a transition of the triggered chain, and the outcome frequencies of each (state,
    action) are the chain's probabilities."""
    from netsus.network.fifo_chain import TriggeredState, triggered_fifo_chain

    T, N, lo, hi = 0.0025, 2, 0.002, 0.010
    F = uniform_delay_cdf(T, lo, hi)
    chain = triggered_fifo_chain(N, F, F.size - 1)
    index = {s: i for i, s in enumerate(chain.states)}
    law = {}
    for (i, a, j, k, p) in chain.transitions:
        law[(i, a, j, k)] = law.get((i, a, j, k), 0.0) + p
    rows = _receiver_run(np.random.default_rng(3), T, N, lo, hi, 60_000, p_send=0.6)[50:]
    seen, total = Counter(), Counter()
    for phase, before, action, after, k in rows:
        # the chain's state before the tick: statuses of the samples taken before it (arrivals by n - 1)
        src = index[TriggeredState(phase, before)]
        dst = index[TriggeredState((phase + 1) % N, after)]
        assert (src, action, dst, k) in law, (phase, before, action, after, k)
        seen[(src, action, dst, k)] += 1
        total[(src, action)] += 1
    for (i, a, j, k), p in law.items():
        n = total[(i, a)]
        if n >= 500:
            assert abs(seen[(i, a, j, k)] / n - p) < 5 * math.sqrt(p * (1 - p) / n) + 1e-3, (chain.states[i], a, k)
    assert sum(1 for key in total if key[1]) >= 3             # unsent samples were exercised


def test_triggered_chain_sending_everything_is_the_fifo_chain():
    from netsus.network.fifo_chain import triggered_fifo_chain

    T, N, lo, hi = 0.0025, 8, 0.010, 0.050
    F = uniform_delay_cdf(T, lo, hi)
    plain, trig = fifo_chain(N, F), triggered_fifo_chain(N, F, F.size - 1)
    out = {}
    for (i, a, j, k, p) in trig.transitions:
        if a is not True and all(x != "u" for x in trig.states[i].status):
            s, d = trig.states[i], trig.states[j]
            key = ((s.phase, tuple(x == "a" for x in s.status)), (d.phase, tuple(x == "a" for x in d.status)), k)
            out[key] = out.get(key, 0.0) + p
    for (i, j, k, p) in plain.transitions:
        s, d = plain.states[i], plain.states[j]
        assert out[((s.phase, s.arrived), (d.phase, d.arrived), k)] == pytest.approx(p, abs=1e-12)


def test_triggered_chain_bad_input():
    from netsus.network.fifo_chain import triggered_fifo_chain

    F = uniform_delay_cdf(0.0025, 0.002, 0.010)
    with pytest.raises(ValueError, match="deadline"):
        triggered_fifo_chain(2, F, F.size - 2)
    with pytest.raises(ValueError, match="N ="):
        triggered_fifo_chain(0, F, F.size - 1)

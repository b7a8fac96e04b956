"""The FIFO channel with independent random delays as a finite Markov chain, at the controller ticks.

Timing (``netsus.network.channel``, ``docs/bound.md`` section 3): sample ``l`` is taken at tick ``lN``
(``N`` controller ticks per sensor period, every sample sent) and reaches the channel's exit at tick
``lN + d_l``, ``d_l = ceil(tau_l / T)`` independent per packet with CDF ``F(j) = P(d <= j)``
(:func:`netsus.bound.ages.uniform_delay_cdf` for the simulator's ``UniformDelay``). FIFO: a packet is
delivered at ``D_l = max(D_(l-1), lN + d_l)``, i.e. at the first tick by which it and every older
packet have reached the exit.

**State** before tick ``n``: the phase ``p = n mod N`` and, for the packets taken but not yet
delivered (newest first), whether each has already reached the exit (``arrived``). The oldest
undelivered packet has not (it would have been delivered), and a younger one may have, waiting behind
it. Given the state, each packet still on its way, ``e`` ticks old at tick ``n``, reaches the exit by
``n`` with the hazard ``(F(e) - F(e-1)) / (1 - F(e-1))``, independently of the others and of the past
(the delays are independent), so the state is a Markov chain: this is exact, not an approximation.
(The held sample's age alone is not Markov under FIFO: which younger packets are waiting matters.)

**One tick** out of ``(p, arrived)``: at ``p = 0`` a new packet (age 0) joins the front; each packet on
its way reaches the exit or not; the oldest ``k`` consecutive packets that have reached it are
delivered. The tick's transition is ``(src, dst, k, probability)``; ``dst`` has phase ``p + 1 mod N`` and
the flags of the packets left. Both users of the chain read what they need from it:

* a held-sample loop (``netsus.design.switched``): after the tick's deliveries the held sample's age is
  ``p + m N`` ticks, ``m`` the number of packets left (``len(dst.arrived)``);
* the time-stamped receiver (``netsus.control.receiver_certificate``): the transition
  ``Transition.step(Mode(p, m unsent-flags), new, k, N)``.

The marginal law of the held age it implies is the ``"fifo"`` pattern of
:func:`netsus.bound.ages.age_pmf` (tested).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

__all__ = ["ChannelState", "FifoChain", "fifo_chain"]


@dataclass(frozen=True)
class ChannelState:
    """Phase ``n mod N`` before the tick and, for each undelivered packet (newest first), whether it has
    reached the channel's exit."""

    phase: int
    arrived: tuple = ()

    @property
    def m(self) -> int:
        return len(self.arrived)


@dataclass(frozen=True)
class FifoChain:
    """States, transitions ``(src index, dst index, k delivered, probability)`` and the stationary law
    ``pi`` (the long-run fraction of ticks spent in each state)."""

    N: int
    cdf: np.ndarray
    states: tuple
    transitions: tuple
    pi: np.ndarray

    def index(self, state: ChannelState) -> int:
        return self.states.index(state)

    def held_age(self, transition) -> int:
        """Age [ticks] of the newest delivered sample after ``transition``'s tick."""
        src, dst = self.states[transition[0]], self.states[transition[1]]
        return src.phase + dst.m * self.N

    def age_pmf(self) -> np.ndarray:
        """``pi[p, a]``: at phase ``p``, the probability that the held sample is ``a`` ticks old
        (the stationary law; compare :func:`netsus.bound.ages.age_pmf` with ``"fifo"``)."""
        amax = max(self.held_age(t) for t in self.transitions)
        out = np.zeros((self.N, amax + 1))
        for t in self.transitions:
            p = self.states[t[0]].phase
            out[p, self.held_age(t)] += self.pi[t[0]] * t[3]
        return out / out.sum(axis=1, keepdims=True)


def _hazard(F: np.ndarray, e: int) -> float:
    """P(reaches the exit by age ``e`` | not by ``e - 1``)."""
    if e >= F.size - 1:
        return 1.0
    before = F[e - 1] if e >= 1 else 0.0
    return float((F[e] - before) / (1.0 - before)) if before < 1.0 else 1.0


def fifo_chain(N: int, cdf, tol: float = 1e-15) -> FifoChain:
    """The chain of a FIFO channel with ``N`` controller ticks per sample and delay CDF ``cdf``
    (``cdf[j] = P(ceil(tau / T) <= j)``, ``j = 0..d_max``, ending at 1), every sample sent.

    States are those reachable from an empty channel at phase 0 that recur (the start-up ones, of
    stationary probability 0, are left out); outcomes of probability below ``tol`` are dropped (the rows
    still sum to 1 within it). ``pi`` solves ``pi P = pi``, ``sum pi = 1``.
    """
    if not (isinstance(N, (int, np.integer)) and N >= 1):
        raise ValueError(f"N = {N!r} (controller ticks per sensor sample) must be an integer >= 1")
    F = np.asarray(cdf, float).ravel()
    if F.size == 0 or abs(F[-1] - 1.0) > 1e-12 or np.any(np.diff(F) < -1e-12) or np.any((F < 0) | (F > 1)):
        raise ValueError("cdf must be non-decreasing, in [0, 1] and end at 1 (cdf[j] = P(delay <= j ticks))")
    N = int(N)
    start = ChannelState(0, ())
    index = {start: 0}
    states, trans, todo = [start], [], [start]
    while todo:
        s = todo.pop()
        p = s.phase
        flags = ((False,) + s.arrived) if p == 0 else s.arrived
        ages = [p + i * N for i in range(len(flags))]
        on_way = [i for i, f in enumerate(flags) if not f]
        for outcome in itertools.product((False, True), repeat=len(on_way)):
            prob = 1.0
            new = list(flags)
            for i, hit in zip(on_way, outcome):
                q = _hazard(F, ages[i])
                prob *= q if hit else 1.0 - q
                new[i] = hit
            if prob < tol:
                continue
            k = 0
            while k < len(new) and new[len(new) - 1 - k]:
                k += 1                                   # the oldest consecutive arrivals are delivered
            dst = ChannelState((p + 1) % N, tuple(new[:len(new) - k]))
            if dst not in index:
                index[dst] = len(states)
                states.append(dst)
                todo.append(dst)
            trans.append((index[s], index[dst], k, prob))
    n = len(states)
    P = np.zeros((n, n))
    for i, j, _k, q in trans:
        P[i, j] += q
    if np.any(np.abs(P.sum(axis=1) - 1.0) > 1e-9):
        raise AssertionError("FIFO chain: transition probabilities do not sum to one")
    A = np.vstack([P.T - np.eye(n), np.ones((1, n))])
    b = np.zeros(n + 1)
    b[-1] = 1.0
    pi = np.linalg.lstsq(A, b, rcond=None)[0]
    pi = np.clip(pi, 0.0, None)
    pi = pi / pi.sum()
    keep = [i for i in range(n) if pi[i] > 1e-13]          # the recurrent class (the start-up states drop out)
    new_index = {i: q for q, i in enumerate(keep)}
    if any(j not in new_index for (i, j, _k, _p) in trans if i in new_index):
        raise AssertionError("FIFO chain: a recurrent state leads to a transient one")
    rec = tuple((new_index[i], new_index[j], k, q) for (i, j, k, q) in trans if i in new_index)
    pk = pi[keep]
    return FifoChain(N=N, cdf=F, states=tuple(states[i] for i in keep), transitions=rec, pi=pk / pk.sum())

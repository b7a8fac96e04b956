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

__all__ = ["ChannelState", "FifoChain", "fifo_chain", "TriggeredState", "TriggeredChain", "triggered_fifo_chain",
           "ON_WAY", "ARRIVED", "UNSENT"]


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


def _outcomes(flags, ages, F: np.ndarray, on_way, hit_value, tol: float):
    """Each tick's outcomes for the packets ``on_way(flag)`` (``ages`` [ticks] at this tick): every pattern
    of which of them reach the exit, as ``(flags with hit_value where one did, probability)``, independent
    hazards (:func:`_hazard`); outcomes below ``tol`` are left out."""
    moving = [i for i, f in enumerate(flags) if on_way(f)]
    for outcome in itertools.product((False, True), repeat=len(moving)):
        prob = 1.0
        new = list(flags)
        for i, hit in zip(moving, outcome):
            q = _hazard(F, ages[i])
            prob *= q if hit else 1.0 - q
            if hit:
                new[i] = hit_value
        if prob >= tol:
            yield new, prob


def _checked_input(N, cdf) -> tuple[int, np.ndarray]:
    """``(N, cdf as an array)``, or a ``ValueError`` naming the bad one."""
    if not (isinstance(N, (int, np.integer)) and N >= 1):
        raise ValueError(f"N = {N!r} (controller ticks per sensor sample) must be an integer >= 1")
    F = np.asarray(cdf, float).ravel()
    if F.size == 0 or abs(F[-1] - 1.0) > 1e-12 or np.any(np.diff(F) < -1e-12) or np.any((F < 0) | (F > 1)):
        raise ValueError("cdf must be non-decreasing, in [0, 1] and end at 1 (cdf[j] = P(delay <= j ticks))")
    return int(N), F


def fifo_chain(N: int, cdf, tol: float = 1e-15) -> FifoChain:
    """The chain of a FIFO channel with ``N`` controller ticks per sample and delay CDF ``cdf``
    (``cdf[j] = P(ceil(tau / T) <= j)``, ``j = 0..d_max``, ending at 1), every sample sent.

    States are those reachable from an empty channel at phase 0 that recur (the start-up ones, of
    stationary probability 0, are left out); outcomes of probability below ``tol`` are dropped (the rows
    still sum to 1 within it). ``pi`` solves ``pi P = pi``, ``sum pi = 1``.
    """
    N, F = _checked_input(N, cdf)
    start = ChannelState(0, ())
    index = {start: 0}
    states, trans, todo = [start], [], [start]
    while todo:
        s = todo.pop()
        p = s.phase
        flags = ((False,) + s.arrived) if p == 0 else s.arrived
        ages = [p + i * N for i in range(len(flags))]
        for new, prob in _outcomes(flags, ages, F, lambda f: not f, True, tol):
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


#: the status of a sample not yet processed by the receiver: sent and still on its way, sent and waiting at
#: the exit behind an older sent one (FIFO), or not sent by the trigger
ON_WAY, ARRIVED, UNSENT = "w", "a", "u"


@dataclass(frozen=True)
class TriggeredState:
    """Phase ``n mod N`` before the tick and the status (:data:`ON_WAY`, :data:`ARRIVED`, :data:`UNSENT`)
    of each sample the time-stamped receiver has not yet processed, newest first."""

    phase: int
    status: tuple = ()

    @property
    def m(self) -> int:
        return len(self.status)

    @property
    def unsent(self) -> tuple:
        """Per sample, newest first: True where it was not sent (the receiver's silence flag)."""
        return tuple(s == UNSENT for s in self.status)


@dataclass(frozen=True)
class TriggeredChain:
    """States and transitions ``(src index, action, dst index, k processed, probability)`` of
    :func:`triggered_fifo_chain`; ``action`` is None off the sample instants, else True when the trigger
    does not send the new sample. Given the actions the probabilities of each ``(src, action)`` sum to 1;
    the actions themselves are the trigger's (they may depend on anything up to the tick), so there is no
    single stationary law."""

    N: int
    cdf: np.ndarray
    deadline: int
    states: tuple
    transitions: tuple


def triggered_fifo_chain(N: int, cdf, deadline: int, tol: float = 1e-15) -> TriggeredChain:
    """The FIFO channel of :func:`fifo_chain` behind an event trigger, as the time-stamped receiver with the
    silence rule processes it (:class:`netsus.control.timestamped.TimeStampedNode`).

    At phase 0 the trigger sends the new sample (action False; it draws its delay as in :func:`fifo_chain`)
    or not (action True; the channel never carries it). A sent sample is delivered at the first tick by
    which it and every older *sent* sample have reached the exit (an unsent one does not hold the channel).
    The receiver processes samples in index order: a delivered sample, with every older unsent one before
    it (they were skipped, so not sent); and an unsent sample on its own once it is ``deadline`` ticks old
    (by then a sent sample would have arrived: ``deadline`` must be at least the largest delay, ``cdf``'s
    last index). So each tick processes the oldest ``k`` samples, ``k`` reaching the youngest delivered or
    timed-out one. States are those reachable from an empty channel under any sequence of actions.
    """
    N, F = _checked_input(N, cdf)
    if isinstance(deadline, bool) or not isinstance(deadline, (int, np.integer)) or deadline < F.size - 1:
        raise ValueError(f"deadline = {deadline!r} ticks must be an integer >= the largest delay, {F.size - 1} "
                         f"ticks (a sent sample has arrived by its deadline)")
    deadline = int(deadline)
    start = TriggeredState(0, ())
    index = {start: 0}
    states, trans, todo = [start], [], [start]
    while todo:
        s = todo.pop()
        p = s.phase
        for action in ((False, True) if p == 0 else (None,)):
            status = s.status if action is None else ((UNSENT if action else ON_WAY),) + s.status
            ages = [p + i * N for i in range(len(status))]
            for new, prob in _outcomes(status, ages, F, lambda f: f == ON_WAY, ARRIVED, tol):
                k = 0
                for j in range(len(new) - 1, -1, -1):          # from the oldest
                    if new[j] == ON_WAY:
                        break                                  # it holds every younger sent one
                    if new[j] == ARRIVED or ages[j] >= deadline:
                        k = len(new) - j                       # processed, with every older one
                dst = TriggeredState((p + 1) % N, tuple(new[:len(new) - k]))
                if dst not in index:
                    index[dst] = len(states)
                    states.append(dst)
                    todo.append(dst)
                trans.append((index[s], action, index[dst], k, prob))
    sums: dict = {}
    for i, a, _j, _k, q in trans:
        sums[(i, a)] = sums.get((i, a), 0.0) + q
    if any(abs(v - 1.0) > 1e-9 for v in sums.values()):
        raise AssertionError("triggered FIFO chain: transition probabilities do not sum to one")
    return TriggeredChain(N=N, cdf=F, deadline=deadline, states=tuple(states), transitions=tuple(trans))

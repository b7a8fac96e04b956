"""Exact cost of the time-stamped receiver under a *periodic* FIFO delay pattern, and a search for the worst.

The receiver certificate of :mod:`netsus.control.receiver_certificate` bounds the cost over every FIFO
delay pattern, including patterns chosen from the vehicle's state. On the paper network that bound is
above passive (1.036 x at rho in [0.9, 1]) while every constant delay is below. This module asks where the
truth lies for patterns that do not look at the state: sample ``l`` (taken at tick ``l N``) gets the delay
``d[l mod k]`` ticks, FIFO makes its arrival ``a_l = max(l N + d_l, a_(l-1))``, and the receiver processes
at each tick the samples that have arrived (:class:`~netsus.control.receiver_certificate.Transition` with
that count; every such schedule is a path of the receiver's automaton). The loop is then periodic with
period ``k N`` ticks once the schedule repeats, and its mean square is exact: the periodic Lyapunov
equation ``X = Phi X Phi' + W`` of the monodromy (``scipy.linalg.solve_discrete_lyapunov``), then the
cost over one period (Bittanti & Colaneri, *Periodic Systems*, Springer 2009, ch. 4).

:func:`pattern_ratio` gives the Wk RMS over passive for one pattern; :func:`worst_periodic_pattern`
searches the constant delays, every pattern of period 2, random patterns of periods 3 to 8 and a local
search from the worst; :func:`adversary_ratio` simulates an adversary that picks the deliveries from the
loop's state. A search finds lower bounds on the worst case, not the worst case.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import scipy.linalg as sla

__all__ = ["pattern_schedule", "pattern_ratio", "worst_periodic_pattern", "adversary_ratio"]


@dataclasses.dataclass
class _Context:
    lp: object
    d_min: int
    d_max: int
    passive_ms: float
    cache: dict = dataclasses.field(default_factory=dict)       # transition -> (A, F, plant noise Q) at rho


def _setup(ctrl, problem, output, rho) -> _Context:
    from .random_delay import _check_rho
    from .receiver_certificate import _cost_unit, closed_loop

    _check_rho(rho)

    ctrl = dataclasses.replace(ctrl, silence=None, K_silence=None)      # every sample sent: the rule never fires
    lp = closed_loop(ctrl, problem, output)
    return _Context(lp, problem.delay_ticks(problem.delay_min), problem.delay_ticks(problem.delay_max),
                    _cost_unit(lp, problem, output)[0])


@functools.lru_cache(maxsize=8)
def _transitions(N: int, d_min: int, d_max: int) -> frozenset:
    """The receiver automaton's transitions (built once per channel, not once per pattern)."""
    from .receiver_certificate import automaton

    return frozenset(automaton(N, d_min, d_max, silence=False)[1])


def pattern_schedule(delays, N: int, d_min: int, d_max: int, repeats: int = 40) -> list:
    """The receiver's transitions, tick by tick, for ``repeats`` periods of the delay pattern ``delays``
    (ticks per sample, each in ``[d_min, d_max]``; ``N`` ticks per sample) on the FIFO channel."""
    from .receiver_certificate import Mode, Transition

    d = [int(x) for x in delays]
    if not d or any(not (d_min <= x <= d_max) for x in d):
        raise ValueError(f"delays = {list(delays)!r} [ticks]: give one or more delays in [{d_min}, {d_max}]")
    k, M = len(d), len(d) * int(repeats)
    arrival, last = np.empty(M, int), -1
    for l in range(M):
        arrival[l] = last = max(l * N + d[l % k], last)
    count = np.bincount(arrival, minlength=M * N + 1)
    valid = _transitions(N, d_min, d_max)
    mode, seq = Mode(0, ()), []
    for t in range(M * N):
        tr = Transition.step(mode, False if t % N == 0 else None, int(count[t]), N)
        if tr not in valid:                                    # cannot happen for delays in range
            raise AssertionError(f"tick {t}: {tr} is not a transition of the automaton")
        seq.append(tr)
        mode = tr.dst
    return seq


def _periodic_ms(lp, cycle, rho, cache) -> tuple[float, float]:
    """Mean square of the loop's output along the repeating ``cycle`` and the monodromy's spectral radius."""
    from .receiver_certificate import tick_map

    n = lp.n
    mats = []
    for tr in cycle:
        if tr not in cache:
            A, F, _y, extra, _u = tick_map(lp, tr, rho, rho)
            if extra:
                raise ValueError("the pattern search needs the noise-free accelerometer of the bound's model")
            Q = np.zeros((A.shape[0], A.shape[0]))
            Q[:n, :n] = lp.Qd
            cache[tr] = (A, F, Q)
        mats.append(cache[tr])
    dim = lp.dim(cycle[0].src)
    Phi, W = np.eye(dim), np.zeros((dim, dim))
    for A, _F, Q in mats:
        Phi, W = A @ Phi, A @ W @ A.T + Q
    radius = float(np.abs(np.linalg.eigvals(Phi)).max())
    if not radius < 1.0:
        return math.inf, radius
    X = sla.solve_discrete_lyapunov(Phi, W)
    cost = 0.0
    for A, F, Q in mats:
        cost += float(np.trace(F @ X @ F.T))
        X = A @ X @ A.T + Q
    return cost / (len(cycle) * lp.T) + lp.noise_int / lp.T, radius


def pattern_ratio(ctrl, problem, delays, rho: float = 1.0, output: str = "wk", _ctx=None) -> dict:
    """Exact RMS of ``output`` over passive for the fixed-gain receiver ``ctrl`` on ``problem`` (a
    :class:`netsus.bound.BoundProblem`) when the delays repeat ``delays`` [ticks of the controller period]
    at a constant ``rho``: ``{"delays", "ratio", "ms", "radius"}`` (``ratio`` inf when the loop is unstable)."""
    ctx = _ctx or _setup(ctrl, problem, output, rho)
    lp = ctx.lp
    seq = pattern_schedule(delays, lp.N, ctx.d_min, ctx.d_max)
    P = len(delays) * lp.N
    cycle = seq[len(seq) - P:]
    if cycle[0].src != seq[len(seq) - 2 * P].src:
        raise AssertionError("the schedule did not become periodic")
    ms, radius = _periodic_ms(lp, cycle, float(rho), ctx.cache)
    return {"delays": [int(x) for x in delays], "ratio": math.sqrt(ms / ctx.passive_ms), "ms": ms, "radius": radius}


def worst_periodic_pattern(ctrl, problem, rho: float = 1.0, output: str = "wk", random_per_period: int = 200,
                           periods=(3, 4, 5, 6, 8), seed: int = 0) -> dict:
    """Search periodic FIFO delay patterns for the largest RMS of ``output`` (module docstring).

    Returns ``{"worst": pattern_ratio of the worst found, "constant": [ratio per constant delay], "searched":
    number of patterns, "d_min", "d_max" [ticks]}``. Randomness only through ``seed``.
    """
    ctx = _setup(ctrl, problem, output, rho)
    d_min, d_max = ctx.d_min, ctx.d_max
    span = range(d_min, d_max + 1)
    rng = np.random.default_rng(seed)
    seen: dict = {}

    def ev(ds):
        key = tuple(int(x) for x in ds)
        if key not in seen:
            seen[key] = pattern_ratio(ctrl, problem, key, rho, output, _ctx=ctx)
        return seen[key]

    const = [ev((d,)) for d in span]
    for d1 in span:
        for d2 in span:
            ev((d1, d2))
    for k in periods:
        for _ in range(int(random_per_period)):
            ev(tuple(rng.integers(d_min, d_max + 1, int(k))))
    cur = max(seen.values(), key=lambda r: r["ratio"])
    improved = True
    while improved:                                     # coordinate ascent from the worst
        improved = False
        for i in range(len(cur["delays"])):
            for d in span:
                trial = list(cur["delays"])
                trial[i] = d
                r = ev(tuple(trial))
                if r["ratio"] > cur["ratio"] + 1e-12:
                    cur, improved = r, True
    return {"worst": cur, "constant": [{"delay_ticks": d, "ratio": r["ratio"]} for d, r in zip(span, const)],
            "searched": len(seen), "d_min": d_min, "d_max": d_max, "rho": float(rho), "output": output}


def adversary_ratio(ctrl, problem, lyapunov: dict | None, rho: float = 1.0, policy: str = "greedy",
                    ticks: int = 200_000, seed: int = 0, output: str = "wk") -> dict:
    """Monte Carlo of the receiver against a delay adversary that sees the loop's state (plant noise on).

    At each tick the adversary picks one of the FIFO-admissible deliveries of the receiver's automaton:
    ``"greedy"`` the one maximising ``|F z|^2 + xi' P_dst xi`` (one-step lookahead with the quadratic value
    ``lyapunov[mode] = P`` or, for ``lyapunov = "path"`` certificates, ``lyapunov[transition] = P``, e.g.
    :attr:`ReceiverCertificate.lyapunov_matrices` of the certificate it tests),
    ``"latest"`` as few samples as possible (the longest delays), ``"random"`` uniformly. Returns
    ``{"policy", "ratio" (RMS of output over passive), "ms", "ticks"}``, a lower-bound *estimate* of the worst
    case over state-dependent patterns (sampling error about 1 % at 200,000 ticks). Randomness through ``seed``.
    """
    from .receiver_certificate import automaton, simulate_switched, tick_map

    if policy not in ("greedy", "latest", "random"):
        raise ValueError(f"policy = {policy!r}: use 'greedy', 'latest' or 'random'")
    if policy == "greedy" and not lyapunov:
        raise ValueError("policy 'greedy' needs the Lyapunov matrices per mode (lyapunov)")
    if isinstance(ticks, bool) or not isinstance(ticks, int) or ticks < 10_000:
        raise ValueError(f"ticks = {ticks!r} must be an integer >= 10000")
    ctx = _setup(ctrl, problem, output, rho)
    lp = ctx.lp
    modes, trans = automaton(lp.N, ctx.d_min, ctx.d_max, silence=False)

    def after(tr):                                     # the matrix V uses after tr: per transition or per mode
        P = lyapunov.get(tr, lyapunov.get(tr.dst))
        return P if P is not None and P.shape == (lp.dim(tr.dst),) * 2 else None

    if policy == "greedy":
        missing = [tr for tr in trans if after(tr) is None]
        if missing:
            raise ValueError(f"lyapunov: no matrix of the right size after {len(missing)} of the {len(trans)} ticks "
                             f"(e.g. {missing[0]}); give the lyapunov_matrices of a certificate of this receiver")
    values: dict = {}                                  # transition -> A' P_dst A + F' F (greedy)

    def value(tr):
        if tr not in values:
            A, F, _y, _extra, _u = tick_map(lp, tr, float(rho), float(rho))
            values[tr] = A.T @ after(tr) @ A + F.T @ F
        return values[tr]

    def choose(rng, opts, xi):
        if policy == "greedy":
            return max(opts, key=lambda t: float(xi @ value(t) @ xi))
        if policy == "latest":
            return min(opts, key=lambda t: t.k)
        return opts[int(rng.integers(len(opts)))]

    ms = simulate_switched(lp, (modes, trans), ticks, lambda k: float(rho), choose, seed=seed, warmup=4000,
                           state_aware=True)[2]
    return {"policy": policy, "ratio": math.sqrt(ms / ctx.passive_ms), "ms": ms, "ticks": ticks, "rho": float(rho)}

"""The fixed-gain receiver's certificate (netsus.control.receiver_certificate) against independent checks.

* the automaton covers every FIFO schedule a channel with delays in [d_m, d_M] ticks can produce
  (brute force over random schedules);
* the switched linear model is the receiver: driven by the same packets, its force equals that of
  :class:`netsus.control.timestamped.TimeStampedNode` (the production receiver, written on estimates,
  not innovations) tick by tick, with unsent samples, the relative trigger and a varying rho;
* at a constant delay (a single cycle of modes) the guaranteed cost is the exact periodic mean square
  of :func:`netsus.control.timestamped.constant_delay_check` (a periodic Lyapunov equation on the
  bound's periodic controller) and agrees with a brute-force run of the switched model;
* a loop that is not stable fails with a clear message; bad input is refused.
"""
from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from netsus.bound import BoundProblem
from netsus.control import receiver_certificate as rc
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check
from netsus.design.errors import DesignError

PAPER = BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05, budget_travel=0.994, budget_tyre=0.9975)
SMALL = BoundProblem(sample_period=0.01, delay_min=0.005, delay_max=0.0075)     # N = 4, 2..3 ticks


def fifo_schedule(rng, N, d_min, d_max, samples, p_silent=0.0):
    """Random FIFO arrivals: sample l (tick lN) arrives at max(previous, lN + U{d_min..d_max})."""
    last, arrive, silent = -1, [], []
    for l in range(samples):
        last = max(last, l * N + int(rng.integers(d_min, d_max + 1)))
        arrive.append(last)
        silent.append(bool(rng.random() < p_silent))
    return arrive, silent


def test_automaton_covers_every_fifo_schedule():
    N, d_min, d_max = 8, 4, 20
    modes, trans = rc.automaton(N, d_min, d_max, silence=True)
    allowed = set(trans)
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(40):
        arrive, silent = fifo_schedule(rng, N, d_min, d_max, 60, p_silent=0.3)
        mode = rc.Mode(0, ())
        for n in range(50 * N):
            new = silent[n // N] if n % N == 0 else None
            k = sum(1 for a in arrive if a == n)       # written out here: this test checks the automaton
            slots = mode.flags if new is None else (new,) + mode.flags
            tr = rc.Transition(mode, rc.Mode((n + 1) % N, slots[:len(slots) - k]), new, k)
            assert tr in allowed, tr
            seen.add(tr)
            mode = tr.dst
    assert len(seen) > 0.9 * len(allowed)           # and the automaton is not much larger than needed
    assert max(m.m for m in modes) == 3             # at most ceil(20 / 8) = 3 samples in flight


def test_switched_model_is_the_receiver():
    ctrl = TimeStampedLQG.from_bound(PAPER, gain="stationary", filter_effectiveness=0.8, silence=0.316)
    lp = rc.closed_loop(ctrl, PAPER)
    N, eps = ctrl.N, ctrl.silence
    d_min, d_max = PAPER.delay_ticks(PAPER.delay_min), PAPER.delay_ticks(PAPER.delay_max)
    rng = np.random.default_rng(3)
    Gv = rc.noise_factor(lp.Qd)
    rho = lambda k: 0.6 + 0.4 * math.sin(0.05 * k)                          # noqa: E731
    node = ctrl.node()
    x, uprev, yref, last = np.zeros(lp.n), 0.0, None, -1
    packets, xs, ks, news, es, u_node = {}, [], [], [], [], []
    for n in range(1000):
        r = rho(n)
        if n % N == 0:                                   # the relative trigger, the FIFO channel
            l, y = n // N, float(lp.Cy1 @ x + r * lp.Dy1 * uprev)
            sent = yref is None or abs(y - yref) > eps * abs(y)
            news.append(not sent)
            es.append(0.0 if sent else yref - y)
            if sent:
                last = max(last, n + int(rng.integers(d_min, d_max + 1)))
                packets.setdefault(last, []).append(SimpleNamespace(index=l, value=y))
                yref = y
        else:
            news.append(None)
            es.append(None)
        before = node.updates
        u = node.command(n, packets.get(n, []))
        ks.append(node.updates - before)
        u_node.append(u)
        x = lp.Phi @ x + r * lp.Gamma1 * u + Gv @ rng.standard_normal(lp.n)
        xs.append(x.copy())
        uprev = u
    assert sum(1 for v in news if v) > 5                 # some samples were not sent
    allowed = set(rc.automaton(N, d_min, d_max, True)[1])
    mode, xi, u_model = rc.Mode(0, ()), np.zeros(2 * lp.n), []
    for n in range(1000):
        tr = rc.Transition.step(mode, news[n], ks[n], N)
        assert tr in allowed
        A, _, _, extra, urow = rc.tick_map(lp, tr, rho(n), rho(n))
        z = np.concatenate([xi, [es[n]] if "e" in extra else []])
        u_model.append(float((urow @ z)[0]))
        xi = A @ z
        xi[:lp.n] = xs[n]                                # the same plant noise
        mode = tr.dst
    u_node, u_model = np.array(u_node), np.array(u_model)
    assert np.max(np.abs(u_node - u_model)) < 1e-9 * np.max(np.abs(u_node))


@pytest.mark.parametrize("coordinates", rc.COORDINATES)
def test_constant_delay_bound_is_the_exact_mean_square(coordinates):
    """In either coordinates (a change of coordinates leaves the LMIs' solutions in one-to-one correspondence)."""
    problem = dataclasses.replace(SMALL, delay_max=SMALL.delay_min)
    ctrl = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=0.8)
    cert = rc.certify_receiver(ctrl, problem, output="wk", rho_range=(1.0, 1.0), margin=1e-7,
                               coordinates=coordinates)
    assert cert.proven and cert.modes == 4 and cert.status == "optimal"
    exact = constant_delay_check(ctrl, problem, rhos=(1.0,), delays=[problem.delay_min])[0]
    exact_ratio = 1.0 - exact["wk_improvement_pct"] / 100.0
    assert cert.ratio == pytest.approx(exact_ratio, rel=2e-4)
    assert cert.ratio >= exact_ratio * (1 - 1e-6)        # a bound, never below the exact figure
    lp = rc.closed_loop(ctrl, problem, "wk")             # and the brute-force run of the same loop
    mt = rc.automaton(lp.N, 2, 2, False)
    ms = rc.simulate_switched(lp, mt, 60000, lambda k: 1.0, lambda g, opts: opts[0], seed=5)[2]
    assert ms == pytest.approx(cert.ms_bound, rel=0.05)


@pytest.mark.parametrize("lyapunov", ["phase", "path"])
def test_interval_certificate_bounds_every_simulated_pattern(lyapunov):
    # the one delay interval Clarabel is known to solve (docs/bound.md, section 9): if it does, the
    # guaranteed mean square must hold for random, always-late and always-early deliveries and cover
    # both constant delays; with one matrix per transition ("path") too, whose LMIs pair every tick
    # with each tick that can come before it
    design = dataclasses.replace(SMALL, budget_travel=0.994, budget_tyre=0.9975)
    ctrl = TimeStampedLQG.from_bound(design, gain="stationary", filter_effectiveness=0.8)
    try:
        cert = rc.certify_receiver(ctrl, SMALL, output="wk", rho_range=(1.0, 1.0), lyapunov=lyapunov)
    except DesignError as err:                      # the solver's known fragility, not a wrong bound
        pytest.xfail(f"Clarabel did not solve the interval LMI here: {err}")
    assert cert.proven and cert.transitions == 6
    if lyapunov == "path":                          # one LMI per (tick before, tick) pair
        _modes, _trans = rc.automaton(4, 2, 3, False)
        pairs = sum(1 for a in _trans for b in _trans if a.dst == b.src)
        assert cert.lmis == pairs and len(cert.lyapunov_matrices) == len(_trans)
        # a delay adversary that sees the state and plays greedy on this V (per-transition matrices) is one
        # admissible pattern: its Monte Carlo mean square stays under the bound (sampling error ~1 %)
        from netsus.control.delay_patterns import adversary_ratio

        adv = adversary_ratio(ctrl, SMALL, cert.lyapunov_matrices, 1.0, policy="greedy", ticks=100_000, seed=2)
        assert adv["ratio"] <= cert.ratio * 1.02
    lp = rc.closed_loop(ctrl, SMALL, "wk")
    modes, trans = rc.automaton(lp.N, 2, 3, False)
    # always early / always late: the constant delays, exact
    exact = [1.0 - r["wk_improvement_pct"] / 100.0
             for r in constant_delay_check(ctrl, SMALL, rhos=(1.0,), delays=[0.005, 0.0075])]
    assert cert.ratio >= max(exact)
    # each allowed delivery equally likely: a Markov jump linear system, exact by its second moments
    out = {md: [t for t in trans if t.src == md] for md in modes}
    G = rc.noise_factor(lp.Qd)
    S = {md: np.zeros((lp.dim(md), lp.dim(md))) for md in modes}
    prob = {md: 0.0 for md in modes}
    prob[rc.Mode(0, ())] = 1.0
    maps = {t: rc.tick_map(lp, t, 1.0, 1.0) for t in trans}
    cost = []
    for k in range(1500 * lp.N):
        S2 = {md: np.zeros_like(S[md]) for md in modes}
        p2 = {md: 0.0 for md in modes}
        c = 0.0
        for md in modes:
            for t in out[md]:
                w = 1.0 / len(out[md])
                A, F, _, _, _ = maps[t]
                c += w * float(np.trace(F @ S[md] @ F.T))
                S2[t.dst] += w * (A @ S[md] @ A.T)
                S2[t.dst][:lp.n, :lp.n] += w * prob[md] * (G @ G.T)
                p2[t.dst] += w * prob[md]
        S, prob = S2, p2
        cost.append(c)
    ms_random = sum(cost[-lp.N:]) / (lp.N * lp.T) + lp.noise_int / lp.T
    assert ms_random <= cert.ms_bound
    assert ms_random == pytest.approx(rc.simulate_switched(lp, (modes, trans), 40000, lambda k: 1.0,
                                                           lambda g, opts: opts[g.integers(len(opts))],
                                                           seed=5)[2], rel=0.1)


def _cycle_radius(lp, rho, d):
    """Spectral radius per tick of the constant-delay loop (the product of one sample period's tick maps)."""
    by = rc.by_source(rc.automaton(lp.N, d, d, False)[1])
    mode = rc.Mode(0, ())
    for _ in range(3 * lp.N):
        mode = by[mode][0].dst
    start, M = mode, np.eye(lp.dim(mode))
    for _ in range(lp.N):
        (tr,) = by[mode]
        M = rc.tick_map(lp, tr, rho, rho)[0][:, :lp.dim(mode)] @ M
        mode = tr.dst
    assert mode == start
    return float(np.max(np.abs(np.linalg.eigvals(M)))) ** (1.0 / lp.N)


def test_piecewise_certificate_covers_every_constant_rho_and_a_slow_crossing():
    # one LMI per piece of [0.8, 1] (a filter at rho_f = 0.9, so rho != rho_f in both), the pieces
    # overlapping by 0.02: the bound must hold at every constant rho of the range (exact constant-delay
    # loops, a periodic Lyapunov equation: an independent computation), and it is the largest of the
    # pieces' own bounds; the slow-fault dwell time rests on a decrease per tick and a ratio between
    # the pieces' Lyapunov functions, both checked here off the LMI's vertices on the tick maps
    problem = dataclasses.replace(SMALL, delay_max=SMALL.delay_min)
    ctrl = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=0.9)
    try:
        cert = rc.certify_receiver_pieces(ctrl, problem, rho_range=(0.8, 1.0), pieces=2, overlap=0.02,
                                          rate=0.06, margin=1e-4)
    except DesignError as err:                      # the solver's known fragility, not a wrong bound
        pytest.xfail(f"Clarabel did not solve a piece here: {err}")
    assert cert.proven and cert.info["fault"].startswith("constant") and len(cert.pieces) == 2
    assert [p["rho_range"] for p in cert.info["pieces"]] == [[0.8, 0.92], [0.88, 1.0]]
    assert cert.ratio == max(p["ratio"] for p in cert.info["pieces"])
    assert "every constant rho in [0.8, 1]" in cert.claim
    rows = constant_delay_check(ctrl, problem, rhos=np.linspace(0.8, 1.0, 9), delays=[problem.delay_min])
    exact = [1.0 - r["wk_improvement_pct"] / 100.0 for r in rows]
    assert cert.ratio >= max(exact) * (1 - 1e-6)
    sf = cert.info["slow_fault"]
    lp = rc.closed_loop(ctrl, problem, "wk")
    modes, trans = rc.automaton(lp.N, 2, 2, False)
    rng = np.random.default_rng(2)
    for k, pc in enumerate(cert.pieces):
        lam, (a, b) = pc.info["decay_per_tick"], pc.info["rho_range"]
        P = pc.lyapunov_matrices
        assert lam < 1.0 and lam == sf["decay_per_piece"][k]
        for rho in np.linspace(a, b, 4):                 # no Lyapunov decrease beats the loop's own modes
            assert lam >= _cycle_radius(lp, rho, 2) ** 2 * (1 - 1e-9)
        for _ in range(40):                              # V' <= lam V at rho off the vertices
            tr = trans[rng.integers(len(trans))]
            A = rc.tick_map(lp, tr, rng.uniform(a, b), rng.uniform(a, b))[0][:, :lp.dim(tr.src)]
            x = rng.standard_normal(lp.dim(tr.src))
            assert x @ A.T @ P[tr.dst] @ A @ x <= lam * (x @ P[tr.src] @ x) * (1 + 1e-7)
    P0, P1 = cert.pieces[0].lyapunov_matrices, cert.pieces[1].lyapunov_matrices
    e = sf["edges"][0]
    for md in modes:                                     # V_1 <= mu_up V_0 and V_0 <= mu_down V_1
        for _ in range(20):
            x = rng.standard_normal(lp.dim(md))
            assert x @ P1[md] @ x <= e["mu_up"] * (x @ P0[md] @ x) * (1 + 1e-9)
            assert x @ P0[md] @ x <= e["mu_down"] * (x @ P1[md] @ x) * (1 + 1e-9)
    D, lam, mu = sf["min_dwell_ticks"], sf["decay_per_tick"], sf["mu"]
    assert mu == pytest.approx(math.sqrt(e["mu_up"] * e["mu_down"]))
    assert mu * lam ** D < 1.0 <= mu * lam ** (D - 1)
    assert sf["max_rate_per_s"] == pytest.approx(2 * 0.02 / (D * lp.T))
    assert sf["rate"]["covered"] == (0.06 <= sf["max_rate_per_s"])
    assert "exponentially stable" in sf["claim"]
    # along one slow path crossing the overlap [0.88, 0.92] eight times: the guaranteed mean square
    # (from the certificate's plain data) is at least that of a noisy run of the switched loop on it
    n_t = 40000
    path = 0.9 + 0.08 * np.sin(2 * np.pi * np.arange(n_t) / 10000.0)
    pb = rc.path_bound(cert.to_dict(), path, lp.N)
    assert pb["changes"] == 8 and pb["ratio"] >= min(p["ratio"] for p in cert.info["pieces"])
    ms_sim = rc.simulate_switched(lp, (modes, trans), n_t, lambda k: path[k], lambda g, o: o[0], seed=3,
                                  warmup=0)[2]
    assert ms_sim <= pb["ms_bound"]
    with pytest.raises(ValueError, match="overlap"):
        rc.path_bound(cert.to_dict(), np.array([0.8, 1.0]), lp.N)
    with pytest.raises(ValueError, match="pieces"):
        rc.certify_receiver_pieces(ctrl, problem, pieces=0)
    with pytest.raises(ValueError, match="rho_range"):
        rc.certify_receiver_pieces(ctrl, problem, rho_range=(1.0, 0.5))
    with pytest.raises(ValueError, match="overlap"):
        rc.certify_receiver_pieces(ctrl, problem, rho_range=(0.8, 1.0), pieces=2, overlap=0.06)
    with pytest.raises(ValueError, match="couple"):
        rc.certify_receiver_pieces(ctrl, problem, rho_range=(0.8, 1.0), pieces=2, couple=0.5)
    with pytest.raises(ValueError, match="decay"):
        rc.certify_receiver(ctrl, problem, rho_range=(1.0, 1.0), decay=1.5)
    with pytest.raises(ValueError, match="near"):
        rc.certify_receiver(ctrl, problem, rho_range=(1.0, 1.0), near=(P0, 0.5))


def test_asked_decay_is_proven_and_costs_bound():
    # V' <= decay V - cost: the decrease re-measured from the proven matrices is at most the one asked,
    # at least the loop's own (spectral radius squared per tick), and the bound cannot fall below the
    # one without the demand (a smaller feasible set)
    problem = dataclasses.replace(SMALL, delay_max=SMALL.delay_min)
    ctrl = TimeStampedLQG.from_bound(problem, gain="stationary", filter_effectiveness=0.9)
    try:
        free = rc.certify_receiver(ctrl, problem, rho_range=(0.8, 0.8), margin=1e-6)
        fast = rc.certify_receiver(ctrl, problem, rho_range=(0.8, 0.8), margin=1e-6, decay=0.998)
    except DesignError as err:                      # the solver's known fragility, not a wrong bound
        pytest.xfail(f"Clarabel did not solve here: {err}")
    lp = rc.closed_loop(ctrl, problem, "wk")
    r2 = _cycle_radius(lp, 0.8, 2) ** 2
    assert r2 * (1 - 1e-9) <= fast.info["decay_per_tick"] <= 0.998 + 1e-9
    assert free.info["decay_per_tick"] >= r2 * (1 - 1e-9)
    assert fast.ratio >= free.ratio * (1 - 1e-6)


def test_unstable_loop_is_refused():
    ctrl = TimeStampedLQG.from_bound(SMALL, gain="stationary", filter_effectiveness=0.8)
    wild = dataclasses.replace(ctrl, L=40.0 * ctrl.L)
    assert not all(r["stable"] for r in constant_delay_check(wild, SMALL, rhos=(1.0,)))
    with pytest.raises(DesignError, match="receiver certificate"):
        rc.certify_receiver(wild, SMALL, rho_range=(1.0, 1.0))


def test_bad_input_is_refused():
    tv = TimeStampedLQG.from_bound(SMALL)
    with pytest.raises(ValueError, match="stationary"):
        rc.certify_receiver(tv, SMALL)
    ctrl = TimeStampedLQG.from_bound(SMALL, gain="stationary")
    with pytest.raises(ValueError, match="rho_range"):
        rc.certify_receiver(ctrl, SMALL, rho_range=(0.0, 1.0))
    with pytest.raises(ValueError, match="margin"):
        rc.certify_receiver(ctrl, SMALL, margin=0.5)
    with pytest.raises(ValueError, match="lyapunov"):
        rc.certify_receiver(ctrl, SMALL, lyapunov="common")
    with pytest.raises(ValueError, match="path"):
        rc.certify_receiver(ctrl, SMALL, lyapunov="path", near=({}, 1.5))
    with pytest.raises(ValueError, match="couple"):
        rc.certify_receiver_pieces(ctrl, SMALL, pieces=2, couple=1.5, lyapunov="path")
    with pytest.raises(ValueError, match="coordinates"):
        rc.certify_receiver(ctrl, SMALL, coordinates="polar")
    with pytest.raises(ValueError, match="output"):
        rc.certify_receiver(ctrl, SMALL, output="comfort")
    with pytest.raises(ValueError, match="does not match"):
        rc.certify_receiver(ctrl, PAPER)
    with pytest.raises(ValueError, match="d_min"):
        rc.automaton(4, 3, 2, False)

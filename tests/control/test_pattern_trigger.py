"""The every-delay-pattern certificate behind the integral and the dynamic trigger, and for a constant rho
(``netsus.control.receiver_certificate.certify_receiver`` with ``trigger = "integral" | "dynamic"`` and
``rho_model = "constant"``).

* the proofs nest: integral <= dynamic (the dynamic proof admits every sequence the integral one does, and
  asks more of the same multiplier);
* each bound holds, in a brute-force run of the switched model (itself checked against the receiver in
  ``tests/control/test_receiver_certificate.py``) with random FIFO deliveries, for the trigger it names,
  written here from its rule, not from the proof: the paper's integral trigger, the dynamic trigger and two
  adversaries that spend exactly the summed sector, hoarding the credit of several samples into one error
  (outside the relative trigger's pointwise sector) or, for the dynamic proof, the credit of sent samples;
* for a constant rho: the (rho, rho^2) map is the tick map on the arc, the triangle holds the arc, and the
  triangle's bound lies between the exact constant-delay mean squares at constant rho's of the piece (a
  periodic Lyapunov equation, ``constant_delay_check``) and the box's bound (every rho path);
* with Lyapunov matrices moving with a constant rho (``rho_lyapunov = "quadratic"``): the piece's bound is above
  the exact periodic mean squares at constant rho's inside it (sending every sample is admissible) and above
  the brute-force switched loop behind the dynamic trigger at three rho's of the piece;
* bad input is refused.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from netsus.control import load_controller
from netsus.control import receiver_certificate as rc
from netsus.design import load_problem
from netsus.design.sound_receiver import bound_problem

EPS = 0.1
GRID = 5      # the values of rho the moving-Lyapunov solve is asked at


def shipped_fast_receiver(delay_max: float):
    """The shipped fast receiver (designed for delays in [2, 10] ms) and its bound problem with the delays cut to
    [2 ms, ``delay_max``]: ``(ctrl, problem)``."""
    ctrl = load_controller("examples/sound/fast_receiver_design.json")
    bp = bound_problem(load_problem("examples/sound/fast_problem_receiver.toml"))
    return ctrl, dataclasses.replace(bp, delay_max=delay_max)


@pytest.fixture(scope="module")
def fast():
    """The shipped fast receiver (designed for delays in [2, 10] ms), proven here for delays in [2, 5] ms: one
    or two controller ticks of 2.5 ms, so the FIFO patterns still vary (a delay of 1 or 2 ticks, samples
    overtaking none), at a seventh of the cost of the full range (about 13 s a proof instead of 85 s). The full
    range is what ``examples/bound/pattern_certificate.py`` proves (docs/design-sound-receiver.md)."""
    return shipped_fast_receiver(0.005)


@pytest.fixture(scope="module")
def proofs(fast):
    ctrl, bp = fast
    return {kind: rc.certify_receiver(ctrl, bp, rho_range=(1.0, 1.0), lyapunov="mode", epsilon=EPS, trigger=kind)
            for kind in ("integral", "dynamic")}


def run_switched(lp, d_min, d_max, decide, ticks=100_000, warmup=4_000, seed=0, rho=1.0):
    """Mean square of the cost output of the switched loop at a constant ``rho``: random FIFO deliveries, the
    sent / unsent choice and the error of each unsent sample from ``decide(l, y, state)`` -> ``(sent, e)``."""
    modes, trans = rc.automaton(lp.N, d_min, d_max, silence=True)
    by_src = rc.by_source(trans)
    rng = np.random.default_rng(seed)
    Gv = rc.noise_factor(lp.Qd)
    maps = {}
    mode, xi, cost, unsent, state = rc.Mode(0, ()), np.zeros(2 * lp.n), 0.0, 0, {}
    for n in range(ticks):
        opts = by_src[mode]
        e = None
        if mode.phase == 0:
            y_row = rc.tick_map(lp, opts[0], rho, rho)[2] if opts[0] not in maps else maps[opts[0]][2]
            y = float(y_row[0, :xi.size] @ xi)
            sent, e = decide(n // lp.N, y, state)
            unsent += not sent
            opts = [t for t in opts if t.new is (not sent)]
        tr = opts[rng.integers(len(opts))]
        if tr not in maps:
            maps[tr] = rc.tick_map(lp, tr, rho, rho)
        A, F, _y, extra, _u = maps[tr]
        assert "noise" not in extra                      # the fast problem's accelerometer is noise-free
        z = np.concatenate([xi, [e]]) if "e" in extra else xi
        if n >= warmup:
            cost += float(np.sum((F @ z) ** 2))
        xi = A @ z
        xi[:lp.n] += Gv @ rng.standard_normal(lp.n)
        mode = tr.dst
    ms = cost / ((ticks - warmup) * lp.T) + lp.noise_int / lp.T
    return ms, unsent / (ticks // lp.N)


def integral_trigger(l, y, s):
    """The paper's integral trigger (window since the last sent sample, samples on the right): not sent while
    sum e^2 <= eps^2 sum y^2 over the run, this sample included; y_ref the last sent value."""
    if "ref" not in s:
        s.update(ref=y, se=0.0, sy=0.0)
        return True, 0.0
    e = s["ref"] - y
    if s["se"] + e * e <= EPS ** 2 * (s["sy"] + y * y):
        s["se"] += e * e
        s["sy"] += y * y
        return False, e
    s.update(ref=y, se=0.0, sy=0.0)
    return True, 0.0


def dynamic_trigger(l, y, s, h=0.005, lam=0.9, theta=10.0):
    """The dynamic trigger: v' = max(0, lam v + s_l), s_l = h (eps^2 y^2 - e^2), not sent while v + theta s_l >= 0."""
    if "ref" not in s:
        s.update(ref=y, v=0.0)
        return True, 0.0
    e = s["ref"] - y
    sl = h * (EPS ** 2 * y * y - e * e)
    sent = s["v"] + theta * sl < 0
    if sent:
        s["ref"], e, sl = y, 0.0, h * EPS ** 2 * y * y
    s["v"] = max(0.0, lam * s["v"] + sl)
    return sent, e


def hoarding(l, y, s, every=4):
    """Never sends; each error 0 for every - 1 samples, then one that spends the run's whole credit
    eps^2 sum y^2 (outside the pointwise sector: e^2 > eps^2 y^2)."""
    s["c"] = s.get("c", 0.0) + EPS ** 2 * y * y
    if l % every:
        return False, 0.0
    e, s["c"] = math.copysign(math.sqrt(s["c"]), y), 0.0
    return False, e


def spending_sent_credit(l, y, s, every=3):
    """Sends every ``every``-th sample (its credit eps^2 y^2 kept, e = 0) and spends all the credit on the
    next unsent one: admissible for the dynamic proof's sum over every horizon, not for the integral one's."""
    s["c"] = s.get("c", 0.0) + EPS ** 2 * y * y
    if l % every == 0:
        return True, 0.0
    e, s["c"] = -math.copysign(math.sqrt(s["c"]), y), 0.0
    return False, e


def test_the_proofs_nest(proofs):
    p = proofs
    assert all(c.proven for c in p.values())
    assert p["integral"].ratio <= p["dynamic"].ratio * (1 + 1e-4)
    assert p["integral"].info["trigger"] == {"kind": "integral", "epsilon": EPS}
    assert "integral trigger" in p["integral"].claim and "dynamic trigger" not in p["integral"].claim
    assert "dynamic trigger" in p["dynamic"].claim and "square-summable" in p["dynamic"].claim


@pytest.mark.parametrize("decide, kind", [(integral_trigger, "integral"), (hoarding, "integral"),
                                          (dynamic_trigger, "dynamic"), (spending_sent_credit, "dynamic")])
def test_bound_holds_for_the_trigger_it_names(fast, proofs, decide, kind):
    ctrl, bp = fast
    lp = rc.closed_loop(ctrl, bp)
    d_min, d_max = bp.delay_ticks(bp.delay_min), bp.delay_ticks(bp.delay_max)
    ms, unsent = run_switched(lp, d_min, d_max, decide, seed=7)
    assert unsent > 0.05                                 # the trigger does leave samples unsent
    assert ms <= proofs[kind].ms_bound


def test_rho_sigma_map_is_the_tick_map_on_the_arc(fast):
    ctrl, bp = fast
    lp = rc.closed_loop(ctrl, bp)
    _modes, trans = rc.automaton(lp.N, 1, 4, True)
    for tr in trans[::3]:
        for r in (0.2, 0.63, 1.0):
            a, b = rc.tick_map(lp, tr, r, r), rc.tick_map_rho_sigma(lp, tr, r, r * r)
            for i in (0, 1, 2, 4):
                assert np.allclose(a[i], b[i], rtol=1e-12, atol=1e-12 * max(1.0, np.abs(a[i]).max()))


@pytest.mark.parametrize("lo, hi", [(0.2, 0.25), (0.5, 1.0), (0.98, 1.0)])
def test_triangle_holds_the_arc(lo, hi):
    V = np.array(rc.constant_rho_vertices(lo, hi))
    for r in np.linspace(lo, hi, 41):
        w = np.linalg.solve(np.vstack([V.T, np.ones(3)]), [r, r * r, 1.0])    # barycentric weights
        assert w.min() >= -1e-12
    assert rc.constant_rho_vertices(0.4, 0.4) == [(0.4, 0.4 * 0.4)]


def test_constant_rho_bound_between_the_exact_figures_and_the_path_bound(fast):
    from netsus.control.timestamped import constant_delay_check

    ctrl, bp = fast
    kw = dict(rho_range=(0.98, 1.0), lyapunov="phase", epsilon=0.0)
    const = rc.certify_receiver(ctrl, bp, rho_model="constant", **kw)
    path = rc.certify_receiver(ctrl, bp, rho_model="path", **kw)
    assert "every constant rho in [0.98, 1]" in const.claim and "rho path" in path.claim
    assert const.ratio <= path.ratio * (1 + 1e-4)
    exact = [1.0 - r["wk_improvement_pct"] / 100.0
             for r in constant_delay_check(ctrl, bp, rhos=(0.98, 0.99, 1.0))]
    assert max(exact) <= const.ratio


def test_bad_input(fast):
    ctrl, bp = fast
    with pytest.raises(ValueError, match="rho_model"):
        rc.certify_receiver(ctrl, bp, rho_range=(1.0, 1.0), rho_model="slow")
    with pytest.raises(ValueError, match="rho_model"):
        rc.certify_receiver_pieces(ctrl, bp, rho_range=(0.9, 1.0), pieces=2, overlap=0.01, epsilon=0.0,
                                   rho_model="constant")
    with pytest.raises(ValueError, match="trigger"):
        rc.certify_receiver(ctrl, bp, rho_range=(1.0, 1.0), trigger="windowed")
    with pytest.raises(ValueError, match="epsilon"):
        rc.certify_receiver(ctrl, bp, rho_range=(1.0, 1.0), epsilon=1.5)
    with pytest.raises(ValueError, match="decay"):
        rc.certify_receiver(ctrl, bp, rho_range=(1.0, 1.0), epsilon=EPS, trigger="integral", decay=0.99)
    with pytest.raises(ValueError, match="silence rule"):
        rc.certify_receiver(dataclasses.replace(ctrl, silence=None, K_silence=None), bp, epsilon=EPS)


@pytest.fixture(scope="module")
def moving(fast):
    """The piece rho in [0.2, 0.3] behind the dynamic trigger with Lyapunov matrices moving with rho
    (``rho_lyapunov = "quadratic"``), at a constant delay of one tick (2-2.5 ms: the trigger's sequences still
    vary; about 80 s, where [2, 5] ms takes 200 s)."""
    ctrl, bp = fast
    one = dataclasses.replace(bp, delay_max=0.0025)
    return one, rc.certify_receiver(ctrl, one, rho_range=(0.2, 0.3), rho_model="constant", rho_lyapunov="quadratic",
                                    rho_grid=GRID, lyapunov="mode", epsilon=EPS, trigger="dynamic")


def test_moving_lyapunov_bound_is_above_the_exact_periodic_figures(fast, moving):
    from netsus.control.timestamped import constant_delay_check

    ctrl, _bp = fast
    one, piece = moving
    assert piece.proven and piece.info["rho_lyapunov"] == "quadratic" and len(piece.info["rho_grid"]) == GRID
    assert "every constant rho in [0.2, 0.3]" in piece.claim and "dynamic trigger" in piece.claim
    # sending every sample is one of the sequences the trigger admits: its exact mean square is below the bound
    exact = [1.0 - r["wk_improvement_pct"] / 100.0 for r in constant_delay_check(ctrl, one, rhos=(0.2, 0.23, 0.3))]
    assert max(exact) <= piece.ratio


@pytest.mark.parametrize("rho", [0.2, 0.26, 0.3])
def test_moving_lyapunov_bound_holds_in_the_switched_loop(fast, moving, rho):
    ctrl, _bp = fast
    one, piece = moving
    lp = rc.closed_loop(ctrl, one)
    d = one.delay_ticks(one.delay_max)
    ms, unsent = run_switched(lp, d, d, dynamic_trigger, seed=3, rho=rho, ticks=60_000)
    assert unsent > 0.05
    assert ms <= piece.ms_bound


def test_moving_lyapunov_bad_input(fast):
    ctrl, bp = fast
    with pytest.raises(ValueError, match="rho_lyapunov"):
        rc.certify_receiver(ctrl, bp, rho_range=(0.2, 0.3), rho_lyapunov="affine")
    with pytest.raises(ValueError, match="rho_model = 'constant'"):
        rc.certify_receiver(ctrl, bp, rho_range=(0.2, 0.3), rho_lyapunov="quadratic", rho_model="path")
    with pytest.raises(ValueError, match="rho_grid"):
        rc.certify_receiver(ctrl, bp, rho_range=(0.2, 0.3), rho_lyapunov="quadratic", rho_model="constant",
                            rho_grid=2)

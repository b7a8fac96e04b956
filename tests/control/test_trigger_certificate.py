"""The receiver's certificate behind an event trigger, i.i.d. uniform delays
(``netsus.control.trigger_certificate``).

* sending every sample, its bound is the exact mean square of the Markov jump system
  (``random_delay.receiver_mean_squares``, the moment recursion) from above;
* behind the paper's integral trigger and the relative trigger it bounds what the quarter-car simulator gives
  with those triggers and random delays, above the periodic bound (``tests/design/test_sound_receiver.py``,
  through ``[sound] trigger_proof``);
* the integral quadratic constraint the integral proof rests on holds for the production trigger: in a
  simulation every run of unsent samples of ``IntegralTrigger(epsilon)`` keeps ``sum (e^2 - eps^2 y^2) <= 0``
  on every prefix, for ``eps = epsilon`` and any larger ``eps`` (so a proof at ``eps`` covers every smaller
  trigger epsilon), and not for a smaller one;
* the dynamic trigger's IQC (every horizon's sum, sent samples included, when ``theta >= 1``, any ``lam``)
  holds for the production trigger in a simulation and against an adversarial error that spends all the
  trigger allows (a brute-force search, independent of the derivation), a run of unsent samples alone does not
  keep its sector, and with ``theta < 1`` the horizon's sum goes positive at its epsilon and stays <= 0 at
  ``epsilon / sqrt(theta)``; the dynamic proof's bound lies above the exact
  every-sample-sent figure and above the simulated loop behind the dynamic trigger; ``proof_covers`` maps each
  trigger to the proofs that cover it;
* the SDP assembled straight for Clarabel and the same SDP through cvxpy give the same bound;
* bad input is refused.
(The chain it is built on is checked against the receiver's own processing in
``tests/network/test_fifo_chain.py``.)
"""
from __future__ import annotations

import numpy as np
import pytest

from netsus.control import load_controller
from netsus.control.random_certificate import certify_receiver_random_pieces
from netsus.control.random_delay import receiver_mean_squares
from netsus.control.trigger_certificate import certify_receiver_trigger, dynamic_proof_epsilon, proof_covers
from netsus.design import load_problem
from netsus.design.sound_receiver import bound_problem


@pytest.fixture(scope="module")
def fast():
    ctrl = load_controller("examples/sound/fast_receiver_design.json")
    p = load_problem("examples/sound/fast_problem_receiver.toml")
    return ctrl, bound_problem(p), p


@pytest.fixture(scope="module")
def periodic(fast):
    ctrl, bp, _p = fast
    return certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), sent_only=True)


def test_every_sample_sent_is_the_exact_mean_square(fast, periodic):
    ctrl, bp, _p = fast
    exact = receiver_mean_squares(ctrl, bp, 1.0, ("wk",))["ratio"]["wk"]
    assert periodic.proven and periodic.info["trigger"] is None
    assert exact <= periodic.ratio <= exact * (1 + 2e-4)


def test_bad_input(fast):
    ctrl, bp, _p = fast
    with pytest.raises(ValueError, match="epsilon"):
        certify_receiver_trigger(ctrl, bp, epsilon=1.5, rho_range=(1.0, 1.0))
    with pytest.raises(ValueError, match="trigger ="):
        certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), trigger="windowed")
    with pytest.raises(ValueError, match="rho_range"):
        certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 0.5))
    from dataclasses import replace

    with pytest.raises(ValueError, match="silence"):
        certify_receiver_trigger(replace(ctrl, silence=None, K_silence=None), bp, epsilon=0.3, rho_range=(1.0, 1.0))
    with pytest.raises(ValueError, match="trigger = "):
        certify_receiver_random_pieces(ctrl, bp, rho_range=(0.9, 1.0), pieces=1, trigger={"kind": "relative"})


def _worst_run_prefix(packets, eps):
    """The largest ``sum (e^2 - eps^2 y^2)`` over every prefix of every run of unsent samples, with
    ``e = y_ref - y`` and ``y_ref`` the last sent sample (the simulator's packet table)."""
    y, sent = packets["y"].to_numpy(), packets["sent"].to_numpy()
    worst, acc, ref = -np.inf, 0.0, None
    for yl, s in zip(y, sent):
        if s:
            acc, ref = 0.0, yl
            continue
        acc += (ref - yl) ** 2 - eps ** 2 * yl ** 2
        worst = max(worst, acc)
    return worst


def test_integral_trigger_keeps_the_proofs_constraint():
    from netsus.network import IntegralTrigger, Network, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate
    from netsus.vehicle import quarter_car

    road = ISO8608Road("B", speed=20.0, duration=30.0, seed=3)
    net = Network(sample_period=0.005, delay=UniformDelay(0.002, 0.010), seed=3)
    r = simulate(quarter_car(), road, 30.0, network=net, trigger=IntegralTrigger(epsilon=0.1, max_interval=1.0))
    pk = r.packets
    assert 0.5 < pk["sent"].mean() < 0.95                  # the trigger does hold samples back
    scale = float(np.mean(pk["y"].to_numpy() ** 2))
    assert _worst_run_prefix(pk, 0.1) <= 1e-12 * scale      # its own epsilon: the IQC of the integral proof
    assert _worst_run_prefix(pk, 0.316) <= 1e-12 * scale    # a larger one: a proof at 0.316 covers epsilon 0.1
    assert _worst_run_prefix(pk, 0.05) > 0                  # a smaller one is not kept (the check has teeth)


def _worst_horizon_prefix(packets, eps):
    """The largest ``sum (e^2 - eps^2 y^2)`` over every prefix of the whole run, sent samples included with
    ``e = 0`` (the dynamic trigger's IQC)."""
    y, sent = packets["y"].to_numpy(), packets["sent"].to_numpy()
    worst, acc, ref = -np.inf, 0.0, None
    for yl, s in zip(y, sent):
        if s:
            ref = yl
        acc += (0.0 if s else (ref - yl) ** 2) - eps ** 2 * yl ** 2
        worst = max(worst, acc)
    return worst


def test_dynamic_trigger_keeps_its_proofs_constraint():
    """The derivation of the module docstring, on the production trigger: with ``theta >= 1`` the sum over every
    horizon stays <= 0 (at its epsilon and any larger one), with ``lam * theta >= 1`` (the clip never acts at an
    unsent sample) and below it (the clip acts: (0.9, 1), (0.5, 1.5), (0, 1)), while single runs of unsent
    samples leave their sector (so the integral proof does not cover it); with ``theta < 1`` the clip lets the
    horizon's sum go positive, and at ``epsilon / sqrt(theta)`` it stays <= 0."""
    from netsus.network import DynamicTrigger, Network, RelativeTrigger, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate
    from netsus.vehicle import quarter_car

    road = ISO8608Road("B", speed=20.0, duration=30.0, seed=3)

    def run(trig):
        net = Network(sample_period=0.005, delay=UniformDelay(0.002, 0.010), seed=3)
        return simulate(quarter_car(), road, 30.0, network=net, trigger=trig)

    relative = run(RelativeTrigger(epsilon=0.316)).transmission_rate
    for lam, theta in ((0.9, 10.0), (0.99, 1.02), (0.9, 1.0), (0.5, 1.5), (0.0, 1.0)):
        r = run(DynamicTrigger(epsilon=0.316, lam=lam, theta=theta))
        pk = r.packets
        scale = float(np.mean(pk["y"].to_numpy() ** 2))
        assert r.transmission_rate < relative                      # the internal variable holds samples back
        assert _worst_horizon_prefix(pk, 0.316) <= 1e-12 * scale   # the IQC of the dynamic proof
        assert _worst_horizon_prefix(pk, 0.5) <= 1e-12 * scale     # and of any proof at a larger epsilon
        assert _worst_run_prefix(pk, 0.316) > 0.1 * scale          # not the integral proof's: runs leave the sector
    slow = DynamicTrigger(epsilon=0.316, lam=0.9, theta=0.5)
    clipped = run(slow).packets
    scale = float(np.mean(clipped["y"].to_numpy() ** 2))
    assert _worst_horizon_prefix(clipped, 0.316) > 0               # theta < 1: not covered at its epsilon
    assert _worst_horizon_prefix(clipped, dynamic_proof_epsilon(slow)) <= 1e-12 * scale   # at eps / sqrt(theta)


def _adversary_worst_sum(lam, theta, steps=400, seed=0, eps=0.5, h=0.005, eps_sum=None, p_sent=0.2):
    """The largest ``sum (e^2 - eps^2 y^2)`` over every prefix when an adversary drives the dynamic trigger's
    rule (``v_(l+1) = max(0, lam v_l + s_l)``, unsent while ``v_l + theta s_l >= 0``, ``s_l = h (eps^2 y_l^2 -
    e_l^2)``, ``e_l = 0`` when sent): random ``y_l`` and, at each sample, the largest error the rule leaves
    unsent (``e^2 = eps^2 y^2 + v / (theta h)``) or, at random, a sent sample. Written from the trigger's
    definition, not from the proof. ``eps_sum``: the epsilon of the sum (default ``eps``)."""
    eps_sum = eps if eps_sum is None else eps_sum
    rng = np.random.default_rng(seed)
    v, acc, worst = 0.0, 0.0, -np.inf
    for _ in range(steps):
        y = rng.normal()
        if rng.random() < p_sent:
            e2 = 0.0                                          # sent
        else:
            e2 = eps ** 2 * y * y + v / (theta * h)           # the largest unsent error
            assert v + theta * h * (eps ** 2 * y * y - e2) >= -1e-12
        s = h * (eps ** 2 * y * y - e2)
        v = max(0.0, lam * v + s)
        acc += e2 - eps_sum ** 2 * y * y
        worst = max(worst, acc)
    return worst


def test_dynamic_trigger_constraint_against_an_adversary():
    """Brute force over the trigger's own rule: with ``theta >= 1`` no error sequence the rule admits makes the
    horizon's sum positive, for ``lam`` from 0 to 0.99; with ``theta < 1`` the adversary makes it positive at the
    trigger's epsilon, and not at ``dynamic_proof_epsilon`` (``epsilon / sqrt(theta)``)."""
    from netsus.network import DynamicTrigger

    for lam in (0.0, 0.3, 0.7, 0.9, 0.99):
        for theta in (1.0, 1.3, 3.0, 30.0):
            for seed in range(3):
                assert _adversary_worst_sum(lam, theta, seed=seed) <= 1e-9, (lam, theta, seed)
        for theta in (0.2, 0.5, 0.9):
            assert max(_adversary_worst_sum(lam, theta, seed=seed) for seed in range(3)) > 1e-3, (lam, theta)
            eff = dynamic_proof_epsilon(DynamicTrigger(epsilon=0.5, lam=lam, theta=theta))
            assert eff == pytest.approx(0.5 / theta ** 0.5)
            for seed in range(3):
                for p in (0.05, 0.2, 0.5):
                    assert _adversary_worst_sum(lam, theta, seed=seed, eps_sum=eff, p_sent=p) <= 1e-9, (lam, theta)


def test_dynamic_proof_bounds_the_exact_periodic_figure_and_the_simulation(short):
    """The dynamic proof covers every sample sent too, so its bound lies above the exact i.i.d. mean square with
    every sample sent (the moment recursion); the quarter-car simulator behind the dynamic trigger
    (lam theta = 9) stays under it. (On this receiver the relative, integral and dynamic proofs give 0.911562,
    0.911572 and 0.911597: docs/design-sound-receiver.md.)"""
    from netsus.control.timestamped import simulate_timestamped
    from netsus.network import DynamicTrigger, Network, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    ctrl, bp = short
    dynamic = certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), trigger="dynamic")
    assert dynamic.proven and dynamic.info["trigger"] == {"kind": "dynamic", "epsilon": 0.316}
    exact = receiver_mean_squares(ctrl, bp, 1.0, ("wk",))["ratio"]["wk"]
    assert exact <= dynamic.ratio < 1.0
    assert "mean-square stable" in dynamic.claim and "dynamic trigger" in dynamic.claim
    road = ISO8608Road("B", speed=20.0, duration=60.0, seed=11)
    trig = DynamicTrigger(epsilon=0.316, lam=0.9, theta=10.0)
    net = lambda: Network(bp.sample_period, UniformDelay(bp.delay_min, bp.delay_max), seed=4)  # noqa: E731
    veh = bp.vehicle()
    base = simulate(veh, road, 60.0, network=net(), trigger=trig).metrics(settle=2.0)["wk_rms_m_s2"]
    r = simulate_timestamped(ctrl, veh, road, 60.0, network=net(), trigger=trig, fault=1.0).result
    assert 0.3 < r.transmission_rate < 0.8
    assert r.metrics(settle=2.0)["wk_rms_m_s2"] / base <= dynamic.ratio * 1.01


def test_direct_assembly_and_cvxpy_give_the_same_proof(short):
    """The SDP assembled straight for Clarabel (the default) and the same SDP written in cvxpy: the same bound to
    the solver's accuracy, behind the relative trigger (a multiplier per unsent action) and with every sample
    sent; each re-checked in numpy. (The dynamic proof on the fast receiver: 0.9203175 and 0.9203169,
    ``bench/bench_direct_sdp.py --proof trigger``.)"""
    ctrl, bp = short
    for kw in ({"trigger": "relative"}, {"sent_only": True}):
        a = certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), **kw)
        b = certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), backend="cvxpy", **kw)
        assert a.proven and b.proven and a.ratio == pytest.approx(b.ratio, rel=2e-5)
    with pytest.raises(ValueError, match="backend = 'mosek'"):
        certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), backend="mosek")


def test_proof_covers():
    from netsus.network import DynamicTrigger, IntegralTrigger, PeriodicTrigger, RelativeTrigger

    rel, iet = RelativeTrigger(epsilon=0.3), IntegralTrigger(epsilon=0.3, max_interval=1.0)
    dyn, low = DynamicTrigger(epsilon=0.3, lam=0.9, theta=10.0), DynamicTrigger(epsilon=0.3, lam=0.9, theta=0.5)
    edge = DynamicTrigger(epsilon=0.3, lam=0.5, theta=1.0)          # lam * theta < 1, theta >= 1: covered
    table = {"relative": (True, False, False, False, False), "integral": (True, True, False, False, False),
             "dynamic": (True, True, True, False, True)}
    for kind, want in table.items():
        assert proof_covers(PeriodicTrigger(), kind, 0.3)[0]
        assert tuple(proof_covers(t, kind, 0.3)[0] for t in (rel, iet, dyn, low, edge)) == want, kind
    ok, why = proof_covers(low, "dynamic", 0.3)
    assert not ok and "theta = 0.5 < 1" in why and "0.424264" in why
    assert proof_covers(low, "dynamic", 0.43)[0] and not proof_covers(low, "integral", 0.43)[0]
    # the paper's eps^2 = 0.1 is epsilon 0.31623: a proof at 0.316 does not cover it
    ok, why = proof_covers(IntegralTrigger(epsilon=0.1 ** 0.5), "integral", 0.316)
    assert not ok and "above the proof's 0.316" in why
    assert proof_covers(IntegralTrigger(epsilon=0.1), "integral", 0.316)[0]          # a smaller epsilon is
    assert not proof_covers(IntegralTrigger(epsilon=0.1, window="sliding"), "dynamic", 0.316)[0]
    assert not proof_covers(IntegralTrigger(epsilon=0.1, rhs="held"), "integral", 0.316)[0]
    with pytest.raises(ValueError, match="kind = 'windowed'"):
        proof_covers(rel, "windowed", 0.3)
    with pytest.raises(ValueError, match="epsilon = 1.5"):
        proof_covers(rel, "integral", 1.5)
    with pytest.raises(ValueError, match="not a netsus.network trigger"):
        proof_covers("relative", "integral", 0.3)

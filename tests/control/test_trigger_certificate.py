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
from netsus.control.trigger_certificate import certify_receiver_trigger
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
        certify_receiver_trigger(ctrl, bp, rho_range=(1.0, 1.0), trigger="dynamic")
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

"""The receiver's certificate behind an event trigger, i.i.d. uniform delays
(``netsus.control.trigger_certificate``).

* sending every sample, its bound is the exact mean square of the Markov jump system
  (``random_delay.receiver_mean_squares``, the moment recursion) from above;
* behind the paper's integral trigger and the relative trigger it bounds what the quarter-car simulator gives
  with those triggers and random delays, above the periodic bound (``tests/design/test_sound_receiver.py``,
  through ``[sound] trigger_proof``);
* bad input is refused.
(The chain it is built on is checked against the receiver's own processing in
``tests/network/test_fifo_chain.py``.)
"""
from __future__ import annotations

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

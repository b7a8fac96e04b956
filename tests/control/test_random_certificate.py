"""The receiver's mean-square certificate under i.i.d. uniform delays (``netsus.control.random_certificate``).

* at a single effectiveness its optimum (both SDP assemblies) is the exact mean square of the Markov jump
  system (the dual of the stationary second-moment equation, ``random_delay.receiver_mean_squares``): from
  above and within the margin;
* over a piece of effectiveness it bounds the exact mean square at every constant rho in the piece, and along a
  rho path that moves inside it (the exact path recursion of ``random_delay``);
* bad input is refused.
"""
from __future__ import annotations

import math

import pytest

from netsus.control import load_controller
from netsus.control.random_certificate import certify_receiver_random, certify_receiver_random_pieces
from netsus.control.random_delay import receiver_mean_squares
from netsus.design import load_problem
from netsus.design.sound_receiver import bound_problem


@pytest.fixture(scope="module")
def fast():
    ctrl = load_controller("examples/sound/fast_receiver_design.json")
    return ctrl, bound_problem(load_problem("examples/sound/fast_problem_receiver.toml"))


def test_single_rho_bound_is_the_exact_mean_square(fast):
    """Both assemblies of the SDP (straight for Clarabel, the default, and through cvxpy)."""
    ctrl, bp = fast
    exact = receiver_mean_squares(ctrl, bp, 1.0, ("wk",))["ratio"]["wk"]
    for backend in ("direct", "cvxpy"):
        c = certify_receiver_random(ctrl, bp, "wk", rho_range=(1.0, 1.0), backend=backend)
        assert c.proven and c.info["delay_model"] == "iid_uniform"
        assert exact <= c.ratio <= exact * (1 + 2e-4)


def test_piece_bound_covers_constant_and_moving_rho(fast):
    ctrl, bp = fast
    c = certify_receiver_random_pieces(ctrl, bp, "wk", rho_range=(0.98, 1.0), pieces=1)
    assert c["proven"] and c["never_worse_than_passive"]
    for rho in (0.98, 0.99, 1.0):
        assert receiver_mean_squares(ctrl, bp, rho, ("wk",))["ratio"]["wk"] <= c["ratio"]
    path = receiver_mean_squares(ctrl, bp, lambda t: 0.99 + 0.01 * math.sin(2.0 * math.pi * t), ("wk",))
    assert path["ratio"]["wk"] <= c["ratio"]


def test_bad_input(fast):
    ctrl, bp = fast
    with pytest.raises(ValueError, match="rho_range"):
        certify_receiver_random(ctrl, bp, rho_range=(1.0, 0.5))
    with pytest.raises(ValueError, match="margin"):
        certify_receiver_random(ctrl, bp, margin=0.5)
    with pytest.raises(ValueError, match="backend = 'mosek'"):
        certify_receiver_random(ctrl, bp, backend="mosek")
    with pytest.raises(ValueError, match="pieces"):
        certify_receiver_random_pieces(ctrl, bp, pieces=0)

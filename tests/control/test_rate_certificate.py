"""The receiver's certificate for a moving effectiveness with a bounded rate, i.i.d. uniform delays
(``netsus.control.rate_certificate``), on a fast-network receiver for delays of 2-5 ms (a small chain):

* it bounds, from above, the exact long-run mean square of the Markov jump system (the moment recursion of
  ``random_delay.receiver_mean_squares``, an independent computation) at constant rho on and between the knots
  and along a moving path within its rate, a path that crosses the knot between its two cells;
* bad input is refused with the parameter named.
"""
from __future__ import annotations

import math

import pytest

from netsus.control.random_delay import receiver_mean_squares
from netsus.control.rate_certificate import certify_receiver_random_rate


@pytest.fixture(scope="module")
def proven(short):
    ctrl, bp = short
    return certify_receiver_random_rate(ctrl, bp, rho_range=(0.6, 0.7), cells=2, rate=1.0)


def test_rate_certificate_bounds_the_exact_mean_squares(short, proven):
    ctrl, bp = short
    assert proven["proven"] and proven["knots"] == [0.6, 0.65, 0.7] and proven["per_tick"] == pytest.approx(0.0025)
    assert proven["min_margin"] >= -proven["margin_proven"]
    assert "|d rho/dt| <= 1 1/s" in proven["claim"] and "mean-square exponentially stable" in proven["claim"]
    for rho in (0.6, 0.625, 0.65, 0.7):
        exact = receiver_mean_squares(ctrl, bp, rho, ("wk",))["ratio"]["wk"]
        assert exact <= proven["ratio"], rho
    # a path across the knot at 0.65, rate at most 0.05 * 2 = 0.1 1/s
    path = receiver_mean_squares(ctrl, bp, lambda t: 0.65 + 0.05 * math.sin(2.0 * t), ("wk",))["ratio"]["wk"]
    assert path <= proven["ratio"] < 1.0


def test_bad_input(short):
    ctrl, bp = short
    with pytest.raises(ValueError, match="rate = 30 1/s moves rho by 0.075 per tick"):
        certify_receiver_random_rate(ctrl, bp, rho_range=(0.6, 0.7), cells=2, rate=30.0)
    with pytest.raises(ValueError, match="cells = 0"):
        certify_receiver_random_rate(ctrl, bp, cells=0)
    with pytest.raises(ValueError, match="rho_range"):
        certify_receiver_random_rate(ctrl, bp, rho_range=(0.7, 0.6))
    with pytest.raises(ValueError, match="rate = -1"):
        certify_receiver_random_rate(ctrl, bp, rate=-1.0)
    with pytest.raises(ValueError, match="backend = 'mosek'"):
        certify_receiver_random_rate(ctrl, bp, backend="mosek")

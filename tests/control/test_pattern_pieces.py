"""Every-delay-pattern proofs over pieces of rho, halved where they fail (``netsus.control.pattern_pieces``).

On the shipped fast receiver behind the dynamic trigger at epsilon 0.1, with delays of one tick (2-2.5 ms, so
that a proof takes seconds; the trigger's sequences still vary):

* one set of Lyapunov matrices over rho in [0.2, 0.3] fails (the solver's point fails the re-check at both
  margins): with ``split = 0`` that is an error naming the piece; with ``split = 1`` its halves are proven;
* each half's bound lies above independent figures: the exact periodic mean square at constant rho's inside it
  (sending every sample is a sequence the trigger admits; ``constant_delay_check``, a periodic Lyapunov
  equation) and the brute-force switched loop behind the dynamic trigger (``test_pattern_trigger.run_switched``);
* ``target`` keeps a proven piece above it once the halvings are spent and says so; ``join_pieces`` accepts the
  result and gives the same bound; bad input is refused;
* Lyapunov matrices moving affinely with a constant rho (``rho_lyapunov = "linear"``) prove [0.9, 1] below one
  fixed set, and above the exact periodic figures and the brute-force loop.
"""
from __future__ import annotations

import pytest
from test_pattern_trigger import dynamic_trigger, run_switched, shipped_fast_receiver

from netsus.control import receiver_certificate as rc
from netsus.control.pattern_pieces import PATTERN_DELAY_MODEL, certify_pattern_pieces
from netsus.control.random_certificate import join_pieces
from netsus.control.timestamped import constant_delay_check
from netsus.design.errors import DesignError

TRIG = {"kind": "dynamic", "epsilon": 0.1}


@pytest.fixture(scope="module")
def one_tick():
    return shipped_fast_receiver(0.0025)


@pytest.fixture(scope="module")
def halved(one_tick):
    """[0.2, 0.3] with one halving allowed and a target (0.98) one half misses (about 30 s, in two processes)."""
    ctrl, bp = one_tick
    return certify_pattern_pieces(ctrl, bp, rho_range=(0.2, 0.3), pieces=1, split=1, target=0.98, trigger=TRIG,
                                  jobs=2)


def test_a_piece_that_fails_is_an_error_without_halvings(one_tick):
    ctrl, bp = one_tick
    with pytest.raises(DesignError, match=r"piece rho in \[0.2, 0.3\] after 0 halving\(s\) \(split = 0\)"):
        certify_pattern_pieces(ctrl, bp, rho_range=(0.2, 0.3), pieces=1, split=0, trigger=TRIG)


def test_halves_are_proven_and_cover_the_range(halved):
    r = halved
    assert r["proven"] and r["halved"] == 1 and r["delay_model"] == PATTERN_DELAY_MODEL and r["trigger"] == TRIG
    assert [p["rho_range"] for p in r["pieces"]] == [[0.2, 0.25], [0.25, 0.3]]
    assert all(p["halvings"] == 1 for p in r["pieces"])
    assert r["ratio"] == max(p["ratio"] for p in r["pieces"]) < 1.0 and r["never_worse_than_passive"]
    # the target: [0.2, 0.25] is above 0.98 (about 0.986) and the halvings are spent, so it is kept, and said
    assert (not r["target_met"]) == (r["ratio"] > 0.98)
    assert "every constant rho in [0.2, 0.3] (2 pieces)" in r["claim"] and "dynamic trigger" in r["claim"]
    joined = join_pieces([{**r, "receiver": "fast"}])
    assert joined["proven"] and joined["gaps"] == [] and joined["ratio"] == r["ratio"]


def test_each_half_is_above_the_exact_periodic_figures(one_tick, halved):
    ctrl, bp = one_tick
    for piece in halved["pieces"]:
        a, b = piece["rho_range"]
        exact = [1.0 - x["wk_improvement_pct"] / 100.0
                 for x in constant_delay_check(ctrl, bp, rhos=(a, 0.5 * (a + b), b))]
        assert max(exact) <= piece["ratio"], (piece["rho_range"], exact)


@pytest.mark.parametrize("rho", [0.2, 0.3])
def test_each_half_holds_in_the_switched_loop(one_tick, halved, rho):
    ctrl, bp = one_tick
    lp = rc.closed_loop(ctrl, bp)
    d = bp.delay_ticks(bp.delay_max)
    ms, unsent = run_switched(lp, d, d, dynamic_trigger, seed=5, rho=rho, ticks=60_000)
    piece = next(p for p in halved["pieces"] if p["rho_range"][0] <= rho <= p["rho_range"][1])
    assert unsent > 0.05
    assert ms <= piece["rms_bound"] ** 2


def test_bad_input(one_tick):
    ctrl, bp = one_tick
    for kw, match in ((dict(split=7), "split = 7"), (dict(split=-1), "split = -1"), (dict(pieces=0), "pieces = 0"),
                      (dict(jobs=1.5), "jobs = 1.5"), (dict(target=0.0), "target = 0.0"),
                      (dict(trigger={"kind": "windowed", "epsilon": 0.1}), "trigger = "),
                      (dict(trigger={"kind": "dynamic", "epsilon": 1.0}), "trigger = "),
                      (dict(rho_range=(0.3, 0.2)), "rho_range")):
        with pytest.raises(ValueError, match=match):
            certify_pattern_pieces(ctrl, bp, **{"rho_range": (0.2, 0.3), **kw})


@pytest.fixture(scope="module")
def linear_and_fixed(one_tick):
    """rho in [0.9, 1] with ``P(rho) = P0 + rho P1`` asked at three rho's (the re-check then finds a dip between
    them and adds it: one refinement round; about 45 s) and with one fixed set of matrices (8 s)."""
    ctrl, bp = one_tick
    kw = dict(rho_range=(0.9, 1.0), rho_model="constant", lyapunov="mode", epsilon=0.1, trigger="dynamic")
    return (rc.certify_receiver(ctrl, bp, rho_lyapunov="linear", rho_grid=3, **kw),
            rc.certify_receiver(ctrl, bp, rho_lyapunov="fixed", **kw))


def test_linear_lyapunov_is_no_worse_than_fixed_and_above_the_exact_figures(one_tick, linear_and_fixed):
    """The fixed matrices are the case ``P1 = 0`` of the linear ones, so the linear bound is at most the fixed one
    (here well below: 0.901 against 0.927); it stays above the exact periodic figures and the brute-force loop."""
    ctrl, bp = one_tick
    lin, fix = linear_and_fixed
    assert lin.proven and lin.info["rho_lyapunov"] == "linear" and len(lin.info["rho_grid"]) >= 3
    assert lin.ratio <= fix.ratio * (1 + 1e-6)
    exact = [1.0 - x["wk_improvement_pct"] / 100.0 for x in constant_delay_check(ctrl, bp, rhos=(0.9, 0.95, 1.0))]
    assert max(exact) <= lin.ratio
    lp = rc.closed_loop(ctrl, bp)
    d = bp.delay_ticks(bp.delay_max)
    for rho in (0.9, 1.0):
        ms, unsent = run_switched(lp, d, d, dynamic_trigger, seed=7, rho=rho, ticks=60_000)
        assert unsent > 0.05 and ms <= lin.ms_bound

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


def _result(*pieces, trigger=None, proven=True, receiver="rx.json"):
    """A result in the form certify_receiver_random_pieces returns: pieces (lo, hi, ratio)."""
    return {"proven": proven, "output": "wk", "delay_model": "iid_uniform", "trigger": trigger, "receiver": receiver,
            "passive_rms": 1.5, "rho_range": [pieces[0][0], pieces[-1][1]],
            "pieces": [{"rho_range": [a, b], "ratio": q} for a, b, q in pieces]}


def test_join_pieces_covers_takes_the_best_piece_and_finds_gaps():
    from netsus.control.random_certificate import join_pieces

    # adjacent pieces, edges that differ in the last bit, a wide piece above passive overlapping narrow ones
    j = join_pieces([_result((0.2, 0.35000000000000003, 0.99), (0.35, 0.5, 0.98)), _result((0.2, 0.5, 1.002))])
    assert j["proven"] and j["gaps"] == [] and j["ratio"] == 0.99 and j["worst"] == [0.2, 0.35]
    assert j["never_worse_than_passive"] and j["rms_bound"] == pytest.approx(1.485)
    # a wide piece alone where the narrow ones do not reach: its ratio counts there
    j = join_pieces([_result((0.2, 0.3, 0.99)), _result((0.2, 0.5, 1.002))])
    assert j["proven"] and j["ratio"] == 1.002 and j["worst"] == [0.3, 0.5] and not j["never_worse_than_passive"]
    # gaps, merged into maximal intervals; a point piece covers only its point
    j = join_pieces([_result((0.2, 0.3, 0.99)), _result((0.4, 0.5, 0.98)), _result((0.6, 0.6, 0.9))],
                    rho_range=(0.2, 0.7))
    assert j["gaps"] == [[0.3, 0.4], [0.5, 0.6], [0.6, 0.7]]
    assert not j["proven"] and not j["never_worse_than_passive"] and "not covered" in j["claim"]
    j = join_pieces([_result((0.2, 0.3, 0.99)), _result((0.5, 0.6, 0.9))], rho_range=(0.1, 0.6))
    assert j["gaps"] == [[0.1, 0.2], [0.3, 0.5]]
    # pieces of different proofs, unproven results, an empty range
    with pytest.raises(ValueError, match="trigger"):
        join_pieces([_result((0.2, 0.3, 0.99)), _result((0.3, 0.4, 0.98), trigger={"kind": "dynamic", "epsilon": 0.1})])
    with pytest.raises(ValueError, match="receiver"):
        join_pieces([_result((0.2, 0.3, 0.99)), _result((0.3, 0.4, 0.98), receiver="other.json")])
    with pytest.raises(ValueError, match="not proven"):
        join_pieces([_result((0.2, 0.3, 0.99), proven=False)])
    with pytest.raises(ValueError, match="no piece"):
        join_pieces([_result((0.2, 0.3, 0.99))], rho_range=(0.5, 0.6))


def test_join_pieces_on_the_shipped_fast_receiver_proofs():
    """The shipped fast-receiver pieces behind the dynamic trigger at the paper's eps^2 = 0.1 cover [0.2, 1]."""
    import glob
    import json

    from netsus.control.random_certificate import join_pieces

    files = [f for f in sorted(glob.glob("examples/bound/fast_receiver_trigger_certificate_eps2_0.1/rho_*.json"))
             if "integral" not in f]
    results = [json.load(open(f)) for f in files]
    j = join_pieces(results, rho_range=(0.2, 1.0))
    assert j["proven"] and j["never_worse_than_passive"]
    assert j["ratio"] == max(p["ratio"] for r in results for p in r["pieces"] if p["rho_range"][1] > p["rho_range"][0])


def test_pieces_in_two_processes_are_the_pieces_in_one(short):
    """``jobs = 2`` (a process pool, what ``[sound] proof_jobs`` sets) proves the same pieces as ``jobs = 1``."""
    ctrl, bp = short
    one = certify_receiver_random_pieces(ctrl, bp, "wk", rho_range=(0.98, 1.0), pieces=2)
    two = certify_receiver_random_pieces(ctrl, bp, "wk", rho_range=(0.98, 1.0), pieces=2, jobs=2)
    assert one["proven"] and two["proven"]
    assert [p["rho_range"] for p in two["pieces"]] == [[0.98, 0.99], [0.99, 1.0]]
    assert [p["ratio"] for p in two["pieces"]] == pytest.approx([p["ratio"] for p in one["pieces"]], rel=1e-9)

"""bound(): brute-force Monte Carlo of its own controller, duality, monotonicity, special cases."""
import math

import pytest

from netsus.bound import BoundProblem, bound, simulate_closed_loop
from netsus.bound.lqg import closed_loop_mean_squares

KEYS = {"acc": "rms", "wk": "wk", "travel": "travel_rms", "tyre": "tyre_rms", "force": "force_rms"}


@pytest.fixture(scope="module")
def paper():
    return bound(BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.05))


@pytest.mark.parametrize("end", ["min", "max"])
def test_monte_carlo_of_the_bound_controller_agrees_with_covariances(paper, end):
    # seeded white road noise through the continuous plant (fine exact sub-steps), the sensor
    # sampling every N ticks, a d-tick delay line, the controller at every tick
    r = paper
    s = r.settings
    d = round(s[f"delay_{end}_used"] * s["controller_rate"])
    mc = simulate_closed_loop(r.tick.model, r.controllers[("wk", end)], T=1 / s["controller_rate"],
                              N=s["ticks_per_sample"], d=d, duration=20.0, burn_in=3.0, runs=48,
                              substeps=8, seed=11 + d)
    att = r.dual["wk"][end]["attained"]
    for k, key in KEYS.items():
        expected = att[key] ** 2
        # 4 standard errors (from the spread between independent runs) plus 1 % for the
        # trapezoidal average inside the sub-steps
        tol = 4 * mc.stderr[k] + 0.01 * expected
        assert abs(mc.ms[k] - expected) < tol, (k, mc.ms[k], expected, mc.stderr[k])


def test_passive_monte_carlo_agrees_with_passive_figures(paper):
    r = paper
    mc = simulate_closed_loop(r.tick.model, None, T=0.0025, N=8, d=0, duration=15.0, runs=32,
                              substeps=8, seed=5)
    for k, key in KEYS.items():
        if key == "force_rms":
            assert mc.ms[k] == 0.0
            continue
        exp = r.passive[key] ** 2
        assert abs(mc.ms[k] - exp) < 4 * mc.stderr[k] + 0.01 * exp, k


def test_budgets_met_and_duality_gap_small(paper):
    for obj in ("wk", "rms"):
        for end in ("min", "max"):
            rec = paper.dual[obj][end]
            assert rec["converged"]
            assert rec["primal_attained"] >= rec["dual_bound"] * (1 - 1e-7)
            assert rec["gap_pct"] < 1e-2
            for c, viol in rec["budget_violation_pct"].items():
                assert viol < 1e-4, (obj, end, c)
            assert rec["attained"]["travel_rms"] <= paper.passive["travel_rms"] * (1 + 1e-6)
            assert rec["attained"]["tyre_rms"] <= paper.passive["tyre_rms"] * (1 + 1e-6)


def test_bound_is_below_passive_and_below_every_feasible_controller(paper):
    r = paper
    assert 0 < r.improvement_pct["wk"] < 100 and 0 < r.improvement_pct["rms"] < 100
    # the tau_M controller (feasible: it meets the budgets) has less information than any
    # constant-tau_m controller, so its Wk value must not beat the bound at tau_m
    ach = r.achievable["bound"]
    assert ach["wk"] >= r.bound["wk"]
    assert ach["rms"] >= r.bound["rms"]
    # evaluate it independently with the full closed-loop covariance at its own delay
    ctrl = r.controllers[("wk", "max")]
    ms = closed_loop_mean_squares(r.tick, ctrl, 0.0)
    assert math.sqrt(ms[1]) == pytest.approx(r.dual["wk"]["max"]["attained"]["wk"], rel=1e-5)
    assert math.sqrt(ms[1]) >= r.bound["wk"]


def test_more_information_or_budget_never_hurts():
    base = dict(sample_period=0.01, delay_min=0.005, delay_max=0.005)
    b0 = bound(BoundProblem(**base), objectives=("wk",)).bound["wk"]
    longer_delay = bound(BoundProblem(**{**base, "delay_min": 0.02, "delay_max": 0.02}),
                         objectives=("wk",)).bound["wk"]
    slower = bound(BoundProblem(**{**base, "sample_period": 0.02}), objectives=("wk",)).bound["wk"]
    state = bound(BoundProblem(**base, information="state"), objectives=("wk",)).bound["wk"]
    travel = bound(BoundProblem(**base, budget_travel=2.0), objectives=("wk",)).bound["wk"]
    assert longer_delay > b0 and slower > b0
    assert state < b0
    assert travel < b0


def test_tiny_force_budget_gives_passive():
    # the force multiplier grows until the force is (almost) zero: the bound equals passive
    r = bound(BoundProblem(sample_period=0.005, delay_min=0.0, delay_max=0.0, budget_force_rms=1e-3))
    assert r.improvement_pct["wk"] == pytest.approx(0.0, abs=1e-3)
    assert r.improvement_pct["rms"] == pytest.approx(0.0, abs=1e-3)
    assert r.bound["wk"] <= r.passive["wk"]


def test_quantisation_notes():
    r = bound(BoundProblem(sample_period=0.021, delay_min=0.011, delay_max=0.011), objectives=("wk",))
    s = r.settings
    assert s["ticks_per_sample"] == 8 and s["sample_period_used"] == pytest.approx(0.02)
    assert s["delay_min_used"] == pytest.approx(0.0125)  # next 2.5 ms tick
    assert len(s["notes"]) == 2
    assert r.improvement_pct["rms"] is None


def test_acceleration_budget(paper):
    # without it, the Wk-optimal controller on the paper's network raises the unweighted RMS
    # (Wk hardly sees force steps at the 400 Hz controller rate); with it, it must not
    assert paper.dual["wk"]["min"]["attained"]["rms"] > paper.passive["rms"]
    r = bound(BoundProblem(sample_period=0.02, delay_min=0.01, delay_max=0.01, budget_acceleration=1.0),
              objectives=("wk",))
    assert r.dual["wk"]["min"]["attained"]["rms"] <= paper.passive["rms"] * (1 + 1e-6)
    assert r.bound["wk"] >= paper.bound["wk"]  # one more constraint: a higher limit
    assert "acceleration" in r.dual["wk"]["min"]["lambda"]


def test_infeasible_budgets_fail_with_a_clear_message():
    # at a constant 50 ms delay RMS travel 1 % and tyre load 0.5 % below passive cannot both be had: the
    # dual grows without bound (weak duality proves it) until the LQR step breaks; a clear error, not
    # scipy's LinAlgError
    p = BoundProblem(sample_period=0.02, delay_min=0.05, delay_max=0.05, budget_travel=0.99, budget_tyre=0.995)
    with pytest.raises(ValueError, match=r"no controller with this information meets the budgets.*budget\.travel"):
        bound(p, objectives=("wk",))


def test_we_budget_is_met_and_its_figures_survive_monte_carlo():
    # the fast network (h 5 ms, a constant 5 ms delay): a budget of 0.95 x passive binds (the Wk-optimal
    # controller under an idle We budget has more), costs Wk, and its controller's We figure (the separation
    # formula) agrees with a brute-force simulation of the 15-state plant
    base = dict(sample_period=0.005, delay_min=0.005, delay_max=0.005)
    free = bound(BoundProblem(**base, budget_we=10.0), objectives=("wk",))
    r = bound(BoundProblem(**base, budget_we=0.95), objectives=("wk",))
    att, pas = r.dual["wk"]["min"]["attained"], r.passive
    assert att["we"] <= 0.95 * pas["we"] * (1 + 1e-6)
    assert free.dual["wk"]["min"]["attained"]["we"] > 0.95 * pas["we"]     # so the budget binds
    assert r.dual["wk"]["min"]["lambda"]["we"] > 0 and r.bound["wk"] > free.bound["wk"]
    assert r.dual["wk"]["min"]["gap_pct"] < 1e-2
    assert "We-weighted acceleration 0.95 x passive" in r.summary()
    s = r.settings
    mc = simulate_closed_loop(r.tick.model, r.controllers[("wk", "min")], T=1 / s["controller_rate"],
                              N=s["ticks_per_sample"], d=round(s["delay_min_used"] * s["controller_rate"]),
                              duration=12.0, burn_in=2.0, runs=32, substeps=4, seed=3)
    assert abs(mc.ms["we"] - att["we"] ** 2) < 4 * mc.stderr["we"] + 0.01 * att["we"] ** 2
    with pytest.raises(ValueError, match="budget.we"):
        BoundProblem(budget_we=0.0)

"""``design(problem, method="sound")`` with ``[sound] route = "receiver"`` (``netsus.design.sound_receiver``).

* a receiver designed on the fast network over rho in [0.98, 1] (one LMI piece, ~40 s) comes back
  certified, and its LMI bound is checked against independent exact figures: it is never below the
  worst constant-delay loop (a periodic Lyapunov solution) nor below the random-delay mean square (a
  Markov-jump moment recursion), both of which are delivery patterns the bound covers;
* the certificate file round-trips: ``load_controller`` gives back the same receiver, and the
  simulator (``netsus.sim.simulate``, which hands it to the node loop) runs it sample for sample as
  ``simulate_timestamped``; the CLI summary carries ``status`` and ``certificate.proven``;
* scope and bad input are refused with messages naming the option; an unstable receiver or a missed
  budget is an ``InfeasibleError`` and nothing is returned.
"""
from __future__ import annotations

import dataclasses as dc
import json
import math

import numpy as np
import pytest

from netsus.control import TimeStampedLQG, is_receiver, load_controller
from netsus.control.timestamped import constant_delay_check, simulate_timestamped
from netsus.design import InfeasibleError, design, load_problem
from netsus.design.certificate import write_certificate
from netsus.design.problem import SoundOptions
from netsus.design.sound_receiver import bound_problem
from netsus.network import Network, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate
from netsus.vehicle import quarter_car

FAST = "examples/sound/fast_problem_receiver.toml"


def _small(path=FAST, **sound):
    """The example problem narrowed to rho in [0.98, 1] with one LMI piece (every rho path in it)."""
    p = load_problem(path)
    return p.replace(faults=dc.replace(p.faults, effectiveness_min=0.98, vertices=(1.0,), rate_max=None),
                     sound=dc.replace(p.sound, rho_pieces=1, **sound))


@pytest.fixture(scope="module")
def designed():
    return design(_small(random_delay_pieces=1, path_proof=(0.99, 0.01, 0.2)))


def _short_delays(**sound):
    """The example problem at rho = 1 alone with delays of 2-5 ms (not 2-10 ms): one vertex and at most one
    sample in flight, so the trigger proof's chain is small (its LMI solves in ~17 s; on the full 2-10 ms
    channel ~90 s, which docs/design-sound-receiver.md measures on the shipped receiver)."""
    p = _small(**sound)
    return p.replace(faults=dc.replace(p.faults, effectiveness_min=1.0), network=dc.replace(p.network, delay_max=0.005))


@pytest.fixture(scope="module")
def designed_behind_trigger():
    """The receiver route with the proof behind the dynamic trigger (which covers the paper's integral one and
    the relative one), on the short-delay problem."""
    return design(_short_delays(trigger_proof="dynamic", trigger_proof_pieces=1))


def test_bound_problem_is_the_design_problem():
    p = load_problem(FAST)
    bp = bound_problem(p)
    veh = bp.vehicle()
    for name in ("A", "B", "B1", "C1", "D1"):
        np.testing.assert_array_equal(getattr(veh, name), getattr(p.plant, name))
    assert bp.ticks_per_sample == p.network.ticks_per_sample == 2
    ticks = p.delay_ticks()
    assert (bp.delay_ticks(bp.delay_min), bp.delay_ticks(bp.delay_max)) == (ticks[0], ticks[-1]) == (1, 4)
    assert (bp.road_class, bp.speed, bp.budget_travel) == ("B", 20.0, 1.0)
    odd = p.replace(plant=quarter_car("viadero2022", sprung_mass=300.0), plant_overrides=(("sprung_mass", 300.0),))
    assert bound_problem(odd).vehicle().sprung_mass == 300.0


def test_receiver_design_is_certified_and_its_bound_is_above_exact_figures(designed):
    res = designed
    assert is_receiver(res.controller) and res.status == "certified" and res.gamma is None
    c = res.certificate["certificate"]
    assert c["proven"] is True and c["never_worse_than_passive"] is True and res.certificate["status"] == "certified"
    assert "periodic transmission" in c["statement"] and c["triggers"]["dynamic"].startswith("NOT certified")
    # independent exact figures at constant delays (periodic Lyapunov equations): the LMI bound covers every
    # FIFO pattern, a constant delay included, so it cannot be below any of them
    bp = bound_problem(_small())
    rows = constant_delay_check(res.controller, bp, rhos=(1.0, 0.99, 0.98))
    worst = max(1.0 - r["wk_improvement_pct"] / 100.0 for r in rows)
    assert all(r["stable"] for r in rows)
    assert c["ratio"] >= worst - 1e-9
    rd = res.certificate["checks"]["random_delay"]["rho_max"]
    assert c["ratio"] >= rd["ratio"]["wk"] - 1e-9
    # the mean-square certificate for i.i.d. delays lies between the exact random-delay figure and the
    # every-pattern bound (it covers fewer delay sequences)
    rnd = c["random_delay_certificate"]
    assert rnd["proven"] and rd["ratio"]["wk"] <= rnd["ratio"] <= c["ratio"] + 1e-9
    # along rho(t) = 0.99 + 0.01 sin(0.2 t): proven stable, and the exact figure lies between the stationary
    # ones at the path's ends (rho = 1 and 0.98, solved separately)
    pth = c["path_certificate"]
    lo_r = res.certificate["checks"]["random_delay"]["rho_min"]["ratio"]["wk"]
    assert pth["proven"] and pth["contraction"] < 1 and "rho(t) = 0.99 + 0.01 sin(0.2 t)" in pth["claim"]
    assert rd["ratio"]["wk"] < pth["ratio"]["wk"] <= pth["ratio_upper"]["wk"] < lo_r
    assert "positive second-moment map" in c["statement"]
    assert "i.i.d." in c["statement"] or "independent per packet" in c["statement"]
    # the fast receiver's exact random-delay figures of docs/bound.md section 13 (within the budgets)
    assert rd["ratio"]["travel"] <= 1.0 and rd["ratio"]["tyre"] <= 1.0
    # the limit it is measured against is netsus bound's random-delay limit at the same budgets
    from netsus.bound import bound

    lim = res.certificate["checks"]["limit"]
    rd_bound = bound(bp, objectives=("wk",)).random_delay
    assert math.isclose(lim["wk_improvement_pct"], rd_bound["improvement_pct"]["wk"], rel_tol=1e-9)
    assert math.isclose(lim["achievable_wk_improvement_pct"], rd_bound["achievable"]["improvement_pct"]["wk"],
                        rel_tol=1e-9)
    assert lim["fraction_of_limit"] >= 0.8


def test_receiver_trigger_proof_covers_the_simulated_triggers(designed_behind_trigger):
    """``[sound] trigger_proof = "dynamic"``: the receiver behind the dynamic trigger (any lam, theta), the
    paper's integral trigger and the relative one with epsilon = silence is proven for i.i.d. delays; the bound
    lies above the exact i.i.d. figure with every sample sent (it covers more) and above what the quarter-car
    simulator gives behind the three triggers at rho = 1."""
    from netsus.network import DynamicTrigger, IntegralTrigger, PeriodicTrigger, RelativeTrigger

    designed = designed_behind_trigger
    c = designed.certificate["certificate"]
    trc = c["trigger_certificate"]
    exact = designed.certificate["checks"]["random_delay"]["rho_max"]["ratio"]["wk"]   # every sample sent, exact
    eps = designed.controller.silence
    assert trc["proven"] and trc["trigger"] == {"kind": "dynamic", "epsilon": eps}
    assert exact < trc["ratio"] < 1.0 and trc["never_worse_than_passive"]
    for kind in ("integral", "relative", "dynamic"):
        assert c["triggers"][kind].startswith("certified for i.i.d."), kind
    assert "any lam" in c["triggers"]["dynamic"] and "sqrt(theta)" in c["triggers"]["dynamic"]
    assert "dynamic trigger" in c["statement"]
    assert not any("dynamic trigger is validated by simulation only" in line for line in c["not_proven"])
    p = _short_delays()
    road = ISO8608Road("B", speed=20.0, duration=60.0, seed=11)
    net = Network(p.network.sensor_period, UniformDelay(p.network.delay_min, p.network.delay_max), seed=4)
    base = simulate(p.plant, road, 60.0, network=net, trigger=PeriodicTrigger()).metrics(settle=2.0)["wk_rms_m_s2"]
    for trig in (IntegralTrigger(epsilon=eps, max_interval=1.0), RelativeTrigger(epsilon=eps),
                 DynamicTrigger(epsilon=eps, lam=0.9, theta=10.0)):
        r = simulate(p.plant, road, 60.0, controller=designed.controller, network=net, trigger=trig)
        assert 0.3 < r.transmission_rate < 0.8                       # the trigger holds samples back
        ratio = r.metrics(settle=2.0)["wk_rms_m_s2"] / base
        assert ratio <= trc["ratio"] * 1.01, (trig.label, ratio, trc["ratio"])


@pytest.fixture(scope="module")
def designed_every_pattern():
    """The same, proven for every FIFO delay pattern (``trigger_proof_delays = "every_pattern"``; ~16 s)."""
    return design(_short_delays(trigger_proof="dynamic", trigger_proof_pieces=1, trigger_proof_delays="every_pattern"))


def test_receiver_trigger_proof_for_every_delay_pattern(designed_every_pattern):
    """``[sound] trigger_proof_delays = "every_pattern"``: the trigger proof covers every FIFO delay pattern; its
    bound lies above the exact figures of delay patterns with every sample sent (a sequence the trigger admits):
    each constant delay (a periodic Lyapunov equation) and i.i.d. delays (the Markov-jump moments)."""
    res = designed_every_pattern
    c = res.certificate["certificate"]
    trc = c["trigger_certificate"]
    assert res.status == "certified" and trc["proven"] and trc["delay_model"] == "every_fifo_pattern"
    assert trc["trigger"] == {"kind": "dynamic", "epsilon": res.controller.silence} and trc["target"] == 1.0
    assert trc["rho_lyapunov"] == "linear"                  # the default; one rho here, so one fixed set in effect
    checks = res.certificate["checks"]
    exact = [1.0 - r["wk_improvement_pct"] / 100.0 for r in checks["constant_delay"]["rows"]]
    exact.append(checks["random_delay"]["rho_max"]["ratio"]["wk"])
    assert max(exact) <= trc["ratio"] < 1.0 and trc["never_worse_than_passive"]
    for kind in ("integral", "relative", "dynamic"):
        assert c["triggers"][kind].startswith("certified for every FIFO delay pattern"), kind
    assert "netsus.control.pattern_pieces" in c["statement"]
    assert c["not_proven"][0].startswith("Event triggers are proven for every FIFO delay pattern")
    with pytest.raises(ValueError, match="sound.trigger_proof_split = 2 needs trigger_proof_delays"):
        SoundOptions(route="receiver", trigger_proof="dynamic", silence=0.3, trigger_proof_split=2)
    with pytest.raises(ValueError, match="sound.trigger_proof_delays = 'worst'"):
        SoundOptions(route="receiver", trigger_proof="dynamic", silence=0.3, trigger_proof_delays="worst")
    with pytest.raises(ValueError, match="sound.trigger_proof_lyapunov = 'affine'"):
        SoundOptions(route="receiver", trigger_proof="dynamic", silence=0.3, trigger_proof_delays="every_pattern",
                     trigger_proof_lyapunov="affine")
    with pytest.raises(ValueError, match="sound.trigger_proof_split = 7 must be an integer in"):
        SoundOptions(route="receiver", trigger_proof="dynamic", silence=0.3, trigger_proof_delays="every_pattern",
                     trigger_proof_split=7)


def test_receiver_certificate_round_trip_and_simulation(designed, tmp_path):
    path = write_certificate(tmp_path / "rx.json", designed.certificate)
    back = load_controller(path)
    assert isinstance(back, TimeStampedLQG)
    for k in ("Phi", "Gamma", "Qd", "Cy", "Dy", "L", "P_prior", "K"):
        np.testing.assert_array_equal(getattr(back, k), getattr(designed.controller, k))
    assert (back.T, back.N, back.R, back.gain) == (designed.controller.T, designed.controller.N,
                                                   designed.controller.R, "stationary")
    road = ISO8608Road("B", speed=20.0, duration=2.0, seed=3)
    net = lambda: Network(sample_period=0.005, delay=UniformDelay(0.002, 0.010), seed=5)  # noqa: E731
    a = simulate(quarter_car(), road, 2.0, controller=back, network=net())
    b = simulate_timestamped(designed.controller, quarter_car(), road, 2.0, network=net()).result
    np.testing.assert_array_equal(a.tick_force, b.tick_force)
    assert np.max(np.abs(a.tick_force)) > 1.0                       # it acts
    with pytest.raises(ValueError, match="controller_rate"):
        simulate(quarter_car(), road, 1.0, controller=back, network=net(), controller_rate=800.0)


def test_receiver_cli_summary_and_analyze_refusal(designed, tmp_path, capsys):
    from netsus.cli import main
    from netsus.cli.design import summary

    s = json.loads(json.dumps(summary(designed.certificate)))
    assert s["status"] == "certified" and s["certificate"]["proven"] is True
    assert s["controller"]["kind"] == "timestamped_lqg" and s["controller"]["ticks_per_sample"] == 2
    path = write_certificate(tmp_path / "rx.json", designed.certificate)
    assert main(["analyze", str(path), "--problem", FAST]) == 2
    assert "time-stamped receiver" in capsys.readouterr().err
    # --path is the analysis that applies to a receiver: the proof along the paper's rho(t), whose figure lies
    # between the stationary ones at the path's extremes (solved separately)
    from netsus.control.random_delay import receiver_mean_squares

    assert main(["analyze", str(path), "--problem", FAST, "--json", "--path"]) == 0
    out = json.loads(capsys.readouterr().out)["random_delay_path"]
    bp = bound_problem(load_problem(FAST))
    ends = [receiver_mean_squares(designed.controller, bp, r)["ratio"]["wk"] for r in (0.9, 0.3)]
    assert out["proven"] and ends[0] < out["ratio"]["wk"] < ends[1]


def test_receiver_route_scope_and_bad_input():
    p = load_problem(FAST)
    with pytest.raises(ValueError, match="rho_pieces = 40 proves each constant rho only"):
        design(p.replace(faults=dc.replace(p.faults, rate_max=None)))
    with pytest.raises(ValueError, match="rate_max = 0.06"):
        design(p.replace(faults=dc.replace(p.faults, rate_max=0.06)))
    with pytest.raises(ValueError, match="objective = 'paper'"):
        design(p.replace(objective="paper"))
    with pytest.raises(ValueError, match="sound.filter_effectiveness"):
        SoundOptions(route="receiver", filter_effectiveness=-0.5)
    with pytest.raises(ValueError, match="sound.force_noise"):
        SoundOptions(route="receiver", force_noise=-1.0)
    with pytest.raises(ValueError, match="sound.silence"):
        SoundOptions(route="receiver", silence=1.5)
    with pytest.raises(ValueError, match="sound.route = 'reciever'"):
        SoundOptions(route="reciever")
    with pytest.raises(ValueError, match="sound.trigger_proof needs sound.silence"):
        SoundOptions(route="receiver", trigger_proof="integral")
    with pytest.raises(ValueError, match="sound.trigger_proof = 'windowed'"):
        SoundOptions(route="receiver", trigger_proof="windowed", silence=0.3)
    with pytest.raises(ValueError, match=r"sound.path_proof = \[0.6, 0.3\]"):
        SoundOptions(route="receiver", path_proof=(0.6, 0.3))
    with pytest.raises(ValueError, match=r"path_proof: rho\(t\) spans \[0.1, 0.9\], outside"):
        design(p.replace(sound=dc.replace(p.sound, path_proof=(0.5, 0.4, 0.2))))


def test_unstable_receiver_is_infeasible():
    # without the filter's force noise the fast receiver at rho_f = 0.7 is unstable at a constant 7.5 ms and
    # rho = 0.2 (tests/control/test_force_noise.py); the exact checks stop it before any LMI
    p = load_problem(FAST)
    with pytest.raises(InfeasibleError, match=r"unstable at a constant delay of 7\.5 ms and rho = 0\.3, 7\.5 ms and rho = 0\.2"):
        design(p.replace(sound=dc.replace(p.sound, force_noise=None)))


def test_missed_budget_is_infeasible():
    with pytest.raises(InfeasibleError, match=r"RMS travel is 1\.0\d+ x passive, above its budget 1"):
        design(_small(design_travel_budget=1.1))


def test_missed_we_budget_is_infeasible():
    # the fast receiver's gain designed to an idle We budget keeps the Wk objective's We above passive
    p = _short_delays(design_we_budget=1.0)
    p = p.replace(objective_spec=dc.replace(p.objective_spec, we_rms_budget=0.9))
    with pytest.raises(InfeasibleError, match=r"RMS We-weighted acceleration is 1\.0\d+ x passive, above its budget "
                                              r"0\.9; lower \[sound\] design_we_budget"):
        design(p)


def test_design_problem_budget_maps_to_the_bound():
    p = _small()
    assert math.isclose(bound_problem(p, 0.9, 0.95).budget_travel, 0.9)
    assert bound_problem(p, 0.9, 0.95).budget_tyre == 0.95
    assert bound_problem(p).budget_we is None                       # no We budget: the 13-state model
    we = p.replace(objective_spec=dc.replace(p.objective_spec, we_rms_budget=1.0))
    assert bound_problem(we).budget_we == 1.0 and bound_problem(we, we_budget=0.95).budget_we == 0.95


def test_example_scenario_runs_the_shipped_certified_receiver():
    from netsus.scenario import load_scenario
    from netsus.scenario.run import resolve_controller, simulate_case

    sc = load_scenario("examples/sound/fast_receiver_iso.toml")
    case = next(i for i, c in enumerate(sc.cases) if c.controller.kind == "file")
    ctrl, info = resolve_controller(sc.cases[case].controller)
    assert is_receiver(ctrl) and info["kind"] == "file"
    shipped = json.loads(open(sc.cases[case].controller.path).read())
    assert shipped["status"] == "certified" and shipped["certificate"]["proven"] is True
    assert shipped["certificate"]["never_worse_than_passive"] is True
    r = simulate_case(dc.replace(sc, duration=1.0, settle=0.0), case, ctrl)
    assert r.tick_force.size == 400 and np.max(np.abs(r.tick_force)) > 1.0


@pytest.mark.parametrize("h, tau", [(0.02, (0.01, 0.05)), (0.005, (0.002, 0.010))])
def test_silence_rule_never_fires_with_every_sample_sent_on_fifo(h, tau):
    """The receiver route's argument for ``[sound] silence``: on the FIFO channel a sent packet arrives by its
    deadline, so with periodic transmission the silence receiver is the periodic one the LMI proves (same force,
    sample for sample, under random delays); under the integral trigger, or drop-stale, the rule does act."""
    from netsus.bound import BoundProblem
    from netsus.network import IntegralTrigger

    bp = BoundProblem(sample_period=h, delay_min=tau[0], delay_max=tau[1])
    rx = TimeStampedLQG.from_bound(bp, gain="stationary", filter_effectiveness=0.8, force_scale=1000.0,
                                   filter_sensor_noise=0.5, silence=0.316)
    plain = dc.replace(rx, silence=None, K_silence=None)
    road = ISO8608Road("B", speed=20.0, duration=20.0, seed=2)

    def run(ctrl, trigger=None, reorder="fifo"):
        net = Network(sample_period=h, delay=UniformDelay(*tau), seed=7, reorder=reorder)
        return simulate_timestamped(ctrl, quarter_car(), road, 20.0, network=net, trigger=trigger).result

    a, b = run(rx), run(plain)
    np.testing.assert_array_equal(a.tick_force, b.tick_force)
    assert a.info["controller"].get("silence") == 0.316
    trig = IntegralTrigger(epsilon=0.1 ** 0.5, max_interval=1.0)
    assert not np.array_equal(run(rx, trig).tick_force, run(plain, trig).tick_force)
    assert not np.array_equal(run(rx, reorder="drop_stale").tick_force, run(plain, reorder="drop_stale").tick_force)


def test_trigger_verdicts_follow_the_proof():
    """What the certificate says of each trigger, for each trigger proof (``_trigger_verdicts``)."""
    from netsus.design.sound_receiver import _trigger_verdicts

    none = _trigger_verdicts(None)
    assert none["periodic"].startswith("certified") and all(none[k].startswith("NOT") for k in
                                                            ("relative", "integral", "dynamic"))
    want = {"relative": ("relative",), "integral": ("relative", "integral"),
            "dynamic": ("relative", "integral", "dynamic")}
    for kind, covered in want.items():
        v = _trigger_verdicts({"trigger": {"kind": kind, "epsilon": 0.316}, "ratio": 0.99})
        for k in ("relative", "integral", "dynamic"):
            assert v[k].startswith("certified for i.i.d.") == (k in covered), (kind, k, v[k])

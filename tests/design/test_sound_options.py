"""``[sound]`` options: parsing with clear errors, and how sound_design uses route, start and backoff.

The certificate and the exact checks are stubbed here (they are tested against the lifted check
and simulation in test_sound.py / test_switched.py): these tests check the plumbing only.
"""
import types

import numpy as np
import pytest

from netsus.control import ControllerMatrices, DOFController
from netsus.design import InfeasibleError, paper_problem
from netsus.design import sound as sound_mod
from netsus.design import sound_lqg
from netsus.design.problem import SoundOptions, load_problem, problem_from_dict


def sky(c):
    return DOFController((ControllerMatrices(A=np.array([[-np.pi]]), B=np.array([[1.0]]), C=np.array([[-c]])),),
                         (1.0,), name=f"sky {c:g}")


@pytest.mark.parametrize("table,match", [
    ({"route": "lqr"}, "sound.route = 'lqr' is not known"),
    ({"order": 0}, "sound.order = 0 must be an integer >= 1"),
    ({"maxiter": 2.5}, "sound.maxiter = 2.5 must be an integer"),
    ({"backoff": []}, "non-empty list of gain factors in \\(0, 1\\]"),
    ({"backoff": [0.5, 1.5]}, "gain factors in \\(0, 1\\]"),
    ({"gain_limit": -1.0}, "sound.gain_limit = -1 N/\\(m/s\\^2\\) is outside"),
    ({"pole_limit": -0.5}, "sound.pole_limit .*rad/s"),
    ({"rho_pieces": 0}, "sound.rho_pieces = 0 must be an integer >= 1"),
    ({"start_noise": []}, "sound.start_noise must not be empty"),
    ({"start_noise": [0.05, -1.0]}, "sound.start_noise = .* values must lie in \\(0, inf\\]"),
    ({"start_delays": [-0.01]}, "sound.start_delays .* s: values must lie in \\[0, inf\\)"),
    ({"start_delays": "soon"}, "sound.start_delays = 'soon' must be a list of numbers"),
    ({"tune_rhos": [1.0, 1.2]}, "sound.tune_rhos .* values must lie in \\(0, 1\\]"),
    ({"tune_delay_step": 0}, "sound.tune_delay_step = 0 must be an integer >= 1"),
    ({"certify_order": -1}, "sound.certify_order = -1 must be an integer >= 0"),
    ({"proof_jobs": 0}, "sound.proof_jobs = 0 must be an integer >= 1"),
    ({"gamma_rtol": 0.0}, "sound.gamma_rtol = 0 is not allowed: it must be > 0"),
    ({"tune_objective": "median"}, "sound.tune_objective = 'median' is not known"),
    ({"start": "no-such-file.json"}, "does not exist"),
    ({"colour": "red"}, "unknown key"),
])
def test_bad_sound_options_fail_clearly(table, match):
    with pytest.raises(ValueError, match=match):
        problem_from_dict({"sound": table})


def test_defaults_and_start_path_relative_to_the_problem_file(tmp_path):
    assert problem_from_dict({}).sound == SoundOptions()
    sky(100.0).save(tmp_path / "start.json")
    (tmp_path / "p.toml").write_text('[sound]\nstart = "start.json"\nbackoff = [0.8, 0.4]\n')
    p = load_problem(tmp_path / "p.toml")
    assert p.sound.start == str(tmp_path / "start.json") and p.sound.backoff == (0.8, 0.4)
    assert p.to_dict()["sound"]["backoff"] == [0.8, 0.4]


@pytest.fixture
def stubs(monkeypatch):
    """Exact checks always pass; the certificate holds only for a gain |C| <= 60 (records the gains)."""
    seen = []

    def evaluate(cm, m, problem):
        return {"ok": True, "stable": True, "worst_wk_pct": 1.0, "lifted_radius": 0.5, "rows": []}

    def certify(problem, m, max_missed):
        gain = float(abs(m.C[0, 0] * m.B[0, 0]))
        seen.append(gain)
        ok = gain <= 60.0 + 1e-9
        return types.SimpleNamespace(certified=ok, gamma=25.0 if ok else None, status="certified" if ok else "x",
                                     message="stub", margins={}, lmi_size=1, n_lmis=1, n_variables=1,
                                     solve_seconds=0.0, to_dict=lambda: {"stub": True})

    monkeypatch.setattr(sound_lqg, "evaluate", evaluate)
    monkeypatch.setattr(sound_mod, "_certify_switched", certify)
    return seen


def test_start_file_and_backoff_from_the_problem(tmp_path, stubs):
    sky(100.0).save(tmp_path / "start.json")
    p = paper_problem().replace(sound=SoundOptions(start=str(tmp_path / "start.json"), backoff=(0.9, 0.6, 0.3)))
    ctrl, gamma, info = sound_mod.sound_design(p)
    assert stubs == pytest.approx([90.0, 60.0])            # tried in the problem's order, stopped at the first
    assert info["alpha"] == 0.6 and gamma == 25.0
    assert info["tuning"]["start_file"] == str(tmp_path / "start.json")
    assert ctrl.at(1.0).C[0, 0] * ctrl.at(1.0).B[0, 0] == pytest.approx(-60.0)


def test_direct_route_never_returns_an_uncertified_controller(monkeypatch, stubs):
    calls = []

    def candidate(problem, opts):
        calls.append(opts)
        return sky(200.0).at(1.0), {"search": "stub"}

    monkeypatch.setattr(sound_mod, "direct_candidate", candidate)
    p = paper_problem().replace(sound=SoundOptions(route="direct", order=5, backoff=(1.0, 0.5)))
    with pytest.raises(InfeasibleError, match="no gain factor"):
        sound_mod.sound_design(p)                           # gains 200 and 100: never certified
    assert stubs == pytest.approx([200.0, 100.0]) and calls[0].order == 5


def test_direct_route_backs_off_to_the_first_certified_gain(monkeypatch, stubs):
    monkeypatch.setattr(sound_mod, "direct_candidate", lambda problem, opts: (sky(200.0).at(1.0), {"search": "stub"}))
    p = paper_problem().replace(sound=SoundOptions(route="direct", backoff=(0.5, 0.25)))
    ctrl, gamma, info = sound_mod.sound_design(p)
    assert stubs == pytest.approx([100.0, 50.0]) and info["alpha"] == 0.25
    assert "direct" in ctrl.name


def test_direct_route_with_an_unstable_start_fails_clearly():
    """On the paper network the tick-rate LQG start is an unstable controller (measured: spectral
    radius 1.29, order 18): balanced truncation cannot reduce it, and the design says so."""
    p = paper_problem().replace(objective="comfort", sound=SoundOptions(route="direct"))
    with pytest.raises(InfeasibleError, match="is itself unstable"):
        sound_mod.sound_design(p)


def test_pole_limit_constraint_against_the_closed_form():
    """DirectCost(pole_limit=a): 1e3 (exp(-a T) - max |eig(Ad)|), an extra shape constraint the SLSQP sees."""
    from netsus.design.sound_direct import DirectCost

    p = paper_problem().replace(objective="comfort")
    T = p.network.controller_period
    Ad = np.diag([np.exp(-0.5 * T), np.exp(-5.0 * T)])
    Bd, C = np.ones((2, 1)), np.ones((1, 2))
    for a in (0.2, 1.0):
        dc = DirectCost(p, delays=(4,), pole_limit=a)
        g = dc.pole_constraints(Ad)
        assert g.shape == (1,) and g[0] == pytest.approx(1e3 * (np.exp(-a * T) - np.exp(-0.5 * T)), rel=1e-12)
        assert (g[0] > 0) == (a < 0.5) and dc.n_shape == len(dc.shape_constraints(Ad, Bd, C)) == 1
    plain = DirectCost(p, delays=(4,))
    assert plain.n_shape == 0 and plain.shape_constraints(Ad, Bd, C).size == 0
    with pytest.raises(ValueError, match="pole_limit"):
        DirectCost(p, delays=(4,), pole_limit=-1.0)
    assert problem_from_dict({"sound": {"pole_limit": 2.0}}).sound.pole_limit == 2.0


def test_rate_max_and_rho_pieces_reach_the_certificate(monkeypatch):
    """[faults] rate_max [1/s] becomes the certificate's per-tick rate bound, [sound] rho_pieces its pieces."""
    import netsus.design.switched as sw

    seen = {}
    monkeypatch.setattr(sw, "certify_switched", lambda *a, **k: seen.update(k) or "cert")
    p = problem_from_dict({"faults": {"rate_max": 0.1}, "sound": {"rho_pieces": 3}})
    assert sound_mod._certify_switched(p, sky(1.0).at(1.0), 0) == "cert"
    assert seen["rho_rate"] == pytest.approx(0.1 * p.network.controller_period) and seen["rho_pieces"] == 3
    seen.clear()
    sound_mod._certify_switched(paper_problem(), sky(1.0).at(1.0), 0)
    assert seen["rho_rate"] is None and "rho_pieces" not in seen


def test_direct_start_screen_and_coarse_tuning_grid_on_the_paper_network():
    """[sound] start_delays x start_noise: on the paper network the default start (4 ticks, noise 0.05) is an
    unstable controller and a 20 ms design delay with noise 10 gives a loop-stable one (docs/design-sound-direct.md,
    session-4 screen: worst Wk +0.79 % after truncation to 7); tune_delay_step keeps the largest delay."""
    opts = SoundOptions(route="direct", start_delays=(0.01, 0.02), start_noise=(0.05, 10.0), tune_rhos=(1.0, 0.2),
                        tune_delay_step=4)
    p = paper_problem().replace(objective="comfort", sound=opts)
    cost = sound_mod._tuning_cost(p, opts)
    assert cost.delays == (4, 8, 12, 16, 20) and tuple(cost.rhos) == (1.0, 0.2)
    # the mean objective is the plain mean of the Wk ratios over the delays (softmax otherwise: >= the max)
    mean_cost = sound_mod._tuning_cost(p, SoundOptions(**{**opts.__dict__, "tune_objective": "mean"}))
    v = [0.99, 1.0, 0.97, 0.98, 0.995]
    assert mean_cost._aggregate(v) == pytest.approx(np.mean(v)) and cost._aggregate(v) >= max(v)
    start, info = sound_mod._direct_start(p, opts, cost)
    screen = {(r["delay_ticks"], r["sensor_noise"]): r for r in info["start_screen"]}
    assert set(screen) == {(4, 0.05), (4, 10.0), (8, 0.05), (8, 10.0)}
    assert "itself unstable" in screen[(4, 0.05)]["why"]
    assert info["start"]["delay_ticks"] == 8 and info["start"]["sensor_noise"] == 10.0
    assert info["start"]["worst_wk_pct"] > 0.5 and start[0].shape == (7, 7)
    stable = [r for r in info["start_screen"] if r.get("stable")]
    assert info["start"]["worst_wk_pct"] == max(r["worst_wk_pct"] for r in stable)
    bad = paper_problem().replace(objective="comfort", sound=SoundOptions(route="direct", start_noise=(0.05,)))
    with pytest.raises(InfeasibleError, match="no start controller can be used.*itself unstable"):
        sound_mod._direct_start(bad, bad.sound, sound_mod._tuning_cost(bad, bad.sound))


def test_certify_order_truncates_and_gamma_rtol_reaches_the_certificate(monkeypatch):
    from netsus.design import switched

    p = load_problem("examples/sound/fast_problem.toml").replace(
        objective="comfort", sound=SoundOptions(route="direct", order=6, maxiter=1, certify_order=4, gamma_rtol=3.0))
    ctrl, info = sound_mod.direct_candidate(p, p.sound)
    assert ctrl.order == 4 and info["truncated"]["to_order"] == 4 and info["truncated"]["from_order"] > 4
    seen = {}
    monkeypatch.setattr(switched, "certify_switched", lambda *a, **kw: seen.update(kw) or "cert")
    assert sound_mod._certify_switched(p, ctrl, 0) == "cert" and seen["bisect_rtol"] == 3.0

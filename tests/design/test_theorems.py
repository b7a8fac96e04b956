"""Theorem 2 (rebuilt) against Theorem 1 at the recovered controller; design errors; CLI; problem files."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from netsus.control import DOFController
from netsus.design import (InfeasibleError, NetworkSpec, design, load_problem, paper_problem,
                           THEOREM1_DEFECTS)
from netsus.design.closed_loop import closed_loop_vertex
from netsus.design.paper import design_paper, psi_matrix, scaled_controller, theorem1_point_from_theorem2
from netsus.design.printed import printed_controller
from netsus.design.theorem1 import theorem1_analysis, theorem1_matrix

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "paper"


def _quick(problem, kappas=(8.0,)):
    return problem.replace(solver=dataclasses.replace(problem.solver, lemma2_scalars=kappas, lemma2_refine=0))


@pytest.fixture(scope="module")
def paper_design():
    return design_paper(_quick(paper_problem()))


def _blockdiag(blocks):
    n = sum(b.shape[0] for b in blocks)
    m = sum(b.shape[1] for b in blocks)
    out = np.zeros((n, m))
    i = j = 0
    for b in blocks:
        out[i:i + b.shape[0], j:j + b.shape[1]] = b
        i, j = i + b.shape[0], j + b.shape[1]
    return out


def test_congruence_38_maps_theorem1_onto_rebuilt_theorem2(paper_design):
    """Upsilon' Phi_j Upsilon (Theorem 1 as printed, at the recovered controller and the implied point)
    equals the exact Psi_j (before Lemma 2); Lemma 2 makes the LMI that was solved an upper bound;
    so a feasible Theorem-2 point makes Theorem 1 feasible at the same gamma."""
    d = paper_design
    v, pl = d.values, d.plant
    p = paper_problem()
    args = (p.network.delay_min, p.network.eta_max, p.trigger.max_interval, p.trigger.epsilon_squared)
    n = 4
    I, Z0 = np.eye(n), np.zeros((n, n))
    J1 = np.block([[v.X, I], [I - v.Y @ v.X, Z0]])
    J2 = np.block([[I, v.Y], [Z0, I]])
    Zm = np.block([[v.X, I], [I, v.Y]])
    V1 = theorem1_point_from_theorem2(v, n)
    one = np.eye(1)
    Ups = _blockdiag([J1, J1, J1, J1, one, one, J1, v.Omega_inv, np.eye(2), J2, J2, one])
    kappa = d.kappa
    for j, (F, m) in enumerate(zip((1.0, 0.2), scaled_controller(pl, v, (1.0, 0.2)))):
        cl = closed_loop_vertex(pl.as_dict(), m, F)
        Phi = theorem1_matrix(cl, V1, *args, form="printed")
        lhs = Ups.T @ Phi @ Ups
        exact = psi_matrix(pl, F, v.W[j], v, *args, 1.0)      # kappa = 1 layout: columns 9-10 unscaled
        for b in (9, 10):
            R = v.R1 if b == 9 else v.R2
            sl = slice(34 + 9 + 2 + (b - 9) * 8, 34 + 9 + 2 + (b - 8) * 8)
            exact[sl, sl] = -Zm @ np.linalg.solve(R, Zm)
        scale = np.abs(exact).max()
        np.testing.assert_allclose(lhs, exact, atol=1e-7 * scale)
        # Lemma 2: the solved LMI (kappa-congruent form) dominates the exact one
        K = np.eye(62)
        K[45:61, 45:61] /= kappa
        solved = psi_matrix(pl, F, v.W[j], v, *args, 1.0 / kappa)
        gap = solved - K.T @ exact @ K
        assert np.linalg.eigvalsh(0.5 * (gap + gap.T))[0] > -1e-8 * scale
        assert np.abs(gap[:45, :45]).max() < 1e-8 * scale
        assert np.linalg.eigvalsh(solved)[-1] < 0
    # the same gamma for Theorem 1
    assert V1.gamma2 == pytest.approx(d.gamma ** 2)


def test_theorem1_sdp_at_recovered_controller_reaches_theorem2_gamma(paper_design):
    d = paper_design
    coords = np.asarray(d.controller.info["theorem1_coordinates"])
    r = theorem1_analysis(d.controller, paper_problem(), coordinates=coords)
    assert r.status == "feasible", r.message
    assert r.gamma <= d.gamma * (1 + 1e-6)
    assert r.gamma > 20.0                              # cannot beat physics by much (passive 21.05)


def test_design_paper_result_and_certificate(paper_design):
    d = paper_design
    assert d.n_variables == 347 and d.lmi_sizes == [62, 62]
    assert all(val < 0 for k, val in d.margins.items() if "< 0" in k)
    assert 20.0 < d.gamma < 23.0
    res = design(_quick(paper_problem()), "paper", certify=False)
    cert = res.certificate
    assert cert["theorem1_as_printed_proves_event_triggered_stability"] is False
    assert len(cert["theorem1_defects"]) == len(THEOREM1_DEFECTS) == 6
    assert "does not prove stability of the event-triggered loop" in cert["summary_line"]
    assert cert["gamma"] == pytest.approx(res.gamma)
    c2 = DOFController.from_dict(cert["controller"])
    np.testing.assert_allclose(c2.vertices[1].C, res.controller.vertices[1].C)


def test_non_fault_tolerant_is_a_relaxation(paper_design):
    nft = design_paper(_quick(paper_problem().non_fault_tolerant()))
    assert len(nft.controller.vertices) == 1
    assert nft.gamma <= paper_design.gamma * (1 + 1e-4)


def test_infeasible_problem_raises_clear_error_and_cli_exits_2(tmp_path, capsys):
    p = _quick(paper_problem(), kappas=(1.0,)).replace(network=NetworkSpec(delay_max=1.0))
    with pytest.raises(InfeasibleError, match="^infeasible"):
        design(p, "paper", certify=False)
    from netsus.cli import main

    toml = (EXAMPLE / "problem.toml").read_text().replace("delay_max = 0.050", "delay_max = 1.0") \
        .replace("lemma2_scalars = [1.0, 8.0, 64.0]", "lemma2_scalars = [1.0]")
    f = tmp_path / "inf.toml"
    f.write_text(toml)
    out = tmp_path / "c.json"
    assert main(["design", str(f), "--method", "paper", "--out", str(out), "--no-checks"]) == 2
    err = capsys.readouterr().err
    assert "infeasible" in err and "Traceback" not in err
    assert not out.exists()


def test_cli_design_json(tmp_path, capsys):
    from netsus.cli import main

    toml = (EXAMPLE / "problem.toml").read_text().replace("lemma2_scalars = [1.0, 8.0, 64.0]",
                                                          "lemma2_scalars = [8.0]") \
        .replace("lemma2_refine = 4", "lemma2_refine = 0").replace("theorem1 = true", "theorem1 = false")
    f = tmp_path / "p.toml"
    f.write_text(toml)
    out = tmp_path / "ctrl.json"
    assert main(["design", str(f), "--method", "paper", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["status"] == "optimal" and 20 < s["gamma"] < 23
    assert s["passive_hinf"] == pytest.approx(21.048, abs=1e-3)
    assert len(s["per_rho"]) == 9 and all({"rho", "stable", "hinf"} <= set(r) for r in s["per_rho"])
    assert len(s["controller"]["vertices"]) == 2 and "A_f" in s["controller"]["vertices"][0]
    c = DOFController.load(out)                       # the certificate file holds the controller
    assert c.scheduled


def test_printed_controller_file_and_analysis(capsys):
    shipped = DOFController.load(EXAMPLE / "printed_controller.json")
    ref = printed_controller()
    for a, b in zip(shipped.vertices, ref.vertices):
        for k in ("A", "B", "C", "B_delay"):
            np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert shipped.rho_vertices == (1.0, 0.2)
    assert any("D_f1" in s for s in shipped.info["assumptions"])
    from netsus.cli import main

    assert main(["analyze", str(EXAMPLE / "printed_controller.json"), "--problem", str(EXAMPLE / "problem.toml"),
                 "--json", "--no-theorem1"]) == 0
    s = json.loads(capsys.readouterr().out)
    rows = {round(r["rho"], 6): r for r in s["per_rho"]}
    assert rows[1.0]["stable"] is False                   # unstable at its own vertex rho = 1
    stable = [r for r in s["per_rho"] if r["stable"]]
    assert len(stable) == 8
    assert min(r["hinf"] for r in stable) > 20.0          # nowhere near the claimed gamma = 10


def test_problem_toml_matches_paper_problem_and_validates(tmp_path):
    p = load_problem(EXAMPLE / "problem.toml")
    q = paper_problem()
    for sec in ("network", "trigger", "faults", "solver", "analysis"):
        assert getattr(p, sec) == getattr(q, sec), sec
    np.testing.assert_array_equal(p.plant.A, q.plant.A)
    bad = tmp_path / "bad.toml"
    bad.write_text("[network]\ndelay_max = -1\n")
    with pytest.raises(ValueError, match="delay_max"):
        load_problem(bad)
    bad.write_text("[trigger]\nepsilon_squared = 1.5\n")
    with pytest.raises(ValueError, match="epsilon_squared"):
        load_problem(bad)
    bad.write_text("[faults]\nvertices = [1.0, 0.1]\n")
    with pytest.raises(ValueError, match="vertices"):
        load_problem(bad)
    bad.write_text("[network]\nfoo = 1\n")
    with pytest.raises(ValueError, match="unknown key"):
        load_problem(bad)
    with pytest.raises(ValueError, match="not known"):
        design(q, method="no-such-method")


def test_simulation_hook():
    from netsus.design import simulation_check

    c = printed_controller()
    assert simulation_check(c, paper_problem())["status"] == "not run"
    r = simulation_check(c, paper_problem(), simulate=lambda ctrl, prob: {"z_l2": 3.0, "w_l2": 2.0}, gamma=10.0)
    assert r["status"] == "run" and r["ratio_z_w"] == pytest.approx(1.5) and r["ratio_below_gamma"]


@pytest.fixture(scope="module")
def nft_search():
    return design_paper(paper_problem().non_fault_tolerant())


def test_kappa_sensitivity_matches_finite_differences():
    """d gamma^2_opt / d log kappa from the LMI multipliers (envelope theorem) against a central
    difference of two further solves."""
    from netsus.design.paper import build_theorem2

    p = paper_problem().non_fault_tolerant()
    prog = build_theorem2(p)
    k, h = 16.0, 0.1
    st, _, f0 = prog.solve_at(k, p.solver)
    assert st == "optimal"
    slope, kt = prog.kappa_sensitivity(k)
    fs = []
    for kk in (k * np.exp(-h), k * np.exp(h)):
        st, _, f = prog.solve_at(kk, p.solver)
        assert st == "optimal"
        fs.append(f)
    fd = (fs[1] - fs[0]) / (2 * h)
    assert slope < 0 and fd < 0                    # the minimum lies above kappa = 16
    assert slope == pytest.approx(fd, rel=0.05)
    assert kt > k                                  # the Lemma-2 tightness point is downhill too


def test_kappa_line_search_finds_the_minimum_to_its_tolerance(nft_search):
    """The derivative search stops with a bracketing tangent bound; solves on either side of the
    returned kappa are not better than gamma by more than the stated tolerance."""
    from netsus.design.paper import KAPPA_SEARCH_RTOL, build_theorem2

    d = nft_search
    ks = d.kappa_search
    assert ks["method"] == "derivative" and ks["converged"] is True
    assert ks["lower_bound_gamma"] <= d.gamma
    assert d.n_solves <= 1 + paper_problem().solver.lemma2_refine
    p = paper_problem().non_fault_tolerant()
    prog = build_theorem2(p)
    g_opt = min(e["gamma"] for e in d.line_search if e["gamma"] is not None)
    for kk in (d.kappa * 0.8, d.kappa * 1.25, 1.0, 64.0):
        st, _, f = prog.solve_at(kk, p.solver)
        assert st == "optimal"
        assert np.sqrt(f) >= g_opt * (1 - KAPPA_SEARCH_RTOL)
    assert g_opt >= ks["lower_bound_gamma"] * (1 - 1e-12)


def _passive_controller():
    from netsus.control import ControllerMatrices

    return DOFController((ControllerMatrices(A=-np.eye(4), B=np.zeros((4, 1)), C=np.zeros((1, 4))),), (1.0,),
                         name="passive (u = 0)")


@pytest.mark.parametrize("form", ["printed", "congruent"])
@pytest.mark.parametrize("hm2u", [True, False])
def test_theorem1_on_equal_delayed_states_is_the_delay_free_lyapunov_form(form, hm2u):
    """The necessary condition behind the 'infeasible' verdict: Phi_j (assembled in full) on
    xi = (v, v, v, v, 0, ...) equals v'[sym(P (A0 + A1)) + h_M^2 U] v for random variables."""
    from netsus.design.theorem1 import Theorem1Variables

    rng = np.random.default_rng(3)
    p = paper_problem()
    cl = closed_loop_vertex(p.plant_matrices(), printed_controller().vertices[0], 1.0)
    n = cl.A0.shape[0]

    def spd(k):
        M = rng.standard_normal((k, k))
        return M @ M.T + k * np.eye(k)

    V = Theorem1Variables(P=spd(n), Q1=spd(n), Q2=spd(n), R1=spd(n), R2=spd(n), S=rng.standard_normal((n, n)),
                          T=spd(1), U=spd(n), Omega=spd(1), gamma2=3.0)
    args = (p.network.delay_min, p.network.eta_max, p.trigger.max_interval, p.trigger.epsilon_squared)
    Phi = theorem1_matrix(cl, V, *args, form=form, include_hM2U=hm2u)
    v = rng.standard_normal(n)
    xi = np.zeros(Phi.shape[0])
    xi[:4 * n] = np.tile(v, 4)
    Acl = cl.A0 + cl.A1
    expect = v @ (V.P @ Acl + Acl.T @ V.P + (p.trigger.max_interval ** 2 * V.U if hm2u else 0)) @ v
    assert xi @ Phi @ xi == pytest.approx(expect, rel=1e-10)


def test_theorem1_verdicts_passive_printed_designed(paper_design):
    """Automatic coordinates: a verdict for each controller. Passive: feasible; printed (either vertex
    order): infeasible (its delay-free loop is unstable at one vertex); designed: feasible at a gamma
    no larger than the Theorem-2 gamma (a Theorem-2 point makes Theorem 1 feasible at that gamma)."""
    p = paper_problem()
    r = theorem1_analysis(_passive_controller(), p)
    assert r.status == "feasible", r.message
    assert 20.0 < r.gamma < 23.0
    for swapped in (False, True):
        r = theorem1_analysis(printed_controller(swapped), p)
        assert r.status == "infeasible" and r.gamma is None, r.message
        assert "Hurwitz" in r.message
    d = paper_design
    r = theorem1_analysis(d.controller, p)                       # no design coordinates given
    assert r.status == "feasible", r.message
    assert r.gamma <= d.gamma * (1 + 1e-6)
    assert all(val < 0 for k, val in r.margins.items() if "< 0" in k)


def test_theorem1_solver_failure_is_no_verdict(monkeypatch):
    import netsus.design.theorem1 as t1

    monkeypatch.setattr(t1, "solve_problem", lambda *a, **k: ("solver_error", 0.0))
    r = t1.theorem1_analysis(_passive_controller(), paper_problem())
    assert r.status == "solver_error" and r.gamma is None
    from netsus.design import SolverError

    with pytest.raises(SolverError):
        t1.theorem1_analysis(_passive_controller(), paper_problem(), raise_errors=True)


def test_vertex_reduction_is_exact():
    """The fault-tolerant SDP with both vertex LMIs and the one-LMI SDP (W~1 = F_j W1_j) have the same
    optimum; the reduced point, mapped back to both vertices, passes the re-check of both LMIs and
    makes them equal matrices."""
    from netsus.design.paper import build_theorem2, psi_matrix, recheck_theorem2

    p = paper_problem()
    so = p.solver
    full, red = build_theorem2(p, reduce_vertices=False), build_theorem2(p)
    assert full.solved_lmi_sizes == [62, 62] and red.solved_lmi_sizes == [62]
    assert full.n_variables == red.n_variables == 347 and red.solved_n_variables == 307
    k = 8.0
    st_f, _, g_full = full.solve_at(k, so)
    st_r, _, g_red = red.solve_at(k, so)
    assert st_f == st_r == "optimal"
    # equal in exact arithmetic; the solver's scatter of gamma^2_opt is a few 1e-5 relative (its residual
    # on the "<= -margin I" constraints, see docs/design-paper.md), the same with or without the reduction
    assert g_red == pytest.approx(g_full, rel=1e-4)
    v = red.values()
    assert len(v.W) == 2
    np.testing.assert_allclose(0.2 * v.W[1][0], 1.0 * v.W[0][0])
    margins, failures = recheck_theorem2(red, v, k, so)
    assert not failures and len([m for m in margins if m.startswith("Psi_")]) == 2
    P1 = psi_matrix(red.plant, 1.0, v.W[0], v, *red.args, 1 / k)
    P2 = psi_matrix(red.plant, 0.2, v.W[1], v, *red.args, 1 / k)
    np.testing.assert_allclose(P1, P2, atol=1e-9 * np.abs(P1).max())


class _FakeProgram:
    """Stands in for Theorem2Program: f(u) = gamma^2 as a known function of u = log kappa."""

    def __init__(self, f, df, fail=()):
        self.f, self.df, self.fail, self.calls = f, df, tuple(fail), []

    def solve_at(self, kappa, so):
        self.calls.append(kappa)
        if any(abs(np.log(kappa) - np.log(k)) < 1e-9 for k in self.fail):
            return "solver_error", 0.0, None
        return "optimal", 0.0, float(self.f(np.log(kappa)))

    def kappa_sensitivity(self, kappa):
        return float(self.df(np.log(kappa))), float("nan")

    def values(self):
        return None


@pytest.mark.parametrize("u_min", [np.log(3.0), np.log(30.0), np.log(50.0)])
def test_kappa_search_on_known_convex_functions(u_min):
    """The search logic alone: the minimum of a known convex f(log kappa) within the stated tolerance,
    in at most 1 + lemma2_refine solves, with a correct lower bound."""
    from netsus.design.paper import KAPPA_SEARCH_RTOL, _line_search

    so = paper_problem().solver
    f = lambda u: 445.0 + 2.0 * (u - u_min) ** 2 + 0.3 * (u - u_min) ** 4
    df = lambda u: 4.0 * (u - u_min) + 1.2 * (u - u_min) ** 3
    prog = _FakeProgram(f, df)
    best, log, _, _, summary = _line_search(prog, so)
    assert summary["converged"] is True
    assert len(log) <= 1 + so.lemma2_refine
    assert np.sqrt(best[0]) <= np.sqrt(f(u_min)) * (1 + KAPPA_SEARCH_RTOL)
    assert summary["lower_bound_gamma"] <= np.sqrt(f(u_min)) * (1 + 1e-12)


def test_kappa_search_minimum_beyond_the_range_and_failed_solves():
    from netsus.design.paper import _line_search

    so = paper_problem().solver
    u_min = np.log(500.0)                                    # beyond the range [1, 64]
    prog = _FakeProgram(lambda u: 100.0 + (u - u_min) ** 2, lambda u: 2.0 * (u - u_min))
    best, log, _, _, summary = _line_search(prog, so)
    assert summary["converged"] is True and "end of the search range" in summary["note"]
    assert best[1] == pytest.approx(64.0)
    # the start fails: the other grid entries are tried, and the search is not stopped by the failed point
    prog = _FakeProgram(lambda u: 100.0 + (u - np.log(20.0)) ** 2, lambda u: 2.0 * (u - np.log(20.0)), fail=(8.0,))
    best, log, _, statuses, summary = _line_search(prog, so)
    assert statuses.get("solver_error") == 1 and best is not None
    assert np.sqrt(best[0]) <= 10.0 * (1 + 5e-5)


def test_kappa_search_reports_a_non_convex_function():
    """Two minima: the search ends within its solve budget, keeps the best solve and does not claim
    the tolerance when the samples contradict convexity."""
    from netsus.design.paper import _line_search

    so = paper_problem().solver
    f = lambda u: 100.0 + np.cos(3.0 * u + 0.5)
    df = lambda u: -3.0 * np.sin(3.0 * u + 0.5)
    prog = _FakeProgram(f, df)
    best, log, _, _, summary = _line_search(prog, so)
    assert len(log) <= 1 + so.lemma2_refine
    assert best[0] == min(f(np.log(k)) for k in prog.calls)
    if summary["convexity_violation_rel"] > 1e-5:
        assert summary["converged"] is False

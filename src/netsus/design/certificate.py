"""The certificate every designed or analysed controller carries (``method-notes.md``).

A plain dict (JSON): problem data, method, solver, status, time, gamma, the re-checked LMI
margins, the independent checks with their verdicts, and what is proven and what is not.
The controller itself sits under ``"controller"`` (``DOFController.load`` reads such a file).
"""
from __future__ import annotations

import json
import math
import platform
from pathlib import Path

import numpy as np

from .. import __version__
from ..control import DOFController
from ..control.controller import write_json_atomic
from .analysis import AnalysisReport
from .problem import DesignProblem

__all__ = ["THEOREM1_DEFECTS", "make_certificate", "write_certificate", "summary_lines", "controller_matrices"]

THEOREM1_DEFECTS = (
    "Jensen's inequality is used in the wrong direction: eps^2 times the integral of zeta' Omega zeta is "
    "replaced by (eps^2/h_M) (int zeta)' Omega (int zeta), which is a lower bound where an upper bound is needed.",
    "V4 = (eta_bar - eta(t)) e' T e jumps upward at every sub-interval switch (eta resets), so its claimed "
    "derivative -e' T e is not a valid decrease over time.",
    "The derivative of V5 is wrong: the h_M^2 U term belongs at theta(t), not at theta(t - eta).",
    "Phi_12 has no coupling between the trigger columns and the state rows, so Omega, eps and h_M never constrain "
    "the loop: the LMI certifies at most periodic sampling with delay (e = 0), not the event trigger.",
    "Vertex-only conditions do not cover intermediate rho when the controller is scheduled on rho (the closed loop "
    "is not affine in the vertex weights), and scheduling needs rho(t) measured online.",
    "With a scalar output Omega cancels out of the trigger condition, so it is no design freedom.",
)


def _clean(x):
    """JSON-safe copy (inf/nan -> strings, numpy -> python)."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.floating, float)):
        f = float(x)
        return f if math.isfinite(f) else ("inf" if f > 0 else "-inf" if f < 0 else "nan")
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def controller_matrices(controller: DOFController) -> list[dict]:
    """State-space matrices per vertex in the paper's names (A_f, B_f, C_f, D_f) and netsus's."""
    out = []
    for r, m in zip(controller.rho_vertices, controller.vertices):
        out.append({"rho": r, "A_f": m.A.tolist(), "B_f": m.B_delay.tolist(), "C_f": m.B.tolist(),
                    "D_f": m.C.tolist(), "D": m.D.tolist(),
                    "note": "x_c' = A_f x_c + B_f x_c(t - eta) + C_f y~, u = D_f x_c (+ D y~); "
                            "netsus ControllerMatrices(A=A_f, B_delay=B_f, B=C_f, C=D_f, D=D); y [m/s^2], u [N]"})
    return out


def _proven(method: str | None, report: AnalysisReport | None) -> tuple[str, list[str]]:
    not_proven = [
        "Theorem 1, as printed (and as rebuilt here), does not prove stability of the event-triggered loop: "
        + " ".join(THEOREM1_DEFECTS)]
    if method == "paper":
        not_proven.insert(0, "The LMI certificate of method 'paper' (Theorem 2 rebuilt) is labelled as NOT proving "
                             "what the paper claims; its gamma is not a proven H-infinity level of the networked, "
                             "event-triggered, faulty loop.")
    not_proven += [
        "Time-varying network delays, the integral event trigger and time-varying rho are not covered by any exact "
        "check here (the simulation hook validates, it does not prove).",
        "The grid checks hold at the grid points only (rho grid, quantised constant delays).",
    ]
    if report is None:
        return "Nothing beyond the solver's LMI margins (independent checks not run).", not_proven
    bad_df = [r["rho"] for r in report.delay_free if not r["stable"]]
    bad_sd = [r["rho"] for r in report.sampled_data if not r["stable"]]
    parts = []
    parts.append("the delay-free loop is " + ("stable at every rho of the grid" if not bad_df else
                 f"UNSTABLE at rho = {bad_df}") + " (exact eigenvalues; H-infinity norms as listed)")
    parts.append("the sampled-data loop with periodic transmission and constant quantised delay is "
                 + ("exponentially stable at every (rho, delay) of the grids" if not bad_sd else
                    f"UNSTABLE for some delay at rho = {bad_sd}") + " (exact lifted spectral radius)")
    return "Proven by exact computation: " + "; ".join(parts) + ".", not_proven


def _sound_guarantee(sc: dict | None, report: AnalysisReport | None, problem: DesignProblem) -> dict | None:
    """The proven statement of method "sound" (``sound_lmi``), cross-checked against the exact lifted check."""
    if not sc:
        return None
    if str(sc.get("kind", "")).startswith("switched"):
        return _switched_guarantee(sc, report, problem)
    from .sound import trigger_statement

    lifted_ok = None if report is None else all(r["stable"] for r in report.sampled_data)
    proven = bool(sc.get("proven")) and lifted_ok is not False
    net, f = problem.network, problem.faults
    d1, d2 = sc["delay_ticks"]
    peaks = sc.get("peaks", {})
    stmt = (f"For every network delay in [{net.delay_min:g}, {net.delay_max:g}] s (no reordering, no loss; "
            f"{d1}..{d2} controller ticks of information age), the static relative trigger with eps^2 = "
            f"{sc['sigma']:g} (or periodic transmission) and every actuator effectiveness rho(t) in "
            f"[{f.effectiveness_min:g}, {f.effectiveness_max:g}] (constant or varying, no online estimate), the "
            f"400 Hz loop is exponentially stable and ||z||_2 <= {sc['gamma']:.6g} ||w||_2 (w = zr', z: objective "
            f"'{problem.objective}')")
    if peaks:
        stmt += "; for ||w||_2 <= %g: " % problem.objective_spec.road_energy + ", ".join(
            f"peak {k} <= {v['bound']:.4g} {v['units']} (limit {v['limit']:.4g}: {'met' if v['met'] else 'VIOLATED'})"
            for k, v in peaks.items())
    stmt += " (sound LMI, every LMI re-checked in numpy)."
    not_proven = [
        "The dynamic (internal-variable) trigger and the paper's windowed integral trigger are not covered by the "
        "proof: validated by simulation only.",
        "Packet loss, reordering beyond FIFO/drop-stale, actuator saturation and the non-linear full vehicle are "
        "outside the model.",
        "RMS figures on the ISO road are exact computations for constant delays and validated by simulation for "
        "random delays; they are not part of the proof.",
    ]
    if lifted_ok is False:
        not_proven.insert(0, "CONTRADICTION: the exact lifted check finds instability at some (rho, constant delay) "
                             "although the LMI was feasible; the certificate is withdrawn.")
    return {"proven": proven, "statement": stmt, "gamma": sc["gamma"], "peaks": peaks,
            "triggers": trigger_statement(sc["sigma"]), "lifted_agrees": lifted_ok,
            "proven_line": ("PROVEN (sound LMI): " + stmt) if proven else ("NOT proven: " + stmt),
            "not_proven": not_proven}


def _switched_guarantee(sc: dict, report: AnalysisReport | None, problem: DesignProblem) -> dict:
    """The proven statement of the switched certificate (``switched.py``)."""
    from .sound import switched_trigger_statement

    lifted_ok = None if report is None else all(r["stable"] for r in report.sampled_data)
    proven = bool(sc.get("certified")) and lifted_ok is not False
    stmt = (f"PROVEN by the switched tick-rate LMI (netsus.design.switched, every LMI re-checked in numpy): "
            f"{sc['proven_statement']}, with gamma = {sc['gamma']:.6g} ({sc['output']}; {sc['input_class']}).")
    not_proven = ["Not covered by the proof: " + "; ".join(sc["not_covered"]) + ".",
                  "Only validated (exact covariance on grids of rho and constant delay, and simulation): the Wk "
                  "comfort improvement, the RMS travel/tyre budgets and 'never worse than passive'."]
    if lifted_ok is False:
        not_proven.insert(0, "CONTRADICTION: the exact lifted check finds instability at some (rho, constant delay) "
                             "although the LMI was feasible; the certificate is withdrawn.")
    return {"proven": proven, "statement": stmt, "gamma": sc["gamma"], "peaks": {},
            "triggers": switched_trigger_statement(int(sc["max_missed"])), "lifted_agrees": lifted_ok,
            "proven_line": stmt if proven else "NOT proven: " + stmt, "not_proven": not_proven,
            "validated": not_proven[-1]}


def make_certificate(controller: DOFController, problem: DesignProblem, *, method: str | None,
                     report: AnalysisReport | None, design_info: dict | None = None,
                     assumptions: list[str] | None = None) -> dict:
    """Assemble the certificate dict (see the module docstring)."""
    proven, not_proven = _proven(method, report)
    di = dict(design_info or {})
    guarantee = _sound_guarantee(di.get("sound_certificate"), report, problem) if method == "sound" else None
    if guarantee is not None:
        proven, not_proven = guarantee["proven_line"], guarantee["not_proven"]
    line = (proven + " NOT proven: " + (not_proven[0] + " " if method == "paper" else "")
            + "Theorem 1, as printed, does not prove stability of the event-triggered loop (reasons under "
              "'not_proven'); time-varying delay, the trigger and time-varying rho are validated at most.")
    cert = {
        "netsus_certificate": 1,
        "netsus_version": __version__,
        "python": platform.python_version(),
        "method": method or "analysis",
        "problem": problem.to_dict(),
        "solver": {"name": problem.solver.solver, "tolerance": problem.solver.tolerance,
                   "scaled": problem.solver.scale, "force_unit_N": problem.solver.force_unit,
                   "threads": problem.solver.threads},
        "status": di.get("status", "analysed"),
        "time": {k: di[k] for k in ("build_seconds", "solve_seconds", "design_seconds", "n_solves") if k in di},
        "gamma": di.get("gamma"),
        "lmi_margins": di.get("margins", {}),
        "sizes": {k: di[k] for k in ("n_variables", "lmi_sizes") if k in di},
        "design": {k: v for k, v in di.items() if k not in ("margins",)},
        "checks": None if report is None else report.to_dict(),
        "passive_hinf": None if report is None else report.passive["hinf"],
        "proven": proven,
        "not_proven": not_proven,
        "summary_line": line,
        "assumptions": list(assumptions or controller.info.get("assumptions", [])),
        "controller": controller.to_dict(),
        "controller_matrices": controller_matrices(controller),
    }
    cert["certificate"] = ({k: guarantee[k] for k in ("proven", "statement", "gamma", "peaks", "triggers",
                                                       "lifted_agrees", "validated", "not_proven") if k in guarantee}
                           if guarantee is not None else
                           {"proven": False, "statement": "no sound certificate for this method "
                                                          "(the independent checks validate, they do not prove "
                                                          "the networked, event-triggered guarantee)"})
    if method == "paper":
        cert["theorem1_as_printed_proves_event_triggered_stability"] = False
        cert["theorem1_defects"] = list(THEOREM1_DEFECTS)
    return _clean(cert)


def write_certificate(path, cert: dict) -> Path:
    """Write the certificate atomically as JSON."""
    return write_json_atomic(path, cert)


def summary_lines(cert: dict) -> list[str]:
    """A short printed summary of a certificate."""
    out = [f"method: {cert['method']}   status: {cert['status']}"]
    if cert.get("gamma") is not None:
        out.append(f"gamma (LMI): {cert['gamma']:.6g}")
    if cert.get("passive_hinf") is not None:
        out.append(f"passive H-infinity norm w -> z: {cert['passive_hinf']:.6g}")
    ch = cert.get("checks")
    if ch:
        for k, v in ch.get("verdicts", {}).items():
            out.append(f"{k}: {v}")
    sc = cert.get("certificate") or {}
    if sc.get("kind") == "receiver guaranteed cost":   # no lifted DOFC checks: its own exact figures
        out.append(f"guaranteed Wk RMS: {sc['ratio']:.4f} x passive over rho in {sc['rho_range']}")
        out.append(sc["validated"])
    elif ch:
        out.append("rho      stable  hinf      max|eig(lifted)|")
        for r in ch["per_rho"]:
            h = r["hinf"] if isinstance(r["hinf"], str) else f"{r['hinf']:.5g}"
            out.append(f"{r['rho']:<8.4g} {str(r['stable']):<7} {h:<9} {r['max_spectral_radius']:.6g}")
    out.append("PROVEN: " + cert["proven"])
    for s in cert["not_proven"]:
        out.append("NOT PROVEN: " + s)
    return out


def load_json(path) -> dict:
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"file {str(p)!r} does not exist")
    with open(p) as fh:
        try:
            return json.load(fh)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{str(p)!r} is not valid JSON: {exc}") from None

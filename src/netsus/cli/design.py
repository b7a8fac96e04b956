"""``netsus design PROBLEM.toml --method paper --out controller.json [--json]``.

Designs a controller (``netsus.design.design``), runs the independent checks and writes the
certificate (which holds the controller; ``netsus.control.load_controller`` reads it: a DOFC, or
the time-stamped receiver of ``[sound] route = "receiver"``). ``--json`` prints
a machine-readable summary on stdout. An infeasible or failed design prints one line and
exits 2; no file is written then.
"""
from __future__ import annotations

import json

__all__ = ["register", "run", "summary"]


def _controller_summary(cert: dict) -> dict:
    c = cert["controller"]
    if c.get("kind") == "timestamped_lqg":          # [sound] route = "receiver": no DOFC matrices
        return {"kind": c["kind"], "name": c.get("name"), "states": len(c["L"]), "period_s": c["T"],
                "ticks_per_sample": c["N"], "filter_effectiveness": c.get("info", {}).get("filter_effectiveness")}
    return {"rho_vertices": c["rho_vertices"], "vertices": cert["controller_matrices"]}


def summary(cert: dict, out: str | None = None) -> dict:
    """Machine-readable summary of a certificate (shared with ``netsus analyze``)."""
    ch = cert.get("checks") or {}
    return {
        "method": cert["method"], "status": cert["status"], "gamma": cert.get("gamma"),
        "certificate": cert.get("certificate", {"proven": False}),
        "passive_hinf": cert.get("passive_hinf"),
        "per_rho": ch.get("per_rho", []),
        "theorem1": None if not ch.get("theorem1") else {k: ch["theorem1"].get(k) for k in
                                                          ("status", "gamma", "message")},
        "simulation": ch.get("simulation"),
        "verdicts": ch.get("verdicts", {}),
        "time": cert.get("time", {}), "sizes": cert.get("sizes", {}),
        "proven": cert["proven"], "not_proven": cert["not_proven"],
        "controller": _controller_summary(cert),
        "out": out,
    }


def run(args) -> int:
    from ..design import design, load_problem
    from ..design.certificate import summary_lines, write_certificate

    problem = load_problem(args.problem)
    if getattr(args, "objective", None):
        problem = problem.replace(objective=args.objective)
    if args.non_fault_tolerant:
        problem = problem.non_fault_tolerant()
    res = design(problem, method=args.method, certify=not args.no_checks)
    if args.out:
        write_certificate(args.out, res.certificate)
    if args.json:
        print(json.dumps(summary(res.certificate, args.out)))
    else:
        for line in summary_lines(res.certificate):
            print(line)
        if args.out:
            print(f"controller and certificate written to {args.out}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("design", help="design a controller from a problem file (LMIs) and certify it",
                              description=__doc__)
    p.add_argument("problem", metavar="PROBLEM.toml", help="design problem (see examples/paper/problem.toml)")
    from ..design.registry import DEFAULT_METHOD

    p.add_argument("--method", default=DEFAULT_METHOD, help=f"design method (default: {DEFAULT_METHOD})")
    p.add_argument("--objective", choices=["paper", "comfort"], default=None,
                   help="override the problem file's objective (comfort: Wk-weighted acceleration with hard "
                        "travel / tyre-load / force limits)")
    p.add_argument("--out", metavar="CONTROLLER.json", help="write the controller and its certificate here")
    p.add_argument("--json", action="store_true", help="print a machine-readable summary on stdout")
    p.add_argument("--non-fault-tolerant", action="store_true",
                   help="design for the single vertex rho = 1 (the paper's NFT case)")
    p.add_argument("--no-checks", action="store_true", help="skip the independent checks (faster)")
    p.set_defaults(func=run)

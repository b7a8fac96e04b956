"""``netsus analyze CONTROLLER.json --problem PROBLEM.toml [--json] [--out CERT.json] [--random-delay]``.

Runs Theorem 1 (rebuilt, controller fixed) and the independent checks
(``netsus.design.analyze``) on any controller file -- one written by ``netsus design`` or
``examples/paper/printed_controller.json`` -- and prints (or writes) its certificate.
``--random-delay`` adds the exact long-run Wk, RMS travel and RMS tyre load against passive for
delays independent and uniform on the network's interval (FIFO, every sample sent) at the ends of
the effectiveness interval (:func:`netsus.control.random_delay.random_delay_rows`; a fixed controller
only); key ``random_delay`` of the JSON summary. ``--path`` adds, for the same delays, the proof of
mean-square stability and the exact long-run figures along the paper's rho(t) = 0.6 + 0.3 sin(0.2 t)
(:func:`netsus.control.random_delay.held_loop_path_certificate`); key ``random_delay_path``. For a
time-stamped receiver (``[sound] route = "receiver"``) ``--path`` is the only analysis
(:func:`netsus.control.random_delay.receiver_path_certificate`).
"""
from __future__ import annotations

import json

__all__ = ["register", "run"]


def run(args) -> int:
    from ..control import is_receiver, load_controller
    from ..design import analyze, load_problem
    from ..design.certificate import make_certificate, summary_lines, write_certificate
    from .design import summary

    problem = load_problem(args.problem)
    controller = load_controller(args.controller)
    if is_receiver(controller):
        if not args.path:
            raise ValueError(f"{args.controller}: a time-stamped receiver ([sound] route = \"receiver\"); netsus "
                             f"analyze checks DOFCs (eq. 8). The receiver's exact checks and proof are in the "
                             f"certificate netsus design wrote (keys 'checks' and 'certificate'); --path alone works "
                             f"for it")
        return _receiver_path(args, controller, problem)
    if args.path and len(controller.vertices) != 1:                  # before the analysis, which takes a while
        raise ValueError(f"--path takes a fixed controller (one vertex); this one is scheduled on rho at "
                         f"{controller.rho_vertices}")
    report = analyze(controller, problem, theorem1=False if args.no_theorem1 else None)
    method = controller.info.get("method")
    info = {"status": "analysed", "gamma": controller.info.get("gamma")}
    cert = make_certificate(controller, problem, method=method, report=report, design_info=info)
    rows = path = None
    if args.random_delay:
        from ..control.random_delay import random_delay_rows

        rows = random_delay_rows(problem, controller)
    if args.path:
        from ..control.random_delay import held_loop_path_certificate, path_summary

        path = path_summary(held_loop_path_certificate(problem, controller.vertices[0]))
    if args.out:
        write_certificate(args.out, cert)
    if args.json:
        out = summary(cert, args.out)
        if rows is not None:
            out["random_delay"] = rows
        if path is not None:
            out["random_delay_path"] = path
        print(json.dumps(out))
    else:
        print(f"controller: {controller.name} ({args.controller})")
        for a in cert["assumptions"]:
            print(f"assumption: {a}")
        for line in summary_lines(cert):
            print(line)
        for r in rows or ():
            print(f"random delay (exact, periodic transmission), rho = {r['rho']:g}: Wk {r['wk_improvement_pct']:+.3f} % "
                  f"vs passive, RMS travel {r['travel_ratio']:.4f}, RMS tyre load {r['tyre_ratio']:.4f} x passive")
        if path is not None:
            _print_path(path)
    return 0


def _print_path(path: dict) -> None:
    r = path["ratio"]
    print(f"random delay along rho(t) = 0.6 + 0.3 sin(0.2 t) (proven mean-square stable, exact): Wk "
          f"{path['wk_improvement_pct']:+.3f} % vs passive, RMS travel {r['travel']:.4f}, RMS tyre load "
          f"{r['tyre']:.4f} x passive")


def _receiver_path(args, controller, problem) -> int:
    """``--path`` for a time-stamped receiver: only the path proof (the DOFC checks do not apply)."""
    from ..control.random_delay import path_summary, receiver_path_certificate
    from ..design.sound_receiver import bound_problem

    path = path_summary(receiver_path_certificate(controller, bound_problem(problem)))
    if args.json:
        print(json.dumps({"controller": args.controller, "kind": "time-stamped receiver", "random_delay_path": path}))
    else:
        print(f"controller: {controller.name} ({args.controller}), a time-stamped receiver")
        _print_path(path)
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("analyze", help="Theorem 1 and independent stability/H-infinity checks of a controller",
                              description=__doc__)
    p.add_argument("controller", metavar="CONTROLLER.json", help="controller file (DOFController JSON or certificate)")
    p.add_argument("--problem", required=True, metavar="PROBLEM.toml", help="design problem file")
    p.add_argument("--json", action="store_true", help="print a machine-readable summary on stdout")
    p.add_argument("--out", metavar="CERT.json", help="write the certificate here")
    p.add_argument("--no-theorem1", action="store_true", help="skip the Theorem-1 SDP")
    p.add_argument("--random-delay", action="store_true",
                   help="exact Wk / travel / tyre load for independent uniform delays at the ends of the rho interval")
    p.add_argument("--path", action="store_true",
                   help="for the same delays: stability proof and exact figures along rho(t) = 0.6 + 0.3 sin(0.2 t)")
    p.set_defaults(func=run)

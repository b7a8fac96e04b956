"""Every-delay-pattern certificate of a designed receiver, with every sample sent or behind an event trigger
(netsus.control.receiver_certificate).

python examples/bound/pattern_certificate.py PROBLEM.toml RECEIVER.json [--pieces K] [--rho-min R] [--rho-max R]
                                             [--lyapunov phase|mode|path] [--margin M[,M2..]] [--rho-model constant|path]
                                             [--rho-lyapunov fixed|linear|quadratic] [--rho-grid G]
                                             [--trigger relative|integral|dynamic] [--epsilon EPS] [--out FILE.json]
                                             [--split S] [--target T] [--jobs J]

PROBLEM.toml is the design problem of the receiver route (examples/sound/*_problem_receiver.toml),
RECEIVER.json its certificate (netsus design --out). Proves, piece by piece, a bound on the Wk RMS for every
FIFO delay pattern in the problem's delay interval and every constant rho in [R_min, R_max] (default the
problem's; with --rho-model path every rho path inside each piece, constant over each controller tick), and
compares it with passive. --rho-lyapunov quadratic lets the Lyapunov matrices move with a constant rho
(P0 + rho P1 + rho^2 P2, asked at G Chebyshev points of each piece, proven on all of it; linear: P0 + rho P1,
a smaller SDP): on a small case a wide piece then proves its worst point's bound. Without --trigger
every sample is sent; with it, every sequence of sent and unsent samples the trigger admits with epsilon EPS
(default the receiver's silence), the unsent ones used by the receiver's silence rule. Prints JSON; --out
writes it. --split S halves a piece whose proof fails, or whose bound is above --target T (x passive), up to S
times, and --jobs J proves J pieces at once (netsus.control.pattern_pieces; --rho-model constant only); the
output is then that function's plain data, which join_pieces.py takes as it is.
"""
import argparse
import json
import sys

from netsus._io import atomic_write_json
from netsus.control.pattern_pieces import certify_pattern_pieces
from netsus.control.receiver_certificate import LYAPUNOV, RHO_LYAPUNOV, RHO_MODELS, certify_receiver_pieces
from netsus.control.trigger_certificate import TRIGGERS
from netsus.design import DesignError
from netsus.design.sound_receiver import load_receiver, trigger_option


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("problem")
    ap.add_argument("receiver")
    ap.add_argument("--pieces", type=int, default=1)
    ap.add_argument("--rho-min", type=float, default=None)
    ap.add_argument("--rho-max", type=float, default=None)
    ap.add_argument("--lyapunov", choices=LYAPUNOV, default="mode")
    ap.add_argument("--margin", default="1e-5,1e-4",
                    help="the decrease asked per tick; comma-separated: tried in order until a piece solves and "
                         "passes the re-check (default 1e-5,1e-4)")
    ap.add_argument("--rho-model", choices=RHO_MODELS, default="constant",
                    help="constant (default: every constant rho in each piece) or path (every rho path inside a piece, "
                         "switching each tick)")
    ap.add_argument("--rho-lyapunov", choices=RHO_LYAPUNOV, default="fixed",
                    help="fixed (default: one set of Lyapunov matrices per piece), linear or quadratic (moving with a "
                         "constant rho; --rho-model constant only)")
    ap.add_argument("--rho-grid", type=int, default=5, help="values of rho the solver is asked at (linear, quadratic)")
    ap.add_argument("--trigger", choices=TRIGGERS, default=None)
    ap.add_argument("--epsilon", type=float, default=None)
    ap.add_argument("--out", default=None)
    ap.add_argument("--split", type=int, default=0, help="halvings of a piece that fails or misses --target")
    ap.add_argument("--target", type=float, default=None, help="halve a proven piece above this bound (x passive)")
    ap.add_argument("--jobs", type=int, default=1, help="pieces proven at once (processes)")
    a = ap.parse_args()
    adaptive = a.split > 0 or a.target is not None or a.jobs > 1
    if adaptive and a.rho_model != "constant":
        ap.error("--split, --target and --jobs need --rho-model constant (netsus.control.pattern_pieces)")
    try:
        margins = tuple(float(v) for v in a.margin.split(","))
    except ValueError:
        ap.error(f"--margin {a.margin!r}: a number in (0, 0.1) or a comma-separated list of them")
    try:
        bp, ctrl, (lo, hi) = load_receiver(a.problem, a.receiver, a.rho_min, a.rho_max)
        t = trigger_option(ctrl, a.receiver, a.trigger, a.epsilon)
        if adaptive:
            out = certify_pattern_pieces(ctrl, bp, "wk", rho_range=(lo, hi), pieces=a.pieces, split=a.split,
                                         target=a.target, margin=margins, jobs=a.jobs, trigger=t, lyapunov=a.lyapunov,
                                         rho_lyapunov=a.rho_lyapunov, rho_grid=a.rho_grid,
                                         progress=lambda c: print(f"proven: rho in {c.info['rho_range']}, "
                                                                  f"{c.ratio:.4f} x passive ({c.solve_s:.0f} s)",
                                                                  file=sys.stderr, flush=True))
        else:
            trig = dict(epsilon=0.0) if t is None else dict(trigger=t["kind"], epsilon=t["epsilon"])
            cert = certify_receiver_pieces(ctrl, bp, "wk", rho_range=(lo, hi), pieces=a.pieces, lyapunov=a.lyapunov,
                                           margin=margins, rho_model=a.rho_model, rho_lyapunov=a.rho_lyapunov,
                                           rho_grid=a.rho_grid, **trig)
            out = {"proven": True, "certificate": cert.to_dict()}
    except DesignError as err:                      # infeasible, solver failure, failed re-check
        out = {"proven": False, "error": str(err)}
    except ValueError as err:                       # bad input: the library's message, without a traceback
        sys.exit(f"pattern_certificate.py: {err}")
    out["receiver"] = a.receiver
    if a.out:
        atomic_write_json(a.out, out, strict=True)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()

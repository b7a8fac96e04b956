"""Try to certify the time-stamped receiver with fixed gains (netsus.control.receiver_certificate).

python examples/bound/receiver_certificate.py BOUND.toml [--rho-min R] [--rho-max R1] [--filter-effectiveness RHO_F]
                                             [--budget-travel X] [--budget-tyre X] [--silence EPS]
                                             [--lyapunov phase|mode|path] [--output wk|travel|tyre|acc|force]
                                             [--coordinates error|estimate] [--force-scale F0]
                                             [--force-noise FE] [--filter-sensor-noise SN] [--margin M]
                                             [--pieces K [--overlap ETA] [--decay LAM] [--couple MU]
                                              [--rate NU]]

Builds ``TimeStampedLQG.from_bound(..., gain="stationary")`` (the design budgets given here replace the
problem's for the controller only) and runs ``certify_receiver`` over the problem's delay interval,
rho in [R, R1] (default R = R1 = 1) and, with ``--silence``, the relative trigger with that epsilon. Prints
JSON: the certificate (guaranteed RMS of the output over passive, for every FIFO delivery pattern) or
the solver's error, the exact constant-delay loops for comparison and, without ``--silence``, the
separation certificate at rho = rho_f (netsus.control.separation: exact, no LMI; a bound from the LMI
is never below its worst case). Clarabel is fragile on these LMIs beyond a constant delay: in the
default error coordinates it solves the fast and the paper network at rho = 1 for the bound's own
receiver, and fails for a filter at rho_f = 0.8 (rightly: that receiver is unstable at a constant 15 ms
delay and rho = 1). ``--force-scale F0`` [N] builds the robust variant (TimeStampedLQG.from_bound);
``--pieces K`` proves rho in [R, R1] in K equal pieces (certify_receiver_pieces: every constant rho,
not a rho that moves from piece to piece; docs/bound.md, section 10). ``--overlap ETA`` widens each
piece by ETA on both sides and adds the slow-fault dwell-time certificate (key ``slow_fault``: the
largest rate of change of rho, 1/s, for which a path crossing pieces is proven exponentially stable;
``--rate NU`` also checks NU and bounds the mean square there); ``--decay LAM`` asks every piece for
``V' <= LAM V`` per tick, ``--couple MU`` solves the pieces in order, each within the factor MU of the
previous one's Lyapunov matrices (docs/bound.md, section 11).
"""
import argparse
import dataclasses
import json
import time

from netsus.bound import load_problem
from netsus.control.receiver_certificate import LYAPUNOV, certify_receiver_pieces
from netsus.control.separation import separation_report
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check, constant_delay_summary
from netsus.design.errors import DesignError

ap = argparse.ArgumentParser()
ap.add_argument("problem")
ap.add_argument("--rho-min", type=float, default=1.0)
ap.add_argument("--rho-max", type=float, default=1.0)
ap.add_argument("--filter-effectiveness", type=float, default=1.0)
ap.add_argument("--budget-travel", type=float, default=None)
ap.add_argument("--budget-tyre", type=float, default=None)
ap.add_argument("--silence", type=float, default=None)
ap.add_argument("--lyapunov", default="phase", choices=LYAPUNOV)
ap.add_argument("--output", default="wk")
ap.add_argument("--coordinates", default="error", help="error ([xhat; xbar - xhat; r], default) or estimate")
ap.add_argument("--force-scale", type=float, default=None, help="robust variant: extra LQR weight 1/F0^2 [N]")
ap.add_argument("--filter-sensor-noise", type=float, default=None,
                help="the accelerometer noise RMS the filter assumes [m/s^2] (default: the problem's)")
ap.add_argument("--force-noise", type=float, default=None,
                help="the filter's model: a white force error of this RMS per tick [N]")
ap.add_argument("--margin", type=float, default=1e-5,
                help="the decrease per tick the LMIs ask for (the re-check proves half of it; default 1e-5)")
ap.add_argument("--pieces", type=int, default=1, help="prove rho in [R, 1] in K equal pieces (constant rho)")
ap.add_argument("--overlap", type=float, default=0.0, help="widen each piece by this much (slow-fault certificate)")
ap.add_argument("--decay", default="1.0", help="ask each piece for V' <= decay V per tick (comma-separated: "
                                             "tried in order until one solves)")
ap.add_argument("--couple", type=float, default=None, help="hold neighbouring pieces within this factor")
ap.add_argument("--rate", type=float, default=None, help="a rate of change of rho to check [1/s]")
a = ap.parse_args()
try:
    decays = tuple(float(v) for v in a.decay.split(","))
except ValueError:
    ap.error(f"--decay {a.decay!r}: a number in (0, 1] or a comma-separated list of them")

bp = load_problem(a.problem)
design = dataclasses.replace(bp, budget_travel=a.budget_travel or bp.budget_travel,
                             budget_tyre=a.budget_tyre or bp.budget_tyre)
try:
    ctrl = TimeStampedLQG.from_bound(design, gain="stationary", filter_effectiveness=a.filter_effectiveness,
                                     silence=a.silence, force_scale=a.force_scale,
                                     force_noise=a.force_noise,
                                     filter_sensor_noise=a.filter_sensor_noise)
except ValueError as err:                           # bad input: the library's message, without a traceback
    raise SystemExit(f"receiver_certificate.py: {err}")
t0 = time.perf_counter()
out = {"controller": {"filter_effectiveness": a.filter_effectiveness, "silence": a.silence,
                      "force_scale_N": a.force_scale, "force_noise_N": a.force_noise,
                      "filter_sensor_noise_m_s2": a.filter_sensor_noise,
                      "design_budgets": {"travel": design.budget_travel, "tyre_load": design.budget_tyre}}}
try:
    out["certificate"] = certify_receiver_pieces(ctrl, bp, output=a.output, rho_range=(a.rho_min, a.rho_max),
                                                 pieces=a.pieces, lyapunov=a.lyapunov,
                                                 coordinates=a.coordinates, margin=a.margin, overlap=a.overlap, rate=a.rate,
                                                 couple=a.couple, decay=decays).to_dict()
except DesignError as err:                          # infeasible, solver failure, failed re-check
    out["certificate"] = {"proven": False, "error": str(err)}
except ValueError as err:                           # bad input: the library's message, without a traceback
    raise SystemExit(f"receiver_certificate.py: {err}")
if a.silence is None:
    out["separation_certificate"] = separation_report(ctrl, bp)
out["constant_delay"] = constant_delay_summary(constant_delay_check(ctrl, bp))
out["elapsed_s"] = time.perf_counter() - t0
print(json.dumps(out, indent=1, default=float))

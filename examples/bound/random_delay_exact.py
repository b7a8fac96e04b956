"""Exact Wk, RMS travel and RMS tyre load under the simulator's random delays, against passive and the limit.

python examples/bound/random_delay_exact.py dofc PROBLEM.toml CONTROLLER.json --bound BOUND.toml
python examples/bound/random_delay_exact.py receiver BOUND.toml [--filter-effectiveness 0.6]
    [--force-scale 600] [--force-noise 7] [--filter-sensor-noise 0.5]
    [--budget-travel 0.994] [--budget-tyre 0.9975]
common options: [--rhos 1,0.8,0.6,0.4,0.2] [--path] [--json]

Delays independent per packet, uniform on the problem's [delay_min, delay_max], FIFO, every sample sent
(periodic transmission; the event triggers are not in this model): the loop is then a Markov jump
linear system and its long-run mean squares are computed exactly (``netsus.control.random_delay``;
docs/bound.md, section 12), with no road seed and no simulation noise. ``dofc``: a DOFController JSON
behind the hold on a design problem's network (the controller at each rho is ``ctrl.at(rho)``);
``receiver``: the fixed-gain time-stamped receiver of ``TimeStampedLQG.from_bound`` (design budgets as
given, scored against the problem's). ``--path`` adds the paper's rho(t) = 0.6 + 0.3 sin(0.2 t), exact
along the path (one 31.4 s period after one period of warm-up; about a minute). ``--bound`` (dofc) or
the receiver's own problem gives the random-delay limit (``netsus bound``, ``random_delay``); the share
of it is reported at rho = 1.
"""
import argparse
import dataclasses
import json
import math
import time

from netsus.bound import bound, load_problem as load_bound
from netsus.control import DOFController
from netsus.control.random_delay import held_loop_mean_squares, receiver_mean_squares
from netsus.design import load_problem

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
sub = ap.add_subparsers(dest="kind", required=True)
d = sub.add_parser("dofc")
d.add_argument("problem")
d.add_argument("controller")
d.add_argument("--bound", help="bound TOML of the same network (for the random-delay limit)")
r = sub.add_parser("receiver")
r.add_argument("problem")
r.add_argument("--filter-effectiveness", type=float, default=1.0)
r.add_argument("--force-scale", type=float, default=None, help="[N]")
r.add_argument("--force-noise", type=float, default=None, help="the filter's force error RMS per tick [N]")
r.add_argument("--filter-sensor-noise", type=float, default=None, help="the filter's accelerometer noise [m/s^2]")
r.add_argument("--budget-travel", type=float, default=None)
r.add_argument("--budget-tyre", type=float, default=None)
for p in (d, r):
    p.add_argument("--rhos", default="1,0.8,0.6,0.4,0.2")
    p.add_argument("--path", action="store_true", help="also the paper's rho(t) = 0.6 + 0.3 sin(0.2 t)")
    p.add_argument("--json", action="store_true")
a = ap.parse_args()
try:
    rhos = [float(x) for x in a.rhos.split(",")]
except ValueError:
    raise SystemExit(f"random_delay_exact.py: --rhos {a.rhos!r}: a comma-separated list of numbers")

try:
    if a.kind == "dofc":
        problem = load_problem(a.problem)
        ctrl = DOFController.load(a.controller)
        limit_problem = load_bound(a.bound) if a.bound else None

        def evaluate(rho):
            return held_loop_mean_squares(problem, ctrl.vertices[0], rho)
        label = a.controller
    else:
        limit_problem = load_bound(a.problem)
        design = dataclasses.replace(limit_problem, budget_travel=a.budget_travel or limit_problem.budget_travel,
                                     budget_tyre=a.budget_tyre or limit_problem.budget_tyre)
        from netsus.control.timestamped import TimeStampedLQG

        rx = TimeStampedLQG.from_bound(design, gain="stationary", filter_effectiveness=a.filter_effectiveness,
                                       force_scale=a.force_scale, force_noise=a.force_noise,
                                       filter_sensor_noise=a.filter_sensor_noise)

        def evaluate(rho):
            return receiver_mean_squares(rx, limit_problem, rho)
        label = (f"receiver rho_f {a.filter_effectiveness:g}, force_scale {a.force_scale}, force_noise "
                 f"{a.force_noise}, filter sensor noise {a.filter_sensor_noise}, design budgets "
                 f"{design.budget_travel:g} / {design.budget_tyre:g}")
    if a.kind == "dofc" and len(ctrl.vertices) > 1:
        raise SystemExit("random_delay_exact.py: a rho-scheduled controller needs rho known online; "
                         "this script evaluates fixed (common-matrix) controllers")
except (OSError, ValueError) as err:
    raise SystemExit(f"random_delay_exact.py: {err}")

limit = None
if limit_problem is not None:
    limit = bound(limit_problem, objectives=("wk",)).random_delay["improvement_pct"]["wk"]
rows = {}
t0 = time.perf_counter()
try:
    for rho in rhos:
        rows[f"rho={rho:g}"] = evaluate(rho)
    if a.path:
        rows["rho(t)=0.6+0.3sin(0.2t)"] = evaluate(lambda t: 0.6 + 0.3 * math.sin(0.2 * t))
except ValueError as err:
    raise SystemExit(f"random_delay_exact.py: {err}")
out = {"controller": label, "random_delay_limit_wk_pct": limit, "seconds": round(time.perf_counter() - t0, 1),
       "rows": {k: {"wk_improvement_pct": v["wk_improvement_pct"], "travel_ratio": v["ratio"]["travel"],
                    "tyre_ratio": v["ratio"]["tyre"], "radius_per_tick": v["radius"]} for k, v in rows.items()}}
if limit and "rho=1" in rows:
    out["share_of_limit_at_rho_1"] = rows["rho=1"]["wk_improvement_pct"] / limit
if a.json:
    print(json.dumps(out, indent=1))
else:
    print(out["controller"])
    if limit is not None:
        print(f"random-delay limit (netsus bound, random_delay): Wk {limit:.3f} %")
    for k, v in out["rows"].items():
        print(f"  {k:26s} Wk {v['wk_improvement_pct']:+7.3f} %   RMS travel {v['travel_ratio']:.4f}   "
              f"RMS tyre load {v['tyre_ratio']:.4f} x passive")
    if "share_of_limit_at_rho_1" in out:
        print(f"  share of the limit at rho = 1: {100 * out['share_of_limit_at_rho_1']:.1f} %")
    print(f"  ({out['seconds']} s; exact for independent uniform delays, FIFO, every sample sent)")

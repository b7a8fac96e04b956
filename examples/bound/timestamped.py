"""Run the random-delay limit's own controller (time-stamped LQG) on the simulated network.

python examples/bound/timestamped.py BOUND.toml [--filter-effectiveness RHO_F] [--gain time_varying|stationary]
                                                [--budget-travel X] [--budget-tyre X] [--duration S]
                                                [--silence EPS] [--force-scale F0] [--force-noise FE] [--filter-sensor-noise SN]
                                                [--road-seed N]
                                                [--network-seed N] [--online]

Prints JSON (a run whose suspension travel passes 1 m or overflows is reported as ``diverged``): the bound (random-delay limit and its achievable figure),
with ``--gain stationary`` and no ``--silence`` the separation certificate (netsus.control.separation: the
exact worst case over every FIFO delay pattern at rho = rho_f, and the exact figure for uniform delays), the exact constant-delay
closed loops at every tick of the delay interval and rho from 0.2 to 1 in steps of 0.1 (stable? Wk improvement,
RMS travel and tyre load over passive), and simulations (ISO 8608 class B at 20 m/s, delays
uniform on [tau_m, tau_M], seeds 11 / 4 unless given, the integral trigger of Section II-C and periodic
transmission) at rho = 1, rho(t) = 0.6 + 0.3 sin(0.2 t) and rho = 0.2, against passive (``--online``: also with
the online effectiveness estimate of netsus.estimation, the force divided by it). The
budgets given here replace the problem's for the controller's design only; the report is always
against passive (budget 1). ``--force-scale F0`` [N]: the robust variant, its LQR gain with an extra
``1 / F0^2`` weight on the force (TimeStampedLQG.from_bound; docs/bound.md, section 10). ``--force-noise FE``
[N]: the filter's model carries a white force error of RMS FE per tick; ``--filter-sensor-noise SN``
[m/s^2]: the accelerometer noise the filter assumes (docs/bound.md, section 13).
"""
import argparse
import dataclasses
import json
import time

import numpy as np

from netsus.bound import bound, load_problem
from netsus.control.separation import separation_report
from netsus.control.timestamped import (TimeStampedLQG, constant_delay_check, constant_delay_summary,
                                       simulate_timestamped)
from netsus.estimation import EffectivenessKalmanFilter
from netsus.faults import Sinusoid
from netsus.network import IntegralTrigger, Network, PeriodicTrigger, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate

ap = argparse.ArgumentParser()
ap.add_argument("problem")
ap.add_argument("--filter-effectiveness", type=float, default=1.0)
ap.add_argument("--gain", default="time_varying",
                help="time_varying (Kalman gain per packet) or stationary (fixed gains: a switched linear receiver)")
ap.add_argument("--budget-travel", type=float, default=None)
ap.add_argument("--budget-tyre", type=float, default=None)
ap.add_argument("--force-scale", type=float, default=None,
                help="robust variant: extra LQR weight 1/F0^2 on the force [N] (default: none)")
ap.add_argument("--filter-sensor-noise", type=float, default=None,
                help="the accelerometer noise RMS the filter assumes [m/s^2] (default: the problem's)")
ap.add_argument("--force-noise", type=float, default=None,
                help="the filter's model: a white force error of this RMS per tick [N] (default: none)")
ap.add_argument("--duration", type=float, default=120.0)
ap.add_argument("--silence", type=float, default=None,
                help="use unsent samples as y_ref +- SILENCE |y_ref| (e.g. the trigger's epsilon)")
ap.add_argument("--road-seed", type=int, default=11)
ap.add_argument("--network-seed", type=int, default=4)
ap.add_argument("--online", action="store_true",
                help="also run each case with the online effectiveness estimate (u / rho_hat)")
a = ap.parse_args()

bp = load_problem(a.problem)
design = dataclasses.replace(bp, budget_travel=a.budget_travel or bp.budget_travel,
                             budget_tyre=a.budget_tyre or bp.budget_tyre)
t0 = time.perf_counter()
try:
    ctrl = TimeStampedLQG.from_bound(design, gain=a.gain, filter_effectiveness=a.filter_effectiveness,
                                     silence=a.silence, force_scale=a.force_scale,
                                     force_noise=a.force_noise,
                                     filter_sensor_noise=a.filter_sensor_noise)
except ValueError as err:                           # bad input: the library's message, without a traceback
    raise SystemExit(f"timestamped.py: {err}")
limit = bound(bp).to_dict()["random_delay"]
out = {"controller": {"filter_effectiveness": a.filter_effectiveness, "gain": a.gain, "silence": a.silence,
                      "force_scale_N": a.force_scale, "force_noise_N": a.force_noise,
                      "filter_sensor_noise_m_s2": a.filter_sensor_noise,
                      "design_budgets": {"travel": design.budget_travel, "tyre_load": design.budget_tyre}},
       "random_delay_limit_wk_pct": limit["improvement_pct"]["wk"],
       "achievable_wk_pct": limit["achievable"]["improvement_pct"]["wk"]}
if a.gain == "stationary" and a.silence is None:
    out["separation_certificate"] = separation_report(ctrl, bp)
out["constant_delay"] = constant_delay_summary(constant_delay_check(ctrl, bp))
vehicle = bp.vehicle()
road = ISO8608Road(road_class="B", speed=20.0, duration=a.duration, seed=a.road_seed)
network = Network(sample_period=bp.sample_period, delay=UniformDelay(bp.delay_min, bp.delay_max),
                  seed=a.network_seed)


def metrics(r):
    if not np.all(np.abs(r.x[:, 0]) < 1.0):
        return None                               # the loop diverged (1 m of suspension travel, or overflow)
    m = r.metrics(settle=2.0)
    wk = [v for k, v in m.items() if "wk" in k.lower() and "rms" in k.lower()][0]
    return {"wk": wk, "travel_rms": float(np.std(r.x[:, 0])), "tyre_rms": float(np.std(r.tyre_load)),
            "travel_max_mm": 1e3 * float(np.max(np.abs(r.x[:, 0]))), "min_tyre_N": float(np.min(r.tyre_load)),
            "rate": r.transmission_rate}


sims = {}
for tname, trig in (("integral", IntegralTrigger()), ("periodic", PeriodicTrigger())):
    pas = metrics(simulate(vehicle, road, a.duration, network=network, trigger=trig))
    cases = [(f, e) for f in ("rho=1", "rho(t)=0.6+0.3sin(0.2t)", "rho=0.2") for e in ((False, True) if a.online
                                                                                        else (False,))]
    for fname, online in cases:
        fault = {"rho=1": 1.0, "rho=0.2": 0.2}.get(fname) or Sinusoid(0.6, 0.3, 0.2)
        est = EffectivenessKalmanFilter(vehicle, ctrl.T, 0.2, 1.0) if online else None
        if online:
            fname = fname + ", online rho_hat"
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                run = simulate_timestamped(ctrl, vehicle, road, a.duration, network=network, trigger=trig,
                                           fault=fault, estimator=est)
            r = metrics(run.result)
        except ValueError as err:                 # the force overflowed
            if "must be finite" not in str(err):
                raise
            r = None
        if r is None:
            sims[f"{tname}, {fname}"] = {"diverged": True}
            continue
        sims[f"{tname}, {fname}"] = {
            "wk_improvement_pct": 100 * (1 - r["wk"] / pas["wk"]),
            "of_random_delay_limit_pct": 100 * (1 - r["wk"] / pas["wk"]) / limit["improvement_pct"]["wk"],
            "travel_ratio": r["travel_rms"] / pas["travel_rms"], "tyre_ratio": r["tyre_rms"] / pas["tyre_rms"],
            "travel_max_mm": r["travel_max_mm"], "min_tyre_N": r["min_tyre_N"], "rate": r["rate"]}
        if online:
            sims[f"{tname}, {fname}"].update(rho_error_rms=run.error_rms(2.0), converged_s=run.convergence_time(0.05))
out["simulation"] = sims
out["elapsed_s"] = time.perf_counter() - t0
print(json.dumps(out, indent=1))

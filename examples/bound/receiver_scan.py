"""Scan the time-stamped receiver's robustness on a network: every exact constant-delay loop, rho 0.2..1.

python examples/bound/receiver_scan.py BOUND.toml RHO_FS F0S TRAVEL_BUDGETS [FORCE_NOISES [SENSOR_NOISES]] [--exact]
    # e.g. examples/bound/fast_network.toml 0.7 800 1.0 0,7 --exact

For each filter effectiveness rho_f, force scale F0 [N] (0: none), design travel budget and filter force
noise f_e [N] (0: none; default 0) and filter sensor noise [m/s^2] (-1: the problem's; default -1),
the loops of ``constant_delay_check`` (every delay tick, rho 0.2 to 1
in steps of 0.1): the number of unstable ones, the worst Wk improvement [%] over the stable ones, at
rho = 1 the worst and mean over the delays (-999 for an unstable loop), and the largest RMS travel and
tyre load over passive (docs/bound.md, sections 11 and 13). ``--exact`` adds the exact figures under the
simulator's independent uniform delays at rho = 1 (``receiver_mean_squares``: Wk improvement [%], RMS
travel and tyre load over passive; docs/bound.md, section 12). Prints one JSON line per setting.
"""
import dataclasses
import itertools
import json
import sys

import numpy as np

from netsus.bound import load_problem
from netsus.control.random_delay import receiver_mean_squares
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check


def numbers(arg: str) -> list[float]:
    try:
        return [float(v) for v in arg.split(",")]
    except ValueError:
        raise SystemExit(f"receiver_scan.py: {arg!r} is not a comma-separated list of numbers")


args = [v for v in sys.argv[1:] if v != "--exact"]
exact = "--exact" in sys.argv[1:]
if len(args) not in (4, 5, 6):
    raise SystemExit(__doc__)
p = load_problem(args[0])
grid = itertools.product(numbers(args[1]), numbers(args[2]), numbers(args[3]),
                         numbers(args[4]) if len(args) >= 5 else [0.0], numbers(args[5]) if len(args) == 6 else [-1.0])
for rf, F0, bt, fe, sn in grid:
    d = dataclasses.replace(p, budget_travel=bt)
    setting = dict(rf=rf, F0=F0, bt=bt, fe=fe, sn=sn)
    try:
        c = TimeStampedLQG.from_bound(d, gain="stationary", filter_effectiveness=rf, force_scale=F0 or None,
                                      force_noise=fe or None, filter_sensor_noise=None if sn < 0 else sn)
    except ValueError as err:
        print(json.dumps(dict(setting, error=str(err))), flush=True)
        continue
    rows = constant_delay_check(c, p)
    ok = [r for r in rows if r["stable"]]
    at1 = [r for r in rows if abs(r["rho"] - 1.0) < 1e-9]
    wk1 = [r["wk_improvement_pct"] if r["stable"] else -999 for r in at1]
    out = dict(setting, unstable=len(rows) - len(ok),
               worst_wk=round(min(r["wk_improvement_pct"] for r in ok), 2) if ok else None,
               at1_worst=round(min(wk1), 2), at1_mean=round(float(np.mean(wk1)), 2),
               max_travel=round(max(r["travel_ratio"] for r in ok), 3) if ok else None,
               max_tyre=round(max(r["tyre_ratio"] for r in ok), 3) if ok else None,
               travel_at1=round(max((r["travel_ratio"] for r in at1 if r["stable"]), default=-1), 3))
    if exact:
        try:
            m = receiver_mean_squares(c, p, rho=1.0)
            out["random_delay_at1"] = dict(wk_pct=round(m["wk_improvement_pct"], 3),
                                           travel=round(m["ratio"]["travel"], 4), tyre=round(m["ratio"]["tyre"], 4))
        except ValueError as err:                 # not mean-square stable
            out["random_delay_at1"] = str(err)
    print(json.dumps(out), flush=True)

"""Scan the time-stamped receiver's robustness on a network: every exact constant-delay loop, rho 0.2..1.

python examples/bound/receiver_scan.py BOUND.toml RHO_FS F0S TRAVEL_BUDGETS   # e.g. 0.6,0.8,1 0,3000,1500,600 1.0

For each filter effectiveness rho_f, force scale F0 [N] (0: none) and design travel budget, the loops of
``constant_delay_check`` (every delay tick, rho 0.2 to 1 in steps of 0.1): the number of unstable ones,
the worst Wk improvement [%] over the stable ones, at rho = 1 the worst and mean over the delays (-999
for an unstable loop), and the largest RMS travel and tyre load over passive (docs/bound.md, section 11).
Prints one JSON line per setting.
"""
import dataclasses
import json
import sys

import numpy as np

from netsus.bound import load_problem
from netsus.control.timestamped import TimeStampedLQG, constant_delay_check


def numbers(arg: str) -> list[float]:
    try:
        return [float(v) for v in arg.split(",")]
    except ValueError:
        raise SystemExit(f"receiver_scan.py: {arg!r} is not a comma-separated list of numbers")


if len(sys.argv) != 5:
    raise SystemExit(__doc__)
p = load_problem(sys.argv[1])
for rf in numbers(sys.argv[2]):
    for F0 in numbers(sys.argv[3]):
        for bt in numbers(sys.argv[4]):
            d = dataclasses.replace(p, budget_travel=bt)
            try:
                c = TimeStampedLQG.from_bound(d, gain="stationary", filter_effectiveness=rf, force_scale=F0 or None)
            except ValueError as err:
                print(json.dumps(dict(rf=rf, F0=F0, bt=bt, error=str(err))), flush=True)
                continue
            rows = constant_delay_check(c, p)
            ok = [r for r in rows if r["stable"]]
            at1 = [r for r in rows if abs(r["rho"] - 1.0) < 1e-9]
            wk1 = [r["wk_improvement_pct"] if r["stable"] else -999 for r in at1]
            print(json.dumps(dict(rf=rf, F0=F0, bt=bt, unstable=len(rows) - len(ok),
                                  worst_wk=round(min(r["wk_improvement_pct"] for r in ok), 2),
                                  at1_worst=round(min(wk1), 2), at1_mean=round(float(np.mean(wk1)), 2),
                                  max_travel=round(max(r["travel_ratio"] for r in ok), 3),
                                  max_tyre=round(max(r["tyre_ratio"] for r in ok), 3),
                                  travel_at1=round(max(r["travel_ratio"] for r in at1 if r["stable"]), 3))),
                  flush=True)

"""Scan the time-stamped receiver's robustness on a network: every exact constant-delay loop, rho 0.2..1.

python examples/bound/receiver_scan.py BOUND.toml RHO_FS F0S TRAVEL_BUDGETS   # e.g. 0.6,0.8,1 0,3000,1500,600 1.0

For each filter effectiveness rho_f, force scale F0 [N] (0: none) and design travel budget: the number of
unstable (delay, rho) loops, the worst Wk improvement [%] over the stable ones, at rho = 1 the worst and
mean over the delays, and the largest RMS travel and tyre load over passive (docs/bound.md, section 11).
"""
import sys, dataclasses, math, json, numpy as np
from netsus.bound import load_problem
from netsus.bound.model import OUTPUTS
from netsus.control.timestamped import TimeStampedLQG, constant_delay_mean_squares
from netsus.bound.core import tick_model
p = load_problem(sys.argv[1])
pm = tick_model(p)[0].passive_ms
rhos = np.round(np.linspace(0.2, 1, 9), 3)
ds = list(range(p.delay_ticks(p.delay_min), p.delay_ticks(p.delay_max) + 1))
for rf in [float(v) for v in sys.argv[2].split(",")]:
    for F0 in [float(v) for v in sys.argv[3].split(",")]:
        for bt in [float(v) for v in sys.argv[4].split(",")]:
            d = dataclasses.replace(p, budget_travel=bt)
            try:
                c = TimeStampedLQG.from_bound(d, gain="stationary", filter_effectiveness=rf, force_scale=F0 or None)
            except Exception as e:
                print(rf, F0, bt, "ERR", str(e)[:80]); continue
            t = constant_delay_mean_squares(c, p, ds, rhos)
            r = lambda v, o: math.sqrt(v[OUTPUTS.index(o)] / pm[o])
            nun = sum(v is None for v in t.values())
            ok = [v for v in t.values() if v is not None]
            at1 = [100 * (1 - r(t[(dd, 1.0)], "wk")) if t[(dd, 1.0)] is not None else -999 for dd in ds]
            print(json.dumps(dict(rf=rf, F0=F0, bt=bt, unstable=nun, worst_wk=round(min(100*(1-r(v,"wk")) for v in ok),2),
                  at1_worst=round(min(at1),2), at1_mean=round(float(np.mean(at1)),2),
                  max_travel=round(max(r(v,"travel") for v in ok),3), max_tyre=round(max(r(v,"tyre") for v in ok),3),
                  travel_at1=round(max(r(t[(dd,1.0)],"travel") for dd in ds if t[(dd,1.0)] is not None),3))), flush=True)

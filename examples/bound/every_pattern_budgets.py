"""What the budgets cost when they must hold for every delay pattern, not on average.

python examples/bound/every_pattern_budgets.py BOUND.toml [--grid 0,0.1,0.3,1,3,10]

The time-stamped receiver with fixed gains (every sample sent, rho = 1) has, by the separation
certificate (netsus.control.separation), its worst case over every FIFO delay pattern at its worst
constant delay, for each output. Here its LQR gain is swept over the budgets' Lagrange multipliers
(travel, tyre load; the weights of netsus.bound.dual), keeping the filter, and each gain is certified:
printed as JSON, the worst-case Wk, travel and tyre load (RMS over passive) per multiplier pair, the best
Wk among the pairs whose worst-case travel and tyre load are within the problem's budgets, and the
pair that keeps the larger of the two lowest. A grid over one family of gains, not an optimum over all
controllers.
"""
import argparse
import dataclasses
import json
import time

import numpy as np

from netsus.bound import load_problem
from netsus.bound.core import budgets_ms, tick_model
from netsus.bound.dual import lqr_weights
from netsus.bound.lqg import lqr_gain
from netsus.control.separation import certify_separation
from netsus.control.timestamped import TimeStampedLQG
from netsus.design.errors import DesignError

ap = argparse.ArgumentParser()
ap.add_argument("problem")
ap.add_argument("--grid", default="0,0.1,0.3,1,3,10", help="multiplier values for travel and tyre load")
a = ap.parse_args()

bp = load_problem(a.problem)
model, tick = tick_model(bp)
pm = model.passive_ms
budgets = budgets_ms(bp, pm)
ctrl0 = TimeStampedLQG.from_bound(bp, gain="stationary")
try:
    grid = [float(v) for v in a.grid.split(",")]
except ValueError:
    ap.error(f"--grid {a.grid!r}: a comma-separated list of multipliers (numbers >= 0)")
if not grid or any(not (v >= 0.0) for v in grid):
    ap.error(f"--grid {a.grid!r}: every multiplier must be a number >= 0 (dimensionless)")
t0 = time.perf_counter()
rows = []
for lt in grid:
    for ly in grid:
        w = lqr_weights("wk", np.array([lt, ly, ctrl0.info["lambda"].get("force", 1e-6)]), pm["wk"], budgets)
        try:
            L = lqr_gain(tick, w)
        except ValueError as err:
            rows.append({"lambda_travel": lt, "lambda_tyre": ly, "error": str(err)})
            continue
        try:
            cert = certify_separation(dataclasses.replace(ctrl0, L=L[0]), bp, outputs=("wk", "travel", "tyre"))
        except DesignError as err:                      # e.g. no travel weight: a marginal loop
            rows.append({"lambda_travel": lt, "lambda_tyre": ly, "error": str(err)})
            continue
        rows.append({"lambda_travel": lt, "lambda_tyre": ly,
                     **{o: cert.worst[o]["ratio"] for o in ("wk", "travel", "tyre")}})
ok = [r for r in rows if "wk" in r and r["travel"] <= bp.budget_travel and r["tyre"] <= bp.budget_tyre]
best = min(ok, key=lambda r: r["wk"]) if ok else None
tightest = min((r for r in rows if "wk" in r), key=lambda r: max(r["travel"] / bp.budget_travel,
                                                               r["tyre"] / bp.budget_tyre))
print(json.dumps({"budgets": {"travel": bp.budget_travel, "tyre_load": bp.budget_tyre},
                  "own_multipliers": ctrl0.info["lambda"],
                  "best_within_budgets_for_every_pattern": best,
                  "lowest_worst_budget_use": tightest, "rows": rows,
                  "elapsed_s": time.perf_counter() - t0}, indent=1))

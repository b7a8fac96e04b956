"""Brute-force check of the robust receiver's loop under a moving fault (docs/bound.md, section 11).

python examples/bound/switched_decay.py RATES      # e.g. 0.06,0.2,1,10 [1/s]

The noise-free switched loop of netsus.control.receiver_certificate (exact tick maps, paper network,
the robust receiver of section 10: rho_f = 0.6, force_scale 600 N, budgets 0.994 / 0.9975) from a random
start, for rho = 0.6 + 0.4 sin(w t) at each rate (two seeds, random FIFO delivery) and for rho alternating
0.2 / 1 every tick (random, always-early and always-late delivery). Prints |xi| / |xi_0| at 1, 11, ..., 51 s. A
check of what the certificate claims, not a proof.
"""
import dataclasses
import json
import math
import sys

import numpy as np

from netsus.bound import load_problem
from netsus.control import receiver_certificate as rc
from netsus.control.timestamped import TimeStampedLQG

try:
    rates = [float(v) for v in sys.argv[1].split(",")]
except (IndexError, ValueError):
    raise SystemExit("switched_decay.py RATES: a comma-separated list of rates of change of rho [1/s], e.g. 0.06,0.2")
bp = load_problem("examples/bound/paper_network.toml")
design = dataclasses.replace(bp, budget_travel=0.994, budget_tyre=0.9975)
ctrl = TimeStampedLQG.from_bound(design, gain="stationary", filter_effectiveness=0.6, force_scale=600)
lp = rc.closed_loop(ctrl, bp)
modes, trans = rc.automaton(lp.N, bp.delay_ticks(bp.delay_min), bp.delay_ticks(bp.delay_max), False)
by = rc.by_source(trans)


def run(rho, ticks, seed, choose="random"):
    rng = np.random.default_rng(seed)
    mode = rc.Mode(0, ())
    xi = np.zeros(lp.dim(mode))
    xi[:2 * lp.n] = rng.standard_normal(2 * lp.n)
    n0, norms = np.linalg.norm(xi), []
    for k in range(ticks):
        opts = by[mode]
        tr = opts[rng.integers(len(opts))] if choose == "random" else (opts[0] if choose == "early" else opts[-1])
        r = rho(k)
        A = rc.tick_map(lp, tr, r, r)[0]
        xi = A[:, :lp.dim(mode)] @ xi
        mode = tr.dst
        if k % 400 == 399:
            norms.append(float(np.linalg.norm(xi) / n0))
    return norms


T = lp.T
out = {}
for nu in rates:
    w = nu / 0.4
    for seed in (1, 2):
        norms = run(lambda k: 0.6 + 0.4 * math.sin(w * k * T), int(60 / T), seed)
        out[f"rate {nu} seed {seed}"] = [f"{v:.2e}" for v in norms[::10]]
norms = run(lambda k: 1.0 if k % 2 else 0.2, int(60 / T), 1)
out["alternate 0.2/1 each tick"] = [f"{v:.2e}" for v in norms[::10]]
for name, ch in (("early", "early"), ("late", "late")):
    out[f"alternate, {name}"] = [f"{v:.2e}" for v in run(lambda k: 1.0 if k % 2 else 0.2, int(60 / T), 1, ch)[::10]]
print(json.dumps(out, indent=1))

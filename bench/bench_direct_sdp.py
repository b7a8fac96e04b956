"""Memory and time of a receiver certificate with its SDP assembled straight for Clarabel, against the same SDP
through cvxpy (the baseline), each in a fresh process so that its peak memory is its own.

    python bench/bench_direct_sdp.py [--proof rate|trigger] [--cells 2] [--delay-max 0.005]

The fast-network receiver of ``examples/sound/fast_problem_receiver.toml`` rebuilt for delays of 2 ms to
``--delay-max`` (0.005: the small chain of the tests; 0.010: the shipped 2-10 ms). ``--proof rate``: the
rate-bounded certificate (``netsus.control.rate_certificate``), ``--cells`` cells of 0.05 from rho = 0.6, rate
1 1/s; ``--proof trigger``: the proof behind the dynamic trigger at epsilon 0.1
(``netsus.control.trigger_certificate``) at rho = 1. Reports per backend the seconds in all and in the solver,
the peak resident memory [GB], the bound; and the ratios cvxpy / direct (nothing is asserted).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

from _timing import ROOT  # one BLAS thread, set before numpy loads

CHILD = """
import dataclasses, json, resource, sys, time
from netsus.control.timestamped import TimeStampedLQG
from netsus.design import load_problem
from netsus.design.sound_receiver import bound_problem
proof, backend, cells, dmax = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
bp = dataclasses.replace(bound_problem(load_problem("examples/sound/fast_problem_receiver.toml")), delay_max=dmax)
ctrl = TimeStampedLQG.from_bound(bp, gain="stationary", filter_effectiveness=0.7, force_scale=800.0,
                                 force_noise=14.0, silence=0.316)
t0 = time.perf_counter()
if proof == "rate":
    from netsus.control.rate_certificate import certify_receiver_random_rate
    r = certify_receiver_random_rate(ctrl, bp, rho_range=(0.6, 0.6 + 0.05 * cells), cells=cells, rate=1.0,
                                     backend=backend)
else:
    from netsus.control.trigger_certificate import certify_receiver_trigger
    c = certify_receiver_trigger(ctrl, bp, epsilon=0.1, rho_range=(1.0, 1.0), trigger="dynamic", backend=backend)
    r = {"solve_s": c.solve_s, "ratio": c.ratio, "status": c.status, "lmis_solved": c.lmis}
print(json.dumps({"seconds": time.perf_counter() - t0, "solve_s": r["solve_s"], "ratio": r["ratio"],
                  "status": r["status"], "lmis_solved": r["lmis_solved"],
                  "peak_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6}))
"""


def run(cells: int = 2, delay_max: float = 0.005, proof: str = "rate") -> dict:
    out = {"proof": proof, "cells": cells, "delay_max": delay_max}
    for backend in ("direct", "cvxpy"):
        t0 = time.perf_counter()
        res = subprocess.run([sys.executable, "-c", CHILD, proof, backend, str(cells), str(delay_max)], cwd=ROOT,
                             capture_output=True, text=True, check=True)
        out[backend] = json.loads(res.stdout.strip().splitlines()[-1])
        out[backend]["wall_s"] = time.perf_counter() - t0
    d, c = out["direct"], out["cvxpy"]
    out["memory_ratio"] = c["peak_gb"] / d["peak_gb"]
    out["time_ratio"] = c["seconds"] / d["seconds"]
    out["bound_difference"] = abs(c["ratio"] - d["ratio"])
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--proof", choices=("rate", "trigger"), default="rate")
    ap.add_argument("--cells", type=int, default=2)
    ap.add_argument("--delay-max", type=float, default=0.005)
    a = ap.parse_args()
    print(json.dumps(run(a.cells, a.delay_max, a.proof), indent=1))

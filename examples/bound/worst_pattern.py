"""The worst periodic FIFO delay pattern found for a designed receiver (netsus.control.delay_patterns).

python examples/bound/worst_pattern.py PROBLEM.toml RECEIVER.json [--rho 1 0.2] [--random 200] [--seed 0]
                                       [--adversary LO HI [--lyapunov phase|mode|path]] [--ticks 200000]
                                       [--out FILE.json]

PROBLEM.toml the receiver route's design problem (examples/sound/*_problem_receiver.toml), RECEIVER.json its
certificate. For each rho: the exact Wk RMS over passive at every constant delay, at every pattern of
period 2 and at --random random patterns of each period 3, 4, 5, 6 and 8 (delays in ticks of the controller
period, FIFO, every sample sent), then a local search from the worst. Prints JSON: a lower bound on the
worst case over delay patterns that do not depend on the vehicle's state, to set against the receiver
certificate's upper bound over every pattern. --adversary LO HI also proves the receiver certificate on
the piece [LO, HI] (netsus.control.receiver_certificate.certify_receiver, minutes) and simulates --ticks
ticks at rho = HI against three delay adversaries that see the state: greedy on that certificate's Lyapunov
function, always the latest delivery, random deliveries (netsus.control.delay_patterns.adversary_ratio).
--lyapunov: the certificate's Lyapunov matrices per tick phase (default, the design's), per mode or per
transition.
"""
import argparse
import dataclasses
import json
import sys

from netsus._io import atomic_write_json
from netsus.control.delay_patterns import adversary_ratio, worst_periodic_pattern
from netsus.control.receiver_certificate import LYAPUNOV, certify_receiver
from netsus.design import DesignError
from netsus.design.sound_receiver import load_receiver

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("problem")
ap.add_argument("receiver")
ap.add_argument("--rho", type=float, nargs="+", default=[1.0, 0.2])
ap.add_argument("--random", type=int, default=200)
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--adversary", type=float, nargs=2, default=None, metavar=("LO", "HI"))
ap.add_argument("--ticks", type=int, default=200_000)
ap.add_argument("--lyapunov", default="phase", choices=LYAPUNOV,
                help="the certificate's matrices per tick phase (default), mode or transition")
ap.add_argument("--out", default=None)
a = ap.parse_args()
try:
    bp, ctrl, _rho = load_receiver(a.problem, a.receiver)
    out = {"receiver": a.receiver,
           "rows": [worst_periodic_pattern(ctrl, bp, r, random_per_period=a.random, seed=a.seed) for r in a.rho]}
    if a.adversary:
        lo, hi = a.adversary
        periodic = dataclasses.replace(ctrl, silence=None, K_silence=None)
        cert = certify_receiver(periodic, bp, "wk", rho_range=(lo, hi), lyapunov=a.lyapunov)
        out["adversary"] = {"piece": [lo, hi], "lyapunov": a.lyapunov, "certificate_ratio": cert.ratio,
                            "solve_s": cert.solve_s, "lmis": cert.lmis,
                            "runs": [adversary_ratio(ctrl, bp, cert.lyapunov_matrices, hi, policy=pol, ticks=a.ticks,
                                                     seed=a.seed) for pol in ("greedy", "latest", "random")]}
except (ValueError, DesignError) as err:
    sys.exit(f"worst_pattern.py: {err}")
if a.out:
    atomic_write_json(a.out, out, strict=True)
print(json.dumps(out, indent=1))

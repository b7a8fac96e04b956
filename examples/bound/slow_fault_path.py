"""The guaranteed mean square along a sinusoidal fault, from a saved slow-fault certificate.

python examples/bound/slow_fault_path.py CERT.json [--mean 0.6] [--amplitude 0.3] [--omega 0.2]
                                         [--duration 1000] [--ticks-per-sample 8]

CERT.json: the output of ``examples/bound/receiver_certificate.py ... --pieces K --overlap ETA`` (e.g.
``examples/bound/robust_receiver_slow_fault.json``, the paper network's robust receiver). The path is
rho(t) = MEAN + AMPLITUDE sin(OMEGA t) (default: the paper's 0.6 + 0.3 sin(0.2 t)) at the certificate's
controller tick; ``netsus.control.receiver_certificate.path_bound`` sums the pieces' guaranteed decrease
along it, with the cost of every piece change (docs/bound.md, section 11). Prints JSON.
"""
import argparse
import json

import numpy as np

from netsus.control.receiver_certificate import path_bound

ap = argparse.ArgumentParser()
ap.add_argument("certificate")
ap.add_argument("--mean", type=float, default=0.6)
ap.add_argument("--amplitude", type=float, default=0.3)
ap.add_argument("--omega", type=float, default=0.2, help="[rad/s]")
ap.add_argument("--duration", type=float, default=1000.0, help="[s]")
ap.add_argument("--ticks-per-sample", type=int, default=8, help="N (paper network: 20 ms / 2.5 ms = 8)")
a = ap.parse_args()
try:
    with open(a.certificate) as f:
        doc = json.load(f)
except (OSError, json.JSONDecodeError) as err:
    raise SystemExit(f"slow_fault_path.py: cannot read the certificate {a.certificate!r}: {err}")
cert = doc.get("certificate", doc)
if not cert.get("proven"):
    raise SystemExit(f"slow_fault_path.py: {a.certificate} holds no proven certificate")
T = cert.get("slow_fault", {}).get("tick_s")
if T is None:
    raise SystemExit(f"slow_fault_path.py: {a.certificate} has no slow-fault certificate (run with --overlap)")
if not (a.duration > 0):
    raise SystemExit(f"slow_fault_path.py: --duration {a.duration} s must be > 0")
t = np.arange(int(round(a.duration / T))) * T
rho = a.mean + a.amplitude * np.sin(a.omega * t)
try:
    out = path_bound(cert, rho, a.ticks_per_sample)
except ValueError as err:
    raise SystemExit(f"slow_fault_path.py: {err}")
out["path"] = {"mean": a.mean, "amplitude": a.amplitude, "omega_rad_s": a.omega,
               "max_rate_per_s": abs(a.amplitude * a.omega), "duration_s": a.duration}
out["max_rate_proven_per_s"] = cert["slow_fault"]["max_rate_per_s"]
print(json.dumps(out, indent=1))

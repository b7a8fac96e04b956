"""Mean-square certificate of a designed receiver under i.i.d. uniform delays and a moving effectiveness with a
bounded rate (netsus.control.rate_certificate).

python examples/bound/rate_certificate.py PROBLEM.toml RECEIVER.json [--cells K] [--rate NU] [--rho-min R]
                                          [--rho-max R] [--margin M] [--out FILE.json]

PROBLEM.toml is the design problem of the receiver route (examples/sound/*_problem_receiver.toml),
RECEIVER.json its certificate (netsus design --out). Proves, with one Lyapunov function per chain state of the
random FIFO channel that moves with rho (linear between K + 1 knots, default 16 cells), a bound on the
long-run Wk RMS for delays independent per packet and uniform on the problem's interval and every
effectiveness path in [R_min, R_max] (default the problem's) with |d rho/dt| <= NU [1/s] (default 1), and
compares it with passive (one SDP: about 1.2 GB per cell on the fast network). Every inequality is re-checked
in numpy at the solver's point. Prints JSON; --out writes it.
"""
import argparse
import json
import sys

from netsus._io import atomic_write_json
from netsus.control.rate_certificate import certify_receiver_random_rate
from netsus.design import DesignError
from netsus.design.sound_receiver import load_receiver

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("problem")
ap.add_argument("receiver")
ap.add_argument("--cells", type=int, default=16)
ap.add_argument("--rate", type=float, default=1.0, help="largest |d rho/dt| [1/s] (default 1)")
ap.add_argument("--rho-min", type=float, default=None)
ap.add_argument("--rho-max", type=float, default=None)
ap.add_argument("--margin", type=float, default=1e-5)
ap.add_argument("--out", default=None)
a = ap.parse_args()


try:
    bp, ctrl, rng = load_receiver(a.problem, a.receiver, a.rho_min, a.rho_max)
    out = certify_receiver_random_rate(ctrl, bp, "wk", rho_range=rng, cells=a.cells, rate=a.rate,
                                       margin=a.margin)
except (ValueError, DesignError) as err:
    sys.exit(f"rate_certificate.py: {err}")
out["receiver"] = a.receiver
if a.out:
    atomic_write_json(a.out, out, strict=True)
print(json.dumps(out, indent=1))

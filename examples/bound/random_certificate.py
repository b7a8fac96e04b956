"""Mean-square certificate of a designed receiver under i.i.d. uniform delays (netsus.control.random_certificate).

python examples/bound/random_certificate.py PROBLEM.toml RECEIVER.json [--pieces K] [--rho-min R] [--rho-max R]
                                            [--margin M] [--jobs J] [--trigger integral|relative|dynamic]
                                            [--epsilon EPS] [--out FILE.json]

PROBLEM.toml is the design problem of the receiver route (examples/sound/*_problem_receiver.toml),
RECEIVER.json its certificate (netsus design --out). Proves, piece by piece (one LMI per chain state of
the random FIFO channel, every LMI re-checked in numpy), a bound on the long-run Wk RMS for delays
independent per packet and uniform on the problem's interval and every constant effectiveness in
[R_min, R_max] (default the problem's), and compares it with passive. With --trigger, behind that event
trigger instead (netsus.control.trigger_certificate: every sequence of sent and unsent samples it admits, the
unsent ones used by the receiver's silence rule; --epsilon the trigger's, default the receiver's silence).
Prints JSON; --out writes it.
"""
import argparse
import json
import sys

from netsus._io import atomic_write_json
from netsus.control.random_certificate import certify_receiver_random_pieces
from netsus.control.trigger_certificate import TRIGGERS
from netsus.design import DesignError
from netsus.design.sound_receiver import load_receiver, trigger_option


def _progress(c):
    r = c.info["rho_range"]
    print(f"piece [{r[0]:g}, {r[1]:g}]: {c.ratio:.4f} x passive ({c.status}, {c.solve_s:.0f} s)", file=sys.stderr,
          flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("problem")
    ap.add_argument("receiver")
    ap.add_argument("--pieces", type=int, default=16)
    ap.add_argument("--rho-min", type=float, default=None)
    ap.add_argument("--rho-max", type=float, default=None)
    ap.add_argument("--margin", type=float, default=1e-5)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--trigger", choices=TRIGGERS, default=None)
    ap.add_argument("--epsilon", type=float, default=None)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    try:
        bp, ctrl, (lo, hi) = load_receiver(a.problem, a.receiver, a.rho_min, a.rho_max)
        trig = trigger_option(ctrl, a.receiver, a.trigger, a.epsilon)
        out = certify_receiver_random_pieces(ctrl, bp, "wk", rho_range=(lo, hi), pieces=a.pieces,
                                             margin=a.margin, jobs=a.jobs, trigger=trig, progress=_progress)
    except (ValueError, DesignError) as err:
        sys.exit(f"random_certificate.py: {err}")
    out["receiver"] = a.receiver
    if a.out:
        atomic_write_json(a.out, out, strict=True)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":  # spawned processes (--jobs) import this file
    main()

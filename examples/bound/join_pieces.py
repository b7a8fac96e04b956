"""Join piece certificates of examples/bound/random_certificate.py or pattern_certificate.py into one claim
(random_certificate.join_pieces).

python examples/bound/join_pieces.py FILE.json [FILE.json ...] [--rho-min R] [--rho-max R] [--out FILE.json]

Each FILE is the JSON that random_certificate.py --out writes (one or more pieces of rho), or that
pattern_certificate.py --out writes (every delay pattern; delay law "every_fifo_pattern", which is never joined
with the i.i.d. one; each of its pieces covers every constant rho in it, whatever its rho model). Checks that every file
is proven and that all are for the same receiver, output, delay law and trigger, then says whether the pieces
cover every constant rho in [R_min, R_max] (default their union), the gaps if not, and the largest bound (each
rho takes the best piece that contains it). Prints JSON; --out writes it. Exit status 1 if the range is not
covered.
"""
import argparse
import json
import sys

from netsus._io import atomic_write_json
from netsus.control.random_certificate import join_pieces

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("files", nargs="+")
ap.add_argument("--rho-min", type=float, default=None)
ap.add_argument("--rho-max", type=float, default=None)
ap.add_argument("--out", default=None)
a = ap.parse_args()
if (a.rho_min is None) != (a.rho_max is None):
    sys.exit("join_pieces.py: give both --rho-min and --rho-max, or neither")


def joinable(d: dict) -> dict:
    """A pattern_certificate.py result in the shape join_pieces takes (random_certificate.py results unchanged)."""
    if "certificate" not in d:
        return d
    if not d.get("proven"):
        return {"proven": False, "rho_range": None}
    c = d["certificate"]
    return {"proven": bool(c["proven"]), "output": c["output"], "delay_model": "every_fifo_pattern",
            "trigger": c.get("trigger"), "receiver": d.get("receiver"), "passive_rms": c["passive_rms"],
            "pieces": c.get("pieces") or [{"rho_range": c["rho_range"], "ratio": c["ratio"]}]}


try:
    results = []
    for f in a.files:
        with open(f) as fh:
            results.append(joinable(json.load(fh)))
    out = join_pieces(results, None if a.rho_min is None else (a.rho_min, a.rho_max))
except (OSError, ValueError, KeyError) as err:
    sys.exit(f"join_pieces.py: {err}")
out["files"] = a.files
if a.out:
    atomic_write_json(a.out, out, strict=True)
print(json.dumps(out, indent=1))
sys.exit(0 if out["proven"] else 1)

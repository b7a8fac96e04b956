"""Cost of a piece proven with Lyapunov matrices that move with rho against the proof at its worst point, in one
process.

    python bench/bench_moving_lyapunov.py [--delay-max 0.005] [--rho-min 0.9] [--rho-max 1] [--repeat 1]

The shipped fast receiver (``examples/sound/fast_receiver_design.json``) for every FIFO delay pattern in
[2 ms, ``--delay-max``], behind the dynamic trigger at epsilon 0.1, per-mode matrices:

* ``point`` (the baseline): ``certify_receiver`` at the constant rho ``--rho-min`` alone (one set of matrices);
* ``piece``: ``certify_receiver(..., rho_model="constant", rho_lyapunov="quadratic", rho_grid=5)`` over
  [``--rho-min``, ``--rho-max``] (``P0 + rho P1 + rho^2 P2``, proven on the whole piece by the re-check);
* ``linear``: the same with ``rho_lyapunov="linear"`` (``P0 + rho P1``, session 26).

Reports seconds, LMIs and the proven Wk ratio of each, and the time ratios to the point (nothing is asserted). The default
delay range (1-2 ticks) keeps it to about 2 minutes; the full 2-10 ms range takes about 20 min a solve and
12.8 GB (docs/design-sound-receiver.md, last section).
"""
from __future__ import annotations

import argparse
import dataclasses
import json

from _timing import ROOT, best_of as _best  # one BLAS thread, set before numpy loads


def run(delay_max: float = 0.005, lo: float = 0.9, hi: float = 1.0, repeat: int = 1) -> dict:
    from netsus.control import load_controller
    from netsus.control.receiver_certificate import certify_receiver
    from netsus.design import load_problem
    from netsus.design.sound_receiver import bound_problem

    ctrl = load_controller(ROOT / "examples/sound/fast_receiver_design.json")
    bp = dataclasses.replace(bound_problem(load_problem(ROOT / "examples/sound/fast_problem_receiver.toml")),
                             delay_max=delay_max)
    kw = dict(lyapunov="mode", epsilon=0.1, trigger="dynamic")
    t_pt, pt = _best(lambda: certify_receiver(ctrl, bp, rho_range=(lo, lo), **kw), repeat)
    out = {"delay_max_s": delay_max, "rho_range": [lo, hi],
           "point": {"seconds": t_pt, "lmis": pt.lmis, "ratio": pt.ratio}}
    for key, form in (("piece", "quadratic"), ("linear", "linear")):
        t_pc, pc = _best(lambda: certify_receiver(ctrl, bp, rho_range=(lo, hi), rho_model="constant",
                                                  rho_lyapunov=form, rho_grid=5, **kw), repeat)
        out[key] = {"seconds": t_pc, "lmis": pc.lmis, "ratio": pc.ratio, "rho_grid": pc.info["rho_grid"],
                    "refine_rounds": pc.info["rho_refine_rounds"], "time_ratio": t_pc / t_pt}
    out["time_ratio"] = out["piece"]["time_ratio"]
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--delay-max", type=float, default=0.005)
    ap.add_argument("--rho-min", type=float, default=0.9)
    ap.add_argument("--rho-max", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    print(json.dumps(run(a.delay_max, a.rho_min, a.rho_max, a.repeat), indent=1))

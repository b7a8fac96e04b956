"""Cost of the periodic-path proof against the exact path figure without proof, in one process.

    python bench/bench_path_certificate.py [--net fast|paper] [--repeat 2]

Along the paper's rho(t) = 0.6 + 0.3 sin(0.2 t) (31.4 s, 12,566 controller ticks), for the shipped receiver
of ``examples/sound/NET_receiver_design.json`` with i.i.d. uniform delays, best of ``--repeat`` each:

* ``exact_path``: ``netsus.control.random_delay.receiver_mean_squares(rho=callable)``, two periods of the
  second-moment recursion from the stationary moments at rho(0), the second averaged (no proof, no error
  bound);
* ``path_certificate``: ``receiver_path_certificate``, the same recursion run to a proven contraction and
  a proven error bound (``netsus.control.jump_moments.periodic_path_moments``).

Reports the seconds of each, their ratio and the difference of the two Wk figures (nothing is asserted).
"""
from __future__ import annotations

import argparse
import json
import math

from _timing import ROOT, best_of as _best  # one BLAS thread, set before numpy loads


def run(net: str = "fast", repeat: int = 2) -> dict:
    from netsus.control import load_controller
    from netsus.control.random_delay import receiver_mean_squares, receiver_path_certificate
    from netsus.design import load_problem
    from netsus.design.sound_receiver import bound_problem

    p = load_problem(ROOT / f"examples/sound/{net}_problem_receiver.toml")
    ctrl = load_controller(ROOT / f"examples/sound/{net}_receiver_design.json")
    bp = bound_problem(p)
    t_exact, ex = _best(lambda: receiver_mean_squares(ctrl, bp, rho=lambda t: 0.6 + 0.3 * math.sin(0.2 * t)),
                        repeat)
    t_cert, ce = _best(lambda: receiver_path_certificate(ctrl, bp), repeat)
    return {"net": net, "exact_path_s": t_exact, "path_certificate_s": t_cert, "ratio": t_cert / t_exact,
            "wk_ratio_exact": ex["ratio"]["wk"], "wk_ratio_certificate": ce["ratio"]["wk"],
            "difference": abs(ex["ratio"]["wk"] - ce["ratio"]["wk"]), "contraction": ce["contraction"],
            "contraction_periods": ce["contraction_periods"]}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--net", choices=("fast", "paper"), default="fast")
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    print(json.dumps(run(a.net, a.repeat), indent=1))

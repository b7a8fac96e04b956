"""Cost of the proof behind the event trigger against the proof with every sample sent, in one process.

    python bench/bench_trigger_certificate.py [--net fast|paper] [--rho R] [--repeat 1]

For the shipped receiver of ``examples/sound/NET_receiver_design.json``, i.i.d. uniform delays, at the
single effectiveness ``--rho`` (default 1), best of ``--repeat`` each:

* ``every_sample_sent`` (the baseline): ``netsus.control.random_certificate.certify_receiver_random`` on the
  receiver without its silence rule (the FIFO chain of ``fifo_chain``);
* ``integral_trigger``: ``netsus.control.trigger_certificate.certify_receiver_trigger`` behind the paper's
  integral trigger with epsilon = the receiver's silence (the chain of ``triggered_fifo_chain``, one LMI per
  state and action of the trigger).

Reports seconds, chain states, LMIs and the proven Wk ratio of each, and the time ratio (nothing is
asserted). The trigger proof's solve may be repeated once with a tripled margin (``margins_tried``).
"""
from __future__ import annotations

import argparse
import dataclasses
import json

from _timing import ROOT, best_of as _best  # one BLAS thread, set before numpy loads


def run(net: str = "fast", rho: float = 1.0, repeat: int = 1) -> dict:
    from netsus.control import load_controller
    from netsus.control.random_certificate import certify_receiver_random
    from netsus.control.trigger_certificate import certify_receiver_trigger
    from netsus.design import load_problem
    from netsus.design.sound_receiver import bound_problem

    p = load_problem(ROOT / f"examples/sound/{net}_problem_receiver.toml")
    ctrl = load_controller(ROOT / f"examples/sound/{net}_receiver_design.json")
    bp = bound_problem(p)
    periodic = dataclasses.replace(ctrl, silence=None, K_silence=None)
    t_sent, sent = _best(lambda: certify_receiver_random(periodic, bp, "wk", rho_range=(rho, rho)), repeat)
    t_trig, trig = _best(lambda: certify_receiver_trigger(ctrl, bp, rho_range=(rho, rho), trigger="integral"),
                         repeat)
    return {"net": net, "rho": rho,
            "every_sample_sent": {"seconds": t_sent, "states": sent.modes, "lmis": sent.lmis, "ratio": sent.ratio},
            "integral_trigger": {"seconds": t_trig, "states": trig.modes, "lmis": trig.lmis, "ratio": trig.ratio,
                                 "epsilon": trig.info["trigger"]["epsilon"],
                                 "margins_tried": trig.info["margins_tried"]},
            "time_ratio": t_trig / t_sent}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--net", choices=("fast", "paper"), default="fast")
    ap.add_argument("--rho", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    print(json.dumps(run(a.net, a.rho, a.repeat), indent=1))

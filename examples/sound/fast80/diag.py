"""Step 1 of session 4: which tick-rate LTI controllers reach 80 % of the bound in the exact cost, and are they
stable when rho switches at the tick rate?  (docs/design-sound-direct.md, "Towards 80 % ... (session 4)")

    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/diag.py        # about 1 min

Exact cost: DirectCost (rho in {1, 0.6, 0.2} x d in {1..4} ticks); "alt radius": largest monodromy radius at
constant delay d = 1..4 with rho alternating 1 / 0.2 at the tick rate (common.alt_radius; > 1 = unstable, so no
certificate can exist); K(1): DC gain [N/(m/s^2)].
"""
import sys


sys.path.insert(0, "examples/sound/fast80")
from common import alt_radius, dc_gain, fmt, problem  # noqa: E402

from netsus.control import DOFController  # noqa: E402
from netsus.design.sound_direct import DirectCost, c2d, lti_lqg, truncate_discrete  # noqa: E402


def line(name, dc, M):
    s = dc.summary(*M)
    ar = max(alt_radius(dc, *M).values()) if s["stable"] else float("nan")
    print(f"{name:50s} {fmt(s)}; alt radius {ar:.5f}; K(1) {dc_gain(*M):9.1f}", flush=True)
    return s


def main():
    P = problem()
    dc = DirectCost(P)
    for f in ("examples/sound/fast_direct_controller_k200.json", "examples/sound/fast_direct_controller.json",
              "examples/sound/fast_direct_certified_blend092.json", "tests/estimation/fast_sound_controller.json"):
        line(f.split("/")[-1], dc, c2d(DOFController.load(f).at(1.0), dc.T))
    for lt, V in ((1.13, 0.05), (1.05, 0.05), (1.2, 0.05), (1.13, 0.02), (1.13, 0.2)):
        for d0 in (1, 2, 3, 4):
            full = lti_lqg(P, d0, {"travel": lt, "tyre": 0.0}, V)
            for o in (None, 14, 10, 7):
                if o is not None and o >= full[0].shape[0]:
                    continue
                try:
                    M = full if o is None else truncate_discrete(*full, o)
                except ValueError as e:
                    print(f"lti_lqg d0={d0} lam={lt} V={V} order {o}: {e}")
                    continue
                line(f"lti_lqg d0={d0} lam_t={lt} V={V} order {o or full[0].shape[0]}", dc, M)


if __name__ == "__main__":
    main()

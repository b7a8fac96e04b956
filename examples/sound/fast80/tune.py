"""Direct SLSQP tuning (sound_direct.direct_tune) with the tick-rate rho-switching constraint (session 4).

    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/tune.py START KMAX ALT MAXITER OUT.json [WALK]
        START: a DOFController JSON (e.g. examples/sound/fast_direct_controller_k200.json) or "lqg:D0:LAM:V:ORDER"
               (lti_lqg(problem, D0, {"travel": LAM, "tyre": 0}, V) truncated to ORDER)
        KMAX : |K| <= KMAX N/(m/s^2) at 0, 0.05, 0.1 Hz (0: no limit)
        WALK : optional "L:THR": radius per sample <= THR on every closed age walk of length <= L with every
               per-tick rho pattern on {1, 0.2} (common.FastWalks: switched_model's lifted radius)
        ALT  : alt radius <= ALT (monodromy radius at constant delay d = 1..4 with rho alternating 1 / 0.2 at the
               tick rate, common.alt_radius; 0: no such constraint)

Cost: DirectCost(problem, margin=0.999, gain_limit=...) on rho {1, 0.6, 0.2} x d {1..4} (as examples/sound/direct.py
tune), SLSQP with restarts; the alt-radius and walk constraints are appended to the shape constraints (AltCost).
"""
import sys
import time

import numpy as np

sys.path.insert(0, "examples/sound/fast80")
from common import FastWalks, all_walks, alt_radius, dc_gain, fmt, problem, BOUND_PCT  # noqa: E402

from netsus.control import DOFController  # noqa: E402
from netsus.design.sound_direct import DirectCost, c2d, d2c_modal, direct_tune, lti_lqg, truncate_discrete  # noqa: E402


class AltCost(DirectCost):
    """DirectCost + ``alt_max - alt_radius >= 0`` (scaled by 100) for each constant delay and alternating rho pattern,
    and optionally walk-radius constraints, appended to the library's shape constraints (gain and pole limits)."""

    def __init__(self, problem, alt_max=0.0, **kw):
        super().__init__(problem, **kw)
        self.alt_max = float(alt_max)
        self.n_alt = 2 * len(self.delays) if self.alt_max > 0 else 0
        self.fw = None

    def add_walks(self, fw, thr):
        """Also ``thr - radius per sample >= 0`` (x 100) on every walk of ``fw`` (a common.FastWalks)."""
        self.fw, self.walk_thr = fw, float(thr)

    @property
    def n_shape(self) -> int:
        return super().n_shape + self.n_alt + (len(self.fw.walks) if self.fw is not None else 0)

    def shape_constraints(self, Ad, Bd, C):
        out = [super().shape_constraints(Ad, Bd, C)]
        if self.n_alt:
            r = alt_radius(self, Ad, Bd, C)
            out.append(np.array([100.0 * (self.alt_max - v) for v in r.values()]))
        if self.fw is not None:
            if Ad.shape[0] != self.fw.nc:
                raise ValueError("order changed")
            out.append(100.0 * (self.walk_thr - self.fw.radii(Ad, Bd, C)))
        return np.concatenate(out)


def start_of(spec, P, T):
    if spec.startswith("lqg:"):
        _, d0, lam, V, order = spec.split(":")
        full = lti_lqg(P, int(d0), {"travel": float(lam), "tyre": 0.0}, float(V))
        return truncate_discrete(*full, int(order))
    return c2d(DOFController.load(spec).at(1.0), T)


def main(start, kmax, alt, maxiter, out, walk=None):
    P = problem()
    gl = () if kmax <= 0 else tuple((f, kmax) for f in (0.0, 0.05, 0.1))
    dc = AltCost(P, alt_max=alt, margin=0.999, gain_limit=gl)
    ev = DirectCost(P)
    M0 = start_of(start, P, dc.T)
    m0 = d2c_modal(*M0, dc.T)          # the continuous start direct_tune uses (may have one more state)
    M0 = c2d(m0, dc.T)
    if walk:
        L, thr = walk.split(":")
        fw = FastWalks(P, M0[0].shape[0], [])
        fw.walks = all_walks(fw.mdl, int(L))
        dc.add_walks(fw, float(thr))
        r0 = fw.radii(*M0)
        print(f"walk constraints: {len(fw.walks)} walks (length <= {L}, rho patterns on 1 / 0.2), radius per sample "
              f"<= {thr}; start max {r0.max():.5f} at {fw.walks[int(np.argmax(r0))]}", flush=True)
    print("start:", fmt(ev.summary(*M0)), "alt", round(max(alt_radius(ev, *M0).values()), 5), "K(1)",
          round(dc_gain(*M0), 1), "constraints", np.round(dc.shape_constraints(*M0), 4), flush=True)
    t0 = time.time()
    ctrl, info = direct_tune(P, m0, cost=dc, maxiter=maxiter, method="slsqp", verbose=True)
    M = info["discrete"]
    s = ev.summary(*M)
    ar = max(alt_radius(ev, *M).values())
    wr = dc.fw.radii(*M).max() if getattr(dc, "fw", None) is not None else float("nan")
    print(f"tuned (order {ctrl.order}): {fmt(s)}; walk max {wr:.5f}; alt {ar:.5f}; K(1) {dc_gain(*M):.1f}; constraints "
          f"{np.round(dc.shape_constraints(*M), 4)}; {time.time() - t0:.0f} s, {info['evaluations']} evaluations, "
          f"{info['message']}", flush=True)
    DOFController((ctrl,), (1.0,), name=f"fast80 direct (order {ctrl.order}, K_max {kmax:g}, alt radius <= {alt:g})",
                  info={"worst_wk_pct": s.get("worst_wk_pct"), "pct_of_bound": 100 * s.get("worst_wk_pct", 0) / BOUND_PCT,
                        "alt_radius": ar, "walk": walk, "walk_radius_max": wr, "start": start, "kmax": kmax, "alt_max": alt, "maxiter": maxiter,
                        "source": "examples/sound/fast80/tune.py"}).save(out)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), sys.argv[5],
         sys.argv[6] if len(sys.argv) > 6 else None)

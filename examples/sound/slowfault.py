"""A slowly developing fault on the fast network (issue 4, session 5; docs/design-sound-direct.md,
"A slowly developing fault (session 5)").

    python examples/sound/slowfault.py tune KMAX POLE OUT.json [MAXITER]
        # the direct route's tuning, i.e. design()'s own candidate (sound.direct_candidate with [sound]
        # gain_limit = KMAX, pole_limit = POLE): SLSQP on the exact sampled-data cost from the tick-rate LQG
        # at d_m, |K| <= KMAX N/(m/s^2) at 0 / 0.05 / 0.1 Hz, every controller pole left of -POLE rad/s
        # (0: no pole limit)
    python examples/sound/slowfault.py certify CTRL.json RATE [P_MAX [PIECES [LO HI]]]
        # certify_switched (age, M = 0, output "paper") with |d rho/dt| <= RATE 1/s (0: constant fault;
        # "none": rho switching every tick, the default claim), rho_pieces = PIECES (default 1), on the
        # effectiveness interval [LO, HI] (default the problem's [0.2, 1]; LO = HI: one fixed rho);
        # prints the verdict, writes nothing

Run from the repository root with OMP_NUM_THREADS=1. The certified design itself, end to end through the
library: ``netsus design examples/sound/fast_problem_slowfault.toml --method sound --out CTRL.json --json``.
Simulation: ``python examples/sound/direct.py simrms CTRL.json``; exact table: ``direct.py check CTRL.json``.
"""
import sys
import time

import numpy as np

sys.path.insert(0, "examples/sound")
import direct  # noqa: E402

from netsus.bound import bound, load_problem as load_bound  # noqa: E402
from netsus.control import DOFController  # noqa: E402
from netsus.design.problem import SoundOptions  # noqa: E402
from netsus.design.sound import _tuning_cost, direct_candidate  # noqa: E402
from netsus.design.sound_direct import DirectCost, c2d  # noqa: E402
from netsus.design.switched import certify_switched  # noqa: E402


def tune(kmax: float, pole: float, out: str, maxiter: int = 300):
    P = direct.problem()
    opts = SoundOptions(route="direct", gain_limit=kmax, pole_limit=pole, maxiter=maxiter)
    t0 = time.time()
    ctrl, info = direct_candidate(P, opts)
    dc = _tuning_cost(P, opts)                                              # the cost direct_candidate tuned
    M = c2d(ctrl, dc.T)
    B = bound(load_bound(direct.BOUND), objectives=("wk",)).improvement_pct["wk"]
    s = DirectCost(P).summary(*M)
    slow = float(np.max(np.linalg.eigvals(ctrl.A).real))
    print(f"K_max {kmax:g}, pole limit {pole:g} rad/s: {direct.fmt(s)}  [{100 * s['worst_wk_pct'] / B:.1f} % of the "
          f"bound {B:.2f} %]; slowest controller pole {slow:.3f} rad/s; shape constraints "
          f"{np.round(dc.shape_constraints(*M), 4)}; {time.time() - t0:.0f} s, {info['evaluations']} evaluations")
    DOFController((ctrl,), (1.0,), name=f"sound-direct (order {ctrl.order}, K_max {kmax:g}, pole limit {pole:g} rad/s)",
                  info={"worst_wk_pct": s["worst_wk_pct"], "kmax": kmax, "pole_limit": pole, "maxiter": maxiter,
                        "source": "examples/sound/slowfault.py"}).save(out)


def certify(path: str, rate: str, p_max: float = 1e6, pieces: int = 1, interval=None):
    from netsus.design.problem import FaultSpec

    P = direct.problem()
    if interval is not None:
        lo, hi = interval
        P = P.replace(faults=FaultSpec(effectiveness_min=lo, effectiveness_max=hi, vertices=(hi, lo) if hi > lo else (hi,)))
    per_tick = None if rate == "none" else float(rate) * P.network.controller_period
    t0 = time.time()
    c = certify_switched(P, DOFController.load(path).at(1.0), max_missed=0, rho_rate=per_tick, bisect_rtol=0.05,
                         p_max=p_max, **({} if per_tick is None else {"rho_pieces": pieces}))
    print(f"{path}: rho in [{P.faults.effectiveness_min:g}, {P.faults.effectiveness_max:g}], rate {rate} 1/s "
          f"({per_tick} per tick), {pieces} piece(s), p_max {p_max:g}: certified {c.certified}, gamma {c.gamma}, "
          f"{c.status}: {c.message}; {time.time() - t0:.0f} s, {c.n_lmis} LMIs of size {c.lmi_size}, "
          f"{c.n_variables} variables, {c.n_solves} solves")


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "tune":
        tune(float(args[0]), float(args[1]), args[2], int(args[3]) if len(args) > 3 else 300)
    elif cmd == "certify":
        certify(args[0], args[1], float(args[2]) if len(args) > 2 else 1e6, int(args[3]) if len(args) > 3 else 1,
                (float(args[4]), float(args[5])) if len(args) > 5 else None)
    else:
        raise SystemExit(__doc__)

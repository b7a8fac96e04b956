"""Screen and certify a controller of examples/sound/fast80 (session 4).

    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/certify.py screen CTRL.json [ALPHA]
        exact checks on 9 rho x 4 delays, alt radius, walk radius / exact gains (backoff_direct.walks), 1 min
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/certify.py certify CTRL.json ALPHA OUT.json|- [RTOL]
        the same + certify_switched(problem, alpha K, max_missed=0, bisect_rtol=RTOL (default 3.0),
        try_direct=False) (age LMI, output "paper"); writes OUT.json (with the certificate in info) if proven
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/certify.py altwalk CTRL.json [ALPHA]
        simulator: constant 7.5 ms delay, periodic transmission, rho alternating 1 / 0.2 every tick
        (the K200-diverging pattern of tests/design/test_direct_rho_switching.py), 20 s from a bump
"""
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, "examples/sound/fast80")
sys.path.insert(0, "examples/sound")
from common import alt_radius, dc_gain, problem  # noqa: E402
import backoff_direct as bd  # noqa: E402

from netsus.control import DOFController  # noqa: E402
from netsus.design.sound_direct import DirectCost, c2d  # noqa: E402
from netsus.design.switched import certify_switched  # noqa: E402


def load(path, alpha=1.0):
    return bd.scaled(DOFController.load(path).at(1.0), alpha)


def screen(path, alpha=1.0):
    m = load(path, alpha)
    e = bd.exact(m)
    dc = DirectCost(problem())
    M = c2d(m, dc.T)
    rows = DirectCost(problem(), rhos=(0.2,)).summary(*M)
    w = bd.walks(m, L_max=8, L_mixed=6, n_random=30, n_gain=6, verbose=False)
    out = {"path": path, "alpha": alpha, **e, "wk_pct_rho0.2_worst": rows.get("worst_wk_pct"),
           "alt_radius": max(alt_radius(dc, *M).values()), "K(1)": dc_gain(*M),
           **{k: w[k] for k in ("max_radius", "max_radius_per_sample", "argmax", "n_walks_radius_ge_1",
                                "max_periodic_gain", "max_gain_walk")}}
    print(json.dumps(out, default=str), flush=True)
    return out


def certify(path, alpha, out=None, rtol=3.0):
    s = screen(path, alpha)
    m = load(path, alpha)
    t0 = time.perf_counter()
    cert = certify_switched(problem(), m, max_missed=0, bisect_rtol=rtol, try_direct=False)
    r = {"path": path, "alpha": alpha, "bisect_rtol": rtol, "certified": cert.certified, "gamma": cert.gamma,
         "status": cert.status, "message": cert.message, "solve_seconds": cert.solve_seconds,
         "wall_seconds": time.perf_counter() - t0, "n_solves": cert.n_solves,
         "min_margin": (min(cert.margins.values()) if cert.margins else None), "n_lmis": cert.n_lmis,
         "lmi_size": cert.lmi_size}
    print(json.dumps(r, default=str), flush=True)
    if cert.certified and out:
        c = DOFController((m,), (1.0,), name=f"fast80 {alpha:g} x {path.split('/')[-1]} (certified, switched age LMI)",
                          info={"method": "sound-direct, session 4", "alpha": alpha, "base": path, "gamma": cert.gamma,
                                "certificate": cert.to_dict(), "exact": s, "source": "examples/sound/fast80/certify.py",
                                "units": "input y [m/s^2], output u [N]"})
        c.save(out + ".tmp")
        os.replace(out + ".tmp", out)
        print("wrote", out)
    return r


def altwalk(path, alpha=1.0):
    """Constant 7.5 ms delay, periodic TX, rho = 1 / 0.2 on alternate ticks (both phases) and constant rho,
    20 s from a 20 mm bump (as tests/design/test_direct_rho_switching.py, 20 s instead of 10 s):
    max |x1| over the last 10 % of the run / max over the first 10 %."""
    from netsus.faults import Constant, Custom
    from netsus.network import ConstantDelay, Network, PeriodicTrigger
    from netsus.road import Bump
    from netsus.sim import simulate

    TC = 0.0025
    p = problem()
    ctrl = DOFController((load(path, alpha),), (1.0,))
    cases = {"rho 1 on odd ticks": Custom(lambda t: np.where(np.floor(t / TC + 1e-9).astype(int) % 2 == 1, 1.0, 0.2)),
             "rho 1 on even ticks": Custom(lambda t: np.where(np.floor(t / TC + 1e-9).astype(int) % 2 == 0, 1.0, 0.2)),
             "rho 1": Constant(1.0), "rho 0.2": Constant(0.2)}
    for name, fault in cases.items():
        r = simulate(p.plant, Bump(height=0.02, length=1.0, speed=10.0, start=0.1), 20.0, controller=ctrl,
                     network=Network(sample_period=0.005, delay=ConstantDelay(0.0075), seed=1),
                     trigger=PeriodicTrigger(), fault=fault)
        x = np.abs(r.x[:, 0])
        n = x.size
        print(f"{name}: late / early max |x1| = {x[-n // 10:].max() / x[: n // 10].max():.3e}", flush=True)


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "screen":
        screen(sys.argv[2], float(sys.argv[3]) if len(sys.argv) > 3 else 1.0)
    elif cmd == "certify":
        certify(sys.argv[2], float(sys.argv[3]), None if sys.argv[4] == "-" else sys.argv[4],
                float(sys.argv[5]) if len(sys.argv) > 5 else 3.0)
    elif cmd == "altwalk":
        altwalk(sys.argv[2], float(sys.argv[3]) if len(sys.argv) > 3 else 1.0)

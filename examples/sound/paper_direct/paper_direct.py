"""The sound method's direct route on the PAPER network (h 20 ms, tau 10-50 ms, rho in [0.2, 1]), session 4.

docs/design-sound-direct.md, section "Paper network, direct route (session 4)"; README.md in this folder.
Every command from the repository root, single-threaded:

    export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
    python examples/sound/paper_direct/paper_direct.py starts                  # candidate starts (a), (b), (a'):
                                   # tick-rate LQG at d0 ticks, RMS-travel multiplier LT, sensor noise V, scaled
    python examples/sound/paper_direct/paper_direct.py tune D0 LT V ORDER OUT.json [MAXITER [KMAX [RESTARTS]]]
                                   # SLSQP on the exact cost (DirectCost(margin 0.999), |K| <= KMAX at 0, 0.05,
                                   # 0.1 Hz, default 200 = the [sound] default) from lti_lqg(D0, LT, V) truncated;
                                   # tuning grid rho {1, 0.2} x every 2nd delay tick; best point kept in OUT.json.best.npz
    python examples/sound/paper_direct/paper_direct.py retune CTRL.json ORDER OUT.json [MAXITER]  # the same from
                                   # the continuous balanced truncation of CTRL.json to ORDER states
    python examples/sound/paper_direct/paper_direct.py truncate CTRL.json ORDER OUT.json   # continuous balanced
                                   # truncation (the age LMI's size grows with the order: keep it low)
    python examples/sound/paper_direct/paper_direct.py simrms CTRL.json   # simulated RMS travel / tyre load vs passive
    python examples/sound/paper_direct/paper_direct.py from-npz OUT.json.best.npz OUT.json   # a stopped run's best
    python examples/sound/paper_direct/paper_direct.py check CTRL.json [ALPHA ...]   # exact table (9 rho x 17
                                   # delays) + the method's own check (sound_lqg.evaluate) of alpha * K
    python examples/sound/paper_direct/paper_direct.py walks CTRL.json ALPHA         # periodic age walks: largest
                                   # lifted radius per sample (screen; >= 1 means no certificate can exist)
    python examples/sound/paper_direct/paper_direct.py probe CTRL.json ALPHA [GAMMA] # one margin solve of the age
                                   # LMI at gamma = 2105 (a screen, never a certificate)
    python examples/sound/paper_direct/paper_direct.py certify CTRL.json ALPHA [OUT.json|- [RTOL]]
                                   # certify_switched(problem, alpha K, max_missed 0, output "paper", age): the
                                   # certificate of design(method="sound"); writes OUT.json if proven

"Exact" = ``sound_direct.DirectCost``: 400 Hz sampled-data covariance, periodic transmission every 20 ms,
constant delay d = 4..20 ticks (10-50 ms), plant input rho u; worst Wk = smallest Wk RMS improvement over
passive over the delays at rho = 1; "all rho" = over 9 rho in [0.2, 1]. Bound 8.0 % (docs/bound.md, sec. 7).
"""
import json
import math
import os
import sys
import time

import numpy as np

from netsus.control import ControllerMatrices, DOFController
from netsus.design import load_problem
from netsus.design.sound_direct import DirectCost, c2d, direct_tune, lti_lqg, truncate_discrete

HERE = os.path.dirname(os.path.abspath(__file__))
PROBLEM = "examples/paper/problem.toml"
BOUND_PCT = 8.0          # netsus bound examples/bound/paper_network.toml (docs/bound.md, section 7)
GAIN_HZ = (0.0, 0.05, 0.1)


def problem():
    return load_problem(PROBLEM).replace(objective="comfort")


def scaled(m: ControllerMatrices, alpha: float) -> ControllerMatrices:
    """u = alpha K y (as ``sound.scaled``)."""
    return ControllerMatrices(A=m.A, B=alpha * m.B, C=m.C)


def fmt(s):
    if not s["stable"]:
        bad = [(r["rho"], r["d"]) for r in s["rows"] if not r["stable"]]
        return f"loop unstable at {len(bad)} of {len(s['rows'])} (rho, d) points, e.g. {bad[:2]}"
    acc = max(r["acc_ratio"] for r in s["rows"])
    return (f"worst Wk {s['worst_wk_pct']:.3f} % (mean {s['mean_wk_pct']:.2f}) at rho=1, all rho {s['worst_wk_pct_all_rho']:.3f} %,"
            f" travel {s['travel_ratio']:.4f} tyre {s['tyre_ratio']:.4f} acc {acc:.4f}")


def starts():
    P = problem()
    dc = DirectCost(P)
    print("delays (ticks):", dc.delays, " rhos:", dc.rhos)

    def line(tag, M):
        rad = float(np.max(np.abs(np.linalg.eigvals(M[0]))))
        print(f"{tag}: order {M[0].shape[0]}, controller spectral radius {rad:.4f}; {fmt(dc.summary(*M))}", flush=True)

    W = {"travel": 1.13, "tyre": 0.0}
    print("(a) default weights (travel 1.13, V 0.05), design delay smallest / mean / largest:")
    for d0 in (4, 12, 20):
        line(f"  d0 = {d0}", lti_lqg(P, d0, W, 0.05))
    print("(b) the d0 = 4 start scaled, u = alpha K y:")
    full = lti_lqg(P, 4, W, 0.05)
    for a in (0.5, 0.1, 0.01, 0.001):
        line(f"  alpha {a}", (full[0], a * full[1], full[2]))
    print("(a') larger sensor-noise knob V (the hold between 20 ms samples, which the LTI model cannot represent):")
    for d0 in (4, 8, 12, 20):
        for lt in (0.3, 1.13):
            for V in (1.0, 3.0, 10.0, 30.0):
                line(f"  d0 = {d0}, LT {lt}, V {V}", lti_lqg(P, d0, {"travel": lt, "tyre": 0.0}, V))
    print("(a') truncations of d0 = 8, LT 1.13, V 10:")
    M = lti_lqg(P, 8, W, 10.0)
    for o in (10, 7, 5, 3):
        line(f"  order {o}", truncate_discrete(*M, o))


class CheckpointCost(DirectCost):
    """DirectCost that saves the best penalised point so far to ``path`` (.npz; a run can be stopped any time)."""

    def __init__(self, *a, path=None, **kw):
        super().__init__(*a, **kw)
        self.path, self.best, self.last_save = path, math.inf, 0.0

    def __call__(self, Ad, Bd, C):
        J = super().__call__(Ad, Bd, C)
        if J < self.best:
            self.best = J
            if self.path and time.time() - self.last_save > 20:
                np.savez(self.path, Ad=Ad, Bd=Bd, C=C, J=J)
                self.last_save = time.time()
        return J


# tuning grid (the checks use every delay tick and 9 rho): every second delay tick, rho at the two vertices;
# measured 0.056 s per SLSQP evaluation instead of 0.138 s on the full 3 x 17 grid (order 7)
TUNE_RHOS = (1.0, 0.2)
TUNE_DELAYS = tuple(range(4, 21, 2))


def tune(d0, lt, V, order, out, maxiter=300, kmax=200.0, restarts=1):
    P = problem()
    gl = tuple((f, kmax) for f in GAIN_HZ) if kmax > 0 else ()
    dc = CheckpointCost(P, margin=0.999, gain_limit=gl, rhos=TUNE_RHOS, delays=TUNE_DELAYS,
                        path=out + ".best.npz")     # as sound.direct_candidate, on the coarser grid
    full = lti_lqg(P, d0, {"travel": lt, "tyre": 0.0}, V)
    M0 = truncate_discrete(*full, order) if full[0].shape[0] > order else full
    t0 = time.time()
    ctrl, info = direct_tune(P, M0, cost=dc, maxiter=maxiter, method="slsqp", verbose=True, restarts=restarts)
    s0, s = dc.summary(*M0), dc.summary(*info["discrete"])
    print(f"start (lti_lqg d0={d0} LT={lt} V={V}, truncated to {order}): {fmt(s0)}")
    if gl:
        print("low-frequency gain constraints 1 - |K|^2/Kmax^2:", np.round(dc.gain_constraints(*info["discrete"]), 4))
    print(f"tuned (continuous order {ctrl.order}): {fmt(s)}  [{100 * s['worst_wk_pct'] / BOUND_PCT:.1f} % of the "
          f"bound {BOUND_PCT} %]  {time.time() - t0:.0f} s, {info['evaluations']} evaluations, {info['message']}")
    DOFController((ctrl,), (1.0,), name=f"sound-direct, paper network (order {ctrl.order}, SLSQP on the exact cost)",
                  info={"worst_wk_pct": s["worst_wk_pct"], "start": {"d0": d0, "travel": lt, "V": V, "order": order},
                        "gain_limit": kmax, "source": "examples/sound/paper_direct/paper_direct.py",
                        "units": "input y [m/s^2], output u [N]"}).save(out)
    print("wrote", out)


def retune(path, order, out, maxiter=100, kmax=200.0, restarts=1):
    """SLSQP (as :func:`tune`) from the continuous balanced truncation of a controller file to ``order`` states.

    The order matters for the certificate: the age LMI has 24 matrices of size 9 + order on the paper network."""
    from netsus.design.sound_lqg import balanced_truncation

    P = problem()
    gl = tuple((f, kmax) for f in GAIN_HZ) if kmax > 0 else ()
    dc = CheckpointCost(P, margin=0.999, gain_limit=gl, rhos=TUNE_RHOS, delays=TUNE_DELAYS, path=out + ".best.npz")
    m0 = balanced_truncation(load(path), order)
    t0 = time.time()
    ctrl, info = direct_tune(P, m0, cost=dc, maxiter=maxiter, method="slsqp", verbose=True, restarts=restarts)
    full = DirectCost(P)
    s0, s = full.summary(*c2d(m0, full.T)), full.summary(*info["discrete"])
    print(f"start ({path} truncated to {order}): {fmt(s0)}")
    print(f"tuned (continuous order {ctrl.order}): {fmt(s)}  [{100 * s['worst_wk_pct'] / BOUND_PCT:.1f} % of the bound]"
          f"  {time.time() - t0:.0f} s, {info['evaluations']} evaluations, {info['message']}")
    DOFController((ctrl,), (1.0,), name=f"sound-direct, paper network (order {ctrl.order}, SLSQP on the exact cost)",
                  info={"worst_wk_pct": s["worst_wk_pct"], "start": {"file": path, "truncated_to": order},
                        "gain_limit": kmax, "source": "examples/sound/paper_direct/paper_direct.py retune",
                        "units": "input y [m/s^2], output u [N]"}).save(out)
    print("wrote", out)


def exact(m: ControllerMatrices):
    """Exact checks on 9 rho x 17 delays (DirectCost) and the method's own check (sound_lqg.evaluate)."""
    from netsus.design.sound_lqg import evaluate
    from netsus.design.sound_tune import CostModel

    P = problem()
    lo, hi = P.faults.effectiveness_min, P.faults.effectiveness_max
    dc = DirectCost(P, rhos=tuple(np.linspace(hi, lo, 9)))
    s = dc.summary(*c2d(m, dc.T))
    ev = evaluate(CostModel(P), m, P)
    meth = {"method_exact_ok": ev["ok"], "method_lifted_radius": ev["lifted_radius"],
            "method_worst_wk_pct": ev["worst_wk_pct"]}
    if not s["stable"]:
        return {"stable": False, "ok": False, **meth}
    acc = max(r["acc_ratio"] for r in s["rows"])
    ok = s["travel_ratio"] <= 1.0 and s["tyre_ratio"] <= 1.0 and acc <= 1.0 and s["worst_wk_pct_all_rho"] >= 0.0
    return {"stable": True, "ok": bool(ok), "worst_wk_pct": s["worst_wk_pct"], "mean_wk_pct": s["mean_wk_pct"],
            "worst_wk_pct_all_rho": s["worst_wk_pct_all_rho"], "travel_ratio": s["travel_ratio"],
            "tyre_ratio": s["tyre_ratio"], "acc_ratio": acc, "pct_of_bound": 100 * s["worst_wk_pct"] / BOUND_PCT,
            "worst_delay_ticks": min((r for r in s["rows"] if r["rho"] == hi), key=lambda r: r["wk_pct"])["d"], **meth}


def load(path):
    return DOFController.load(path).at(1.0)


def walks(m, L_max=16, n_random=40, seed=0):
    """Largest lifted radius per sample over periodic admissible walks on the age graph (screen)."""
    sys.path.insert(0, os.path.join(HERE, ".."))
    from backoff_direct import closed_walks, walk_radius
    from netsus.design.switched import random_age_walk, switched_model

    mdl = switched_model(problem(), m, max_missed=0)
    t0 = time.perf_counter()
    cyc = closed_walks(mdl, L_max)
    rows = []
    for c in cyc:
        for r in (1.0, 0.2):
            rows.append((walk_radius(mdl, c, [r] * len(c)), c, (r,) * len(c)))
    rng = np.random.default_rng(seed)
    for i in range(n_random):
        a = random_age_walk(mdl, 200, rng, p_new=float(rng.uniform(0.2, 0.8)))
        idx = [(i0, j0) for i0 in range(len(a)) for j0 in range(i0 + 2, min(len(a), i0 + 80)) if a[j0] == a[i0] and j0 - i0 >= 8]
        if not idx:
            continue
        i0, j0 = idx[int(rng.integers(len(idx)))]
        c = tuple(int(x) for x in a[i0:j0])
        for rr in ((1.0,) * len(c), (0.2,) * len(c), tuple(float(x) for x in rng.choice([1.0, 0.2], len(c)))):
            rows.append((walk_radius(mdl, c, rr), c, rr))
    rows.sort(key=lambda x: -x[0] ** (mdl.N / len(x[1])))
    r0 = rows[0]
    res = {"n_cycles": len(cyc), "n_walks": len(rows), "max_radius_per_sample": r0[0] ** (mdl.N / len(r0[1])),
           "argmax_ages": list(r0[1]), "argmax_rhos": list(r0[2]),
           "n_radius_ge_1": sum(1 for x in rows if x[0] >= 1), "seconds": time.perf_counter() - t0}
    print(json.dumps(res))
    return res


def probe(m, gamma=None):
    """One margin solve of the age LMI at gamma = 2105 (certify_switched's ceiling): backoff_direct.margin_probe
    on the paper problem."""
    sys.path.insert(0, os.path.join(HERE, ".."))
    from backoff_direct import margin_probe

    r = margin_probe(problem(), m, gamma)
    print(json.dumps(r))
    return r


def certify(path, alpha, out=None, bisect_rtol=0.02):
    from netsus.design.sound import LYAPUNOV
    from netsus.design.switched import certify_switched

    m = scaled(load(path), alpha)
    e = exact(m)
    print(json.dumps({"alpha": alpha, **e}, default=str), flush=True)
    t0 = time.perf_counter()
    cert = certify_switched(load_problem(PROBLEM), m, max_missed=0, output="paper", lyapunov=LYAPUNOV,
                            bisect_rtol=bisect_rtol)
    r = {"alpha": alpha, "certified": cert.certified, "gamma": cert.gamma, "status": cert.status,
         "message": cert.message, "solve_seconds": cert.solve_seconds, "wall_seconds": time.perf_counter() - t0,
         "n_solves": cert.n_solves, "min_margin": (min(cert.margins.values()) if cert.margins else None),
         "n_lmis": cert.n_lmis, "lmi_size": cert.lmi_size, "n_variables": cert.n_variables}
    print(json.dumps(r, default=str), flush=True)
    if cert.certified and out:
        d = cert.to_dict()
        # as netsus.design.certificate: proven = LMI certified (numpy re-check passed) and the exact lifted
        # check at every (rho, constant delay) of the grid agrees
        d["proven"] = bool(cert.certified) and bool(e.get("stable"))
        c = DOFController((m,), (1.0,), name=f"sound-direct paper network x {alpha:g} (certified, switched age LMI)",
                          info={"method": "sound-direct back-off (paper network)", "alpha": alpha, "gamma": cert.gamma,
                                "certificate": d, "exact": e, "base": path,
                                "source": "examples/sound/paper_direct/paper_direct.py",
                                "units": "input y [m/s^2], output u [N]"})
        c.save(out)  # atomic: DOFController.save writes a temporary file, then renames
        print("wrote", out)
    return r


def simrms(path):
    """examples/sound/simulate.py's run (ISO B 20 m/s, 120 s, seed 11, uniform delays 10-50 ms seed 4, integral
    trigger eps^2 = 0.1, h_M = 1 s) on the paper network: direct.simrms with this PROBLEM."""
    sys.path.insert(0, os.path.join(HERE, ".."))
    from direct import simrms as simrms_on

    simrms_on(path, PROBLEM, digits=3)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    cmd, a = sys.argv[1], sys.argv[2:]
    if cmd == "starts":
        starts()
    elif cmd == "tune":
        tune(int(a[0]), float(a[1]), float(a[2]), int(a[3]), a[4], int(a[5]) if len(a) > 5 else 300,
             float(a[6]) if len(a) > 6 else 200.0, int(a[7]) if len(a) > 7 else 1)
    elif cmd == "truncate":        # truncate CTRL.json ORDER OUT.json: continuous balanced truncation (sound_lqg)
        from netsus.design.sound_lqg import balanced_truncation
        mt = balanced_truncation(load(a[0]), int(a[1]))
        DOFController((mt,), (1.0,), name=f"sound-direct, paper network, balanced truncation to order {mt.order}",
                      info={"base": a[0], "source": "examples/sound/paper_direct/paper_direct.py truncate",
                            "units": "input y [m/s^2], output u [N]"}).save(a[2])
        print(json.dumps({"wrote": a[2], **exact(mt)}, default=str))
    elif cmd == "simrms":
        simrms(a[0])
    elif cmd == "retune":          # retune CTRL.json ORDER OUT.json [MAXITER]
        retune(a[0], int(a[1]), a[2], int(a[3]) if len(a) > 3 else 100)
    elif cmd == "from-npz":        # from-npz BEST.npz OUT.json: a stopped tuning's best point as a controller file
        from netsus.design.sound_direct import d2c_modal
        z = np.load(a[0])
        m = d2c_modal(z["Ad"], z["Bd"], z["C"], problem().network.controller_period)
        DOFController((m,), (1.0,), name="sound-direct, paper network (best point of a stopped SLSQP run)",
                      info={"source": "examples/sound/paper_direct/paper_direct.py from-npz", "J": float(z["J"]),
                            "units": "input y [m/s^2], output u [N]"}).save(a[1])
        print("wrote", a[1], "order", m.order, "J", float(z["J"]))
    elif cmd == "check":
        m = load(a[0])
        for al in (a[1:] or ["1"]):
            print(json.dumps({"alpha": float(al), **exact(scaled(m, float(al)))}, default=str), flush=True)
    elif cmd == "walks":
        walks(scaled(load(a[0]), float(a[1])))
    elif cmd == "probe":
        probe(scaled(load(a[0]), float(a[1])), float(a[2]) if len(a) > 2 else None)
    elif cmd == "certify":
        certify(a[0], float(a[1]), a[2] if len(a) > 2 and a[2] != "-" else None, float(a[3]) if len(a) > 3 else 0.02)
    else:
        raise SystemExit(__doc__)

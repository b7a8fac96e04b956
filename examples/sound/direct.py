"""Direct fixed-order DOFC tuning on the exact sampled-data cost (issue 4, docs/design-sound-direct.md).

    python examples/sound/direct.py diagnose                      # the diagnosis table (about 1 min)
    python examples/sound/direct.py tune ORDER OUT.json [MAXITER [KMAX [NOISE]]]  # LTI-LQG start (d = d_m), SLSQP;
                                      # KMAX: |K| <= KMAX N/(m/s^2) at 0, 0.05, 0.1 Hz; NOISE: white noise on
                                      # every sample in the cost [(m/s^2)^2] (0.17 stands for the random delays'
                                      # jitter in the travel, docs/design-sound-direct.md, "Random delays, exactly")
    python examples/sound/direct.py retune CTRL.json TRAVEL OUT.json [MAXITER [KMAX]]  # SLSQP warm-started
                                      # from CTRL.json with the RMS travel budget TRAVEL x passive (default 150, 1000)
    python examples/sound/direct.py check CTRL.json                # exact table: 9 rho x every delay tick
    python examples/sound/direct.py simrms CTRL.json [PROBLEM.toml] # simulated RMS travel / tyre load vs passive
    python examples/sound/direct.py simvar CTRL.json               # 60 s: constant vs random delay, trigger vs periodic

Problem: examples/sound/fast_problem.toml (comfort), bound: examples/bound/fast_network.toml.
"""
import dataclasses
import json
import math
import sys
import time

import numpy as np

from netsus.bound import bound, load_problem as load_bound
from netsus.bound import core
from netsus.bound.lqg import PeriodicController, build_controller, closed_loop_mean_squares
from netsus.bound.model import OUTPUTS
from netsus.control import DOFController
from netsus.design import load_problem
from netsus.design.sound_direct import DirectCost, c2d, direct_tune, lti_lqg, truncate_discrete

PROBLEM = "examples/sound/fast_problem.toml"
BOUND = "examples/bound/fast_network.toml"
SOUND = "tests/estimation/fast_sound_controller.json"


def problem():
    return load_problem(PROBLEM).replace(objective="comfort")


def fmt(s, top=1.0):
    if not s["stable"]:
        bad = [(r["rho"], r["d"]) for r in s["rows"] if not r["stable"]]
        return f"unstable at (rho, d) {bad[:3]}"
    return (f"worst Wk {s['worst_wk_pct']:6.2f} % (mean {s['mean_wk_pct']:5.2f}) at rho=1, "
            f"worst over rho {s['worst_wk_pct_all_rho']:5.2f} %, travel {s['travel_ratio']:.4f}, tyre {s['tyre_ratio']:.4f}")


def diagnose():
    P = problem()
    dc = DirectCost(P)
    BP = load_bound(BOUND)
    br = bound(BP, objectives=("wk",))
    B = br.improvement_pct["wk"]
    print(f"bound (LQG at d_m) {B:.3f} %, achievable (LQG at d_M) {br.achievable['improvement_pct']['wk']:.3f} %")
    pm = dc.pm

    def per(pc, rho, d):     # the periodic LQG designed at pc.d, run with delay d (same phase logic, shifted)
        s = d - pc.d
        idx = [(p - s) % pc.N for p in range(pc.N)]
        q = PeriodicController(T=pc.T, N=pc.N, d=d, A=pc.A[idx], B=pc.B[idx], C=rho * pc.C[idx],
                               D=rho * pc.D[idx], L=pc.L, K=pc.K)
        try:
            ms = dict(zip(OUTPUTS, map(float, closed_loop_mean_squares(dc.cm.tick, q))))
        except ValueError:
            return None
        return 100 * (1 - math.sqrt(ms["wk"] / pm["wk"])), math.sqrt(ms["travel"] / pm["travel"]), math.sqrt(ms["tyre"] / pm["tyre"])

    model, tick = core._setup(BP)
    print("\n(b, c) periodic LQG designed at delay d0 (dual multipliers of the bound), exact cost at (rho, d):")
    for d0 in dc.delays:
        est, sols = core._solve(BP, model, tick, dc.N, d0, ("wk",))
        pc = build_controller(tick, est, sols["wk"].L)
        for r in dc.rhos:
            cells = []
            for d in dc.delays:
                v = per(pc, r, d)
                cells.append("unstable" if v is None else f"{v[0]:6.2f} (t {v[1]:.3f}, f {v[2]:.3f})")
            print(f"  d0={d0} rho={r}: " + " | ".join(cells))
    print("\n(e) budgets:")
    for name, kw in (("no travel budget", {"budget_travel": 100.0}), ("no tyre budget", {"budget_tyre": 100.0}),
                     ("no budgets", {"budget_travel": 100.0, "budget_tyre": 100.0})):
        print(f"  {name}: bound {bound(dataclasses.replace(BP, **kw), objectives=('wk',)).improvement_pct['wk']:.2f} %")
    print("\n(a, d) LTI controllers at 400 Hz (exact cost over rho in", dc.rhos, "x d in", dc.delays, "):")
    s = dc.summary(*c2d(DOFController.load(SOUND).at(1.0), dc.T))
    print(f"  current sound design (order 6): {fmt(s)}  [{100 * s.get('worst_wk_pct', 0) / B:.0f} % of bound]")
    for lt, V in ((1.13, 0.05), (1.13, 0.2), (1.3, 0.1)):
        full = lti_lqg(P, min(dc.delays), {"travel": lt, "tyre": 0.0}, V)
        for o in (None, 10, 7, 5):
            M = full if o is None else truncate_discrete(*full, o)
            s = dc.summary(*M)
            print(f"  LTI LQG d={min(dc.delays)} lam_travel={lt} V={V} order {o or full[0].shape[0]}: {fmt(s)}"
                  + (f"  [{100 * s['worst_wk_pct'] / B:.0f} %]" if s["stable"] else ""))


def tune(order, out, maxiter=300, kmax=None, noise=0.0):
    """SLSQP from the LTI LQG (d = d_m, lam_travel = 1.13, V = 0.05) truncated to ``order``; ``kmax``:
    |K| <= kmax N/(m/s^2) at 0, 0.05 and 0.1 Hz (None: no low-frequency limit); ``noise`` the cost's sensor
    variance [(m/s^2)^2] (``DirectCost(sensor_variance=...)``)."""
    P = problem()
    gl = () if kmax is None else tuple((f, kmax) for f in (0.0, 0.05, 0.1))
    dc = DirectCost(P, margin=0.999, gain_limit=gl, sensor_variance=noise)
    full = lti_lqg(P, min(dc.delays), {"travel": 1.13, "tyre": 0.0}, 0.05)
    M0 = truncate_discrete(*full, order)
    t0 = time.time()
    ctrl, info = direct_tune(P, M0, cost=dc, maxiter=maxiter, method="slsqp", verbose=True)
    B = bound(load_bound(BOUND), objectives=("wk",)).improvement_pct["wk"]
    s0, s = dc.summary(*M0), dc.summary(*info["discrete"])
    print(f"start (LTI LQG truncated to {order}): {fmt(s0)}")
    if gl:
        print("low-frequency gain constraints 1 - |K|^2/Kmax^2:", np.round(dc.gain_constraints(*info["discrete"]), 4))
    print(f"tuned (continuous order {ctrl.order}): {fmt(s)}  [{100 * s['worst_wk_pct'] / B:.1f} % of the bound {B:.2f} %]"
          f"  {time.time() - t0:.0f} s, {info['evaluations']} evaluations")
    DOFController((ctrl,), (1.0,), name=f"sound-direct (order {ctrl.order}, SLSQP on the exact cost)",
                  info={"worst_wk_pct": s["worst_wk_pct"], "source": "examples/sound/direct.py"}).save(out)


def retune(path, travel, out, maxiter=150, kmax=1000.0):
    """SLSQP warm-started from the controller file ``path`` with the RMS travel budget ``travel`` x passive
    (a margin for what the integral trigger adds in simulation; the exact cost assumes periodic transmission)."""
    P = problem()
    P = dataclasses.replace(P, objective_spec=dataclasses.replace(P.objective_spec, travel_rms_budget=travel))
    dc = DirectCost(P, margin=0.999, gain_limit=tuple((f, kmax) for f in (0.0, 0.05, 0.1)))
    M0 = c2d(DOFController.load(path).at(1.0), dc.T)
    t0 = time.time()
    ctrl, info = direct_tune(P, M0, cost=dc, maxiter=maxiter, method="slsqp", verbose=False)
    B = bound(load_bound(BOUND), objectives=("wk",)).improvement_pct["wk"]
    s0, s = dc.summary(*M0), dc.summary(*info["discrete"])
    print(f"start ({path}): {fmt(s0)}")
    print(f"travel budget {travel:g}: {fmt(s)}  [{100 * s['worst_wk_pct'] / B:.1f} % of the bound {B:.2f} %]"
          f"  {time.time() - t0:.0f} s")
    DOFController((ctrl,), (1.0,), name=f"sound-direct (order {ctrl.order}, SLSQP, travel budget {travel:g})",
                  info={"worst_wk_pct": s["worst_wk_pct"], "source": "examples/sound/direct.py retune"}).save(out)


def check(path):
    P = problem()
    lo, hi = P.faults.effectiveness_min, P.faults.effectiveness_max
    dc = DirectCost(P, rhos=tuple(np.linspace(hi, lo, 9)))
    s = dc.summary(*c2d(DOFController.load(path).at(1.0), dc.T))
    print(fmt(s))
    for r in s["rows"]:
        print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()}))


def simrms(path, problem_path=PROBLEM, digits=2):
    """The simulation of examples/sound/simulate.py (ISO B 20 m/s, 120 s, seed 11, uniform delays seed 4,
    integral trigger) on the network of ``problem_path``, reporting RMS suspension travel and RMS dynamic
    tyre load against passive (Wk to ``digits`` decimals)."""
    from netsus.faults import Sinusoid
    from netsus.network import IntegralTrigger, Network, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    p = load_problem(problem_path)
    net = p.network
    road = ISO8608Road(road_class="B", speed=20.0, duration=120.0, seed=11)
    network = Network(sample_period=net.sensor_period, delay=UniformDelay(net.delay_min, net.delay_max), seed=4)
    ctrl = DOFController.load(path)

    def run(c, fault):
        r = simulate(p.plant, road, 120.0, controller=c, network=network, trigger=IntegralTrigger(), fault=fault)
        m = r.metrics(settle=2.0)
        wk = [v for k, v in m.items() if "wk" in k.lower() and "rms" in k.lower()][0]
        k0 = int(np.searchsorted(r.t, 2.0))
        tyre = np.asarray(r.tyre_load)[k0:]
        return wk, float(np.sqrt(np.mean(np.asarray(r.x)[k0:, 0] ** 2))), float(np.std(tyre)), r.transmission_rate

    pw, pt, pf, _ = run(None, 1.0)
    for name, fault in (("rho=1", 1.0), ("rho=0.2", 0.2), ("rho(t)=0.6+0.3sin(0.2t)", Sinusoid(0.6, 0.3, 0.2))):
        w, t, f, rate = run(ctrl, fault)
        print(f"{name}: Wk {100 * (1 - w / pw):.{digits}f} %, RMS travel {t / pt:.4f} x passive, "
              f"RMS dynamic tyre load {f / pf:.4f} x passive, TX rate {rate:.3f}")


def simvar(path):
    """Travel offset from held samples: constant vs uniform delays, integral trigger vs periodic transmission."""
    from netsus.network import IntegralTrigger, Network, PeriodicTrigger, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    p = load_problem(PROBLEM)
    net = p.network
    road = ISO8608Road(road_class="B", speed=20.0, duration=60.0, seed=11)
    ctrl = DOFController.load(path)

    def run(c, lo, hi, trig):
        network = Network(sample_period=net.sensor_period, delay=UniformDelay(lo, hi), seed=4)
        r = simulate(p.plant, road, 60.0, controller=c, network=network, trigger=trig, fault=1.0)
        m = r.metrics(settle=2.0)
        wk = [v for k, v in m.items() if "wk" in k.lower() and "rms" in k.lower()][0]
        k0 = int(np.searchsorted(r.t, 2.0))
        x1 = np.asarray(r.x)[k0:, 0]
        return wk, float(np.sqrt(np.mean(x1 ** 2))), float(np.mean(x1)), r.transmission_rate

    for lo, hi in ((0.002, 0.002), (0.010, 0.010), (0.002, 0.010)):
        for tn, mk in (("integral", IntegralTrigger), ("periodic", PeriodicTrigger)):
            pw, pt, _, _ = run(None, lo, hi, mk())
            w, t, mean, rate = run(ctrl, lo, hi, mk())
            print(f"tau U[{lo}, {hi}] {tn}: Wk {100 * (1 - w / pw):.2f} %, RMS travel {t / pt:.4f} x passive, "
                  f"mean travel {1e3 * mean:.3f} mm, TX rate {rate:.3f}")


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "diagnose":
        diagnose()
    elif cmd == "tune":
        tune(int(sys.argv[2]), sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 300,
             float(sys.argv[5]) if len(sys.argv) > 5 else None, float(sys.argv[6]) if len(sys.argv) > 6 else 0.0)
    elif cmd == "check":
        check(sys.argv[2])
    elif cmd == "retune":
        retune(sys.argv[2], float(sys.argv[3]), sys.argv[4], int(sys.argv[5]) if len(sys.argv) > 5 else 150,
               float(sys.argv[6]) if len(sys.argv) > 6 else 1000.0)
    elif cmd == "simrms":
        simrms(sys.argv[2], *sys.argv[3:4])
    elif cmd == "simvar":
        simvar(sys.argv[2])

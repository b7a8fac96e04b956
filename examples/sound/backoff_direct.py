"""Back-off of the direct-tuned K_max = 200 controller to a certified one (issue 4, fast network).

docs/design-sound-direct.md, section "Back-off to a certified controller (session 3)".

One command for every screen number of the section (measured 1-1.5 min; no certificate):

    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/backoff_direct.py table

and with the certificates and controller files too (sequential, about 75 min on one core):

    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/backoff_direct.py all

Single steps:

    python examples/sound/backoff_direct.py walks CTRL.json [ALPHA [L_MAX]]   # periodic admissible age walks:
                                   # largest lifted spectral radius (rho = 1, 0.2, mixed) and exact gain
    python examples/sound/backoff_direct.py screen ALPHA [ALPHA ...]           # exact checks + walk radius of
                                   # alpha * K200 (u = alpha K y), no certificate
    python examples/sound/backoff_direct.py blend A B                         # screen u = A K200 y + B K_sound y
    python examples/sound/backoff_direct.py probe ALPHA [GAMMA]               # one margin solve of the age LMI
                                   # at gamma = 2105 (certify_switched's ceiling): a screen, never a certificate
    python examples/sound/backoff_direct.py certify ALPHA [OUT.json|- [RTOL]]  # screen + certify_switched (age,
                                   # M = 0, bisect_rtol = RTOL, default 0.02); writes OUT.json if certified
                                   # (temp file, then rename)
    python examples/sound/backoff_direct.py certify-blend A B [OUT.json|- [RTOL [nodirect]]]  # the same for the
                                   # blend; "nodirect": certify_switched(try_direct=False), no stage-1 solve

Simulation of a written controller: ``examples/sound/simulate.py examples/sound/fast_problem.toml CTRL.json``
and ``examples/sound/direct.py simrms CTRL.json``.

Everything with ``OMP_NUM_THREADS=1`` from the repository root. "Exact" = ``DirectCost`` (400 Hz
sampled-data covariance at constant delay d in {1..4} ticks, periodic transmission), worst Wk at
rho = 1; budgets RMS travel / tyre load / acceleration <= 1.0 x passive and Wk never worse than passive on
9 rho in [0.2, 1] x 4 delays. "Walk radius": spectral radius of the monodromy of the switched model
(``switched.switched_model``, M = 0, output "paper") over one period of a periodic walk on the held-age
graph (``switched.age_graph``); >= 1 for one admissible walk means no certificate can exist.
"""
import itertools
import json
import math
import sys
import time

import numpy as np

from netsus.control import ControllerMatrices, DOFController
from netsus.design import load_problem
from netsus.design.sound_direct import DirectCost, c2d
from netsus.design.switched import (age_graph, certify_switched, constant_delay_modes, periodic_sequence_gain,
                                    random_age_walk, switched_model)

PROBLEM = "examples/sound/fast_problem.toml"
K200 = "examples/sound/fast_direct_controller_k200.json"
SOUND = "tests/estimation/fast_sound_controller.json"
BOUND_PCT = 12.79      # netsus bound examples/bound/fast_network.toml (docs/design-sound-direct.md)


def problem():
    return load_problem(PROBLEM).replace(objective="comfort")


def scaled(m: ControllerMatrices, alpha: float) -> ControllerMatrices:
    """u = alpha K y (as ``sound.scaled``)."""
    return ControllerMatrices(A=m.A, B=alpha * m.B, C=m.C)


def closed_walks(mdl, L_max):
    """Every closed walk of length <= L_max on the age graph, as an age tuple starting at its smallest rotation."""
    ages, trans = age_graph(mdl)
    succ = {a: [b for (x, b) in trans if x == a] for a in ages}
    seen = set()
    out = []

    def canon(c):
        rots = [c[i:] + c[:i] for i in range(len(c))]
        return min(rots)

    def dfs(path):
        if len(path) > L_max:
            return
        for b in succ[path[-1]]:
            if b == path[0]:
                c = canon(tuple(path))
                if c not in seen:
                    seen.add(c)
                    out.append(c)
            if len(path) < L_max:
                dfs(path + [b])

    for a in ages:
        dfs([a])
    return out


def walk_radius(mdl, ages, rhos):
    """Spectral radius of the product of the mode matrices along one period of the walk."""
    P = np.eye(mdl.n)
    for a, r in zip(ages, rhos):
        A, _ = mdl.mode_matrices(a % mdl.N, a // mdl.N, float(r))
        P = A @ P
    return float(np.max(np.abs(np.linalg.eigvals(P))))


def walk_gain(mdl, ages, rhos):
    ages = list(ages)
    n0 = ages[0] % mdl.N
    return periodic_sequence_gain(mdl, [a // mdl.N for a in ages], list(rhos), n0=n0)


def walks(m: ControllerMatrices, L_max=8, L_mixed=6, n_random=40, n_gain=12, seed=0, verbose=True):
    """Largest lifted spectral radius / exact gain over periodic admissible walks (see the module docstring)."""
    P = problem()
    mdl = switched_model(P, m, max_missed=0)
    t0 = time.perf_counter()
    cyc = closed_walks(mdl, L_max)
    res = {"n_cycles": len(cyc), "L_max": L_max}
    rows = []
    for c in cyc:
        for r in (1.0, 0.2):
            rows.append((walk_radius(mdl, c, [r] * len(c)), c, (r,) * len(c)))
    # per-tick mixed rho (vertices 0.2 / 1) on the shorter cycles
    nmix = 0
    for c in cyc:
        if len(c) > L_mixed:
            continue
        for rr in itertools.product((1.0, 0.2), repeat=len(c)):
            if len(set(rr)) > 1:
                rows.append((walk_radius(mdl, c, rr), c, rr)); nmix += 1
    res["n_mixed"] = nmix
    rng = np.random.default_rng(seed)
    nr = 0
    for i in range(n_random):
        Lh = int(rng.integers(10, 41))
        a = random_age_walk(mdl, 4 * Lh, rng, p_new=float(rng.uniform(0.2, 0.8)))
        # a periodic admissible walk: a closed sub-walk a[i..j) with a[j] = a[i]
        idx = [(i0, j0) for i0 in range(len(a)) for j0 in range(i0 + 2, len(a)) if a[j0] == a[i0] and j0 - i0 >= 8]
        if not idx:
            continue
        i0, j0 = idx[int(rng.integers(len(idx)))]
        c = tuple(int(x) for x in a[i0:j0])
        for rr in ((1.0,) * len(c), (0.2,) * len(c), tuple(float(x) for x in rng.choice([1.0, 0.2], len(c)))):
            rows.append((walk_radius(mdl, c, rr), c, rr)); nr += 1
    res["n_random"] = nr
    # growth per sensor period (N ticks): radius ** (N / L), comparable across walk lengths
    rows.sort(key=lambda x: -x[0] ** (mdl.N / len(x[1])))
    res["max_radius"] = max(x[0] for x in rows)
    res["max_radius_per_sample"] = rows[0][0] ** (mdl.N / len(rows[0][1]))
    res["argmax"] = {"ages": list(rows[0][1]), "rhos": list(rows[0][2]), "radius": rows[0][0]}
    res["n_walks_radius_ge_1"] = sum(1 for x in rows if x[0] >= 1)
    for r in (1.0, 0.2):
        sub = [x for x in rows if set(x[2]) == {r}]
        res[f"max_radius_rho{r:g}"] = max(x[0] for x in sub)
        res[f"max_radius_per_sample_rho{r:g}"] = sub[0][0] ** (mdl.N / len(sub[0][1]))
        res[f"argmax_rho{r:g}"] = list(sub[0][1])
    # constant delays (periodic transmission): d = 1..4 ticks
    const = {}
    for d in range(mdl.d_min, mdl.d_max + 1):
        sl = constant_delay_modes(mdl, d, mdl.N)
        for r in (1.0, 0.2):
            g, rad = periodic_sequence_gain(mdl, sl, [r] * mdl.N)
            const[f"d={d},rho={r:g}"] = (g, rad)
    res["constant_delay_gain"] = {k: v[0] for k, v in const.items()}
    res["constant_delay_radius"] = {k: v[1] for k, v in const.items()}
    # exact gains: the n_gain cycles of largest radius (< 1), the constant delays
    gains = []
    done = set()
    for rad, c, rr in rows:
        if rad >= 1 or (c, rr) in done:
            continue
        done.add((c, rr))
        g, _ = walk_gain(mdl, c, rr)
        gains.append((g, rad, c, rr))
        if len(gains) >= n_gain:
            break
    # plus random periodic walks with per-tick random rho (not selected by radius)
    for i in range(n_gain):
        Lh = int(rng.integers(4, 16)) * mdl.N
        a = random_age_walk(mdl, 3 * Lh, rng)
        idx = [(i0, j0) for i0 in range(len(a)) for j0 in range(i0 + 2, len(a)) if a[j0] == a[i0]]
        i0, j0 = idx[int(rng.integers(len(idx)))]
        c = tuple(int(x) for x in a[i0:j0])
        rr = tuple(float(x) for x in rng.uniform(0.2, 1.0, len(c)))
        rad = walk_radius(mdl, c, rr)
        g = walk_gain(mdl, c, rr)[0] if rad < 1 else math.inf
        gains.append((g, rad, c, rr))
    gains.sort(key=lambda x: -x[0])
    cg = max(res["constant_delay_gain"].values())
    res["max_periodic_gain"] = max(gains[0][0], cg)
    res["max_gain_walk"] = ({"ages": list(gains[0][2]), "rhos": [round(x, 3) for x in gains[0][3]]}
                            if gains[0][0] >= cg else "constant delay")
    res["seconds"] = time.perf_counter() - t0
    if verbose:
        print(json.dumps(res, indent=1, default=str))
    return res


def exact(m: ControllerMatrices):
    """Exact checks on 9 rho x 4 delays (DirectCost)."""
    P = problem()
    lo, hi = P.faults.effectiveness_min, P.faults.effectiveness_max
    dc = DirectCost(P, rhos=tuple(np.linspace(hi, lo, 9)))
    s = dc.summary(*c2d(m, dc.T))
    if not s["stable"]:
        return {"stable": False, "ok": False}
    acc = max(r["acc_ratio"] for r in s["rows"])
    ok = s["travel_ratio"] <= 1.0 and s["tyre_ratio"] <= 1.0 and acc <= 1.0 and s["worst_wk_pct_all_rho"] >= 0.0
    return {"stable": True, "ok": bool(ok), "worst_wk_pct": s["worst_wk_pct"], "mean_wk_pct": s["mean_wk_pct"],
            "worst_wk_pct_all_rho": s["worst_wk_pct_all_rho"], "travel_ratio": s["travel_ratio"],
            "tyre_ratio": s["tyre_ratio"], "acc_ratio": acc, "pct_of_bound": 100 * s["worst_wk_pct"] / BOUND_PCT}


def base():
    return DOFController.load(K200).at(1.0)


def blend(a: float, b: float) -> ControllerMatrices:
    """u = a K200 y + b K_sound y (parallel connection, order 8 + 6)."""
    k1, k2 = base(), DOFController.load(SOUND).at(1.0)
    import scipy.linalg as sla
    return ControllerMatrices(A=sla.block_diag(k1.A, k2.A), B=np.vstack([a * k1.B, b * k2.B]), C=np.hstack([k1.C, k2.C]))


def screen(alpha, L_max=8, b=None):
    m = scaled(base(), alpha) if b is None else blend(alpha, b)
    e = exact(m)
    w = walks(m, L_max=L_max, L_mixed=6, n_random=30, n_gain=6, verbose=False)
    out = {"alpha": alpha, **({} if b is None else {"b_sound": b}), **e, **{k: w[k] for k in ("max_radius", "max_radius_per_sample", "argmax",
           "n_walks_radius_ge_1", "max_radius_rho1", "max_radius_rho0.2", "max_periodic_gain", "max_gain_walk")}}
    print(json.dumps(out, default=str))
    return out


def probe(alpha, gamma=None):
    """One margin solve of the age LMI at a fixed (large) gamma: the last probe of ``certify_switched``'s search.

    ``t* <= margin`` there means ``certify_switched`` cannot certify at any gamma up to its ceiling (t*(gamma^2) is
    non-decreasing); ``t* > margin`` only says a full ``certify_switched`` call is worth running. Never a
    certificate: nothing is concluded from it except "skip". Same matrices, scaling and solver settings as
    ``certify_switched`` (``switched._lmi_blocks``, ``_balance``, ``_solve_clean``).
    """
    r = {"alpha": alpha, **margin_probe(problem(), scaled(base(), alpha), gamma)}
    print(json.dumps(r))
    return r


def margin_probe(P, m, gamma=None):
    """The margin solve of :func:`probe` for problem ``P`` and controller matrices ``m`` (also used by
    examples/sound/paper_direct/paper_direct.py): the age LMI at ``gamma`` (default the ceiling, g = 1e4)."""
    import cvxpy as cp
    from netsus.design import switched as sw

    mdl = switched_model(P, m, max_missed=0)
    gref = sw.passive_continuous_gain(P, "paper")
    gval = 1e4 if gamma is None else (gamma / gref) ** 2          # certify_switched's g_max = 1e4 by default
    Dg = sw._balance(mdl, mdl.rho_max)
    Di = np.linalg.inv(Dg)
    n, S = mdl.n, mdl.S
    sc = 1.0 / (gref * math.sqrt(mdl.T / S))
    Bw, Lw = Di @ mdl.Bw, sc * mdl.Lw
    nl = Lw.shape[0]
    keys, blocks = sw._lmi_blocks(mdl, "age", Di, Dg, sc)
    Pv = {k: cp.Variable((n, n), symmetric=True) for k in keys}
    t = cp.Variable()
    size = 2 * n + S + nl
    cons = []
    for (_lab, kl, kr, A, Lx) in blocks:
        Pk, Pn = Pv[kl], Pv[kr]
        Mx = cp.bmat([[Pk, np.zeros((n, S)), A.T @ Pn, Lx.T], [np.zeros((S, n)), gval * np.eye(S), Bw.T @ Pn, Lw.T],
                      [Pn @ A, Pn @ Bw, Pn, np.zeros((n, nl))], [Lx, Lw, np.zeros((nl, n)), np.eye(nl)]])
        cons.append(0.5 * (Mx + Mx.T) >> t * np.eye(size))
    cons += [Pv[k] << 1e6 * np.eye(n) for k in keys] + [t <= 1.0]
    prob = cp.Problem(cp.Maximize(t), cons)
    st, secs = sw._solve_clean(prob, "CLARABEL", False)
    r = {"gamma": math.sqrt(gval) * gref, "status": st, "t_star": None if t.value is None else float(t.value),
         "margin": 1e-7, "seconds": secs, "n_lmis": len(blocks), "n": n}
    return r


def certify(alpha, out=None, bisect_rtol=0.02, b=None, try_direct=True):
    m = scaled(base(), alpha) if b is None else blend(alpha, b)
    s = screen(alpha, b=b)
    t0 = time.perf_counter()
    cert = certify_switched(problem(), m, max_missed=0, bisect_rtol=bisect_rtol, try_direct=try_direct)
    wall = time.perf_counter() - t0
    r = {"alpha": alpha, **({} if b is None else {"b_sound": b}), "bisect_rtol": bisect_rtol, "try_direct": try_direct, "certified": cert.certified, "gamma": cert.gamma, "status": cert.status,
         "message": cert.message, "solve_seconds": cert.solve_seconds, "wall_seconds": wall,
         "n_solves": cert.n_solves, "min_margin": (min(cert.margins.values()) if cert.margins else None),
         "n_lmis": cert.n_lmis, "lmi_size": cert.lmi_size}
    print(json.dumps(r, default=str))
    if cert.certified and out:
        nm = (f"sound-direct K_max = 200 x {alpha:g}" if b is None else
              f"{alpha:g} x sound-direct K_max = 200 + {b:g} x sound (parallel, order {m.order})")
        c = DOFController((m,), (1.0,), name=nm + " (certified, switched age LMI)",
                          info={"method": "sound-direct back-off", "alpha": alpha, "b_sound": b, "gamma": cert.gamma,
                                "certificate": cert.to_dict(), "exact": s,
                                "source": "examples/sound/backoff_direct.py", "base": K200,
                                "blend_with": None if b is None else SOUND,
                                "units": "input y [m/s^2], output u [N]"})
        c.save(out)  # atomic: DOFController.save writes a temporary file, then renames
        print("wrote", out)
    return r


ALPHAS = (1.0, 0.975, 0.965, 0.96, 0.95, 0.9, 0.85, 0.8, 0.6, 0.45, 0.3)
BLENDS = ((0.9, 0.2), (0.92, 0.2), (0.93, 0.15), (0.95, 0.1), (0.85, 0.3), (0.9, 0.1), (0.85, 0.2), (0.8, 0.3),
          (0.9, 0.25), (0.88, 0.3), (0.95, 0.3), (0.9, 0.5), (0.95, -0.3), (1.0, -0.5), (1.0, 0.5))


def table():
    walks(base())
    for a in ALPHAS:
        screen(a)
    for a, b in BLENDS:
        screen(a, b=b)


def run_all():
    table()
    for a in (0.8, 0.9, 0.95):
        probe(a)
    certify(0.8, "examples/sound/fast_direct_certified_a080.json")
    certify(0.9, "examples/sound/fast_direct_certified_a090.json")
    certify(0.95, None, 0.02)                   # measured: numpy re-check fails at gamma 76.50
    certify(0.95, "examples/sound/fast_direct_certified_a095.json", 3.0)
    certify(0.9, "examples/sound/fast_direct_certified_blend.json", 3.0, b=0.2)
    certify(0.92, "examples/sound/fast_direct_certified_blend092.json", 3.0, b=0.2, try_direct=False)   # the best


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "table":
        table()
    elif cmd == "all":
        run_all()
    elif cmd == "walks":
        m = DOFController.load(sys.argv[2]).at(1.0)
        if len(sys.argv) > 3:
            m = scaled(m, float(sys.argv[3]))
        walks(m, L_max=int(sys.argv[4]) if len(sys.argv) > 4 else 8)
    elif cmd == "blend":          # blend A B: u = A K200 y + B K_sound y
        screen(float(sys.argv[2]), b=float(sys.argv[3]))
    elif cmd == "certify-blend":  # certify-blend A B [OUT.json|- [RTOL]]
        certify(float(sys.argv[2]), sys.argv[4] if len(sys.argv) > 4 and sys.argv[4] != "-" else None,
                float(sys.argv[5]) if len(sys.argv) > 5 else 0.02, b=float(sys.argv[3]),
                try_direct=not (len(sys.argv) > 6 and sys.argv[6] == "nodirect"))
    elif cmd == "screen":
        for a in sys.argv[2:]:
            screen(float(a))
    elif cmd == "probe":
        probe(float(sys.argv[2]), float(sys.argv[3]) if len(sys.argv) > 3 else None)
    elif cmd == "certify":
        certify(float(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 and sys.argv[3] != "-" else None,
                float(sys.argv[4]) if len(sys.argv) > 4 else 0.02)
    else:
        raise SystemExit(__doc__)

"""Shared helpers of examples/sound/fast80 (session 4: towards 80 % of the bound on the fast network).

``alt_radius``: spectral radius of the one-sample-period monodromy of the DirectCost loop (constant delay
d ticks, periodic transmission) with a *per-phase* rho (rho_p at tick phase p = k mod N), i.e. rho switching
at the 400 Hz tick rate synchronised with the sampling. Same loop as ``bound.lqg.closed_loop_mean_squares``
(whose tick map is copied here) with ``C[p] = rho_p C``; for N = 2 and rho = (1, 0.2) or (0.2, 1) these are the
constant-delay walks with alternating rho of examples/sound/backoff_direct.py (the K200 instability:
constant delay 3 ticks, rho alternating 1 / 0.2, radius 1.01224 per sample).
"""
import itertools

import numpy as np

from netsus.bound.lqg import measurement_matrices
from netsus.design import load_problem

PROBLEM = "examples/sound/fast_problem.toml"
BOUND_PCT = 12.79


def problem():
    return load_problem(PROBLEM).replace(objective="comfort")


def monodromy(tick, Ad, Bd, C, d, rhos_by_phase):
    """Monodromy over one sensor period (N ticks) of plant + hold + delay line + controller."""
    Phi, Gam = tick.Phi, tick.Gamma
    n = Phi.shape[0]
    N = len(rhos_by_phase)
    Cy, Dy = measurement_matrices(tick, "output")
    nc = Ad.shape[0]
    m = nc + 1                     # controller state + held measurement
    nz = n + 1 + m + d
    Psi = np.eye(nz)
    for p in range(N):
        Z = np.eye(nz)
        x, up, c, dl = Z[:n], Z[n:n + 1], Z[n + 1:n + 1 + m], Z[n + 1 + m:]
        ys = (Cy @ x + Dy @ up) if p == 0 else np.zeros((1, nz))
        yin = dl[d - 1:d]
        dln = np.vstack([ys, dl[:d - 1]])
        arrival = (p - d) % N == 0
        # periodic DOFC of DirectCost.periodic: state [x_c; y_hold]
        A = np.zeros((m, m)); B = np.zeros((m, 1)); Cp = np.zeros((1, m))
        Cp[0, :nc] = rhos_by_phase[p] * C[0]
        A[:nc, :nc] = Ad
        if arrival:
            B[:nc] = Bd; B[nc, 0] = 1.0
        else:
            A[:nc, nc] = Bd[:, 0]; A[nc, nc] = 1.0
            yin = np.zeros_like(yin)
        u = Cp @ c
        cn = A @ c + B @ yin
        xn = Phi @ x + Gam @ u
        Psi = np.vstack([xn, u, cn, dln]) @ Psi
    return Psi


def alt_radius(dc, Ad, Bd, C, delays=None, patterns=None):
    """max over delays and per-phase rho patterns of the monodromy spectral radius (per sample period)."""
    delays = delays or dc.delays
    lo, hi = 0.2, 1.0
    patterns = patterns or [p for p in itertools.product((hi, lo), repeat=dc.N) if len(set(p)) > 1]
    out = {}
    for d in delays:
        for pat in patterns:
            out[(d, pat)] = float(np.max(np.abs(np.linalg.eigvals(monodromy(dc.cm.tick, Ad, Bd, C, d, pat)))))
    return out


def dc_gain(Ad, Bd, C):
    n = Ad.shape[0]
    return float((C @ np.linalg.solve(np.eye(n) - Ad, Bd))[0, 0])


def fmt(s):
    if not s["stable"]:
        bad = [(r["rho"], r["d"]) for r in s["rows"] if not r["stable"]]
        return f"unstable at (rho, d) {bad[:4]}"
    return (f"worst Wk {s['worst_wk_pct']:6.2f} % ({100 * s['worst_wk_pct'] / BOUND_PCT:5.1f} % of bound, mean "
            f"{s['mean_wk_pct']:5.2f}), worst over rho {s['worst_wk_pct_all_rho']:5.2f} %, travel "
            f"{s['travel_ratio']:.4f}, tyre {s['tyre_ratio']:.4f}")


class FastWalks:
    """Lifted walk radii of ``switched.switched_model`` (M = 0, output "paper") for any tick-rate controller
    ``(Ad, Bd, C)`` of a fixed order without rebuilding the plant part: the model is built once with a dummy
    controller (continuous A = B = 0, so Ad = I, Bd = 0) and only the controller rows are replaced
    (the construction of ``switched_model``: ``A0[ic] = Ad I[ic] + Bd yt``, ``A1[ix] = Gu U``, ``A1[iu] = U``,
    ``U = C I[ic]``). ``walks``: (ages, rhos) periodic admissible walks; radius per sample = radius^(N / L)."""

    def __init__(self, problem, order, walks):
        from netsus.control import ControllerMatrices
        from netsus.design.switched import switched_model

        nc = int(order)
        dummy = ControllerMatrices(A=np.zeros((nc, nc)), B=np.zeros((nc, 1)), C=np.eye(1, nc))
        self.mdl = mdl = switched_model(problem, dummy, max_missed=0)
        self.npl, self.nc, self.N = mdl.n_plant, nc, mdl.N
        ic0 = self.npl
        # Gu from the dummy (C = e_1): A1[ix, ic0] = Gu
        j0, A0, A1, _, _ = mdl.modes[0][0]
        self.Gu = A1[:self.npl, ic0].copy()
        self.walks = [(tuple(a), tuple(r)) for a, r in walks]
        self.base = {}
        for k in range(mdl.N):
            for (j, A0, A1, _l0, _l1) in mdl.modes[k]:
                # yt = the row of the held value: dummy A0[ic] = I[ic] + outer(Bd=0, yt) carries no yt, so rebuild
                self.base[(k, j)] = (A0.copy(), A1.copy())
        # held value rows yt per (k, j): the buffer after the shift, Sh[ib + j] (A0[ib:] = Sh[ib:], and at k = 0
        # the shifted buffer), so yt = A0[ib + j] for k = 0 and the identity row otherwise
        ib = self.npl + nc + 1
        self.yt = {}
        for (k, j), (A0, _A1) in self.base.items():
            self.yt[(k, j)] = A0[ib + j].copy()

    def modes(self, Ad, Bd, C):
        npl, nc = self.npl, self.nc
        ic = slice(npl, npl + nc)
        iu = npl + nc
        out = {}
        for (k, j), (A0, A1) in self.base.items():
            n = A0.shape[0]
            U = np.zeros(n); U[ic] = C[0]
            B0 = A0.copy(); B1 = np.zeros_like(A1)
            B0[ic] = 0.0
            B0[ic, ic] = Ad
            B0[ic] += np.outer(Bd[:, 0], self.yt[(k, j)])
            B1[:npl] = np.outer(self.Gu, U)
            B1[iu] = U
            out[(k, j)] = (B0, B1)
        return out

    def radii(self, Ad, Bd, C):
        md = self.modes(Ad, Bd, C)
        N = self.N
        res = []
        for ages, rhos in self.walks:
            P = np.eye(self.mdl.n)
            for a, r in zip(ages, rhos):
                B0, B1 = md[(a % N, a // N)]
                P = (B0 + r * B1) @ P
            rad = float(np.max(np.abs(np.linalg.eigvals(P))))
            res.append(rad ** (N / len(ages)))
        return np.array(res)


def all_walks(mdl, L_max, rhos=(1.0, 0.2)):
    """Every closed walk of length <= L_max (examples/sound/backoff_direct.closed_walks) with every per-tick rho
    pattern on the vertices."""
    import sys
    sys.path.insert(0, "examples/sound")
    import backoff_direct as bd
    out = []
    for c in bd.closed_walks(mdl, L_max):
        for rr in itertools.product(rhos, repeat=len(c)):
            out.append((c, rr))
    return out

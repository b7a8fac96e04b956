"""A certificate for the time-stamped receiver under random delays and a *moving* effectiveness with a bounded rate.

:mod:`netsus.control.random_certificate` proves, one piece of ``[rho_min, rho_max]`` at a time, that every
path *inside* a piece is mean-square stable with a bounded RMS, each piece with its own Lyapunov matrices; so
together the pieces cover every constant rho, and a path that crosses from one piece to the next is not
covered (Clarabel solves pieces of width 0.05 only, so the whole interval as one piece is out of reach). This
module joins the pieces with one Lyapunov function that moves with rho, the standard parameter-dependent
Lyapunov function of LPV analysis (Apkarian & Adams, IEEE TCST 6(1), 1998; Daafouz & Bernussou, Systems &
Control Letters 43(5), 2001, for discrete time), on the Markov jump system of the FIFO channel (Costa, Fragoso
& Marques 2005, ch. 4)::

    V(n) = xi_n' P_(s_n)(rho_n) xi_n,   P_s(rho) linear between knots rho_0 < ... < rho_K (continuous),

and covers every path with ``|rho_(n+1) - rho_n| <= d`` per controller tick (``d = rate * T``), arbitrary
inside that bound: slow drifts, the paper's ``rho(t)`` and faults that develop over a few ticks, not an abrupt
jump across the interval.

The inequalities. On a cell ``[a, b]`` between two knots, ``P_s(rho)`` is affine. The step from tick ``n`` to
``n + 1`` takes ``rho_t = rho_n`` (the force over the tick), ``rho_s = rho_(n-1)`` (the force the new sample
saw, phase 0 only) and lands on ``P_(s')(rho_(n+1))``. Ask, for every chain state ``s``::

    P_s(rho) - delta I - sum over transitions s -> s' of  p (A' P_(s')(rho+) A + F' F)  >=  0        (*)

on the boxes ``rho, rho+ in [a, b]`` (any move inside a cell) and, at each knot ``b`` between cells ``k`` and
``k + 1``, ``rho in [b - d, b], rho+ in [b, b + d]`` (with cell ``k + 1``'s ``P``) and the mirror box, with
``rho_s`` within ``d`` of ``rho`` in each box (clipped to the interval). ``A(rho_s, rho_t)`` and ``F`` are
multi-affine (:func:`netsus.control.receiver_certificate.tick_map`), so the left side of (*) is concave in
``rho_s`` and in ``rho`` (``-A' P A`` and ``-F' F`` are concave in a parameter ``A`` depends on affinely when
``P >= 0``; ``P_s(rho)`` is affine) and affine in ``rho+``: concave in each variable separately, so its least
eigenvalue over a box is attained at a vertex, and the vertices prove each box. A path with ``|rho_(n+1) -
rho_n| <= d <= `` the narrowest cell lies, at every tick, in one of these boxes, so ``E V(n+1) <= E V(n) - E
cost(n) - delta E|xi_n|^2 + noise(n)``: mean-square exponential stability, and a long-run mean square at most

    ( max over knots rho_k of  sum over transitions pi_s p tr(P_(s')(rho_k) Q) ) / T  +  the within-tick term

(the noise term is affine in rho on each cell, so its largest value is at a knot; the channel's chain does not
depend on rho, so its long-run law ``pi`` is the one of :mod:`netsus.control.random_certificate`).

Solving. One SDP over all knots, assembled directly in Clarabel's form (:mod:`netsus.control._direct_sdp`;
through cvxpy the same SDP takes 16 % more memory and 12 % more time: ``bench/bench_direct_sdp.py``). It takes
about 1.1 GB per cell on the fast network (6 chain states, 40 inequalities a cell). Solving overlapping windows
of cells with the knots between them fixed was tried and fails: a knot kept from one window leaves Clarabel no interior in the next
(``NumericalError``), scaled up or not. The inequalities of the knot-crossing boxes are not in the solve (with
``d`` small they differ from the cells' vertices by ``O(d)``); like every inequality they are proven by the
numpy re-check of the solver's point, which is the proof: every ``P_s(rho_k) > 0`` and every vertex of every box
with least eigenvalue ``>= -delta / 2`` (a failure is a ``RecheckError`` naming the box).

Not covered: a jump of rho larger than ``d`` in one tick, every delay pattern (the worst case of
:mod:`netsus.control.receiver_certificate`), event triggers (every sample sent), loss.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ._direct_sdp import LmiProblem, check_backend, evaluate
from .random_certificate import _setup_jump, solve_lmi_problem
from .receiver_certificate import _piece_cores

__all__ = ["certify_receiver_random_rate"]


def _box_vertices(lo: float, hi: float, r0: float, r1: float, d: float):
    """The rho_s values of a box with rho in [r0, r1] (within d, clipped to [lo, hi])."""
    return sorted({min(hi, max(lo, r0 - d)), min(hi, max(lo, r1 + d))})


def certify_receiver_random_rate(ctrl, problem, output: str = "wk", rho_range=(0.2, 1.0), cells: int = 16,
                                 rate: float = 1.0, margin: float = 1e-5, backend: str = "direct") -> dict:
    """Prove the bound of the module docstring for ``ctrl`` on ``problem`` along every effectiveness path in
    ``rho_range`` whose rate is at most ``rate`` [1/s].

    ``ctrl``: a stationary-gain :class:`netsus.control.timestamped.TimeStampedLQG`; ``problem`` its
    :class:`netsus.bound.BoundProblem`; ``cells`` equal cells between the knots of ``P_s(rho)`` (width 0.05 is
    what Clarabel solves on the fast network); ``rate`` [1/s] the largest ``|d rho / dt|``, i.e. ``|rho_(n+1) -
    rho_n| <= rate * T`` per controller tick ``T`` (at most the cell width); ``margin`` the decrease asked per
    tick (the re-check proves half of it); ``backend`` "direct" (default: :mod:`netsus.control._direct_sdp`) or
    "cvxpy" (the same SDP through cvxpy, more memory; the baseline of ``bench/bench_direct_sdp.py``). Returns
    plain data: ``proven``, ``ratio`` (RMS bound over passive),
    ``rms_bound``, ``passive_rms``, ``never_worse_than_passive``, ``claim``, ``rate``, ``per_tick``, ``rho_range``,
    ``knots``, ``lmis`` (re-checked), ``lmis_solved``, ``status``, ``min_margin``, ``solve_s``, ``seconds``.
    Raises ``ValueError`` for bad input and a :class:`netsus.design.errors.DesignError` when the solve fails or
    the point fails the re-check.
    """
    from ..design._sdp import LmiCheck, raise_on_failures, recheck

    t0 = time.perf_counter()
    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo < hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min < rho_max")
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or not (1 <= cells <= 400):
        raise ValueError(f"cells = {cells!r} must be an integer in [1, 400]")
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not (0.0 < margin < 0.1):
        raise ValueError(f"margin = {margin!r} (the decrease of V per tick asked for) must be in (0, 0.1)")
    check_backend(backend)
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (rate > 0.0 and math.isfinite(rate)):
        raise ValueError(f"rate = {rate!r} 1/s (the largest |d rho/dt|) must be a positive number")
    js = _setup_jump(ctrl, problem, output)
    states, dims, trans, scaled, Qs, weights = js.states, js.dims, js.trans, js.scaled, js.Qs, js.weights
    T = js.lp.T
    knots = [lo] + [b for (_a, b) in _piece_cores(lo, hi, int(cells))]
    width = min(b - a for a, b in zip(knots[:-1], knots[1:]))
    d = float(rate) * T
    if d > width:
        raise ValueError(f"rate = {rate:g} 1/s moves rho by {d:g} per tick of {T:g} s, more than a cell "
                         f"({width:g}); use fewer cells or a lower rate")
    delta = float(margin)
    out_of: dict = {}
    for t in trans:
        out_of.setdefault(t[0], []).append(t)
    cache: dict = {}

    def maps(i, j, tr_i, tr, rs, rt):
        key = (i, tr_i, rs, rt)
        if key not in cache:
            cache[key] = scaled(i, j, tr, rs, rt)
        return cache[key]

    # every box: (cell of rho, (r0, r1), cell of rho+, (q0, q1), crossing?)
    boxes = []
    K = len(knots) - 1
    for k in range(K):
        a, b = knots[k], knots[k + 1]
        boxes.append((k, (a, b), k, (a, b), False))
        if k + 1 < K:
            boxes.append((k, (max(a, b - d), b), k + 1, (b, min(knots[k + 2], b + d)), True))
        if k > 0:
            boxes.append((k, (a, min(b, a + d)), k - 1, (max(knots[k - 1], a - d), a), True))
    blocks = []                                  # (state, cell, rho, cell+, rho+, rs, [(p, j, A, F)], crossing)
    for (kc, (r0, r1), kp, (q0, q1), cross) in boxes:
        for i, outs in sorted(out_of.items()):
            rss = _box_vertices(lo, hi, r0, r1, d) if states[i].phase == 0 else [None]
            for rt in sorted({r0, r1}):
                for rs in rss:
                    terms = [(p, j, *maps(i, j, n_, tr, rt if rs is None else rs, rt))
                             for n_, (_i, j, p, tr) in enumerate(outs)]
                    for rp in sorted({q0, q1}):
                        blocks.append((i, kc, rt, kp, rp, rs, terms, cross))

    def weights_at(k, r):
        """``P_s(r)`` on cell ``k`` as ``[(knot, weight)]``."""
        a, b = knots[k], knots[k + 1]
        w = (r - a) / (b - a)
        if w <= 0.0:
            return [(k, 1.0)]
        if w >= 1.0:
            return [(k + 1, 1.0)]
        return [(k, 1.0 - w), (k + 1, w)]

    def expand(b):
        """Block ``b`` as ``C0 + sum c A' P[knot][state] A``: ``(C0, [(knot, state, A or None, c)])``."""
        i, kc, rt, kp, rp, _rs, terms, _c = b
        C0 = -delta * np.eye(dims[i])
        out = [(k, i, None, w) for k, w in weights_at(kc, rt)]
        for p, j, As, Fs in terms:
            C0 = C0 - p * (Fs.T @ Fs)
            out += [(k, j, As, -p * w) for k, w in weights_at(kp, rp)]
        return C0, out

    noise: dict = {}                              # state j -> sum over transitions into j of pi_i p Q_ij
    for (i, j), w in weights.items():
        noise[j] = noise.get(j, 0.0) + w * Qs[(i, j)]

    where = (f"i.i.d. uniform delays in [{problem.delay_min:g}, {problem.delay_max:g}] s (FIFO), every rho path in "
             f"[{lo:g}, {hi:g}] with |d rho/dt| <= {rate:g} 1/s")
    S = len(dims)
    index = {(k, i): k * S + i for k in range(K + 1) for i in range(S)}
    pr = LmiProblem([dims[i] for _k in range(K + 1) for i in range(S)])
    for k in range(K + 1):
        for i in range(S):
            pr.lower(index[(k, i)], delta)
        pr.bound_by_t([(index[(k, j)], W) for j, W in noise.items()])
    # every block as C0 + sum c A' X_v A over the problem's variables (v = index[(knot, state)])
    expanded = [(0.5 * (C0 + C0.T), [(index[(k, j)], As, c) for k, j, As, c in out])
                for C0, out in (expand(b) for b in blocks)]
    solved = 0
    for b, lmi in zip(blocks, expanded):
        if b[7]:
            continue                              # the knot-crossing boxes: re-checked below, not solved
        pr.lmi(*lmi)
        solved += 1
    status, Xs, secs = solve_lmi_problem(pr, backend, "rate-bounded receiver certificate", where)
    X = [0.5 * (x + x.T) for x in Xs]
    Pk = [[X[index[(k, i)]] for i in range(S)] for k in range(K + 1)]
    margins, failures = recheck([LmiCheck(f"P{i}({knots[k]:g})", Pk[k][i], "pos")
                                 for k in range(K + 1) for i in range(S)])
    for b, lmi in zip(blocks, expanded):
        ev = float(np.linalg.eigvalsh(evaluate(*lmi, X))[0])
        name = (f"state {b[0]} {states[b[0]]}, rho {b[2]:g} -> {b[4]:g}"
                + ("" if b[5] is None else f", rho_s {b[5]:g}") + (" (crossing)" if b[7] else ""))
        margins[name] = ev
        if ev < -0.5 * delta:
            failures.append((name, -ev))
    raise_on_failures(failures, "rate-bounded receiver certificate")
    val = max(sum(float(np.sum(Pk[k][j] * W.T)) for j, W in noise.items()) for k in range(K + 1))
    ms = (js.cn * val + js.lp.noise_int) / T
    rms, pas = math.sqrt(ms), math.sqrt(js.passive_ms)
    claim = (f"for delays independent per packet and uniform on [{problem.delay_min:g}, {problem.delay_max:g}] s "
             f"(FIFO channel, every sample sent) and every effectiveness path in [{lo:g}, {hi:g}], constant over each "
             f"controller tick of {T:g} s, moving by at most {d:g} per tick (|d rho/dt| <= {rate:g} 1/s) and otherwise "
             f"arbitrary (independent of the future delays): mean-square exponentially stable, and the long-run RMS "
             f"of {output} is at most {rms:.6g} ({rms / pas:.4f} x passive)")
    return {"proven": True, "output": output, "delay_model": "iid_uniform", "rho_range": [lo, hi], "rate": float(rate),
            "per_tick": d, "ratio": rms / pas, "rms_bound": rms, "passive_rms": pas,
            "never_worse_than_passive": rms / pas <= 1.0, "claim": claim, "knots": knots, "lmis": len(blocks),
            "min_margin": min(margins.values()), "margin_proven": delta / 2, "status": status,
            "solve_s": secs, "lmis_solved": solved, "seconds": time.perf_counter() - t0}

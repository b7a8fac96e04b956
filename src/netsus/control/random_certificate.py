"""A certificate for the time-stamped receiver under *random* delays and any effectiveness path.

:mod:`netsus.control.receiver_certificate` proves a bound for every delay pattern, including patterns an
adversary picks knowing the road and the state. The simulations, and the random-delay limit the receiver
is measured against (``netsus bound``, ``random_delay``), draw each packet's delay independently, uniform
on ``[delay_min, delay_max]``. For that law the loop is a Markov jump linear system
(:mod:`netsus.control.random_delay`: the FIFO channel's chain, :func:`netsus.network.fifo_chain.fifo_chain`,
one transition ``s -> s'`` with probability ``p`` per tick, ``xi' = A xi + v``, cost ``|F xi|^2 + c``). This
module proves, with one Lyapunov matrix ``P_s`` per chain state and a margin ``delta > 0``::

    P_s - delta I - sum over transitions s -> s' of  p (A' P_s' A + F' F)  >=  0          (every s, every vertex)

at every vertex of ``(rho at the sample, rho over the tick)`` in ``[rho_min, rho_max]^2`` (both enter
``A`` and ``F`` multi-affinely, :func:`netsus.control.receiver_certificate.tick_map`, and the left side is
matrix-concave in each of them, so the vertices cover the box). Then, for ``V = E[xi' P_s xi]``, every
effectiveness path ``rho`` with values in the interval, constant over each controller tick and varying
arbitrarily from tick to tick (independent of the future delays), gives

    E V(n+1) <= E V(n) - E cost(n) - delta E|xi_n|^2 + sum over transitions p P(state_n = s) tr(P_s' Q)

so the loop is mean-square exponentially stable and its long-run mean square of the output is at most

    ( sum over transitions of  pi_s p (tr(P_s' Q) + c) ) / T,

``pi`` the chain's long-run law (the bound is the dual of the stationary second-moment equation of
:mod:`netsus.control.jump_moments`: Costa, Fragoso & Marques, *Discrete-Time Markov Jump Linear Systems*,
Springer 2005, ch. 4, the H2 control; with ``rho_min = rho_max`` its optimum is the exact mean square, which
the tests check). The bound is minimised by Clarabel in the error coordinates and scaling of
:func:`~netsus.control.receiver_certificate.certify_receiver` and re-checked in numpy (every ``P_s > 0``,
every block's least eigenvalue ``>= -delta / 2``); a failed solve or re-check is a ``DesignError``.

What it covers and what not: independent uniform delays (the simulator's :class:`netsus.network.UniformDelay`
on a FIFO channel), every sample sent (periodic transmission; the silence rule of a receiver never fires
then, see :mod:`netsus.design.sound_receiver`), no loss; any rho path in the interval, the paper's
``rho(t) = 0.6 + 0.3 sin(0.2 t)`` and abrupt faults included. It is not a worst case over delay patterns.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .receiver_certificate import (CLARABEL_SETTINGS, ReceiverCertificate, _Coordinates, _cost_unit, _piece_cores,
                                   _scales, automaton, closed_loop, tick_map)

__all__ = ["certify_receiver_random", "certify_receiver_random_pieces", "join_pieces", "piece_pool", "JOIN_KEYS"]


def certify_receiver_random(ctrl, problem, output: str = "wk", rho_range=(0.2, 1.0), margin: float = 1e-5,
                            backend: str = "direct") -> ReceiverCertificate:
    """Prove the mean-square bound of the module docstring for ``ctrl`` on ``problem``.

    ``ctrl``: a stationary-gain :class:`netsus.control.timestamped.TimeStampedLQG`; ``problem`` its
    :class:`netsus.bound.BoundProblem` (tick model, delay interval); ``rho_range`` [dimensionless] the
    effectiveness interval; ``margin`` the decrease ``delta`` asked per tick (scaled coordinates, V in units
    of the passive cost per tick; the re-check proves half of it); ``backend`` "direct" (default, the SDP
    assembled straight for Clarabel, :mod:`netsus.control._direct_sdp`) or "cvxpy" (the same SDP through
    cvxpy). Returns a :class:`ReceiverCertificate`
    (``info["delay_model"] = "iid_uniform"``). Raises ``ValueError`` for bad input,
    :class:`netsus.design.errors.InfeasibleError` when no such ``P_s`` exists,
    :class:`netsus.design.errors.SolverError` for a solver failure and
    :class:`netsus.design.errors.RecheckError` when the point fails the numpy re-check.
    """
    from ..design._sdp import LmiCheck, raise_on_failures, recheck
    from ._direct_sdp import LmiProblem, check_backend, evaluate

    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not (0.0 < margin < 0.1):
        raise ValueError(f"margin = {margin!r} (the decrease of V per tick asked for) must be in (0, 0.1)")
    check_backend(backend)
    delta = float(margin)
    js = _setup_jump(ctrl, problem, output)
    states, dims, trans, scaled, Qs, weights = js.states, js.dims, js.trans, js.scaled, js.Qs, js.weights
    lp, cn, pas_ms = js.lp, js.cn, js.passive_ms
    out_of: dict = {}
    for t in trans:
        out_of.setdefault(t[0], []).append(t)
    verts = sorted({lo, hi})
    blocks = []                                          # (state, rs, rt, (C0, [(j, As, -p)]))
    for i, outs in sorted(out_of.items()):
        rss = verts if states[i].phase == 0 else [verts[-1]]
        for rs in rss:
            for rt in verts:
                # P_i - delta I - sum p (A' P_j A + F' F) as C0 + sum c A' P_v A
                C0, terms = -delta * np.eye(dims[i]), [(i, None, 1.0)]
                for (_i, j, p, tr) in outs:
                    As, Fs = scaled(i, j, tr, rs, rt)
                    C0 = C0 - p * (Fs.T @ Fs)
                    terms.append((j, As, -p))
                blocks.append((i, rs, rt, (0.5 * (C0 + C0.T), terms)))

    form = [(j, w * Qs[(i, j)]) for (i, j), w in weights.items()]      # the objective sum w tr(P_j Q_ij)
    pr = LmiProblem(list(dims))
    for i in range(len(dims)):
        pr.lower(i, delta)
    pr.bound_by_t(form)
    for b in blocks:
        pr.lmi(*b[3])
    where = (f"i.i.d. uniform delays in [{problem.delay_min:g}, {problem.delay_max:g}] s (FIFO), every rho path in "
             f"[{lo:g}, {hi:g}]")
    status, Xs, secs = solve_lmi_problem(pr, backend, "random-delay receiver certificate", where)
    del pr
    Pv = [0.5 * (x + x.T) for x in Xs]
    margins, failures = recheck([LmiCheck(f"P{i}", Pv[i], "pos") for i in range(len(Pv))])
    for b in blocks:
        ev = float(np.linalg.eigvalsh(evaluate(*b[3], Pv))[0])
        name = f"state {b[0]} {states[b[0]]}, rho {b[1]:g}/{b[2]:g}"
        margins[name] = ev
        if ev < -0.5 * delta:
            failures.append((name, -ev))
    raise_on_failures(failures, "random-delay receiver certificate")
    val = sum(float(np.sum(Pv[j] * W.T)) for j, W in form)
    ms = (cn * val + lp.noise_int) / lp.T
    rms, pas = math.sqrt(ms), math.sqrt(pas_ms)
    claim = (f"for delays independent per packet and uniform on [{problem.delay_min:g}, {problem.delay_max:g}] s "
             f"(FIFO channel, every sample sent) and every effectiveness path in [{lo:g}, {hi:g}], constant over each "
             f"controller tick of {lp.T:g} s and otherwise arbitrary (independent of the future delays): mean-square "
             f"exponentially stable, and the long-run RMS of {output} is at most {rms:.6g} ({rms / pas:.4f} x passive)")
    return ReceiverCertificate(proven=True, output=output, ms_bound=ms, rms_bound=rms, passive_rms=pas,
                               ratio=rms / pas, claim=claim, modes=len(states), transitions=len(trans),
                               lmis=len(blocks), min_margin=min(margins.values()), solve_s=secs, status=status,
                               info={"delay_model": "iid_uniform", "rho_range": [lo, hi],
                                     "margin_proven": delta / 2, "cost_unit": cn, "noise_int": lp.noise_int,
                                     "fault": "any path in the interval (constant over each tick)"})


def solve_lmi_problem(pr, backend: str, what: str, where: str) -> tuple[str, list, float]:
    """Solve a :class:`netsus.control._direct_sdp.LmiProblem` ``pr`` with Clarabel (``backend`` "direct" or
    "cvxpy"); ``(status, [X_v], seconds)`` when it is optimal (or ``optimal_inaccurate``: the numpy re-check that
    follows decides). Any other status is a :class:`netsus.design.errors.DesignError` naming ``what`` and
    ``where`` (what is then not proven)."""
    from ..design.errors import InfeasibleError, SolverError

    status, Xs, _obj, secs = pr.solve(dict(CLARABEL_SETTINGS), backend)
    if status.startswith("infeasible"):
        raise InfeasibleError(f"{what}: infeasible ({status}): no mean-square decrease with one quadratic form per "
                              f"channel state for {where}; nothing is proven")
    if status not in ("optimal", "optimal_inaccurate"):
        raise SolverError(f"{what}: Clarabel status {status!r}; nothing is proven for {where}")
    return status, Xs, secs


@dataclass
class _JumpSetup:
    """The receiver's Markov jump system in the certificate's coordinates (error coordinates, scaled)."""

    lp: object
    n: int
    states: list
    dims: list
    trans: list                     # (src, dst, p, Transition)
    scaled: object                  # (src, dst, Transition, rho_s, rho_t) -> (A, F) scaled
    Qs: dict                        # (src, dst) -> plant noise in the destination's scaled coordinates
    weights: dict                   # (src, dst) -> pi_src p summed over the transitions
    cn: float                       # passive cost per tick [output units^2 s]: the unit of V
    passive_ms: float


def _setup_jump(ctrl, problem, output) -> _JumpSetup:
    from .random_delay import receiver_chain

    if problem.sensor_noise_rms != 0:
        raise ValueError(f"sensor_noise_rms = {problem.sensor_noise_rms:g} m/s^2: this certificate is written for "
                         f"the bound's noise-free accelerometer (0)")
    lp = closed_loop(ctrl, problem, output)
    n, N = lp.n, lp.N
    chain, states, dims, trans = receiver_chain(lp, problem)
    d_min, d_max = problem.delay_ticks(problem.delay_min), problem.delay_ticks(problem.delay_max)
    co = _Coordinates.of(n, _scales(lp, automaton(N, d_min, d_max, silence=False), 0.0), error=True)
    pas_ms, cn = _cost_unit(lp, problem, output)

    def scaled(i, j, tr, rs, rt):
        A, F, _y, extra, _u = tick_map(lp, tr, rs, rt)
        if extra:
            raise ValueError(f"tick map with extra columns {extra}: not written for this certificate")
        A, F = co.change(A, True), co.change(F, False)
        Ds, Dd = co.D(states[i].m), co.D(states[j].m)
        return (A * Ds[None, :]) / Dd[:, None], F * Ds[None, :] / math.sqrt(cn)

    Qs, weights = {}, {}
    for (i, j, p, _tr) in trans:
        Qf = np.zeros((dims[j], dims[j]))
        Qf[:2 * n, :2 * n] = co.plant_noise(lp.Qd, states[j].m)
        Qs[(i, j)] = Qf
        weights[(i, j)] = weights.get((i, j), 0.0) + float(chain.pi[i]) * p
    return _JumpSetup(lp=lp, n=n, states=states, dims=dims, trans=trans, scaled=scaled, Qs=Qs, weights=weights,
                      cn=cn, passive_ms=pas_ms)


def _piece(args):
    ctrl, problem, output, rng, margin, trigger = args
    if trigger is None:
        return certify_receiver_random(ctrl, problem, output, rho_range=rng, margin=margin)
    from .trigger_certificate import certify_receiver_trigger

    return certify_receiver_trigger(ctrl, problem, epsilon=trigger["epsilon"], output=output, rho_range=rng,
                                    margin=margin, trigger=trigger["kind"])


def piece_pool(jobs: int):
    """A pool whose ``map`` solves pieces in ``jobs`` processes (in this process for ``jobs = 1``).

    Spawned, not forked: after a large solve the parent holds Clarabel's worker threads, and a forked child then
    hangs (measured: the 2-5 ms test receiver, two pieces, a solve before the pool; session 23).
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if jobs > 1:
        return ProcessPoolExecutor(max_workers=int(jobs), mp_context=multiprocessing.get_context("spawn"))
    return _Inline()


class _Inline:
    """``map`` in this process (the one-job case of a process pool)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @staticmethod
    def map(fn, items):
        return map(fn, items)


def certify_receiver_random_pieces(ctrl, problem, output: str = "wk", rho_range=(0.2, 1.0), pieces: int = 16,
                                   margin: float = 1e-5, jobs: int = 1, trigger: dict | None = None,
                                   progress=None) -> dict:
    """:func:`certify_receiver_random` on ``pieces`` equal pieces of ``rho_range``, each its own LMI.

    Each piece covers every effectiveness path inside it (arbitrary from tick to tick), so together they
    cover every *constant* rho in the range (a path that crosses pieces is not covered), with the RMS of
    ``output`` at most the largest piece bound: ``ratio`` (x passive), ``never_worse_than_passive``.
    ``trigger = {"kind": "relative" | "integral" | "dynamic", "epsilon": eps}`` proves each piece behind that event
    trigger instead (:func:`netsus.control.trigger_certificate.certify_receiver_trigger`). ``jobs > 1``
    solves pieces in that many processes; ``progress(cert)``, if given, is called with each piece's
    certificate as it is proven (in order); the processes are spawned, so a script that calls this with
    ``jobs > 1`` needs an ``if __name__ == "__main__":`` guard. Returns plain data (``pieces``: per piece the
    range, ratio, status, seconds); a piece that fails raises its ``DesignError``, naming the piece.
    """
    from ..design.errors import DesignError

    from .trigger_certificate import check_trigger_option

    check_trigger_option(trigger)

    if isinstance(pieces, bool) or not isinstance(pieces, (int, np.integer)) or not (1 <= pieces <= 200):
        raise ValueError(f"pieces = {pieces!r} must be an integer in [1, 200]")
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
        raise ValueError(f"jobs = {jobs!r} must be an integer >= 1")
    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    tasks = [(ctrl, problem, output, r, margin, trigger) for r in _piece_cores(lo, hi, int(pieces))]
    t0 = time.perf_counter()
    certs = []
    try:
        with piece_pool(jobs) as ex:
            for c in ex.map(_piece, tasks):
                certs.append(c)
                if progress is not None:
                    progress(c)
    except DesignError as err:
        raise type(err)(f"random-delay receiver certificate, {pieces} pieces of [{lo:g}, {hi:g}]: {err}") from err
    worst = max(certs, key=lambda c: c.ratio)
    from .trigger_certificate import COVERED, SUMMED

    sending = ("every sample sent" if trigger is None else
               f"behind {COVERED[trigger['kind']]}, with epsilon {trigger['epsilon']:g}, every sequence of sent and "
               f"unsent samples it admits")
    stab = ("mean-square stable" if trigger is not None and trigger["kind"] in SUMMED else
            "mean-square exponentially stable")
    claim = (f"for delays independent per packet and uniform on [{problem.delay_min:g}, {problem.delay_max:g}] s "
             f"(FIFO channel, {sending}) and every constant effectiveness in [{lo:g}, {hi:g}] (and every "
             f"path inside one of {pieces} equal pieces): {stab}, and the long-run RMS of "
             f"{output} is at most {worst.rms_bound:.6g} ({worst.ratio:.4f} x passive)")
    return {"proven": all(c.proven for c in certs), "output": output, "delay_model": "iid_uniform", "trigger": trigger,
            "rho_range": [lo, hi], "ratio": worst.ratio, "rms_bound": worst.rms_bound,
            "passive_rms": worst.passive_rms, "never_worse_than_passive": worst.ratio <= 1.0, "claim": claim,
            "seconds": time.perf_counter() - t0,
            "pieces": [{"rho_range": c.info["rho_range"], "ratio": c.ratio, "status": c.status,
                        "solve_s": c.solve_s, "min_margin": c.min_margin,
                        "margins_tried": c.info.get("margins_tried", [margin])} for c in certs]}


#: the results' keys that must agree for their pieces to be joined (a piece proves its claim only for its
#: receiver, output, delay law and trigger)
JOIN_KEYS = ("output", "delay_model", "trigger", "receiver")


def join_pieces(results, rho_range=None) -> dict:
    """Join results of :func:`certify_receiver_random_pieces` (plain data, e.g. read back from their JSON files)
    into one claim for every constant effectiveness in ``rho_range`` (default the union of their ranges).

    Each constant rho is covered by every proven piece that contains it, so its bound is the smallest of those
    pieces' ratios (overlapping pieces are allowed: a wide piece and its narrower parts); the joined ratio is the
    largest of these over ``rho_range``. Every result must be proven and agree on :data:`JOIN_KEYS` and on the
    passive RMS (``ValueError`` naming the key otherwise). Returns ``proven`` (every rho of the range covered),
    ``gaps`` (the uncovered sub-intervals ``[a, b]`` of the range; their ends may be covered), ``ratio``,
    ``rms_bound``, ``passive_rms``, ``never_worse_than_passive``, ``worst`` (where the largest bound is) and
    ``claim``; the agreeing keys are copied. Edges closer than 1e-9 count as one (0.35 and 0.35000000000000003).
    """
    res = list(results)
    if not res:
        raise ValueError("results is empty: give at least one certify_receiver_random_pieces result")
    first = res[0]
    for n, r in enumerate(res):
        if not r.get("proven"):
            raise ValueError(f"result {n} ({r.get('rho_range')}) is not proven: only proven pieces can be joined")
        for key in JOIN_KEYS + ("passive_rms",):
            a, b = first.get(key), r.get(key)
            same = (math.isclose(a, b, rel_tol=1e-9) if key == "passive_rms" and a is not None and b is not None
                    else a == b)
            if not same:
                raise ValueError(f"result {n} has {key} = {b!r}, result 0 {a!r}: pieces of different proofs "
                                 f"cannot be joined")
    pieces = [(float(p["rho_range"][0]), float(p["rho_range"][1]), float(p["ratio"])) for r in res
              for p in r["pieces"]]
    lo, hi = ((min(p[0] for p in pieces), max(p[1] for p in pieces)) if rho_range is None else
              (float(v) for v in rho_range))
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    tol = 1e-9
    edges = sorted({lo, hi} | {e for p in pieces for e in p[:2] if lo - tol < e < hi + tol})
    pts = [edges[0]]
    for e in edges[1:]:
        if e - pts[-1] > tol:
            pts.append(e)
    pts[0], pts[-1] = lo, hi

    def best(x):
        inside = [q for a, b, q in pieces if a - tol <= x <= b + tol]
        return min(inside) if inside else None

    # every edge, and every open interval between two edges (its midpoint stands for it)
    probes = [((x, x), best(x)) for x in pts] + [((a, b), best(0.5 * (a + b))) for a, b in zip(pts[:-1], pts[1:])]
    # the uncovered probes, joined where they meet at an uncovered point (a covered edge between two uncovered
    # intervals, e.g. a single-rho piece, keeps them apart)
    open_pts = [iv[0] for iv, q in probes if q is None and iv[0] == iv[1]]
    gaps = []
    for a, b in sorted(iv for iv, q in probes if q is None):
        meet = gaps and a <= gaps[-1][1] + tol
        if meet and (a == b or gaps[-1][0] == gaps[-1][1] or any(abs(a - x) <= tol for x in open_pts)):
            gaps[-1][1] = max(gaps[-1][1], b)
        else:
            gaps.append([a, b])
    covered = [(iv, q) for iv, q in probes if q is not None]
    if not covered:
        raise ValueError(f"no piece lies in rho_range [{lo:g}, {hi:g}]")
    worst_iv, ratio = max(covered, key=lambda c: (c[1], c[0][1] - c[0][0]))    # an interval before an edge
    pas = float(first["passive_rms"])
    proven = not gaps
    where = f"every constant effectiveness in [{lo:g}, {hi:g}]"
    claim = (f"{where}: the long-run RMS of {first.get('output')} is at most {ratio * pas:.6g} "
             f"({ratio:.4f} x passive), joined from {len(pieces)} proven pieces ({first.get('delay_model')} delays, "
             f"trigger {first.get('trigger')})" if proven else
             f"not proven for {where}: not covered {gaps}; on the covered part at most {ratio:.4f} x passive")
    out = {k: first.get(k) for k in JOIN_KEYS}
    out.update({"proven": proven, "rho_range": [lo, hi], "gaps": gaps, "ratio": ratio, "rms_bound": ratio * pas,
                "passive_rms": pas, "never_worse_than_passive": proven and ratio <= 1.0,
                "worst": list(worst_iv), "pieces": len(pieces), "claim": claim})
    return out

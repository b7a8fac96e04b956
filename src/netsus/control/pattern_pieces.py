"""Every-delay-pattern proofs of the receiver over pieces of rho, halved where a piece does not prove.

:func:`netsus.control.receiver_certificate.certify_receiver` proves, for one interval of a *constant*
effectiveness rho, a bound on the RMS of an output for every FIFO delay pattern (patterns an adversary picks
from the state included), with every sample sent or behind an event trigger. One set of Lyapunov matrices
over a wide interval is conservative, so the proof comes in pieces. Which pieces prove is not known before
the solve: behind the dynamic trigger at epsilon 0.1 the shipped fast receiver needs pieces 0.01 wide at
rho = 0.2 and takes 0.05 from 0.4 (session 24: 27 pieces chosen by hand). :func:`certify_pattern_pieces`
finds them: it starts from equal pieces and halves a piece whose solve or re-check fails
(:class:`netsus.design.errors.DesignError`) or whose bound is above ``target`` (e.g. 1.0: passive), up to
``split`` times, the halves solved again. A constant rho lies in some proven piece, so every constant rho of
the range is covered, with the RMS at most the largest piece bound. This is the joining argument of
:func:`netsus.control.random_certificate.join_pieces`, which accepts the result (plain data, the same keys as
:func:`~netsus.control.random_certificate.certify_receiver_random_pieces`, ``delay_model =
"every_fifo_pattern"``). A path of rho that crosses pieces is not covered (the pieces share no Lyapunov
function).

The halving is bisection on an interval cover (the adaptive gridding of robust-analysis tools; e.g. the
branch and bound over parameter boxes of Balakrishnan, Boyd & Balemi, Int. J. Robust Nonlinear Control 1(4),
1991): it only chooses where to ask; each piece's proof is its own LMI with its own numpy re-check.
"""
from __future__ import annotations

import time

from .random_certificate import piece_pool
from .receiver_certificate import _piece_cores, _stability_words, _trigger_words, certify_receiver_pieces

__all__ = ["certify_pattern_pieces", "PATTERN_DELAY_MODEL", "MAX_PIECES", "MAX_SPLIT"]

#: the ``delay_model`` of these results (:data:`netsus.control.random_certificate.JOIN_KEYS`)
PATTERN_DELAY_MODEL = "every_fifo_pattern"
#: the most equal pieces to start from, and the most halvings of one piece
MAX_PIECES, MAX_SPLIT = 64, 6


def _prove(args):
    """One piece in a worker: its certificate, or the ``DesignError`` it raised (returned, so that the pool goes on)."""
    from ..design.errors import DesignError

    ctrl, problem, output, rng, margins, kwargs = args
    try:
        return certify_receiver_pieces(ctrl, problem, output, rho_range=rng, pieces=1, margin=margins, **kwargs)
    except DesignError as err:
        return err


def certify_pattern_pieces(ctrl, problem, output: str = "wk", rho_range=(0.2, 1.0), pieces: int = 4,
                           split: int = 0, target: float | None = None, margin=(1e-5, 1e-4), jobs: int = 1,
                           trigger: dict | None = None, lyapunov: str = "mode", rho_lyapunov: str = "fixed",
                           rho_grid: int = 5, progress=None) -> dict:
    """Prove every constant rho in ``rho_range`` for every FIFO delay pattern, halving pieces that fail.

    ``ctrl``: a stationary-gain :class:`netsus.control.timestamped.TimeStampedLQG`; ``problem`` its
    :class:`netsus.bound.BoundProblem`; ``rho_range`` [dimensionless]; ``pieces`` (an integer in [1, 64]) the
    equal pieces to start from; ``split`` (an integer in [0, 6]) how many times a piece may be halved;
    ``target`` (a ratio to passive > 0, or None) also halves a proven piece whose bound is above it (1.0: ask
    for never worse than passive); ``margin`` the decrease asked per tick, a number or a sequence tried in
    order (:func:`~netsus.control.receiver_certificate.certify_receiver_pieces`); ``trigger`` None (every
    sample sent) or ``{"kind": "relative" | "integral" | "dynamic", "epsilon": eps}`` with eps in (0, 1) (every
    sequence of sent and unsent samples that trigger admits, the unsent ones used by the receiver's silence
    rule); ``lyapunov``, ``rho_lyapunov``, ``rho_grid`` as in
    :func:`~netsus.control.receiver_certificate.certify_receiver` (``rho_model = "constant"`` always);
    ``jobs`` processes (spawned: a script calling this with ``jobs > 1`` needs an ``if __name__ ==
    "__main__":`` guard); ``progress(cert)`` is called with each proven piece.

    Returns plain data: ``proven``, ``ratio`` (the largest piece bound over passive), ``rms_bound``,
    ``passive_rms``, ``never_worse_than_passive``, ``claim``, ``pieces`` (per piece, in rho order: range,
    ratio, status, seconds, margin, halvings) and ``halved`` (how many pieces were split). A piece that still
    fails after ``split`` halvings raises its ``DesignError``, naming the piece; a piece above ``target``
    after them is kept (its bound is proven) and the result says so (``target_met``).
    """
    from ..design.errors import DesignError
    from .trigger_certificate import check_trigger_option

    check_trigger_option(trigger)
    for name, val, top in (("pieces", pieces, MAX_PIECES), ("split", split, MAX_SPLIT), ("jobs", jobs, 64)):
        low = 0 if name == "split" else 1
        if isinstance(val, bool) or not isinstance(val, int) or not (low <= val <= top):
            raise ValueError(f"{name} = {val!r} must be an integer in [{low}, {top}]")
    if target is not None and (isinstance(target, bool) or not isinstance(target, (int, float)) or not target > 0):
        raise ValueError(f"target = {target!r} (a bound over passive RMS, dimensionless) must be a number > 0 or None")
    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    margins = tuple(margin) if isinstance(margin, (tuple, list)) else (margin,)
    kwargs = dict(lyapunov=lyapunov, rho_model="constant", rho_lyapunov=rho_lyapunov, rho_grid=rho_grid)
    if trigger is None:                                 # every sample sent: the silence rule never fires
        kwargs["epsilon"] = 0.0
    else:
        kwargs.update(trigger=trigger["kind"], epsilon=float(trigger["epsilon"]))

    t0 = time.perf_counter()
    todo = [(a, b, 0) for a, b in _piece_cores(lo, hi, pieces)]
    done, halved = [], 0
    with piece_pool(jobs) as pool:
        while todo:
            results = list(pool.map(_prove, [(ctrl, problem, output, (a, b), margins, kwargs) for a, b, _ in todo]))
            nxt = []
            for (a, b, depth), res in zip(todo, results):
                failed = isinstance(res, DesignError)
                if (failed or (target is not None and res.ratio > target)) and depth < split:
                    mid = round(0.5 * (a + b), 12)
                    nxt += [(a, mid, depth + 1), (mid, b, depth + 1)]
                    halved += 1
                elif failed:
                    raise type(res)(f"every-pattern proof, piece rho in [{a:g}, {b:g}] after {depth} halving(s) "
                                    f"(split = {split}): {res}") from res
                else:
                    done.append((a, b, depth, res))
                    if progress is not None:
                        progress(res)
            todo = nxt
    done.sort(key=lambda d: d[0])
    worst = max((d[3] for d in done), key=lambda c: c.ratio)
    met = target is None or worst.ratio <= target
    claim = (f"for every FIFO delay pattern in [{problem.delay_min:g}, {problem.delay_max:g}] s, every constant "
             f"rho in [{lo:g}, {hi:g}] ({len(done)} piece{'s' if len(done) > 1 else ''}) and "
             f"{_trigger_words(worst.info.get('trigger'))}: "
             f"{_stability_words(worst.info.get('trigger'))}, and the long-run RMS of {output} is at most "
             f"{worst.rms_bound:.6g} ({worst.ratio:.4f} x passive)")
    return {"proven": all(d[3].proven for d in done), "output": output, "delay_model": PATTERN_DELAY_MODEL,
            "trigger": worst.info.get("trigger"), "rho_range": [lo, hi], "ratio": worst.ratio, "rms_bound": worst.rms_bound,
            "passive_rms": worst.passive_rms, "never_worse_than_passive": worst.ratio <= 1.0, "claim": claim,
            "target": target, "target_met": met, "halved": halved, "seconds": time.perf_counter() - t0,
            "lyapunov": lyapunov, "rho_lyapunov": rho_lyapunov,
            "pieces": [{"rho_range": [a, b], "ratio": c.ratio, "rms_bound": c.rms_bound, "status": c.status,
                        "solve_s": c.solve_s, "min_margin": c.min_margin, "margin_asked": c.info.get("margin_asked"),
                        "halvings": depth}
                       for a, b, depth, c in done]}

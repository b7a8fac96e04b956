"""A certificate for the time-stamped receiver behind an event trigger (the relative one, the paper's integral
one or the dynamic one), with random delays.

:mod:`netsus.control.random_certificate` proves a mean-square bound for independent uniform delays when every
sample is sent. Behind the relative trigger (:class:`netsus.network.RelativeTrigger`, ``epsilon``) a sample
``y_l`` is not sent when ``(y_ref - y_l)^2 <= epsilon^2 y_l^2``, ``y_ref`` the last sent value, and the
receiver's silence rule (:class:`netsus.control.timestamped.TimeStampedNode`) processes it as the value
``y_ref = y_l + e_l`` with its silence gain ``K_silence``: once a younger sample is delivered, or at its
deadline. Given the trigger's choices the channel and the receiver's processing form the Markov chain of
:func:`netsus.network.fifo_chain.triggered_fifo_chain` (exact, the delays being independent); the choices are
the trigger's, a function of the state, so the loop is a Markov decision process with the error ``e_l``
constrained by ``e_l^2 <= epsilon^2 y_l^2``.

Certificate: one matrix ``P_s > 0`` per chain state, ``t_q`` per tick phase and, for every state ``s``,
every action ``a`` of the trigger at ``s`` (send, or not and then with an error ``e`` in the sector), and every
vertex of ``(rho at the sample, rho over the tick)``::

    Pi - tau eps^2 y'y - sum over outcomes s -> s' of  p (A' P_s' A + F' F)  >=  0,
    Pi = diag(P_s - delta I, tau - delta [e]),    tau >= 0 (only for the action "not sent")
    t_q >= sum over outcomes p tr(P_s' Q)                     (every s at phase q and every a)

(``A``, ``F``, ``y`` of :func:`netsus.control.receiver_certificate.tick_map`, multi-affine in the two rho's,
the left side concave in them, so the box's vertices prove it on the box; the S-procedure, Yakubovich 1971,
Boyd et al. 1994 sec. 2.6.3, turns the sector into ``tau``). Then ``E V(n+1) <= E V(n) - E cost(n) -
delta E|xi_n|^2 + t_(n mod N)`` for every trigger sequence the sector admits (whatever the trigger decides
from), every effectiveness path in the interval (constant over each tick) and the delays independent
uniform: the loop is mean-square exponentially stable and its long-run mean square is at most
``(sum_q t_q / N) / T`` plus the within-tick noise term. The noise term is a worst case over states and
actions (the trigger chooses the law of the states), not the stationary average of the periodic
certificate, so with every sample sent (``sent_only = True``, for comparison) the bound can be looser than
:func:`~netsus.control.random_certificate.certify_receiver_random`'s (on the fast network at rho = 1 the two
agree to 1e-6).

Three triggers (``trigger``):

* ``"relative"``: one ``tau`` per LMI. The sector holds for every unsent sample, so each tick's inequality
  holds and the decrease is per tick: mean-square exponential stability.
* ``"integral"`` (default): one ``tau`` for every LMI. The paper's integral trigger
  (:class:`netsus.network.IntegralTrigger`, ``window = "since_last"``, ``rhs = "samples"``: not sent when
  ``sum e_m^2 <= eps^2 sum y_m^2`` over the samples since the last sent one, this one included) does not bound
  each error, but every run of unsent samples keeps ``sum (e_m^2 - eps^2 y_m^2) <= 0`` (the condition at its
  last sample), so the sum of ``tau (e^2 - eps^2 y^2)`` over any horizon is ``<= 0`` with a common ``tau``: an
  integral quadratic constraint (Megretski & Rantzer, IEEE TAC 42(6), 1997) whose multiplier is constant in
  time. Summing the per-tick inequalities then gives the same long-run bound and ``sum E|xi_n|^2 < inf``
  without noise (mean-square stability). It covers the relative trigger too (each sample's sector implies
  every run's), with any forced transmission (a sent sample is always an admissible action) and any ``h_M``.

* ``"dynamic"``: one ``tau`` for every LMI, and at a sent sample the term ``tau (0 - eps^2 y^2)`` too. The
  dynamic trigger (:class:`netsus.network.DynamicTrigger`; Girard, IEEE TAC 60(7), 2015; Dolk, Borgers,
  Heemels, IEEE TAC 62(1), 2017) keeps an internal variable ``v_(l+1) = max(0, lam v_l + s_l)``, ``v_0 = 0``,
  ``s_l = h (eps^2 y_l^2 - e_l^2)`` with ``e_l = 0`` at a sent sample, and does not send while
  ``v_l + theta s_l >= 0``. Then ``v_(l+1) - v_l <= s_l`` at every sample once ``theta >= 1``
  (:data:`DYNAMIC_MIN_THETA`), whatever ``lam`` in [0, 1): where the clip does not act, ``v_(l+1) - v_l =
  s_l - (1 - lam) v_l <= s_l`` (``v_l >= 0``); where it acts (``lam v_l + s_l < 0``, so ``s_l < 0`` and the
  sample is unsent, since ``s_l >= 0`` at a sent one), ``v_(l+1) - v_l = -v_l <= -v_l / theta <= s_l`` by the
  unsent rule. Summing, ``sum_(l <= L) s_l >= v_(L+1) - v_0 >= 0``: ``sum (e_l^2 - eps^2 y_l^2) <= 0`` over
  every horizon, **sent samples included**. (Until session 22 the proof asked ``lam theta >= 1``, under which
  the clip never acts at an unsent sample; that is the special case ``s_l = v_(l+1) - lam v_l``, and
  ``lam theta >= 1`` implies ``theta > 1``.) A run of unsent samples alone may exceed its sector (the credit
  comes from the sent samples' ``eps^2 y^2``), so the integral proof does not cover this trigger, and this one
  asks for the sent samples' term as well. It covers the other two (their sums over the unsent samples are
  ``<= 0`` and the sent samples add ``-eps^2 y^2 <= 0``), at a bound no smaller than theirs. With ``theta < 1``
  a clipped step can discard more than ``v_l`` (``s_l`` down to ``-v_l / theta``) and the sum at ``eps`` can go
  positive (the test finds it for ``lam = 0.9, theta = 0.5``), but at ``eps' = eps / sqrt(theta)`` it cannot:
  with ``s'_l = h (eps'^2 y_l^2 - e_l^2) = s_l + h (1/theta - 1) eps^2 y_l^2``, every step keeps ``v_(l+1) - v_l
  <= theta s'_l``. Clipped: ``-v_l <= theta s_l <= theta s'_l`` by the unsent rule. Unclipped with ``s_l <= 0``:
  ``s_l - (1 - lam) v_l <= s_l <= theta s_l <= theta s'_l``. Unclipped with ``s_l > 0`` (sent, or unsent with
  a small error): ``(1 - theta) s_l <= (1 - theta) h eps^2 y_l^2 = theta (s'_l - s_l)``, since ``s_l <= h eps^2
  y_l^2``. Summing, ``sum (e^2 - eps'^2 y^2) <= 0`` over every horizon: the dynamic proof at ``eps'`` covers
  it (:func:`dynamic_proof_epsilon`; an adversarial error checks it in the test).

Every proof at ``epsilon`` also covers the same trigger with any smaller epsilon: its unsent samples keep
the smaller sector, hence the larger one (``tests/control/test_trigger_certificate.py`` checks the integral
and the dynamic trigger's sums in a simulation). So a receiver proven behind the paper's trigger at epsilon
0.316 is proven behind the integral trigger at epsilon 0.1 too, with the same bound. Note that the paper's
eps^2 = 0.1 is epsilon 0.31623, just above 0.316. :func:`proof_covers` says whether a proof covers a given
trigger object.

The SDP is assembled straight in Clarabel's form (:mod:`netsus.control._direct_sdp`; ``backend = "cvxpy"`` writes
the same SDP in cvxpy, 1.16 x the peak memory on the fast receiver: ``bench/bench_direct_sdp.py --proof
trigger``); the numpy re-check of every inequality, not the solver's status, is the proof.

Not covered: loss, a channel that drops stale packets, the integral trigger's other readings (a sliding
window, the ``current`` or ``held`` right-hand side), and the start-up before the first sample arrives (the
receiver has no reference value then; it does not change the long-run figure or stability).
"""
from __future__ import annotations

import math

import numpy as np

from ._direct_sdp import LmiProblem, check_backend, evaluate
from .random_certificate import solve_lmi_problem
from .receiver_certificate import (Mode, ReceiverCertificate, Transition, _Coordinates,
                                   _cost_unit, _scales, automaton, closed_loop, tick_map)

__all__ = ["certify_receiver_trigger", "trigger_epsilon", "check_trigger_option", "proof_covers", "TRIGGERS", "SUMMED", "COVERED", "DYNAMIC_MIN_THETA",
           "dynamic_proof_epsilon"]

#: which sector the certificate asks for: per sample (the relative trigger: one multiplier per LMI), summed
#: over each run of unsent samples (the paper's integral trigger: one multiplier for all) or summed over every
#: sample, sent ones included (the dynamic trigger: one multiplier for all, also at sent samples)
TRIGGERS = ("relative", "integral", "dynamic")

#: the proofs with one multiplier common to every inequality (an integral quadratic constraint summed over the
#: horizon): they prove mean-square stability, not a decrease per tick
SUMMED = ("integral", "dynamic")

#: the dynamic trigger's ``theta`` from which ``v_(l+1) - v_l <= s_l`` at every sample, clipped or not, for every
#: ``lam``: what its IQC needs (module docstring)
DYNAMIC_MIN_THETA = 1.0

#: the triggers each proof covers, in words (claims and certificates)
COVERED = {"relative": "the relative trigger",
           "integral": "the relative trigger and the paper's integral trigger (window since the last sent sample, "
                       "any h_M)",
           "dynamic": "the relative trigger, the paper's integral trigger (window since the last sent sample, any "
                      f"h_M) and the dynamic trigger (any lam; with theta < {DYNAMIC_MIN_THETA:g} its epsilon counted "
                      f"as epsilon / sqrt(theta))"}

#: the factor by which the decrease asked for is raised, once, when the solver's point fails the re-check
RETRY_FACTOR = 3.0
#: the share of the decrease asked for (``margin``) that the re-check must prove: ``lambda_min >= -(1 - KEEP)
#: margin`` in every inequality, which proves each with the decrease ``margin + lambda_min >= KEEP margin`` in
#: the state and a multiplier of ``e^2`` at most ``tau`` (``info["margin_proven"]``)
KEEP = 0.1


def check_trigger_option(trigger) -> None:
    """Refuse a piece proof's ``trigger`` option unless it is None (every sample sent) or ``{"kind": one of
    :data:`TRIGGERS`, "epsilon": a number in (0, 1)}`` (``ValueError`` naming the allowed form)."""
    if trigger is None:
        return
    eps = trigger.get("epsilon") if isinstance(trigger, dict) else None
    if not (isinstance(trigger, dict) and set(trigger) == {"kind", "epsilon"} and trigger["kind"] in TRIGGERS
            and isinstance(eps, (int, float)) and not isinstance(eps, bool) and 0.0 < eps < 1.0):
        raise ValueError(f"trigger = {trigger!r}: use None (every sample sent) or {{'kind': one of {TRIGGERS}, "
                         f"'epsilon': a number in (0, 1)}}")


def trigger_epsilon(ctrl, epsilon, periodic: bool) -> float:
    """The trigger epsilon [dimensionless] a receiver certificate proves, and the checks both proofs share.

    ``epsilon`` None takes the receiver's ``silence`` (its relative trigger's epsilon; 0 without a silence rule
    when ``periodic``). A given ``epsilon`` must be a number in ``[0, 1)`` (``periodic``: 0 is periodic
    transmission) or ``(0, 1)``; above 0 the receiver needs its silence rule (``silence`` and ``K_silence``), since
    an unsent sample it never processes is not what the certificates model. Raises ``ValueError`` naming the
    parameter, its value and the allowed range."""
    has_rule = getattr(ctrl, "silence", None) is not None and getattr(ctrl, "K_silence", None) is not None
    if epsilon is None:
        if not has_rule and not periodic:
            raise ValueError("the receiver has no silence rule (silence = None): an unsent sample is never "
                             "processed, which this certificate does not model; build it with silence = the "
                             "trigger's epsilon")
        return float(ctrl.silence) if getattr(ctrl, "silence", None) is not None else 0.0
    low = 0.0 if periodic else math.nextafter(0.0, 1.0)
    if isinstance(epsilon, bool) or not isinstance(epsilon, (int, float)) or not (low <= epsilon < 1.0):
        allowed = "[0, 1); 0: periodic transmission" if periodic else "(0, 1)"
        raise ValueError(f"epsilon = {epsilon!r} (the trigger's, dimensionless) must be in {allowed}")
    if epsilon > 0 and not has_rule:
        raise ValueError("the receiver has no silence rule (silence = None): an unsent sample is never processed, "
                         "which this certificate does not model; build it with silence set"
                         + (", or epsilon = 0" if periodic else ""))
    return float(epsilon)


def certify_receiver_trigger(ctrl, problem, epsilon: float | None = None, output: str = "wk", rho_range=(0.2, 1.0),
                             margin: float = 1e-5, sent_only: bool = False, trigger: str = "integral",
                             backend: str = "direct") -> ReceiverCertificate:
    """Prove the bound of the module docstring for ``ctrl`` behind ``trigger`` (relative, integral or dynamic) with
    ``epsilon``.

    ``ctrl``: a stationary-gain :class:`netsus.control.timestamped.TimeStampedLQG` with the silence rule
    (``silence`` set); ``problem``: its :class:`netsus.bound.BoundProblem` (noise-free accelerometer);
    ``epsilon`` [dimensionless, in (0, 1)]: the trigger's (default the receiver's ``silence``; the relative
    trigger's ``epsilon2`` is its square); ``rho_range`` the effectiveness interval; ``margin`` the decrease
    asked per tick (scaled coordinates; the re-check proves at least ``KEEP`` of it, ``info["margin_proven"]``;
    raised once by ``RETRY_FACTOR`` when the solver's point fails the re-check, ``info["margins_tried"]``);
    ``sent_only``: only the action "send" (periodic transmission, for comparison); ``backend``: "direct"
    (default, the SDP assembled straight for Clarabel, :mod:`netsus.control._direct_sdp`) or "cvxpy" (the same
    SDP through cvxpy). Returns a :class:`ReceiverCertificate` (``info["delay_model"] = "iid_uniform"``,
    ``info["trigger"]``). Raises ``ValueError`` for bad input and the
    :class:`netsus.design.errors.DesignError` family when the solve or the numpy re-check fails.
    """
    from ..bound.ages import uniform_delay_cdf
    from ..design._sdp import LmiCheck, raise_on_failures, recheck
    from ..network.fifo_chain import triggered_fifo_chain

    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not (0.0 < margin < 0.1):
        raise ValueError(f"margin = {margin!r} (the decrease of V per tick asked for) must be in (0, 0.1)")
    eps = trigger_epsilon(ctrl, epsilon, periodic=False)
    if trigger not in TRIGGERS:
        raise ValueError(f"trigger = {trigger!r} is not allowed; use one of {TRIGGERS}")
    check_backend(backend)
    if problem.sensor_noise_rms != 0:
        raise ValueError(f"sensor_noise_rms = {problem.sensor_noise_rms:g} m/s^2: this certificate is written for "
                         f"the bound's noise-free accelerometer (0)")
    lp = closed_loop(ctrl, problem, output)
    n, N = lp.n, lp.N
    d_min, d_max = problem.delay_ticks(problem.delay_min), problem.delay_ticks(problem.delay_max)
    chain = triggered_fifo_chain(N, uniform_delay_cdf(lp.T, problem.delay_min, problem.delay_max),
                                 int(ctrl.deadline_ticks))
    states = list(chain.states)
    allowed = {}                                     # (src, action) -> [(dst, k, p)]
    for (i, a, j, k, p) in chain.transitions:
        if not (sent_only and a):
            allowed.setdefault((i, a), []).append((j, k, p))
    succ = {}                                        # src -> its successors under the allowed actions
    for (i, _a), outs in allowed.items():
        succ.setdefault(i, set()).update(j for (j, _k, _p) in outs)
    reach, todo = {0}, [0]                           # the states reachable from the empty channel
    while todo:
        for j in succ.get(todo.pop(), ()):
            if j not in reach:
                reach.add(j)
                todo.append(j)
    actions = {key: outs for key, outs in allowed.items() if key[0] in reach}
    used = sorted(reach)
    modes = {i: Mode(states[i].phase, states[i].unsent) for i in used}
    dims = {i: lp.dim(modes[i]) for i in used}
    co = _Coordinates.of(n, _scales(lp, automaton(N, d_min, d_max, silence=True), eps), error=True)
    pas_ms, cn = _cost_unit(lp, problem, output)
    Qs = {}
    for i in used:
        Q = np.zeros((dims[i], dims[i]))
        Q[:2 * n, :2 * n] = co.plant_noise(lp.Qd, modes[i].m)
        Qs[i] = Q

    # the variables: P_s per used state, then the multipliers tau (1 x 1): one common to every LMI for the
    # summed proofs, one per action "not sent" for the relative one
    index = {i: v for v, i in enumerate(used)}
    taus = []                                        # the variable indices of the tau's, allocated as they are met

    def new_tau():
        taus.append(len(used) + len(taus))
        return taus[-1]
    verts = sorted({lo, hi})
    blocks = []                                      # (src, action, rs, rt, ys, [(p, dst, As, Fs)], tau index)
    for (i, a), outs in sorted(actions.items(), key=lambda kv: (kv[0][0], str(kv[0][1]))):
        # the multiplier: at an unsent sample always; at a sent one only for "dynamic" (its IQC counts the
        # sent samples' -eps^2 y^2 too); a tick without a sample has none
        tau = None
        if a or (a is False and trigger == "dynamic"):
            tau = taus[0] if (trigger in SUMMED and taus) else new_tau()
        for rs in (verts if states[i].phase == 0 else [verts[-1]]):
            for rt in verts:
                terms, ys = [], None
                for (j, k, p) in outs:
                    tr = Transition.step(modes[i], a, k, N)
                    if tr.dst != modes[j]:
                        raise AssertionError(f"chain and receiver disagree: {tr.dst} against {modes[j]}")
                    A, F, y, extra, _u = tick_map(lp, tr, rs, rt)
                    if extra not in ([], ["e"]):
                        raise ValueError(f"tick map with extra columns {extra}: not written for this certificate")
                    A, F, y = co.change(A, True), co.change(F, False), co.change(y, False)
                    Dz = np.concatenate([co.D(modes[i].m), np.full(len(extra), co.r)])
                    terms.append((p, j, (A * Dz[None, :]) / co.D(modes[j].m)[:, None], F * Dz[None, :] / math.sqrt(cn)))
                    ys = y * Dz[None, :]
                blocks.append((i, a, rs, rt, ys, terms, tau))

    def expand(b, d):
        """Block ``b`` as ``C0 + sum c A' X_v A`` (``X_v`` the P's and tau's): ``(C0, [(v, A or None, c)])``."""
        i, a, _rs, _rt, ys, terms, tau = b
        size = dims[i] + (1 if a else 0)
        C0 = -d * np.eye(size)
        out = [(index[i], None if size == dims[i] else np.eye(dims[i], size), 1.0)]
        if a:
            # the e block carries the margin too, so the re-check's slack cannot enlarge the multiplier of e^2
            # beyond tau (which would break the sector / IQC step of the proof)
            out.append((tau, np.eye(1, size, size - 1), 1.0))
        if tau is not None:                          # tau (e^2 - eps^2 y^2); at a sent sample ("dynamic") e = 0
            out.append((tau, ys, -eps ** 2))
        for p, j, As, Fs in terms:
            C0 = C0 - p * (Fs.T @ Fs)
            out.append((index[j], As, -p))
        return 0.5 * (C0 + C0.T), out

    def noise_forms():
        """Per action ``(phase, [(v, p Q)])``: ``t_phase >= sum p tr(P_s' Q_s')``."""
        return [(states[i].phase, [(index[j], p * Qs[j]) for (j, _k, p) in outs]) for (i, _a), outs in actions.items()]

    trig = "periodic transmission" if sent_only else f"{COVERED[trigger]}, with epsilon {eps:g}"
    where = (f"{trig}, i.i.d. uniform delays in [{problem.delay_min:g}, {problem.delay_max:g}] s (FIFO), every rho "
             f"path in [{lo:g}, {hi:g}]")
    # Clarabel's point can miss the re-check by a few 1e-6 at margin 1e-5 (fast receiver over rho in [0.98, 1]:
    # 5-8.7e-6): the decrease asked for is then raised once, by RETRY_FACTOR, and solved again
    tried, secs = [], 0.0
    for delta in (float(margin), RETRY_FACTOR * float(margin)):
        pr = LmiProblem([dims[i] for i in used] + [1] * len(taus), weights=[1.0 / N] * N)
        for i in used:
            pr.lower(index[i], delta)
        for v in taus:
            pr.lower(v, 0.0)
        for q, form in noise_forms():
            pr.bound_by_t(form, k=q)
        expanded = [expand(b, delta) for b in blocks]
        for C0, out in expanded:
            pr.lmi(C0, out)
        status, Xs, s_ = solve_lmi_problem(pr, backend, "triggered receiver certificate", where)
        del pr
        secs += s_
        X = [0.5 * (x + x.T) for x in Xs]
        Pv = {i: X[index[i]] for i in used}
        margins, failures = recheck([LmiCheck(f"P{i}", Pv[i], "pos") for i in used])
        for v in taus:
            if X[v][0, 0] < 0:
                failures.append((f"tau {v - len(used)}", -float(X[v][0, 0])))
        for b, (C0, out) in zip(blocks, expanded):
            M = evaluate(C0, out, X)
            # eigvalsh is backward stable: the true lambda_min is within c n eps |M| of the computed one
            ev = float(np.linalg.eigvalsh(M)[0]) - 16 * M.shape[0] * np.finfo(float).eps * float(np.linalg.norm(M, 2))
            name = (f"state {b[0]} {states[b[0]]}, {'not sent' if b[1] else 'sent' if b[1] is False else 'tick'}, "
                    f"rho {b[2]:g}/{b[3]:g}")
            margins[name] = ev
            if delta + ev < KEEP * delta:
                failures.append((name, -ev))
        tried.append(delta)
        if not failures:
            break
    raise_on_failures(failures, f"triggered receiver certificate (margins tried {tried})")
    tq = np.zeros(N)
    for q, form in noise_forms():
        tq[q] = max(tq[q], sum(float(np.sum(X[v] * W.T)) for v, W in form))
    ms = (cn * tq.sum() / N + lp.noise_int) / lp.T
    rms, pas = math.sqrt(ms), math.sqrt(pas_ms)
    proven_margin = delta + min(v for k, v in margins.items() if k.startswith("state"))
    stab = ("mean-square stable (without road input the sum over ticks of E|state|^2 is finite)"
            if trigger in SUMMED and not sent_only else "mean-square exponentially stable")
    claim = (f"for delays independent per packet and uniform on [{problem.delay_min:g}, {problem.delay_max:g}] s "
             f"(FIFO channel), {trig} (every sequence of sent and unsent samples it admits, unsent ones used by the "
             f"silence rule) and every effectiveness path in [{lo:g}, {hi:g}] constant over each controller tick: "
             f"{stab}, and the long-run RMS of {output} is at most {rms:.6g} "
             f"({rms / pas:.4f} x passive)")
    return ReceiverCertificate(proven=True, output=output, ms_bound=ms, rms_bound=rms, passive_rms=pas,
                               ratio=rms / pas, claim=claim, modes=len(used), transitions=len(chain.transitions),
                               lmis=len(blocks), min_margin=min(margins.values()), solve_s=secs, status=status,
                               info={"delay_model": "iid_uniform", "trigger": None if sent_only else
                                     {"kind": trigger, "epsilon": eps}, "rho_range": [lo, hi],
                                     "margin_proven": proven_margin, "margins_tried": tried, "cost_unit": cn,
                                     "noise_int": lp.noise_int, "noise_per_phase": tq.tolist()})


def proof_covers(trigger, kind: str, epsilon: float) -> tuple[bool, str]:
    """Whether a proof of :func:`certify_receiver_trigger` with ``trigger = kind`` at ``epsilon`` covers
    ``trigger`` (a :class:`netsus.network.Trigger`), and why (module docstring).

    Periodic transmission is always covered; the relative trigger by every proof; the paper's integral
    trigger (window ``"since_last"``, right-hand side ``"samples"``) by the integral and the dynamic proof; the
    dynamic trigger by the dynamic proof (any ``lam``). Each needs the trigger's epsilon ``<= epsilon``, the
    dynamic trigger's counted as :func:`dynamic_proof_epsilon` (``epsilon / sqrt(theta)`` when ``theta < 1``);
    ``max_interval`` does not matter (a sent sample is always admissible).
    """
    from ..network.triggers import DynamicTrigger, IntegralTrigger, PeriodicTrigger, RelativeTrigger

    if kind not in TRIGGERS:
        raise ValueError(f"kind = {kind!r} is not a trigger proof; use one of {TRIGGERS}")
    if isinstance(epsilon, bool) or not isinstance(epsilon, (int, float)) or not (0.0 < epsilon < 1.0):
        raise ValueError(f"epsilon = {epsilon!r} (the proof's, dimensionless) must be in (0, 1)")
    if isinstance(trigger, PeriodicTrigger):
        return True, "every sample sent: an action every proof admits"
    if not isinstance(trigger, (RelativeTrigger, IntegralTrigger, DynamicTrigger)):
        raise ValueError(f"trigger = {trigger!r} is not a netsus.network trigger")
    if trigger.epsilon > epsilon:
        return False, (f"the trigger's epsilon {trigger.epsilon:.6g} (eps^2 = {trigger.epsilon ** 2:.6g}) is above the "
                       f"proof's {epsilon:.6g} (eps^2 = {epsilon ** 2:.6g})")
    if isinstance(trigger, RelativeTrigger):
        return True, f"each unsent sample is in the sector of epsilon {epsilon:g}"
    if isinstance(trigger, IntegralTrigger):
        if (trigger.window, trigger.rhs) != ("since_last", "samples"):
            return False, (f"the integral trigger's reading window = {trigger.window!r}, rhs = {trigger.rhs!r} keeps "
                           f"no sum over each run of unsent samples; only since_last / samples is proven")
        if kind == "relative":
            return False, "the relative proof asks each unsent sample's sector; the integral trigger keeps only sums"
        return True, f"every run of unsent samples keeps its sum in the sector of epsilon {epsilon:g}"
    if kind != "dynamic":
        return False, (f"the {kind} proof does not count the sent samples' -eps^2 y^2, which the dynamic trigger's "
                       f"internal variable spends on later unsent ones")
    eff = dynamic_proof_epsilon(trigger)
    if eff > epsilon:
        return False, (f"theta = {trigger.theta:.6g} < {DYNAMIC_MIN_THETA:g}: the sum over every sample stays in the "
                       f"sector of epsilon / sqrt(theta) = {eff:.6g} only, above the proof's {epsilon:.6g}")
    return True, (f"theta = {trigger.theta:.6g}: the sum over every sample stays in the sector of epsilon {eff:.6g} "
                  f"<= {epsilon:g}")


def dynamic_proof_epsilon(trigger) -> float:
    """The smallest epsilon of a ``"dynamic"`` proof that covers the :class:`netsus.network.DynamicTrigger`
    ``trigger``: its epsilon when ``theta >= 1``, ``epsilon / sqrt(theta)`` when ``theta < 1`` (module docstring;
    the sum ``sum (e^2 - eps'^2 y^2) <= 0`` over every horizon holds at that ``eps'``), whatever ``lam``."""
    return float(trigger.epsilon) / math.sqrt(min(float(trigger.theta), DYNAMIC_MIN_THETA))

"""``[sound] route = "receiver"``: the random-delay limit's own controller, made robust, as a design.

The other routes of method "sound" return a DOFC (eq. 8). This one returns the time-stamped LQG
receiver (:class:`netsus.control.TimeStampedLQG`): the controller whose cost *is* the random-delay
limit of ``netsus bound`` at full effectiveness, with the robust filter of ``docs/bound.md``,
section 13. Steps (every figure exact, none from a simulation):

1. **Problem** (:func:`bound_problem`): the design problem as a :class:`netsus.bound.BoundProblem`:
   the same quarter car, sensor period, delay interval and controller rate, the ISO 8608 road and
   the RMS travel / tyre-load budgets of ``[objective]`` (``ObjectiveSpec``; multiples of passive).
2. **Controller** (:meth:`TimeStampedLQG.from_bound`, ``gain="stationary"``): the LQR gain at the dual
   optimum of the budgets ``[sound] design_travel_budget`` / ``design_tyre_budget`` (default: the
   objective's), with the robust options ``filter_effectiveness`` rho_f, ``force_scale`` F0 [N],
   ``force_noise`` f_e [N] and ``filter_sensor_noise`` [m/s^2] (their meaning is in ``from_bound``).
3. **Exact checks** (validation, not proof): every constant-delay loop on the problem's rho grid
   (:func:`netsus.control.timestamped.constant_delay_check`) must be stable and not worse than
   passive in Wk; with independent uniform delays (FIFO, every sample sent;
   :func:`netsus.control.random_delay.receiver_mean_squares`, a Markov-jump moment recursion) the
   RMS travel and tyre load at ``rho_max`` must meet the objective's budgets; the Wk improvement
   there is reported against the random-delay limit of ``netsus bound`` at the same budgets (its
   ``random_delay.improvement_pct``, the dual bound; and its ``achievable`` figure), and at ``rho_min``.
4. **Proof** (:func:`netsus.control.receiver_certificate.certify_receiver_pieces`; with ``[sound]
   random_delay_pieces > 0`` also :func:`netsus.control.random_certificate.certify_receiver_random_pieces`,
   the mean-square bound for i.i.d. uniform delays): a guaranteed-cost
   LMI over the receiver's exact switched model (one Lyapunov matrix per delivery phase; every FIFO
   delay pattern in ``[delay_min, delay_max]``, periodic transmission), solved on ``[sound]
   rho_pieces`` equal pieces of the effectiveness interval, each re-checked in numpy: exponential
   stability and an RMS bound on the Wk-weighted acceleration for every constant rho in the
   interval (one piece: for every rho path in it). A failed solve or re-check is a ``DesignError``:
   no receiver is returned without it.

``[sound] silence`` = epsilon adds the silence rule for event triggers (``TimeStampedLQG``, step 1b):
a sample that has not arrived by its deadline ``lN + ceil(tau_M / T)`` was not sent, and is used as
``y_ref +- epsilon |y_ref|``. The proof is unchanged: on the FIFO channel of the proof a sent packet
waits for the one ahead, so it arrives by ``l h + max_(j <= l) tau_j <= l h + tau_M``, i.e. by its
deadline; with every sample sent the rule never fires and the receiver is the one without it, which is
the system the LMI is solved for (``tests/design/test_sound_receiver.py`` checks in the simulator that
the two give the same force, sample for sample). Under an event trigger the rule acts; ``[sound]
trigger_proof = "integral"`` (or ``"relative"``, or ``"dynamic"``, which covers the dynamic trigger with
any ``lam`` and ``theta``, with ``epsilon / sqrt(theta)`` in place of epsilon when ``theta < 1``, and the other two) proves that loop too, for i.i.d. uniform delays and every
constant rho (:func:`netsus.control.trigger_certificate.certify_receiver_trigger` on ``trigger_proof_pieces``
pieces, with epsilon = ``silence``); ``trigger_proof_delays = "every_pattern"`` proves it for every FIFO delay
pattern instead (:func:`netsus.control.pattern_pieces.certify_pattern_pieces`: a constant rho, per-mode
Lyapunov matrices moving with it as ``trigger_proof_lyapunov`` says, pieces halved up to ``trigger_proof_split``
times where a proof fails or is above passive); without either the triggered loop is validated by simulation only.

``[faults] vertices`` (the DOFC polytope of eq. 20) are not used: the proof covers the whole
effectiveness interval. ``design(..., certify=False)`` does not skip the proof: it is the design.

Scope, stated in the certificate: periodic transmission for every delay pattern, event triggers only with
``trigger_proof`` (i.i.d. delays, or every delay pattern and a constant rho); a constant unknown fault when ``rho_pieces > 1``
(``[faults] rate_max = 0`` is required then); no slow-fault (rate) claim (the dwell-time certificate
of ``docs/bound.md`` section 11 proves rates far below the paper's rho(t) for these receivers, so it
is left to ``examples/bound/receiver_certificate.py --overlap``).
"""
from __future__ import annotations

import dataclasses
import math
import platform
import time

import numpy as np

from .. import __version__
from ..control.trigger_certificate import COVERED, DYNAMIC_MIN_THETA
from .errors import InfeasibleError
from .problem import DesignProblem

__all__ = ["bound_problem", "load_receiver", "receiver_design", "receiver_certificate_dict", "RECEIVER_ASSUMPTIONS"]

RECEIVER_ASSUMPTIONS = [
    "Linear quarter car (eq. 2, Table I) with the ISO 8608 road-velocity filter and the ISO 2631-1 Wk filter "
    "(netsus.bound.model); force held over each controller tick (ZOH); rho constant over each tick.",
    "Every sensor sample is sent (periodic transmission) and carries its time stamp; delays in [tau_m, tau_M], "
    "FIFO (a packet overtaken by a newer one is not used); sensor and controller clocks aligned.",
    "The guaranteed RMS is for the white road-velocity input of the ISO road at the given speed (the "
    "stationary mean square of the switched loop, whatever the delivery pattern).",
]


def load_receiver(problem_path, receiver_path, rho_min: float | None = None, rho_max: float | None = None):
    """A design problem file and a receiver's certificate file, for the receiver proofs' scripts: ``(problem,
    receiver, (rho_min, rho_max))``, ``problem`` the :func:`bound_problem` of the file and the interval the
    problem's effectiveness interval unless given. Raises ``ValueError`` when the certificate holds a DOFC, not a
    time-stamped receiver."""
    from ..control import is_receiver, load_controller
    from .problem import load_problem

    p = load_problem(problem_path)
    ctrl = load_controller(receiver_path)
    if not is_receiver(ctrl):
        raise ValueError(f"{receiver_path}: not a time-stamped receiver (a DOFC: see netsus analyze --random-delay)")
    lo = p.faults.effectiveness_min if rho_min is None else rho_min
    hi = p.faults.effectiveness_max if rho_max is None else rho_max
    return bound_problem(p), ctrl, (lo, hi)


def trigger_option(ctrl, receiver_path, trigger: str | None, epsilon: float | None) -> dict | None:
    """The proof scripts' ``--trigger`` / ``--epsilon``: ``{"kind", "epsilon"}`` (epsilon default the receiver's
    ``silence``) or None (every sample sent). Raises ``ValueError`` for ``--epsilon`` without ``--trigger`` and for
    a trigger on a receiver without a silence rule."""
    if epsilon is not None and trigger is None:
        raise ValueError("--epsilon needs --trigger")
    if trigger is None:
        return None
    if getattr(ctrl, "silence", None) is None:
        raise ValueError(f"{receiver_path}: the receiver has no silence rule; --trigger proves a receiver that uses "
                         f"unsent samples (design it with [sound] silence)")
    return {"kind": trigger, "epsilon": ctrl.silence if epsilon is None else epsilon}


def bound_problem(problem: DesignProblem, travel_budget: float | None = None, tyre_budget: float | None = None,
                  we_budget: float | None = None):
    """The :class:`netsus.bound.BoundProblem` of ``problem`` (module docstring, step 1).

    Budgets default to ``problem.objective_spec``'s RMS budgets [x passive] (the We budget, and with it
    the model's We branch, only when ``[objective] we_rms_budget`` is set). The accelerometer is
    noise-free (as in ``netsus bound``). Raises ``ValueError`` if a plant override has no
    counterpart in the bound's vehicle data (the two plants must be the same).
    """
    from ..bound.problem import _VEHICLE_FIELDS, BoundProblem

    over = dict(problem.plant_overrides)
    extra = sorted(set(over) - set(_VEHICLE_FIELDS))
    if extra:
        raise ValueError(f"[plant] override(s) {extra} have no counterpart in netsus.bound's vehicle data; allowed "
                         f"for the receiver route: {list(_VEHICLE_FIELDS)}")
    net, spec = problem.network, problem.objective_spec
    bp = BoundProblem(vehicle_parameters=over, parameter_set=problem.plant_parameter_set,
                      sample_period=net.sensor_period, delay_min=net.delay_min, delay_max=net.delay_max,
                      controller_rate=1.0 / net.controller_period, road_class=spec.road_class, speed=spec.speed,
                      budget_travel=spec.travel_rms_budget if travel_budget is None else travel_budget,
                      budget_tyre=spec.tyre_rms_budget if tyre_budget is None else tyre_budget,
                      budget_we=(None if spec.we_rms_budget is None else
                                 spec.we_rms_budget if we_budget is None else we_budget),
                      source=f"design problem {problem.name!r}")
    veh = bp.vehicle()
    for name in ("A", "B", "B1", "C1", "D1"):
        if not np.allclose(getattr(veh, name), getattr(problem.plant, name), rtol=1e-12, atol=0.0):
            raise ValueError(f"the bound's quarter car differs from the design problem's in {name}")
    return bp


def _check_scope(problem: DesignProblem) -> None:
    f, pieces = problem.faults, problem.sound.rho_pieces
    if f.rate_max is not None and f.rate_max > 0:
        raise ValueError(f"[faults] rate_max = {f.rate_max:g} 1/s: the receiver route proves either every rho path "
                         f"(rho_pieces = 1, rate_max absent) or every constant rho (rate_max = 0); its slow-fault "
                         f"certificate is examples/bound/receiver_certificate.py --overlap (docs/bound.md, section 11)")
    if pieces > 1 and f.rate_max is None:
        raise ValueError(f"[sound] rho_pieces = {pieces} proves each constant rho only, not rho switching between "
                         f"pieces; set [faults] rate_max = 0 (a constant unknown fault) or rho_pieces = 1")
    if problem.trigger.certified_missed:
        raise ValueError(f"[trigger] certified_missed = {problem.trigger.certified_missed}: the receiver route "
                         f"certifies periodic transmission only (0)")
    if problem.sound.design_we_budget is not None and problem.objective_spec.we_rms_budget is None:
        raise ValueError(f"[sound] design_we_budget = {problem.sound.design_we_budget:g} needs [objective] "
                         f"we_rms_budget (the We budget the exact check holds the receiver to, x passive)")
    if problem.objective != "comfort":
        raise ValueError(f"objective = {problem.objective!r}: the receiver route minimises the Wk-weighted "
                         f"acceleration; use objective = 'comfort' (--objective comfort)")
    if problem.sound.path_proof:
        off, amp, _w = problem.sound.path_proof
        if off - amp < f.effectiveness_min - 1e-12 or off + amp > f.effectiveness_max + 1e-12:
            raise ValueError(f"[sound] path_proof: rho(t) spans [{off - amp:g}, {off + amp:g}], outside the "
                             f"effectiveness interval [{f.effectiveness_min:g}, {f.effectiveness_max:g}] the receiver "
                             f"is checked on")


def _limit(bp, fifo_solution) -> tuple[float, float]:
    """Wk improvement [%] of ``netsus bound``'s random-delay limit (``random_delay.improvement_pct``: the dual
    bound of the "newest" information pattern) and of its achievable figure (the "fifo" receiver's primal,
    ``fifo_solution`` from :func:`netsus.bound.core.random_delay_solution`), as
    :func:`netsus.bound.core._random_delay` reports them, for ``bp``'s budgets."""
    from ..bound.core import _dual_record, random_delay_solution

    tick, _est, newest = random_delay_solution(bp, "wk", "newest")
    pm = tick.model.passive_ms["wk"]
    b = _dual_record("wk", newest, pm, None, None)["dual_bound"]
    a = _dual_record("wk", fifo_solution[2], pm, None, None)["primal_attained"]
    return 100.0 * (1.0 - b / math.sqrt(pm)), 100.0 * (1.0 - a / math.sqrt(pm))


def receiver_design(problem: DesignProblem):
    """Design and certify the receiver (module docstring); returns ``(controller, info)``.

    Raises ``ValueError`` for options outside the route's scope, :class:`InfeasibleError` when an
    exact check fails (an unstable or worse-than-passive constant loop, a budget missed at random
    delays) and what :func:`certify_receiver_pieces` raises when the proof fails.
    """
    from ..bound.core import random_delay_solution
    from ..control.pattern_pieces import certify_pattern_pieces
    from ..control.random_certificate import certify_receiver_random_pieces
    from ..control.random_delay import receiver_mean_squares
    from ..control.receiver_certificate import certify_receiver_pieces
    from ..control.timestamped import TimeStampedLQG, constant_delay_check

    _check_scope(problem)
    opts, spec, f = problem.sound, problem.objective_spec, problem.faults
    t0 = time.perf_counter()
    bp = bound_problem(problem)
    dtr = opts.design_travel_budget or spec.travel_rms_budget
    dty = opts.design_tyre_budget or spec.tyre_rms_budget
    dwe = opts.design_we_budget or spec.we_rms_budget
    bp_design = bound_problem(problem, dtr, dty, dwe)
    limit = random_delay_solution(bp, "wk", "fifo")
    sol = limit if bp_design == bp else random_delay_solution(bp_design, "wk", "fifo")
    ctrl = TimeStampedLQG.from_bound(bp_design, gain="stationary", filter_effectiveness=opts.filter_effectiveness,
                                     solution=sol, force_scale=opts.force_scale, force_noise=opts.force_noise,
                                     filter_sensor_noise=opts.filter_sensor_noise, silence=opts.silence)
    ctrl = dataclasses.replace(ctrl, name=f"time-stamped receiver ({problem.name})")
    t_build = time.perf_counter() - t0

    # 3. exact checks
    rhos = [float(r) for r in problem.rho_grid()]
    rows = constant_delay_check(ctrl, bp, rhos=rhos)
    bad = [r for r in rows if not r["stable"]]
    if bad:
        where = ", ".join(f"{r['delay_s'] * 1e3:g} ms and rho = {r['rho']:g}" for r in bad[:3])
        raise InfeasibleError(f"sound receiver route: the receiver is unstable at a constant delay of {where}"
                              f"{' ...' if len(bad) > 3 else ''} ({len(bad)} of {len(rows)} exact loops); make it "
                              f"more robust ([sound] force_noise, filter_sensor_noise, force_scale or a lower "
                              f"filter_effectiveness)")
    worst = min(rows, key=lambda r: r["wk_improvement_pct"])
    if worst["wk_improvement_pct"] < 0:
        raise InfeasibleError(f"sound receiver route: worse than passive at a constant delay of "
                              f"{worst['delay_s'] * 1e3:g} ms and rho = {worst['rho']:g} (Wk "
                              f"{worst['wk_improvement_pct']:+.3f} %)")
    outs = ("wk", "travel", "tyre", "acc") + (("we",) if spec.we_rms_budget is not None else ())
    rand = {"rho_max": receiver_mean_squares(ctrl, bp, f.effectiveness_max, outs),
            "rho_min": receiver_mean_squares(ctrl, bp, f.effectiveness_min, outs)}
    top = rand["rho_max"]["ratio"]
    missed = [(k, top[k], b) for k, b in (("travel", spec.travel_rms_budget), ("tyre", spec.tyre_rms_budget),
                                          ("we", spec.we_rms_budget)) if b is not None and top[k] > b * (1 + 1e-9)]
    if missed:
        k, val, b = missed[0]
        label = {"we": "We-weighted acceleration"}.get(k, k)
        raise InfeasibleError(f"sound receiver route: at random delays and rho = {f.effectiveness_max:g} the RMS {label} is "
                              f"{val:.4f} x passive, above its budget {b:g}; lower [sound] design_{k}_budget")
    limit_pct, achievable_pct = _limit(bp, limit)
    got_pct = rand["rho_max"]["wk_improvement_pct"]
    t_check = time.perf_counter() - t0 - t_build

    # 4. proof
    # with every sample sent on the FIFO channel the silence rule never fires (module docstring): the
    # periodic receiver is the system to prove
    periodic = dataclasses.replace(ctrl, silence=None, K_silence=None)
    cert = certify_receiver_pieces(periodic, bp, "wk", rho_range=(f.effectiveness_min, f.effectiveness_max),
                                   pieces=opts.rho_pieces)
    if not cert.proven:                                 # certify_receiver raises first; never return unproven
        raise InfeasibleError(f"sound receiver route: the certificate is not proven ({cert.status})")
    random_cert = None
    if opts.random_delay_pieces:
        random_cert = certify_receiver_random_pieces(periodic, bp, "wk", (f.effectiveness_min, f.effectiveness_max),
                                                     pieces=opts.random_delay_pieces, jobs=opts.proof_jobs)
    trigger_cert = None
    if opts.trigger_proof:
        # the receiver as built (with its silence rule), behind the trigger with epsilon = silence
        trig = {"kind": opts.trigger_proof, "epsilon": opts.silence}
        rho_range = (f.effectiveness_min, f.effectiveness_max)
        if opts.trigger_proof_delays == "every_pattern":
            trigger_cert = certify_pattern_pieces(ctrl, bp, "wk", rho_range, pieces=opts.trigger_proof_pieces,
                                                  split=opts.trigger_proof_split, target=1.0, jobs=opts.proof_jobs,
                                                  trigger=trig, rho_lyapunov=opts.trigger_proof_lyapunov)
        else:
            trigger_cert = certify_receiver_random_pieces(ctrl, bp, "wk", rho_range, pieces=opts.trigger_proof_pieces,
                                                          jobs=opts.proof_jobs, trigger=trig)
    path_cert = None
    if opts.path_proof:
        from ..control.random_delay import path_summary, receiver_path_certificate
        from ..faults.effectiveness import Sinusoid

        path_cert = path_summary(receiver_path_certificate(periodic, bp, Sinusoid(*opts.path_proof)))
    info = {
        "route": "receiver", "build_seconds": t_build, "check_seconds": t_check, "solve_seconds": cert.solve_s,
        "receiver_options": {k: getattr(opts, k) for k in ("filter_effectiveness", "force_scale", "force_noise",
                                                            "filter_sensor_noise", "silence")},
        "design_budgets": {"travel": dtr, "tyre": dty, **({"we": dwe} if dwe is not None else {})},
        "bound_problem": {k: getattr(bp, k) for k in ("sample_period", "delay_min", "delay_max", "controller_rate",
                                                      "road_class", "speed", "budget_travel", "budget_tyre")
                          + (("budget_we",) if bp.budget_we is not None else ())},
        "constant_delay": {"loops": len(rows), "all_stable": True,
                           "worst_wk_improvement_pct": worst["wk_improvement_pct"],
                           "worst_at": {"delay_s": worst["delay_s"], "rho": worst["rho"]},
                           "max_travel_ratio": max(r["travel_ratio"] for r in rows),
                           "max_tyre_ratio": max(r["tyre_ratio"] for r in rows), "rows": rows},
        "random_delay": {key: {"rho": r, "wk_improvement_pct": val["wk_improvement_pct"], "ratio": dict(val["ratio"])}
                         for (key, val), r in zip(rand.items(), (f.effectiveness_max, f.effectiveness_min))},
        "limit": {"wk_improvement_pct": limit_pct,
                  "budgets": {"travel": bp.budget_travel, "tyre": bp.budget_tyre,
                              **({"we": bp.budget_we} if bp.budget_we is not None else {})},
                  "fraction_of_limit": got_pct / limit_pct if limit_pct > 0 else None,
                  "achievable_wk_improvement_pct": achievable_pct,
                  "source": "netsus bound, random_delay: the dual bound for i.i.d. uniform delays (every older sample "
                            "with the newest that arrived) at the same budgets; 'achievable' is the bound's own "
                            "time-stamped receiver (FIFO)"},
        "receiver_certificate": cert.to_dict(),
        "random_delay_certificate": random_cert,
        "trigger_certificate": trigger_cert,
        "path_certificate": path_cert,
    }
    return ctrl, info


def receiver_certificate_dict(ctrl, problem: DesignProblem, info: dict) -> dict:
    """The certificate of a receiver design (same top-level keys as ``certificate.make_certificate``)."""
    from .certificate import _clean

    rc, f = info["receiver_certificate"], problem.faults
    lim, rd = info["limit"], info["random_delay"]
    scope = ("every constant rho" if problem.sound.rho_pieces > 1 else "every rho path (constant or varying)")
    stmt = (f"PROVEN by the receiver guaranteed-cost LMI (netsus.control.receiver_certificate, every LMI re-checked "
            f"in numpy, {problem.sound.rho_pieces} piece(s)): {rc['claim']}; i.e. for {scope} in "
            f"[{f.effectiveness_min:g}, {f.effectiveness_max:g}] the Wk-weighted RMS acceleration is at most "
            f"{rc['ratio']:.4f} x passive ({'never worse than passive' if rc['never_worse_than_passive'] else 'the bound is ABOVE passive: never-worse is not proven'}).")
    rnd = info.get("random_delay_certificate")
    if rnd is not None:
        stmt += (f" And, by the mean-square LMI of netsus.control.random_certificate ({len(rnd['pieces'])} piece(s)), "
                 f"{rnd['claim']} ({'never worse than passive' if rnd['never_worse_than_passive'] else 'ABOVE passive'}).")
    trc = info.get("trigger_certificate")
    if trc is not None:
        how = ("the every-delay-pattern LMI behind the event trigger of netsus.control.pattern_pieces"
               if _every_pattern(trc) else "the mean-square LMI behind the event trigger of netsus.control.trigger_certificate")
        stmt += (f" And, by {how} ({len(trc['pieces'])} piece(s)), {trc['claim']} "
                 f"({'never worse than passive' if trc['never_worse_than_passive'] else 'ABOVE passive'}).")
    pth = info.get("path_certificate")
    if pth is not None:
        stmt += (f" And, by the positive second-moment map over the path's period "
                 f"(netsus.control.random_delay.receiver_path_certificate), {pth['claim']}: Wk RMS "
                 f"{pth['ratio']['wk']:.4f} x passive ({pth['wk_improvement_pct']:+.3f} %; "
                 f"{'never worse than passive' if pth['never_worse_than_passive'] else 'ABOVE passive'}).")
    validated = (f"Exact, not part of the proof: {info['constant_delay']['loops']} constant-delay loops stable, worst Wk "
                 f"{info['constant_delay']['worst_wk_improvement_pct']:+.3f} %; i.i.d. uniform delays at rho = "
                 f"{rd['rho_max']['rho']:g}: Wk {rd['rho_max']['wk_improvement_pct']:+.3f} % "
                 f"({100 * (lim['fraction_of_limit'] or 0):.1f} % of the random-delay limit "
                 f"{lim['wk_improvement_pct']:+.3f} %; its own receiver achieves {lim['achievable_wk_improvement_pct']:+.3f} %), "
                 f"travel {rd['rho_max']['ratio']['travel']:.4f}, tyre {rd['rho_max']['ratio']['tyre']:.4f}"
                 + (f", We {rd['rho_max']['ratio']['we']:.4f}" if "we" in rd["rho_max"]["ratio"] else "")
                 + " x passive; "
                 f"at rho = {rd['rho_min']['rho']:g}: Wk {rd['rho_min']['wk_improvement_pct']:+.3f} %.")
    sil = problem.sound.silence
    if trc is None:
        triggers_line = ("Event triggers (the traditional, dynamic and the paper's integral trigger) are not covered: "
                         "the receiver " + ("ignores unsent samples" if sil is None else
                                            f"uses an unsent sample as y_ref +- {sil:g} |y_ref| (the silence rule, "
                                            f"which never fires with every sample sent on the FIFO channel, so the "
                                            f"proof is of this receiver)")
                         + " and is validated for them by simulation only ([sound] trigger_proof proves them for "
                           "i.i.d. delays, with trigger_proof_delays = \"every_pattern\" for every delay pattern).")
    else:
        kind = trc["trigger"]["kind"]
        triggers_line = ((f"Event triggers are proven for every FIFO delay pattern and epsilon <= {sil:g} "
                          f"({COVERED[kind]}) at a constant rho only (a rho that moves between the proof's "
                          f"{len(trc['pieces'])} pieces is not covered)") if _every_pattern(trc) else
                         (f"Event triggers are proven only for i.i.d. uniform delays and epsilon <= {sil:g} "
                          f"({COVERED[kind]}), not for every delay pattern in this certificate ([sound] "
                          f"trigger_proof_delays = \"every_pattern\" proves that)"))
        triggers_line += ("." if kind == "dynamic" else "; the dynamic trigger is validated by simulation only "
                                                        "([sound] trigger_proof = \"dynamic\" proves it).")
    not_proven = [
        triggers_line,
        "A rho that moves between pieces is not covered (rho_pieces > 1); no rate of change is certified"
        + (" (only the one periodic path above, for i.i.d. delays)." if pth is not None else "."),
        "Packet loss, reordering beyond FIFO, actuator saturation and the non-linear full vehicle are outside the "
        "model; the peak (energy-to-peak) limits of [objective] are not part of this route's proof.",
        validated,
    ]
    if problem.sound.rho_pieces == 1:
        not_proven.pop(1)
    proven = bool(rc["proven"])
    cert = {
        "netsus_certificate": 1, "netsus_version": __version__, "python": platform.python_version(),
        "method": "sound", "problem": problem.to_dict(),
        "solver": {"name": "CLARABEL", "tolerance": None, "scaled": True, "threads": problem.solver.threads},
        "status": "certified" if proven else "not certified",
        "time": {k: info[k] for k in ("build_seconds", "check_seconds", "solve_seconds", "design_seconds") if k in info},
        "gamma": None,
        "lmi_margins": {"min_margin": rc["min_margin"]},
        "sizes": {"modes": rc["modes"], "transitions": rc["transitions"], "lmis": rc["lmis"]},
        # what "checks" and "certificate" carry is not repeated here
        "design": {k: v for k, v in info.items() if k not in ("receiver_certificate", "random_delay_certificate",
                                                               "trigger_certificate", "path_certificate",
                                                               "constant_delay", "random_delay", "limit")},
        "checks": {"verdicts": {"constant-delay loops": "all stable, none worse than passive",
                                "random-delay budgets": "met at rho_max"},
                   "constant_delay": info["constant_delay"], "random_delay": rd, "limit": lim},
        "passive_hinf": None,
        "proven": stmt if proven else "NOT proven: " + stmt,
        "not_proven": not_proven,
        "summary_line": stmt,
        "assumptions": list(RECEIVER_ASSUMPTIONS) + (
            ["The receiver's model and the exact checks carry the ISO 2631-1 We branch (netsus.bound.model, two "
             "states); the We budget is met in the exact random-delay check at rho_max, not proven."]
            if problem.objective_spec.we_rms_budget is not None else []),
        "controller": ctrl.to_dict(),
        "controller_matrices": None,
        "certificate": {"proven": proven, "statement": stmt, "gamma": None, "kind": "receiver guaranteed cost",
                        "output": "wk", "rms_bound": rc["rms_bound"], "passive_rms": rc["passive_rms"],
                        "ratio": rc["ratio"], "never_worse_than_passive": rc["never_worse_than_passive"],
                        "rho_range": [f.effectiveness_min, f.effectiveness_max],
                        "pieces": rc.get("pieces", [{"rho_range": rc.get("rho_range"), "ratio": rc["ratio"]}]),
                        "triggers": _trigger_verdicts(trc),
                        "random_delay_certificate": rnd,
                        "trigger_certificate": trc,
                        "path_certificate": pth,
                        "validated": validated, "not_proven": not_proven},
    }
    return _clean(cert)


def _trigger_verdicts(trc: dict | None) -> dict:
    """What the certificate says of each trigger, given the trigger proof (None: not asked for)."""
    out = {"periodic": "certified (every FIFO delay pattern)",
           "relative": "NOT certified (validated by simulation only)",
           "dynamic": "NOT certified (validated by simulation only)",
           "integral": "NOT certified: the paper's windowed integral trigger is validated by simulation only"}
    if trc is not None:
        eps, kind = trc["trigger"]["epsilon"], trc["trigger"]["kind"]
        delays = ("every FIFO delay pattern" if _every_pattern(trc) else
                  "i.i.d. uniform delays (not for every delay pattern)")
        verdict = (f"certified for {delays} with epsilon <= {eps:g}: Wk RMS at most {trc['ratio']:.4f} x passive for "
                   f"every constant rho")
        out["relative"] = verdict
        if kind in ("integral", "dynamic"):
            out["integral"] = verdict + " (window since the last sent sample, rhs the samples' sum, any h_M)"
        if kind == "dynamic":
            out["dynamic"] = verdict + (f" (any lam; with theta < {DYNAMIC_MIN_THETA:g} the bound on epsilon is on "
                                        f"epsilon / sqrt(theta); internal variable starting at 0)")
    return out


def _every_pattern(trc: dict) -> bool:
    """Whether a trigger proof covers every FIFO delay pattern (netsus.control.pattern_pieces) or i.i.d. delays."""
    from ..control.pattern_pieces import PATTERN_DELAY_MODEL

    return trc.get("delay_model") == PATTERN_DELAY_MODEL

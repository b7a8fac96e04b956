"""``design(problem, method="sound")``: performance first, proof second, never an uncertified controller.

1. **Performance** (``sound_lqg.search``): a continuous LQG/H2 controller for the Wk comfort
   cost on the ISO road (``netsus.bound`` model: Wk filter, white road velocity), with the
   mean information age as a Pade delay on the measurement, balanced-truncated to order 4-8,
   and evaluated with the EXACT sampled-data covariance of the 400 Hz loop over grids of
   rho and constant delay (``sound_tune.CostModel``); the grid point with the best worst-case
   Wk improvement that meets the RMS budgets, is never worse than passive and is
   lifted-stable wins. If none does, the first attempt's order-2 tuning (``sound_tune``).
   With ``[sound] route = "direct"`` (``problem.sound``, :class:`~netsus.design.problem.SoundOptions`)
   the candidate is instead a fixed-order controller tuned by SLSQP on the exact sampled-data cost,
   RMS budgets as constraints and a low-frequency gain limit (:func:`direct_candidate`,
   docs/design-sound-direct.md); with ``[sound] start = FILE`` it is that controller file.
   With ``[sound] route = "receiver"`` the controller is not a DOFC but the time-stamped LQG receiver
   of the random-delay limit with a robust filter, proven by its own LMI (``sound_receiver``,
   docs/design-sound-receiver.md); steps 2-3 below do not apply to it.
2. **Proof** (``switched.certify_switched``, ``lyapunov="age"``): the tick-rate switched-system LMI
   (Lyapunov matrices indexed by the held-sample age, one LMI per admissible age transition of the
   FIFO/drop-stale hold and per rho vertex): exponential stability and
   ``||z||_2 <= gamma ||w||_2`` for every delay pattern, trigger, loss pattern with at most
   ``max_missed`` consecutive undelivered samples, FIFO/drop-stale, and time-varying rho (switching
   arbitrarily every tick, or, with ``[faults] rate_max``, no faster than that rate: rho-dependent
   Lyapunov matrices, ``switched.certify_switched(rho_rate=...)``).
3. **Back-off**: if the candidate fails the exact checks or the certificate, its gain is
   scaled (``u -> alpha u``, alpha from ``[sound] backoff``, default ``BACKOFF``); if no alpha works,
   :class:`InfeasibleError` says why. An uncertified controller is never returned.

The first attempt's delay-system LMI stays available as ``sound_lmi`` / :func:`certify`.
The registry then runs ``analysis.analyze`` (delay-free and exact lifted checks) and the
certificate records what is proven (``certificate.py``).
"""
from __future__ import annotations

import time

import numpy as np

from ..control import ControllerMatrices, DOFController
from .errors import InfeasibleError
from .problem import SOUND_BACKOFF, SoundOptions
from .registry import MethodOutput, register_method
from .sound_tune import CostModel, tune

__all__ = ["sound_design", "certify", "BACKOFF", "SOUND_ASSUMPTIONS", "trigger_statement"]

#: gain factors tried, in order, when the tuned controller is not certified (``[sound] backoff``)
BACKOFF = SOUND_BACKOFF

# the direct route's start: the tick-rate LQG at the smallest delay with these weights (RMS travel
# multiplier and sensor noise intensity [(m/s^2)^2 s]), found in the diagnosis of
# docs/design-sound-direct.md (``examples/sound/direct.py diagnose``)
DIRECT_START_WEIGHTS = {"travel": 1.13, "tyre": 0.0}
DIRECT_START_NOISE = 0.05
DIRECT_GAIN_LIMIT_HZ = (0.0, 0.05, 0.1)

SOUND_ASSUMPTIONS = [
    "Linear quarter car (eq. 2, Table I); actuator force held over each 400 Hz controller tick (ZOH), "
    "rho(t) in [rho_min, rho_max] held over each tick; sensor and controller clocks aligned.",
    "Network delays in [tau_m, tau_M], a packet used from the first controller tick at or after arrival; FIFO or "
    "drop-stale receiver; at most max_missed consecutive samples undelivered (not sent or lost).",
    "The L2 gain bound (switched LMI, netsus.design.switched) is from the road velocity w = zr', piecewise "
    "constant on T/4 as in the simulator, to z = [zs''; x1] in continuous time, zero initial state.",
    "Wk comfort, RMS budgets and 'never worse than passive' are exact sampled-data covariance computations on "
    "grids of rho and constant delay (validated, not proven, for random delays and event triggers).",
]


def trigger_statement(sigma: float) -> dict:
    """Which trigger the certificate covers (and which it does not)."""
    return {
        "relative": (f"certified: static relative trigger with eps^2 = {sigma:g} (traditional, cases 2-3)"
                     if sigma > 0 else "periodic transmission certified (eps^2 = 0)"),
        "periodic": "certified (a special case: every sample sent, e = 0)",
        "dynamic": "NOT certified: validated by simulation only (no proof derived and verified for the "
                   "internal-variable trigger with this delay model)",
        "integral": "NOT certified: the paper's windowed integral trigger is validated by simulation only",
    }


def scaled(ctrl: ControllerMatrices, alpha: float) -> ControllerMatrices:
    return ControllerMatrices(A=ctrl.A, B=alpha * ctrl.B, C=ctrl.C)


def certify(controller: DOFController, problem, tl=None, gamma_guess=None) -> dict:
    """The first attempt's delay-system LMI (``sound_lmi``) on ``controller``; certificate dict plus a verdict."""
    from .sound_lmi import sound_analysis

    res = sound_analysis(controller, problem, tl=tl, gamma_guess=gamma_guess)
    d = res.to_dict()
    ok = res.certified and (res.limits_met is not False)
    d["proven"] = bool(ok)
    return d


#: Lyapunov function of the switched certificate used by the design: "age" (one matrix per held-sample age, one
#: LMI per admissible age transition; contains "phase" as the special case P_a = P_{a mod N}, so it certifies
#: every controller "phase" certifies, at a gamma no larger). See ``switched`` module docstring.
LYAPUNOV = "age"


def rho_rate_per_tick(problem) -> float | None:
    """``problem.faults.rate_max`` [1/s] times the controller period: the certificate's bound on
    ``|rho_(n+1) - rho_n|`` (None: arbitrary switching)."""
    r = problem.faults.rate_max
    return None if r is None else float(r) * problem.network.controller_period


def sound_assumptions(problem) -> list[str]:
    """:data:`SOUND_ASSUMPTIONS`, with the rate bound on rho when ``problem.faults.rate_max`` is set."""
    r = problem.faults.rate_max
    if r is None:
        return list(SOUND_ASSUMPTIONS)
    what = "rho constant (an unknown constant fault)" if r == 0 else f"|d rho/dt| <= {r:g} 1/s"
    return [SOUND_ASSUMPTIONS[0] + f" Certified only for {what} ([faults] rate_max); abrupt jumps of rho are "
            "NOT covered.", *SOUND_ASSUMPTIONS[1:]]


def _certify_switched(problem, m: ControllerMatrices, max_missed: int):
    from .switched import certify_switched

    rate = rho_rate_per_tick(problem)
    opts = getattr(problem, "sound", None) or SoundOptions()
    return certify_switched(problem, m, max_missed=max_missed, output="paper", lyapunov=LYAPUNOV, rho_rate=rate,
                            bisect_rtol=opts.gamma_rtol, **({} if rate is None else {"rho_pieces": opts.rho_pieces}))


def switched_trigger_statement(max_missed: int) -> dict:
    """Which triggers the switched certificate covers."""
    cov = (f"certified if it never leaves more than {max_missed} consecutive samples undelivered "
           f"(set its maximum interval h_M <= {max_missed + 1} h); otherwise validated by simulation only")
    return {"periodic": "certified (every sample sent; any delay pattern, FIFO or drop-stale)",
            "relative": cov, "integral": cov, "dynamic": cov,
            "loss": f"certified for at most {max_missed} consecutive undelivered samples"}


def _tuning_cost(problem, opts: SoundOptions):
    """The direct route's tuning cost: ``DirectCost`` on ``opts.tune_rhos`` x every ``opts.tune_delay_step``-th
    delay tick (the largest kept), RMS budgets at 0.999, the gain and pole limits, the worst case (soft
    maximum) or, with ``opts.tune_objective = "mean"``, the mean over the delays as objective."""
    from .sound_direct import DirectCost

    gl = tuple((f, opts.gain_limit) for f in DIRECT_GAIN_LIMIT_HZ) if opts.gain_limit > 0 else ()
    kw = {"margin": 0.999, "gain_limit": gl, "pole_limit": opts.pole_limit, "delay_step": opts.tune_delay_step}
    if opts.tune_objective == "mean":
        kw["mode"] = "mean"
    if opts.tune_rhos:
        kw["rhos"] = tuple(opts.tune_rhos)
    return DirectCost(problem, **kw)


def _direct_start(problem, opts: SoundOptions, cost) -> tuple[tuple, dict]:
    """The LQG start of the direct route: ``lti_lqg`` at each (``start_delays`` x ``start_noise``), truncated
    to ``opts.order``; with one pair that start, with several the loop-stable one with the best worst-case Wk
    on the tuning grid. Raises :class:`InfeasibleError` when none can be used."""
    import itertools
    import math

    from .sound_direct import lti_lqg, truncate_discrete

    T = cost.T
    delays = ([int(math.ceil(t / T - 1e-9)) for t in opts.start_delays] if opts.start_delays
              else [min(cost.delays)])
    pairs = list(itertools.product(delays, opts.start_noise))
    screen, best = [], None
    for d0, V in pairs:
        full = lti_lqg(problem, d0, dict(DIRECT_START_WEIGHTS), V)
        radius = float(np.max(np.abs(np.linalg.eigvals(full[0]))))
        row = {"delay_ticks": d0, "sensor_noise": V, "order": int(full[0].shape[0]), "radius": radius}
        screen.append(row)
        if full[0].shape[0] > opts.order and radius >= 1.0:
            row["why"] = (f"the start controller is itself unstable (spectral radius {radius:.4f}, order "
                          f"{full[0].shape[0]}), so balanced truncation cannot reduce it to order {opts.order}")
            continue
        start = truncate_discrete(*full, opts.order) if full[0].shape[0] > opts.order else full
        if len(pairs) == 1:
            return start, {"start": row, "start_screen": screen}
        s = cost.summary(*start)
        row["stable"] = bool(s["stable"])
        if s["stable"]:
            row["worst_wk_pct"] = float(s["worst_wk_pct"])
            if best is None or row["worst_wk_pct"] > best[1]["worst_wk_pct"]:
                best = (start, row)
    if best is None:
        raise InfeasibleError(
            "sound design, direct route: no start controller can be used (tick-rate LQG at "
            + ", ".join(f"d0 = {r['delay_ticks']} ticks, noise {r['sensor_noise']:g}: "
                        f"{r.get('why', 'loop unstable on the tuning grid')}" for r in screen)
            + "); give other [sound] start_delays / start_noise, use route = \"lqg\" or a start controller "
              "([sound] start = FILE); no controller")
    return best[0], {"start": best[1], "start_screen": screen}


def direct_candidate(problem, opts: SoundOptions) -> tuple[ControllerMatrices, dict]:
    """The direct route's candidate: SLSQP on the exact sampled-data cost (``sound_direct.DirectCost``,
    RMS budgets as constraints, |K| <= ``opts.gain_limit`` at DIRECT_GAIN_LIMIT_HZ) from the
    tick-rate LQG start (:func:`_direct_start`; by default at the smallest delay) truncated to
    ``opts.order``, then, with ``opts.certify_order``, a continuous balanced truncation
    (docs/design-sound-direct.md)."""
    from .sound_direct import direct_tune
    from .sound_lqg import balanced_truncation

    cost = _tuning_cost(problem, opts)
    start, sinfo = _direct_start(problem, opts, cost)
    ctrl, info = direct_tune(problem, start, cost=cost, maxiter=opts.maxiter, method="slsqp")
    summary = cost.summary(*info["discrete"])
    grid = (f", tuned on rho {list(cost.rhos)} x {len(cost.delays)} delay ticks"
            if (opts.tune_rhos or opts.tune_delay_step > 1) else "")
    if opts.tune_objective == "mean":
        grid += ", objective: mean Wk over the delays"
    out = {"search": f"sound_direct (SLSQP on the exact sampled-data cost, order {opts.order}, "
                     f"|K| <= {opts.gain_limit:g} N/(m/s^2) at {list(DIRECT_GAIN_LIMIT_HZ)} Hz"
                     + (f", controller poles left of -{opts.pole_limit:g} rad/s" if opts.pole_limit else "")
                     + grid + ")",
           "evaluations": info.get("evaluations"), "worst_wk_pct_tuned": summary.get("worst_wk_pct"), **sinfo}
    if opts.certify_order and ctrl.order > opts.certify_order:
        out["truncated"] = {"from_order": ctrl.order, "to_order": opts.certify_order}
        ctrl = balanced_truncation(ctrl, opts.certify_order)
    return ctrl, out


def sound_design(problem, *, order: int = 6, controller: DOFController | None = None, backoff=None,
                 max_missed: int = 0, search_options: dict | None = None):
    """Performance first (``problem.sound.route``: ``sound_lqg.search`` or :func:`direct_candidate`; or
    the controller file ``problem.sound.start``), then proof (``switched.certify_switched``), then back-off
    over ``backoff`` (default ``problem.sound.backoff``).

    Returns ``(DOFController, gamma, info)``; raises :class:`InfeasibleError` when no gain factor gives a
    controller that meets the RMS budgets, is never worse than passive on the grid and is certified.
    """
    from .sound_lqg import evaluate, search

    t0 = time.perf_counter()
    opts = getattr(problem, "sound", None) or SoundOptions()
    backoff = opts.backoff if backoff is None else tuple(backoff)
    spec_problem = problem if problem.objective == "comfort" else problem.replace(objective="comfort")
    cm = CostModel(spec_problem)
    tinfo: dict = {}
    if controller is None and opts.start is not None:
        controller = DOFController.load(opts.start)
    if controller is None and opts.route == "direct":
        base, tinfo = direct_candidate(spec_problem, opts)
    elif controller is None:
        best, trials = search(spec_problem, order=order, cm=cm, **(search_options or {}))
        tinfo = {"search": "sound_lqg (LQG + Pade delay, balanced truncation, exact sampled-data grid)",
                 "trials": len(trials)}
        if best is None:
            ctrl, ti = tune(spec_problem, order=2, maxiter=300, starts=4, seed=0)
            ti.pop("cost_model", None)
            base = ctrl.at(1.0)
            tinfo.update({"fallback": "sound_tune order 2 (no LQG candidate met every condition)", **ti})
        else:
            base = best[0]
            tinfo.update({k: v for k, v in best[1].items() if k != "rows"})
    else:
        base = controller.at(1.0)
        tinfo = {"given": controller.name, **({"start_file": opts.start} if opts.start else {})}
    tried = []
    for alpha in backoff:
        m = scaled(base, alpha)
        ev = evaluate(cm, m, spec_problem)
        entry = {"alpha": alpha, "exact_ok": ev["ok"], "worst_wk_pct": ev["worst_wk_pct"],
                 "lifted_radius": ev["lifted_radius"]}
        if not ev["ok"]:
            entry["why"] = ("lifted-unstable" if not ev["stable"] else
                            f"budgets/never-worse: travel x{ev.get('travel_ratio', float('nan')):.4f}, tyre "
                            f"x{ev.get('tyre_ratio', float('nan')):.4f}, acc x{ev.get('acc_ratio', float('nan')):.4f}, "
                            f"worst Wk {ev.get('worst_wk_pct_all_rho', float('nan')):+.3f} %")
            tried.append(entry)
            continue
        cert = _certify_switched(problem, m, max_missed)
        entry.update({"certified": cert.certified, "gamma": cert.gamma, "status": cert.status})
        tried.append(entry)
        if not cert.certified:
            entry["why"] = cert.message
            continue
        d = cert.to_dict()
        d["proven"] = True
        info = {"sound_certificate": d, "alpha": alpha, "backoff": tried, "tuning": tinfo,
                "rms_grid": ev["rows"], "passive_rms": {k: float(np.sqrt(v)) for k, v in cm.passive.items()},
                "worst_wk_improvement_pct": ev["worst_wk_pct"], "design_seconds": time.perf_counter() - t0,
                "trigger_coverage": switched_trigger_statement(max_missed), "assumptions": sound_assumptions(problem),
                "margins": cert.margins, "n_solves": None, "lmi_sizes": [cert.lmi_size] * cert.n_lmis,
                "n_variables": cert.n_variables, "solve_seconds": cert.solve_seconds}
        route = "given" if "given" in tinfo else ("direct" if opts.route == "direct" else "LQG/H2 comfort")
        out = DOFController((m,), (1.0,), name=f"sound ({route}, order {m.order}, gain factor {alpha:g})",
                            info={"method": "sound", "gamma": cert.gamma, "assumptions": sound_assumptions(problem),
                                  "units": "input y [m/s^2], output u [N]"})
        return out, cert.gamma, info
    why = "; ".join(f"alpha={e['alpha']:g}: {e.get('why', '?')}" for e in tried[-3:])
    raise InfeasibleError(f"sound design: no gain factor gives a controller that meets the budgets, is never worse "
                          f"than passive and is certified by the switched LMI ({why}); no controller")


@register_method("sound")
def sound_method(problem) -> MethodOutput:
    """Registry entry of ``method="sound"`` (:func:`sound_design`; M = ``problem.trigger.certified_missed``)."""
    if problem.sound.route != "receiver" and problem.objective_spec.we_rms_budget is not None:
        raise ValueError(f"objective.we_rms_budget = {problem.objective_spec.we_rms_budget:g} is used by the receiver "
                         f"route only ([sound] route = \"receiver\"); the {problem.sound.route!r} route has no We filter")
    if problem.sound.route == "receiver":
        from .sound_receiver import receiver_certificate_dict, receiver_design

        ctrl, info = receiver_design(problem)          # design() adds the time to the certificate
        return MethodOutput(controller=ctrl, gamma=None, status="certified", info=info,
                            certificate=receiver_certificate_dict(ctrl, problem, info))
    ctrl, gamma, info = sound_design(problem, max_missed=problem.trigger.certified_missed)
    return MethodOutput(controller=ctrl, gamma=gamma, status="certified", info=info)

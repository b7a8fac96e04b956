"""``bound(problem)``: the best comfort any causal controller with the same information can reach.

See ``docs/bound.md`` for the formulation. In short: the quarter car on an
ISO 8608 road (white road velocity), the ISO 2631-1 Wk filter as extra
states, the 400 Hz zero-order-hold controller and the sampled, delayed
accelerometer; the continuous-time mean squares computed exactly (Van
Loan); the budgets on travel, tyre load and force by Lagrange duality, each
dual evaluation an LQG problem with a delayed, periodic Kalman filter.

Which delay: with delays anywhere in ``[tau_m, tau_M]`` (no reordering) the
information at every instant is a subset of what a constant delay
``tau_m`` gives, so the bound at ``tau_m`` is a valid lower limit for every
delay pattern in the interval (``bound``). The LQG controller for the
constant delay ``tau_M`` can be run on the real network with a play-out
buffer (the packets carry their sample index), so the value at ``tau_M`` is
achievable (``achievable``). The truly optimal controller for the interval
lies between the two. For delays that are random, independent per packet
(uniform on the interval, the simulator's ``UniformDelay``), ``random_delay``
gives the bound and the achievable value for that law itself
(:mod:`netsus.bound.ages`).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._io import atomic_savefig
from .ages import age_estimator, age_pmf, uniform_delay_cdf
from .dual import BUDGET_NAMES, DualSolution, maximise_dual
from .lqg import PeriodicController, build_controller, sample_kalman
from .model import AugmentedModel, TickModel, augmented_model, discretise
from .problem import BoundProblem

__all__ = ["BoundResult", "bound", "bound_sweep", "plot_bound_sweep", "LAMBDA_FORCE_MIN", "tick_model", "budgets_ms",
           "random_delay_estimator", "random_delay_solution"]

#: smallest force multiplier used (normalised units: passive objective = 1)
LAMBDA_FORCE_MIN = 1e-6

_OBJ = {"wk": "wk", "rms": "acc"}   # report key -> model output
_REPORT_NAME = BUDGET_NAMES                      # report key of each budgeted output


def _metrics(ms: dict) -> dict:
    return {"rms": math.sqrt(ms["acc"]), "wk": math.sqrt(ms["wk"]),
            "travel_rms": math.sqrt(ms["travel"]), "tyre_rms": math.sqrt(ms["tyre"]),
            "force_rms": math.sqrt(ms["force"]),
            **({"we": math.sqrt(ms["we"])} if ms.get("we", 0.0) > 0 else {})}


def _improvement(passive: dict, value: dict) -> dict:
    return {k: 100.0 * (1.0 - value[k] / passive[k]) for k in ("rms", "wk")}


@dataclass(frozen=True)
class BoundResult:
    """What :func:`bound` returns (SI units; RMS values).

    passive : RMS of ``rms`` (zs'' [m/s^2]), ``wk`` (Wk-weighted zs''),
        ``travel_rms`` [m], ``tyre_rms`` (dynamic tyre load [N]), ``force_rms`` [N]
    bound : ``wk`` and ``rms`` are the dual bounds (at the minimum delay) of the
        two objectives; ``travel_rms``, ``tyre_rms``, ``force_rms`` are what the
        Wk-optimal controller uses
    improvement_pct : ``{"rms", "wk"}`` = 100 (1 - bound / passive)
    achievable : the same at the maximum delay (achievable with a play-out buffer)
    dual : per objective (``"wk"``, ``"rms"``) and per delay (``"min"``, ``"max"``):
        multipliers, dual and primal values, attained metrics, budget violations
    gap : per objective, relative duality gap on the RMS at the minimum delay [%]
    settings : the quantised network, road model, noise, notes
    random_delay : for delays uniform on the interval and independent per packet (None for a
        constant delay): ``bound`` and ``improvement_pct`` (dual bounds when every older sample
        comes with the newest one that arrived, the delays known), ``achievable`` (what the LQG
        controller with a time-stamped Kalman filter attains on an in-order channel, budgets
        met), ``mean_age_s``, ``dual`` (per objective and pattern); see :mod:`netsus.bound.ages`
    controller : the Wk-optimal controller at the minimum delay
    controllers : ``{(objective, "min"|"max"): PeriodicController}``
    """

    passive: dict
    bound: dict
    improvement_pct: dict
    achievable: dict
    dual: dict
    gap: dict
    settings: dict
    controller: PeriodicController
    random_delay: dict | None = None
    controllers: dict = field(repr=False, default_factory=dict)
    tick: TickModel | None = field(repr=False, default=None)

    def to_dict(self) -> dict:
        return {"passive": self.passive, "bound": self.bound,
                "improvement_pct": self.improvement_pct, "achievable": self.achievable,
                "random_delay": self.random_delay,
                "dual": self.dual, "gap": self.gap, "settings": self.settings}

    def summary(self) -> str:
        s = self.settings
        budget = (f"budgets: travel {s['budget_travel']:g} x passive, tyre load {s['budget_tyre']:g} x passive, "
                  f"force {s['budget_force_rms']:g} N RMS")
        if s.get("budget_acceleration") is not None:
            budget += f", unweighted acceleration {s['budget_acceleration']:g} x passive (Wk objective)"
        if s.get("budget_we") is not None:
            budget += f", We-weighted acceleration {s['budget_we']:g} x passive"
        lines = [
            f"netsus bound: ISO 8608 class {s['road_class']} at {s['speed']:g} m/s, "
            f"h = {1e3 * s['sample_period_used']:g} ms, delay {1e3 * s['delay_min_used']:g}"
            f"-{1e3 * s['delay_max_used']:g} ms, controller {s['controller_rate']:g} Hz, "
            f"information: {s['information']}",
            budget,
            f"{'':26s}{'passive':>10s}{'bound':>10s}{'achievable':>12s}  (bound at the minimum delay, "
            "achievable at the maximum)",
        ]
        ach = self.achievable["bound"]
        for label, key in (("RMS zs'' [m/s^2]", "rms"), ("Wk RMS zs'' [m/s^2]", "wk")):
            if self.improvement_pct.get(key) is None:
                continue
            lines.append(f"{label:26s}{self.passive[key]:10.4f}{self.bound[key]:10.4f}{ach[key]:12.4f}")
        ip, ia = self.improvement_pct, self.achievable["improvement_pct"]
        for label, key in (("improvement RMS [%]", "rms"), ("improvement Wk [%]", "wk")):
            if ip.get(key) is not None:
                lines.append(f"{label:26s}{'':10s}{ip[key]:10.2f}{ia[key]:12.2f}")
        rd = self.random_delay
        if rd is not None and rd["improvement_pct"].get("wk") is not None:
            lines.append(f"random delay (uniform, independent per packet): Wk {rd['improvement_pct']['wk']:.2f} % "
                         f"bound, {rd['achievable']['improvement_pct']['wk']:.2f} % achievable with time stamps "
                         f"(mean age of the newest sample {1e3 * rd['mean_age_s']['bound']:.1f} / "
                         f"{1e3 * rd['mean_age_s']['achievable']:.1f} ms)")
            g = rd.get("guaranteed")
            if g and g.get("proven"):
                lines.append(f"  that controller (fixed gains, every sample sent, rho = 1) guarantees Wk "
                             f"{g['improvement_pct']['wk']:.2f} % for every FIFO delay pattern, RMS travel <= "
                             f"{g['travel_ratio']:.3f} and tyre load <= {g['tyre_ratio']:.3f} x passive "
                             f"(its worst constant delay; netsus.control.separation)")
        lines.append("what the optimal controllers use (at the minimum delay):")
        we = "we" in self.passive
        lines.append(f"  {'':22s}{'RMS zs``':>10s}{'Wk':>9s}{'travel mm':>11s}{'tyre N':>9s}{'force N':>9s}"
                     .replace("``", "''") + (f"{'We':>9s}" if we else ""))
        rows = [("passive", self.passive)]
        for key, label in (("wk", "Wk-optimal"), ("rms", "RMS-optimal")):
            if key in self.dual:
                rows.append((label, self.dual[key]["min"]["attained"]))
        for label, a in rows:
            lines.append(f"  {label:22s}{a['rms']:10.4f}{a['wk']:9.4f}{1e3 * a['travel_rms']:11.4f}"
                         f"{a['tyre_rms']:9.2f}{a['force_rms']:9.2f}" + (f"{a.get('we', 0.0):9.4f}" if we else ""))
        gaps = ", ".join(f"{k} {v:.1e} %" for k, v in self.gap.items() if v is not None)
        lines.append(f"duality gap (primal - dual, relative): {gaps}")
        lines.append("bound: no causal controller with this information (any delay in the interval) "
                     "does better; achievable: LQG at the maximum delay with a play-out buffer")
        for note in s.get("notes", []):
            lines.append(f"note: {note}")
        return "\n".join(lines)


def tick_model(problem: BoundProblem):
    """``(model, tick)``: the problem's augmented model (quarter car, road, Wk filter, and the We branch
    when the problem has a We budget; eq. 2 and :func:`netsus.bound.model.augmented_model`) and its exact
    discretisation at the controller period (:func:`netsus.bound.model.discretise`)."""
    model = augmented_model(problem.vehicle(), problem.road_class, problem.speed,
                            problem.cutoff_high, problem.cutoff_low, we=problem.budget_we is not None)
    tick = discretise(model, problem.controller_period)
    return model, tick


def budgets_ms(problem: BoundProblem, pm: dict) -> dict:
    """The problem's budgets as mean squares [SI units squared]: travel and tyre load are multiples of the
    passive RMS ``pm`` (``model.passive_ms``), the force an RMS in N."""
    b = {"travel": problem.budget_travel ** 2 * pm["travel"],
         "tyre": problem.budget_tyre ** 2 * pm["tyre"],
         "force": problem.budget_force_rms ** 2}
    if problem.budget_acceleration is not None:
        b["acc"] = problem.budget_acceleration ** 2 * pm["acc"]
    if problem.budget_we is not None:
        if not pm.get("we", 0.0) > 0:
            raise ValueError("budget.we needs the model's We branch (augmented_model(..., we=True))")
        b["we"] = problem.budget_we ** 2 * pm["we"]
    return b


_setup, _budgets = tick_model, budgets_ms          # the names used inside the package


def _solve(problem: BoundProblem, model: AugmentedModel, tick: TickModel, N: int, d: int,
           objectives=("wk", "rms")):
    pm = model.passive_ms
    est = sample_kalman(tick, N, d, problem.sensor_noise_rms ** 2, problem.information)
    sols: dict[str, DualSolution] = {}
    for key in objectives:
        out = _OBJ[key]
        sols[key] = maximise_dual(tick, est, out, pm[out], _budgets(problem, pm),
                                  lambda_force_min=LAMBDA_FORCE_MIN)
    return est, sols


def _dual_record(key: str, sol: DualSolution, pm_obj: float, delay: float, d: int) -> dict:
    b = math.sqrt(max(sol.dual, 0.0) * pm_obj)
    p = math.sqrt(sol.primal * pm_obj)
    return {"delay": delay, "delay_ticks": d,
            "lambda": {_REPORT_NAME[c]: x for c, x in sol.lam.items()},
            "dual_bound": b, "primal_attained": p,
            "gap_pct": 100.0 * (p - b) / b if b > 0 else math.inf,
            "attained": _metrics(sol.ms),
            "budget_violation_pct": {_REPORT_NAME[c]: 100 * x for c, x in sol.violation.items()},
            "evaluations": sol.evaluations, "converged": sol.converged}


def random_delay_estimator(problem: BoundProblem, tick: TickModel, pattern: str):
    """The :class:`~netsus.bound.ages.AgeEstimator` of ``problem``'s delays, uniform on
    ``[delay_min, delay_max]`` and i.i.d. per packet, for the information ``pattern``
    ("newest": the bound; "fifo": in order with time stamps, achievable)."""
    N = problem.ticks_per_sample
    cdf = uniform_delay_cdf(problem.controller_period, problem.delay_min, problem.delay_max)
    return age_estimator(tick, N, age_pmf(N, cdf, pattern), problem.sensor_noise_rms ** 2,
                         problem.information, pattern)


def random_delay_solution(problem: BoundProblem, objective: str = "wk", pattern: str = "fifo"):
    """``(tick, estimator, DualSolution)``: the LQG dual optimum for ``problem``'s random delay.

    ``objective`` "wk" or "rms" (report keys); the budgets of ``problem`` (multiples of passive).
    With ``pattern="fifo"`` the solution's gain ``L`` is that of the time-stamped controller whose
    cost is the ``random_delay.achievable`` figure of :func:`bound`.
    """
    if objective not in _OBJ:
        raise ValueError(f"objective = {objective!r} is not allowed; use 'wk' or 'rms'")
    model, tick = _setup(problem)
    pm = model.passive_ms
    est = random_delay_estimator(problem, tick, pattern)
    sol = maximise_dual(tick, est, _OBJ[objective], pm[_OBJ[objective]], _budgets(problem, pm),
                        lambda_force_min=LAMBDA_FORCE_MIN)
    return tick, est, sol


def _random_delay(problem: BoundProblem, model: AugmentedModel, tick: TickModel,
                  objectives: tuple, passive: dict) -> dict:
    """Bound and achievable value for delays uniform on ``[delay_min, delay_max]``, i.i.d. per packet."""
    pm = model.passive_ms
    out = {"delay_law": {"kind": "uniform", "independent_per_packet": True,
                         "delay_min": problem.delay_min, "delay_max": problem.delay_max},
           "mean_age_s": {}, "dual": {}}
    fifo_wk = None                                      # the time-stamped controller's own solution
    for pattern, label in (("newest", "bound"), ("fifo", "achievable")):
        est = random_delay_estimator(problem, tick, pattern)
        out["mean_age_s"][label] = est.mean_age_ticks * problem.controller_period
        value = None
        for key in objectives:
            sol = maximise_dual(tick, est, _OBJ[key], pm[_OBJ[key]], _budgets(problem, pm),
                                lambda_force_min=LAMBDA_FORCE_MIN)
            if pattern == "fifo" and key == "wk":
                fifo_wk = (tick, est, sol)
            rec = _dual_record(key, sol, pm[_OBJ[key]], None, None)
            rec["pattern"] = pattern
            out["dual"].setdefault(key, {})[label] = rec
            if value is None:
                value = dict(rec["attained"])
            # the bound is the dual value; the achievable figure is what the controller attains
            value[key] = rec["dual_bound"] if label == "bound" else rec["primal_attained"]
        imp = _improvement(passive, {**passive, **value})
        for k in ("rms", "wk"):
            if k not in objectives:
                imp[k] = None
        if label == "bound":
            out["bound"], out["improvement_pct"] = value, imp
        else:
            out["achievable"] = {"bound": value, "improvement_pct": imp}
    if fifo_wk is not None and problem.information == "output":
        out["guaranteed"] = _guaranteed(problem, fifo_wk)
    return out


def _guaranteed(problem: BoundProblem, solution: tuple) -> dict:
    """What the achievable figure's own controller (the time-stamped receiver with fixed gains, every
    sample sent, full effectiveness) guarantees for **every** FIFO delay pattern in the interval: its
    worst constant delay, exact by :mod:`netsus.control.separation`. RMS over passive per output and the
    Wk improvement [%]; ``proven`` False with the reason when the loop is not stable. ``solution``: the
    random-delay dual already solved for the "fifo" pattern and the Wk objective."""
    from ..control.separation import certify_separation
    from ..control.timestamped import TimeStampedLQG
    from ..design.errors import DesignError

    try:
        cert = certify_separation(TimeStampedLQG.from_bound(problem, gain="stationary", solution=solution), problem,
                                  outputs=("wk", "travel", "tyre"))
    except DesignError as err:
        return {"proven": False, "error": str(err)}
    return {"proven": True, "improvement_pct": {"wk": 100.0 * (1.0 - cert.worst["wk"]["ratio"])},
            "worst_delay_s": {o: w["delay_ticks"] * problem.controller_period for o, w in cert.worst.items()},
            "travel_ratio": cert.worst["travel"]["ratio"], "tyre_ratio": cert.worst["tyre"]["ratio"],
            "claim": cert.claim}


def bound(problem: BoundProblem, objectives=("wk", "rms")) -> BoundResult:
    """Lower bound on RMS and Wk-weighted body acceleration for ``problem``.

    One LQG dual ascent per objective (``"wk"``: ISO 2631-1 Wk-weighted
    zs''; ``"rms"``: unweighted zs'') and per delay end (minimum: the bound;
    maximum: achievable). Returns a :class:`BoundResult`.
    """
    t0 = time.perf_counter()
    objectives = tuple(objectives)
    for o in objectives:
        if o not in _OBJ:
            raise ValueError(f"objective {o!r} is not allowed; use 'wk' and/or 'rms'")
    if "wk" not in objectives:
        objectives = ("wk",) + objectives
    model, tick = _setup(problem)
    pm = model.passive_ms
    passive = _metrics(pm)
    N = problem.ticks_per_sample
    T = problem.controller_period
    ends = {"min": problem.delay_min, "max": problem.delay_max}
    results, controllers, duals = {}, {}, {}
    for end, delay in ends.items():
        d = problem.delay_ticks(delay)
        if end == "max" and d == problem.delay_ticks(problem.delay_min):
            results["max"] = results["min"]
            for key in objectives:
                controllers[(key, "max")] = controllers[(key, "min")]
                duals.setdefault(key, {})["max"] = duals[key]["min"]
            continue
        est, sols = _solve(problem, model, tick, N, d, objectives)
        results[end] = (est, sols, d)
        for key, sol in sols.items():
            controllers[(key, end)] = build_controller(tick, est, sol.L, problem.information)
            duals.setdefault(key, {})[end] = _dual_record(key, sol, pm[_OBJ[key]], delay, d)

    def _bound_at(end):
        b = dict(duals["wk"][end]["attained"])
        for key in objectives:
            b[key] = duals[key][end]["dual_bound"]
        return b

    bnd = _bound_at("min")
    ach = _bound_at("max")
    improvement = {k: v for k, v in _improvement(passive, {**passive, **bnd}).items()}
    for k in ("rms", "wk"):
        if k not in objectives:
            improvement[k] = None
    notes = []
    h_used = N * T
    if abs(h_used - problem.sample_period) > 1e-9 * max(1.0, problem.sample_period):
        notes.append(f"sample period {problem.sample_period:g} s quantised to {h_used:g} s "
                     f"({N} controller periods)")
    for delay in sorted(set(ends.values())):
        d = problem.delay_ticks(delay)
        if abs(d * T - delay) > 1e-9:
            notes.append(f"delay {delay:g} s first usable at the next controller tick: {d * T:g} s "
                         f"({d} periods); exact for a {problem.controller_rate:g} Hz controller")
    settings = {
        "source": problem.source,
        "parameter_set": problem.parameter_set,
        "vehicle_overrides": dict(problem.vehicle_parameters),
        "road_class": problem.road_class, "speed": problem.speed,
        "road_velocity_intensity": model.road["intensity_q"],
        "road_velocity_psd_one_sided": 2 * model.road["intensity_q"],
        "cutoff_high": problem.cutoff_high, "cutoff_low": problem.cutoff_low,
        "sample_period": problem.sample_period, "sample_period_used": h_used,
        "ticks_per_sample": N,
        "delay_min": problem.delay_min, "delay_max": problem.delay_max,
        "delay_min_used": problem.delay_ticks(problem.delay_min) * T,
        "delay_max_used": problem.delay_ticks(problem.delay_max) * T,
        "controller_rate": problem.controller_rate,
        "budget_travel": problem.budget_travel, "budget_tyre": problem.budget_tyre,
        "budget_force_rms": problem.budget_force_rms,
        "budget_acceleration": problem.budget_acceleration,
        "budget_we": problem.budget_we,
        "sensor_noise_rms": problem.sensor_noise_rms, "information": problem.information,
        "lambda_force_min": LAMBDA_FORCE_MIN,
        "objectives": list(objectives),
        "notes": notes,
    }
    random_delay = None
    if problem.delay_ticks(problem.delay_max) > problem.delay_ticks(problem.delay_min):
        random_delay = _random_delay(problem, model, tick, objectives, passive)
    settings["elapsed_s"] = time.perf_counter() - t0
    gap = {k: duals[k]["min"]["gap_pct"] for k in objectives}
    for k in ("rms", "wk"):
        gap.setdefault(k, None)
    return BoundResult(
        passive=passive, bound=bnd, improvement_pct=improvement,
        achievable={"delay": problem.delay_max, "bound": ach,
                    "improvement_pct": _improvement(passive, {**passive, **ach})},
        dual=duals, gap=gap, settings=settings, random_delay=random_delay,
        controller=controllers[("wk", "min")], controllers=controllers, tick=tick)


def bound_sweep(problem: BoundProblem, sample_periods=None, delays=None,
                objectives=("wk", "rms")):
    """Bound over a grid of sensor periods and constant delays -> ``pandas.DataFrame``.

    Columns: ``sample_period``, ``delay`` (requested, s), ``sample_period_used``,
    ``delay_used`` (quantised), ``age`` (= used h + delay, s), ``wk``, ``rms``
    (bounds, m/s^2), ``passive_wk``, ``passive_rms``, ``improvement_wk_pct``,
    ``improvement_rms_pct``, ``travel_rms``, ``tyre_rms``, ``force_rms`` (of the
    Wk-optimal controller), ``gap_wk_pct``. Defaults: the problem's
    ``[sweep]`` lists, else 5, 10, 20 ms and 0-50 ms.
    """
    import pandas as pd

    if sample_periods is None:
        sample_periods = problem.sweep_sample_periods or (0.0025, 0.005, 0.01, 0.02)
    if delays is None:
        delays = problem.sweep_delays or (0.0, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05)
    from .problem import _float_list

    sample_periods = _float_list("sample_periods", np.asarray(sample_periods, float).ravel().tolist(),
                                 positive=True)
    delays = _float_list("delays", np.asarray(delays, float).ravel().tolist())
    objectives = tuple(objectives)
    model, tick = _setup(problem)
    pm = model.passive_ms
    passive = _metrics(pm)
    T = problem.controller_period
    rows = []
    for h in sample_periods:
        for tau in delays:
            p = problem.with_network(h, tau)
            N, d = p.ticks_per_sample, p.delay_ticks(tau)
            _, sols = _solve(p, model, tick, N, d, objectives)
            row = {"sample_period": h, "delay": tau, "sample_period_used": N * T,
                   "delay_used": d * T, "age": N * T + d * T,
                   "passive_wk": passive["wk"], "passive_rms": passive["rms"]}
            for key in ("wk", "rms"):
                if key in sols:
                    b = math.sqrt(max(sols[key].dual, 0.0) * pm[_OBJ[key]])
                    row[key] = b
                    row[f"improvement_{key}_pct"] = 100 * (1 - b / passive[key])
            sw = sols["wk"] if "wk" in sols else next(iter(sols.values()))
            att = _metrics(sw.ms)
            row.update(travel_rms=att["travel_rms"], tyre_rms=att["tyre_rms"],
                       force_rms=att["force_rms"],
                       gap_wk_pct=100 * (math.sqrt(sw.primal / max(sw.dual, 1e-300)) - 1))
            rows.append(row)
    return pd.DataFrame(rows)


def plot_bound_sweep(df, path, title: str | None = None) -> Path:
    """Chart 'achievable comfort vs network quality' from :func:`bound_sweep` (PNG/SVG/PDF, atomic)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    if not path.parent.exists():
        raise ValueError(f"output folder {str(path.parent)!r} does not exist")
    keys = [k for k in ("wk", "rms") if f"improvement_{k}_pct" in df.columns]
    fig, axes = plt.subplots(1, len(keys), figsize=(5.2 * len(keys), 4.0), squeeze=False)
    for ax, key in zip(axes[0], keys):
        for h, g in df.groupby("sample_period_used"):
            g = g.sort_values("delay_used")
            ax.plot(1e3 * g["delay_used"], g[f"improvement_{key}_pct"], marker="o",
                    label=f"h = {1e3 * h:g} ms")
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel("network delay [ms]")
        ax.set_ylabel(("Wk-weighted" if key == "wk" else "unweighted") +
                      " RMS body acceleration:\nbest improvement over passive [%]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title or "Achievable comfort vs network quality (LQG limit)", fontsize=10)
    fig.tight_layout()
    suffix = path.suffix.lower().lstrip(".") or "png"
    try:
        return atomic_savefig(path, fig, format=suffix, dpi=130, suffix=f".{suffix}", make_parents=False)
    finally:
        plt.close(fig)

"""The design problem as data: plant, network, trigger, faults, objective, solver.

A :class:`DesignProblem` holds everything Theorems 1-2 of the paper and the
independent checks need, in SI units:

* plant: the quarter car of eq. (2) (``netsus.vehicle.quarter_car``, Table I);
* network (Table II): sensor period ``h`` [s], controller period (400 Hz in
  Section IV) [s], delay bounds ``tau_m <= tau_k <= tau_M`` [s] (Section II-D);
* trigger (Table II): ``eps^2`` of eq. (5)/(17) and ``h_M`` [s], the longest
  time between two transmissions;
* faults: the actuator-effectiveness interval ``[rho_min, rho_max]`` of eq. (3)
  and the polytope vertices of eq. (20) (Section IV: 1 and 0.2); a single
  vertex ``(1.0,)`` is the non-fault-tolerant (NFT) design;
* objective: ``"paper"``, the paper's ``z = [zs''; x1]`` (C2, D2 of eq. 2) with
  ``w = zr'``;
* solver options (:class:`SolverOptions`) and analysis options
  (:class:`AnalysisOptions`).

Loadable from TOML with :func:`load_problem` (``examples/paper/problem.toml``
is the paper's problem).
"""
from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import _validate as v
from ..vehicle import QuarterCar, quarter_car
from .sound_objective import ObjectiveSpec

__all__ = ["NetworkSpec", "TriggerSpec", "FaultSpec", "SolverOptions", "AnalysisOptions",
           "DesignProblem", "load_problem", "problem_from_dict", "paper_problem", "OBJECTIVES"]

OBJECTIVES = {"paper": "z = [zs''; x1] (C2, D2 of eq. 2), w = zr' (road velocity), unweighted",
              "comfort": "ISO 2631-1 Wk-weighted zs'' (H-infinity), hard energy-to-peak limits on travel, "
                         "tyre load and force (netsus.design.sound_objective.ObjectiveSpec)"}


@dataclass(frozen=True)
class NetworkSpec:
    """Sampling and network-delay data (Table II, Section II-D).

    sensor_period : h [s], > 0 (paper: 0.020)
    controller_period : period of the discrete controller [s] (paper: 1/400);
        h must be a whole multiple of it
    delay_min, delay_max : tau_m, tau_M [s], 0 <= tau_m <= tau_M (paper: 0.010, 0.050)
    """

    sensor_period: float = 0.020
    controller_period: float = 0.0025
    delay_min: float = 0.010
    delay_max: float = 0.050

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensor_period", v.positive("sensor_period", self.sensor_period, "s"))
        object.__setattr__(self, "controller_period",
                           v.positive("controller_period", self.controller_period, "s"))
        v.integer_ratio("sensor_period", self.sensor_period, "controller_period", self.controller_period)
        object.__setattr__(self, "delay_min", v.nonnegative("delay_min", self.delay_min, "s"))
        object.__setattr__(self, "delay_max", v.in_range("delay_max", self.delay_max, self.delay_min,
                                                          np.inf, "s"))

    @property
    def ticks_per_sample(self) -> int:
        """Controller ticks per sensor period (paper: 8)."""
        return v.integer_ratio("sensor_period", self.sensor_period, "controller_period", self.controller_period)

    @property
    def eta_max(self) -> float:
        """eta_bar = h + tau_M of eq. (15) [s]."""
        return self.sensor_period + self.delay_max


@dataclass(frozen=True)
class TriggerSpec:
    """Integral event-trigger data of eq. (5)/(17) (Table II).

    epsilon_squared : eps^2, in (0, 1) (paper: 0.1)
    max_interval : h_M [s], a whole multiple of h, >= h (paper: 1.0)
    certified_missed : M, integer >= 0: the certificate of method "sound" (``design.switched``)
        covers every trigger and loss pattern that leaves at most M consecutive sensor samples
        undelivered (0: periodic transmission; an event trigger with a maximum interval
        <= (M + 1) h is covered). Larger M costs LMIs and conservatism.
    """

    epsilon_squared: float = 0.1
    max_interval: float = 1.0
    certified_missed: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.certified_missed, bool) or int(self.certified_missed) != self.certified_missed \
                or self.certified_missed < 0:
            raise ValueError(f"trigger.certified_missed = {self.certified_missed!r} must be an integer >= 0 "
                             "(consecutive undelivered samples the certificate covers)")
        object.__setattr__(self, "certified_missed", int(self.certified_missed))
        object.__setattr__(self, "epsilon_squared", v.in_range("epsilon_squared", self.epsilon_squared,
                                                               0.0, 1.0, "", lo_open=True, hi_open=True))
        object.__setattr__(self, "max_interval", v.positive("max_interval", self.max_interval, "s"))


@dataclass(frozen=True)
class FaultSpec:
    """Actuator effectiveness rho of eq. (3) and the polytope vertices of eq. (20).

    effectiveness_min, effectiveness_max : the interval [rho_min, rho_max], 0 <= rho_min <= rho_max
    vertices : polytope vertices used by the design, inside the interval
        (paper, Section IV: (1.0, 0.2); ``(1.0,)`` = non-fault-tolerant design)
    rate_max : the largest |d rho / dt| [1/s] the sound (switched) certificate may assume. None (default,
        absent from the TOML): none assumed, the proof covers rho switching arbitrarily every controller tick
        (abrupt faults included). 0: an unknown constant fault. A number: a fault that develops no faster
        (the paper's rho(t) = 0.6 + 0.3 sin(0.2 t) has 0.06 1/s). ``switched.certify_switched(rho_rate=...)``.
    """

    effectiveness_min: float = 0.2
    effectiveness_max: float = 1.0
    vertices: tuple[float, ...] = (1.0, 0.2)
    rate_max: float | None = None

    def __post_init__(self) -> None:
        lo = v.nonnegative("effectiveness_min", self.effectiveness_min)
        hi = v.in_range("effectiveness_max", self.effectiveness_max, lo, np.inf)
        verts = tuple(float(r) for r in self.vertices)
        if len(verts) not in (1, 2):
            raise ValueError(f"faults.vertices must hold 1 or 2 effectiveness values; got {list(verts)}")
        if len(verts) == 2 and verts[0] == verts[1]:
            raise ValueError(f"faults.vertices must differ; got {list(verts)}")
        for r in verts:
            v.in_range("faults.vertices entry", r, lo, hi)
        object.__setattr__(self, "effectiveness_min", lo)
        object.__setattr__(self, "effectiveness_max", hi)
        object.__setattr__(self, "vertices", verts)
        if self.rate_max is not None:
            object.__setattr__(self, "rate_max", v.nonnegative("faults.rate_max", self.rate_max, "1/s"))

    @property
    def fault_tolerant(self) -> bool:
        return len(self.vertices) == 2


@dataclass(frozen=True)
class SolverOptions:
    """Numerical options of the LMI solves.

    solver : CVXPY solver name (default "CLARABEL")
    scale : balance the plant states and express the force in ``force_unit`` newtons
        before solving (undone on the way out)
    force_unit : [N] (default 1000: kN)
    lemma2_scalars : the scalars kappa of Lemma 2 (eq. 31/39, -Z R^-1 Z <= kappa^2 R - 2 kappa Z):
        the search range [min, max] and its start (the middle entry); with ``lemma2_refine = 0`` a
        plain grid (docs/design-paper.md, "The Lemma-2 line search")
    lemma2_refine : the most solves after the start of the derivative search in log(kappa)
        (slopes from the LMI multipliers, stops on a bracketing tangent bound; 0: grid only)
    trigger_weight_max : bound on T and on Omega~ = Omega^-1 (Theorem 2) / on T and 1/Omega
        (Theorem 1), whose optimum otherwise sits at infinity
    margin : strictness margin of "< 0" and "> 0" constraints (LMI <= -margin I), in the solver's
        (scaled) units; 1e-3 because at tolerance 1e-7 the solver's residual on the paper's LMIs
        (entries up to 1e4) reaches a few 1e-5
    gamma_backoff : relative increase of gamma^2 before the re-check (the returned gamma is
        sqrt((1 + backoff) gamma^2_opt))
    tolerance : the solver's feasibility and (absolute and relative) gap tolerances (Clarabel's
        default 1e-8 stalls at about 1.1e-8 on the paper's problem for kappa >= 30; every point is
        re-checked in numpy whatever the tolerance)
    analysis_margin : strictness margin of the Theorem-1 analysis SDP (controller fixed)
    threads : solver threads (1: deterministic and the benchmark's "one core")
    recheck_tol : a point passes the re-check if every "< 0" LMI has largest eigenvalue < 0
        and every ">= 0" LMI has smallest eigenvalue >= -recheck_tol * its norm
    max_iters : solver iteration cap
    verbose : print solver output
    """

    solver: str = "CLARABEL"
    scale: bool = True
    force_unit: float = 1000.0
    lemma2_scalars: tuple[float, ...] = (1.0, 8.0, 64.0)
    lemma2_refine: int = 4
    trigger_weight_max: float = 100.0
    tolerance: float = 1.0e-7
    threads: int = 1
    analysis_margin: float = 1.0e-6
    margin: float = 1.0e-3
    gamma_backoff: float = 1.0e-4
    recheck_tol: float = 1.0e-9
    max_iters: int = 200
    verbose: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "force_unit", v.positive("solver.force_unit", self.force_unit, "N"))
        ks = tuple(float(k) for k in self.lemma2_scalars)
        if not ks:
            raise ValueError("solver.lemma2_scalars must hold at least one value > 0")
        for k in ks:
            v.positive("solver.lemma2_scalars entry", k)
        object.__setattr__(self, "lemma2_scalars", ks)
        object.__setattr__(self, "trigger_weight_max",
                           v.positive("solver.trigger_weight_max", self.trigger_weight_max))
        object.__setattr__(self, "margin", v.nonnegative("solver.margin", self.margin))
        object.__setattr__(self, "analysis_margin", v.nonnegative("solver.analysis_margin", self.analysis_margin))
        object.__setattr__(self, "gamma_backoff", v.nonnegative("solver.gamma_backoff", self.gamma_backoff))
        object.__setattr__(self, "recheck_tol", v.nonnegative("solver.recheck_tol", self.recheck_tol))
        object.__setattr__(self, "tolerance", v.in_range("solver.tolerance", self.tolerance, 0.0, 1e-3,
                                                         lo_open=True))
        if int(self.threads) < 0:
            raise ValueError(f"solver.threads = {self.threads} must be >= 0 (0: solver default)")
        if int(self.lemma2_refine) < 0:
            raise ValueError(f"solver.lemma2_refine = {self.lemma2_refine} must be >= 0")
        if int(self.max_iters) < 1:
            raise ValueError(f"solver.max_iters = {self.max_iters} must be >= 1")


@dataclass(frozen=True)
class AnalysisOptions:
    """Grids of the independent checks.

    rho_points : number of effectiveness values over [rho_min, rho_max] (delay-free and lifted checks)
    delay_points : None: every controller tick between tau_m and tau_M (exact for the
        quantised delay); an int: that many delays, evenly spaced
    theorem1 : also solve Theorem 1 with the controller fixed (an SDP per controller)
    simulation : also run the networked loop (``netsus.design.simcheck``) and measure ||z|| / ||w||
    simulation_duration : its length [s]
    """

    rho_points: int = 9
    delay_points: int | None = None
    theorem1: bool = True
    simulation: bool = True
    simulation_duration: float = 20.0

    def __post_init__(self) -> None:
        if int(self.rho_points) < 1:
            raise ValueError(f"analysis.rho_points = {self.rho_points} must be >= 1")
        if self.delay_points is not None and int(self.delay_points) < 1:
            raise ValueError(f"analysis.delay_points = {self.delay_points} must be >= 1")


#: gain factors method "sound" tries, in order, when its candidate is not certified
SOUND_BACKOFF = (1.0, 0.7, 0.5, 0.35, 0.25, 0.15, 0.1)
SOUND_ROUTES = ("lqg", "direct", "receiver")
#: the event triggers ``[sound] trigger_proof`` can prove the receiver behind (netsus.control.trigger_certificate)
SOUND_TRIGGER_PROOFS = ("integral", "relative", "dynamic")
#: the delays ``[sound] trigger_proof`` covers: independent uniform (netsus.control.trigger_certificate) or every
#: FIFO pattern in the delay interval (netsus.control.pattern_pieces)
SOUND_TRIGGER_DELAYS = ("iid", "every_pattern")
#: how the every-pattern trigger proof's Lyapunov matrices move with a constant rho (netsus.control.receiver_certificate)
SOUND_TRIGGER_LYAPUNOV = ("fixed", "linear", "quadratic")
SOUND_TUNE_OBJECTIVES = ("worst", "mean")


@dataclass(frozen=True)
class SoundOptions:
    """How method "sound" finds its candidate before the proof (docs/design-sound.md).

    route : "lqg" (default): continuous LQG/H2 with a Pade delay, balanced truncation, search
        on the exact sampled-data grid (``sound_lqg``); "direct": fixed-order tuning of the
        exact sampled-data cost by SLSQP from a tick-rate LQG (``sound_direct``,
        docs/design-sound-direct.md)
    order : controller order of the direct route, an integer >= 1 (default 7)
    gain_limit : direct route only: |K(j 2 pi f)| <= gain_limit [N/(m/s^2)] at f = 0, 0.05 and
        0.1 Hz (keeps held samples from drifting the travel); 0 = no limit (default 200)
    pole_limit : direct route only: every controller pole left of -pole_limit [rad/s] (0 = no limit,
        the default); a very slow controller pole is what the switched certificate fails on
        (docs/design-sound-direct.md, "A slowly developing fault")
    maxiter : SLSQP iterations of the direct route, >= 1 (default 300)
    rho_pieces : with ``[faults] rate_max`` only: the certificate's rho-dependent Lyapunov matrices are
        affine on this many equal pieces of the effectiveness interval, continuous for a rate > 0, and
        certified piece by piece for a constant fault (rate 0) (default 1;
        ``switched.certify_switched(rho_pieces=...)``)
    start_delays : direct route only: design delays [s] of the tick-rate LQG start (rounded up to
        controller ticks; default: the smallest delay)
    start_noise : direct route only: sensor-noise intensities [(m/s^2)^2 s] of the LQG start (default
        0.05). With more than one (delay, noise) pair every start is evaluated on the tuning grid and
        the loop-stable one with the best worst-case Wk is tuned (on the paper network only a large
        noise, which stands for the 20 ms hold, gives a stable start: docs/design-sound-direct.md)
    tune_rhos : direct route only: effectiveness values of the tuning grid (default 1, 0.6, 0.2)
    tune_delay_step : direct route only: tune on every n-th delay tick (the largest always kept),
        integer >= 1 (default 1); the checks and the certificate use every delay
    tune_objective : direct route only: "worst" (default: a smooth maximum of the Wk mean square over the
        delay grid at full effectiveness) or "mean" (its mean over the delays: a proxy for random delays,
        which the simulations use; the budgets and "never worse than passive" stay constraints at every
        grid point, so the worst case is still checked)
    certify_order : direct route only: continuous balanced truncation of the tuned controller to this
        order before the checks and the certificate (the certificate's cost grows steeply with the
        order); 0 (default) keeps the tuned order
    gamma_rtol : relative tolerance of the certificate's gamma bisection, > 0 (default 0.02); a larger
        one stops at the first feasible gamma bracket (fewer, slow solves; the gamma is a looser bound)
    start : a controller file (DOFController JSON) used as the candidate instead of either
        search; a relative path is read from the problem file's folder
    backoff : gain factors alpha in (0, 1], tried in order (u -> alpha u) until the candidate
        meets the exact checks and the certificate holds (default 1, 0.7, 0.5, 0.35, 0.25, 0.15, 0.1)
    filter_effectiveness : receiver route only: the effectiveness rho_f its filter assumes, > 0 (default 1)
    force_scale : receiver route only: F0 [N], an extra LQR weight 1/F0^2 on the force (absent: none)
    force_noise : receiver route only: a white force error of this RMS [N] in the filter's model (absent: none)
    filter_sensor_noise : receiver route only: the accelerometer noise RMS [m/s^2] the filter assumes
        (absent: the bound's, 0)
    silence : receiver route only: epsilon in (0, 1) of the silence rule for event triggers (a sample that has
        not arrived by its deadline was not sent, and is used as ``y_ref +- silence |y_ref|``;
        ``TimeStampedLQG.from_bound(silence=...)``); set it to the trigger's epsilon. Absent: unsent samples
        are ignored. On a FIFO channel with every sample sent the rule never fires, so the periodic
        certificate is of the receiver as built; under a trigger it is validated by simulation only
    design_travel_budget, design_tyre_budget : receiver route only: the RMS budgets [x passive] the LQR gain
        is designed to (absent: the objective's travel_rms_budget / tyre_rms_budget, which the exact
        random-delay figures must meet); a design budget a little below the objective's leaves room for
        the robust filter (``netsus.control.TimeStampedLQG.from_bound``, docs/design-sound-receiver.md)
    design_we_budget : receiver route only, with ``[objective] we_rms_budget``: the We-weighted RMS budget
        [x passive] of the LQR gain (absent: the objective's)
    random_delay_pieces : receiver route only: also prove the mean-square bound for i.i.d. uniform delays
        on this many equal pieces of the effectiveness interval (``netsus.control.random_certificate``);
        0 (default) skips it (it costs about 4 min per piece on the paper network)
    path_proof : receiver route only: ``[offset, amplitude, omega]`` of a sinusoidal effectiveness path
        ``rho(t) = offset + amplitude sin(omega t)`` [-, -, rad/s] inside the effectiveness interval (the
        paper's is ``[0.6, 0.3, 0.2]``); adds the proof of mean-square stability and the exact long-run RMS
        along it for i.i.d. uniform delays (``netsus.control.random_delay.receiver_path_certificate``, about
        1 min). Empty (default): skipped
    trigger_proof : receiver route only: ``"integral"``, ``"relative"`` or ``"dynamic"`` proves the receiver
        behind that event trigger with epsilon = ``silence`` (required) for i.i.d. uniform delays, every sequence
        of sent and unsent samples the trigger admits and every constant rho (``trigger_proof_pieces`` equal
        pieces; ``netsus.control.trigger_certificate``; "integral" is the paper's windowed trigger and covers
        the relative one too; "dynamic" covers all three, the dynamic trigger with any lam and theta, its epsilon counted as epsilon / sqrt(theta) when theta < 1). Absent
        (default): skipped; the triggers are then validated by simulation only
    trigger_proof_pieces : pieces of the effectiveness interval for ``trigger_proof`` (default 16; 3-6 min per
        piece on the fast network; on the paper network at epsilon 0.1 15-45 min and 8.9 GB per piece of width
        0.05, at epsilon 0.316 one rho alone 6 min and a piece of 0.05 did not finish in 30 min)
    trigger_proof_delays : ``"iid"`` (default: independent uniform delays, as above) or ``"every_pattern"``:
        every FIFO delay pattern in the delay interval, patterns chosen from the state included, every constant
        rho (``netsus.control.pattern_pieces``, per-mode Lyapunov matrices; 1-10 min per piece on the fast
        network, pieces 0.01-0.05 wide at epsilon 0.1; no proof for the paper receiver: its periodic
        every-pattern bound is already above passive)
    trigger_proof_split : ``"every_pattern"`` only: how many times a piece whose proof fails, or whose bound is
        above passive, is halved and proven again (an integer in [0, 6]; default 0: the equal pieces only)
    trigger_proof_lyapunov : ``"every_pattern"`` only: how its Lyapunov matrices depend on the constant rho of a
        piece: ``"linear"`` (default, ``P0 + rho P1``: on the fast receiver a piece 0.1 wide proves its worst
        point's bound, 18.5 min and 9.2 GB a piece), ``"quadratic"`` or ``"fixed"`` (one set per piece: a third of
        the memory, but pieces 0.01-0.05 wide)
    proof_jobs : processes for the piece proofs ``random_delay_pieces`` and ``trigger_proof_pieces`` (default 1;
        each holds its own solve: 8.9 GB per paper-network trigger piece, so 2 fit in 23 GB)
    """

    route: str = "lqg"
    order: int = 7
    gain_limit: float = 200.0
    maxiter: int = 300
    pole_limit: float = 0.0
    rho_pieces: int = 1
    start_delays: tuple[float, ...] = ()
    start_noise: tuple[float, ...] = (0.05,)
    tune_rhos: tuple[float, ...] = ()
    tune_delay_step: int = 1
    tune_objective: str = "worst"
    certify_order: int = 0
    gamma_rtol: float = 0.02
    start: str | None = None
    backoff: tuple[float, ...] = SOUND_BACKOFF
    filter_effectiveness: float = 1.0
    force_scale: float | None = None
    force_noise: float | None = None
    filter_sensor_noise: float | None = None
    silence: float | None = None
    design_travel_budget: float | None = None
    design_tyre_budget: float | None = None
    design_we_budget: float | None = None
    random_delay_pieces: int = 0
    path_proof: tuple[float, ...] = ()
    trigger_proof: str | None = None
    trigger_proof_pieces: int = 16
    trigger_proof_delays: str = "iid"
    trigger_proof_split: int = 0
    trigger_proof_lyapunov: str = "linear"
    proof_jobs: int = 1

    def __post_init__(self) -> None:
        if self.route not in SOUND_ROUTES:
            raise ValueError(f"sound.route = {self.route!r} is not known; allowed: {list(SOUND_ROUTES)}")
        for name, lo in (("order", 1), ("maxiter", 1), ("rho_pieces", 1), ("tune_delay_step", 1),
                         ("certify_order", 0), ("random_delay_pieces", 0), ("trigger_proof_pieces", 1),
                         ("trigger_proof_split", 0), ("proof_jobs", 1)):
            val = getattr(self, name)
            if isinstance(val, bool) or int(val) != val or val < lo:
                raise ValueError(f"sound.{name} = {val!r} must be an integer >= {lo}")
            object.__setattr__(self, name, int(val))
        object.__setattr__(self, "gain_limit", v.in_range("sound.gain_limit", self.gain_limit, 0.0, np.inf,
                                                          "N/(m/s^2)"))
        object.__setattr__(self, "pole_limit", v.nonnegative("sound.pole_limit", self.pole_limit, "rad/s"))
        object.__setattr__(self, "gamma_rtol", v.positive("sound.gamma_rtol", self.gamma_rtol))
        if self.tune_objective not in SOUND_TUNE_OBJECTIVES:
            raise ValueError(f"sound.tune_objective = {self.tune_objective!r} is not known; allowed: "
                             f"{list(SOUND_TUNE_OBJECTIVES)}")
        for name, unit, lo, hi, empty_ok in (("start_delays", "s", 0.0, np.inf, True),
                                             ("start_noise", "(m/s^2)^2 s", 0.0, np.inf, False),
                                             ("tune_rhos", "", 0.0, 1.0, True)):
            vals = getattr(self, name)
            if isinstance(vals, (int, float)) and not isinstance(vals, bool):
                vals = (vals,)
            try:
                vals = tuple(float(x) for x in vals)
            except (TypeError, ValueError):
                raise ValueError(f"sound.{name} = {vals!r} must be a list of numbers") from None
            if not vals and not empty_ok:
                raise ValueError(f"sound.{name} must not be empty")
            bad = [x for x in vals if not (np.isfinite(x) and lo <= x <= hi) or (name != "start_delays" and x <= 0)]
            if bad:
                rng = f"(0, {hi:g}]" if name != "start_delays" else f"[0, {hi:g})"
                raise ValueError(f"sound.{name} = {list(vals)!r}{' ' + unit if unit else ''}: values must lie in {rng}")
            object.__setattr__(self, name, vals)
        alphas = tuple(float(a) for a in self.backoff)
        if not alphas or any(not (0.0 < a <= 1.0) for a in alphas):
            raise ValueError(f"sound.backoff = {list(self.backoff)!r} must be a non-empty list of gain factors "
                             "in (0, 1]")
        object.__setattr__(self, "backoff", alphas)
        object.__setattr__(self, "filter_effectiveness",
                           v.positive("sound.filter_effectiveness", self.filter_effectiveness))
        for name, unit, check in (("force_scale", "N", v.positive), ("force_noise", "N", v.nonnegative),
                                  ("filter_sensor_noise", "m/s^2", v.nonnegative),
                                  ("design_travel_budget", "x passive", v.positive),
                                  ("design_tyre_budget", "x passive", v.positive),
                                  ("design_we_budget", "x passive", v.positive)):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check(f"sound.{name}", getattr(self, name), unit))
        if self.silence is not None:
            object.__setattr__(self, "silence", v.in_range("sound.silence", self.silence, 0.0, 1.0, "",
                                                           lo_open=True, hi_open=True))
        if self.start is not None and not isinstance(self.start, str):
            raise ValueError(f"sound.start = {self.start!r} must be a path to a controller JSON file")
        try:
            path = tuple(float(x) for x in self.path_proof)
        except (TypeError, ValueError):
            raise ValueError(f"sound.path_proof = {self.path_proof!r} must be [offset, amplitude, omega] "
                             f"(numbers) or empty") from None
        if path and (len(path) != 3 or not all(np.isfinite(path)) or path[2] <= 0 or path[1] < 0):
            raise ValueError(f"sound.path_proof = {list(path)!r}: give [offset, amplitude >= 0, omega > 0 rad/s] "
                             f"of rho(t) = offset + amplitude sin(omega t), or leave it empty")
        object.__setattr__(self, "path_proof", path)
        if self.trigger_proof is not None:
            if self.trigger_proof not in SOUND_TRIGGER_PROOFS:
                raise ValueError(f"sound.trigger_proof = {self.trigger_proof!r} is not known; allowed: "
                                 f"{list(SOUND_TRIGGER_PROOFS)} (or absent)")
            if self.silence is None:
                raise ValueError("sound.trigger_proof needs sound.silence (the trigger's epsilon, in (0, 1)): the "
                                 "proof is of the receiver that uses unsent samples by the silence rule")
        if self.trigger_proof_delays not in SOUND_TRIGGER_DELAYS:
            raise ValueError(f"sound.trigger_proof_delays = {self.trigger_proof_delays!r} is not known; allowed: "
                             f"{list(SOUND_TRIGGER_DELAYS)}")
        if self.trigger_proof_delays == "every_pattern":
            from ..control.pattern_pieces import MAX_PIECES, MAX_SPLIT

            if self.trigger_proof_pieces > MAX_PIECES:
                raise ValueError(f"sound.trigger_proof_pieces = {self.trigger_proof_pieces} must be at most {MAX_PIECES} "
                                 f"with trigger_proof_delays = 'every_pattern' (trigger_proof_split halves them further)")
            if self.trigger_proof_split > MAX_SPLIT:
                raise ValueError(f"sound.trigger_proof_split = {self.trigger_proof_split} must be an integer in "
                                 f"[0, {MAX_SPLIT}]")
        if self.trigger_proof_lyapunov not in SOUND_TRIGGER_LYAPUNOV:
            raise ValueError(f"sound.trigger_proof_lyapunov = {self.trigger_proof_lyapunov!r} is not known; allowed: "
                             f"{list(SOUND_TRIGGER_LYAPUNOV)}")
        if self.trigger_proof_delays != "every_pattern" and self.trigger_proof_split:
            raise ValueError(f"sound.trigger_proof_split = {self.trigger_proof_split} needs trigger_proof_delays = "
                             f"'every_pattern' (the i.i.d. proof uses trigger_proof_pieces equal pieces)")


@dataclass(frozen=True)
class DesignProblem:
    """Everything a design or an analysis needs (see the module docstring)."""

    plant: QuarterCar = field(default_factory=quarter_car)
    network: NetworkSpec = field(default_factory=NetworkSpec)
    trigger: TriggerSpec = field(default_factory=TriggerSpec)
    faults: FaultSpec = field(default_factory=FaultSpec)
    objective: str = "paper"
    solver: SolverOptions = field(default_factory=SolverOptions)
    analysis: AnalysisOptions = field(default_factory=AnalysisOptions)
    name: str = "problem"
    plant_parameter_set: str = "viadero2022"
    plant_overrides: tuple[tuple[str, float], ...] = ()
    objective_spec: ObjectiveSpec = field(default_factory=ObjectiveSpec)   # weights/limits of "comfort"
    sound: SoundOptions = field(default_factory=SoundOptions)             # how method "sound" searches

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective = {self.objective!r} is not known; allowed: {sorted(OBJECTIVES)}")
        h = self.network.sensor_period
        v.integer_ratio("trigger.max_interval", self.trigger.max_interval, "network.sensor_period", h)

    # -- plant matrices of the objective ------------------------------------------------
    def plant_matrices(self) -> dict[str, np.ndarray]:
        """A, B, B1, C1, D1, C2, D2 of eq. (2) for the objective (SI: force in N)."""
        p = self.plant
        return {"A": p.A, "B": p.B, "B1": p.B1, "C1": p.C1, "D1": p.D1, "C2": p.C2, "D2": p.D2}

    def rho_grid(self) -> np.ndarray:
        """Effectiveness grid of the independent checks (ends included)."""
        lo, hi = self.faults.effectiveness_min, self.faults.effectiveness_max
        return np.linspace(hi, lo, int(self.analysis.rho_points)) if hi > lo else np.array([hi])

    def delay_ticks(self) -> np.ndarray:
        """Constant delays of the lifted check, in controller ticks: the first tick >= tau."""
        T = self.network.controller_period
        lo = int(np.ceil(self.network.delay_min / T - 1e-9))
        hi = int(np.ceil(self.network.delay_max / T - 1e-9))
        ticks = np.arange(lo, hi + 1)
        if self.analysis.delay_points is not None and len(ticks) > int(self.analysis.delay_points):
            taus = np.linspace(self.network.delay_min, self.network.delay_max, int(self.analysis.delay_points))
            ticks = np.unique(np.ceil(taus / T - 1e-9).astype(int))
        return ticks

    def non_fault_tolerant(self) -> "DesignProblem":
        """The same problem with the single vertex rho = 1 (the NFT design)."""
        return dataclasses.replace(self, faults=dataclasses.replace(self.faults, vertices=(1.0,)),
                                   name=f"{self.name} (NFT)")

    def replace(self, **sections) -> "DesignProblem":
        """Copy with whole sections replaced, e.g. ``p.replace(network=NetworkSpec(...))``."""
        return dataclasses.replace(self, **sections)

    def to_dict(self) -> dict:
        """Plain-data description (for certificates)."""
        pl = self.plant
        return {
            "name": self.name,
            "plant": {"parameter_set": self.plant_parameter_set, "overrides": dict(self.plant_overrides),
                      "sprung_mass": pl.sprung_mass, "unsprung_mass": pl.unsprung_mass,
                      "suspension_stiffness": pl.suspension_stiffness,
                      "suspension_damping": pl.suspension_damping,
                      "tyre_stiffness": pl.tyre_stiffness, "tyre_damping": pl.tyre_damping,
                      "units": "SI (kg, N/m, N s/m)"},
            "network": {**dataclasses.asdict(self.network), "eta_max": self.network.eta_max, "units": "s"},
            "trigger": dataclasses.asdict(self.trigger),
            "faults": {**dataclasses.asdict(self.faults), "vertices": list(self.faults.vertices),
                       "fault_tolerant": self.faults.fault_tolerant},
            "objective": {"name": self.objective, "description": OBJECTIVES[self.objective],
                          **({"spec": self.objective_spec.to_dict()} if self.objective == "comfort" else {})},
            "solver": {**dataclasses.asdict(self.solver), "lemma2_scalars": list(self.solver.lemma2_scalars)},
            "analysis": dataclasses.asdict(self.analysis),
            "sound": {**dataclasses.asdict(self.sound), "backoff": list(self.sound.backoff)},
        }


_SECTIONS = {"network": NetworkSpec, "trigger": TriggerSpec, "faults": FaultSpec,
             "solver": SolverOptions, "analysis": AnalysisOptions, "sound": SoundOptions}


def _section(cls, name: str, data: dict):
    if not isinstance(data, dict):
        raise ValueError(f"[{name}] must be a table; got {type(data).__name__}")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - known
    if unknown:
        raise ValueError(f"[{name}] has unknown key(s) {sorted(unknown)}; allowed: {sorted(known)}")
    kw = dict(data)
    for key in ("vertices", "lemma2_scalars", "backoff"):
        if key in kw:
            kw[key] = tuple(kw[key])
    return cls(**kw)


def problem_from_dict(data: dict, name: str = "problem", base_dir=None) -> DesignProblem:
    """Build a :class:`DesignProblem` from the TOML structure (see ``examples/paper/problem.toml``).

    ``base_dir``: the folder a relative ``[sound] start`` path is read from (the problem file's).
    """
    allowed = {"name", "plant", "objective", *_SECTIONS}
    unknown = set(data) - allowed
    if unknown:
        raise ValueError(f"problem file has unknown section(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    plant_tbl = dict(data.get("plant", {}))
    pset = plant_tbl.pop("parameter_set", "viadero2022")
    plant = quarter_car(pset, **plant_tbl)
    kw = {k: _section(cls, k, data[k]) for k, cls in _SECTIONS.items() if k in data}
    snd = kw.get("sound")
    if snd is not None and snd.start is not None:
        start = Path(snd.start)
        if not start.is_absolute() and base_dir is not None:
            start = Path(base_dir) / start
        if not start.is_file():
            raise ValueError(f"[sound] start = {snd.start!r}: controller file {str(start)!r} does not exist")
        kw["sound"] = dataclasses.replace(snd, start=str(start))
    obj = data.get("objective", "paper")
    spec = ObjectiveSpec()
    if isinstance(obj, dict):
        spec_keys = {f.name for f in dataclasses.fields(ObjectiveSpec)}
        extra = set(obj) - {"name"} - spec_keys
        if extra:
            raise ValueError(f"[objective] has unknown key(s) {sorted(extra)}; allowed: {sorted({'name'} | spec_keys)}")
        spec = ObjectiveSpec(**{k: x for k, x in obj.items() if k in spec_keys})
        obj = obj.get("name", "paper")
    return DesignProblem(plant=plant, objective=obj, name=str(data.get("name", name)), objective_spec=spec,
                         plant_parameter_set=pset,
                         plant_overrides=tuple(sorted((k, float(x)) for k, x in plant_tbl.items()
                                                      if k != "name")), **kw)


def load_problem(path) -> DesignProblem:
    """Read a design problem from a TOML file (python's ``tomllib``)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"problem file {str(p)!r} does not exist")
    try:
        with open(p, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"problem file {str(p)!r} is not valid TOML: {exc}") from None
    return problem_from_dict(data, name=p.stem, base_dir=p.parent)


def paper_problem() -> DesignProblem:
    """The paper's problem (Tables I-II, vertices rho = 1 and 0.2), built in code."""
    return DesignProblem(name="paper")

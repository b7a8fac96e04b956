"""Exact mean squares under independent random delays (the simulator's ``UniformDelay``), periodic transmission.

The simulations draw each packet's delay independently, uniform on ``[delay_min, delay_max]``, and
deliver in FIFO order. That channel is a finite Markov chain at the controller ticks
(:mod:`netsus.network.fifo_chain`), and each of netsus's linear loops is, at the ticks, a linear system
switched by the chain's transition. Its long-run mean squares are therefore the stationary second
moments of a Markov jump linear system (:mod:`netsus.control.jump_moments`): exact numbers for the
random delay, with no seed and no simulation noise, at a constant effectiveness or along a given path
``rho(t)``. Every sample is sent (periodic transmission: the event triggers are not in the model).

* :func:`receiver_mean_squares`: the fixed-gain time-stamped receiver
  (:mod:`netsus.control.timestamped`, ``gain = "stationary"``) on the bound's tick model, the loop of
  :func:`netsus.control.receiver_certificate.tick_map` (the same mean squares as
  :func:`netsus.bound.lqg.closed_loop_mean_squares` at a constant delay, and as the brute-force
  :func:`netsus.control.receiver_certificate.simulate_switched` with random FIFO delays: tested);
* :func:`held_loop_mean_squares`: a dynamic output-feedback controller behind the zero-order hold, on
  the switched model of :mod:`netsus.design.switched` (the held sample's age after the tick's
  deliveries, ``p + m N``, picks the mode), with the road velocity white on the sub-steps;
* :func:`receiver_path_certificate` and :func:`held_loop_path_certificate`: along a *periodic* path
  (the paper's ``rho(t) = 0.6 + 0.3 sin(0.2 t)`` by default) a proof of mean-square exponential
  stability and the long-run mean squares with a proven error bound
  (:func:`netsus.control.jump_moments.periodic_path_moments`).

Results are ``{"ms": {output: mean square}, "passive_ms": ..., "ratio" (RMS over passive),
"wk_improvement_pct", "radius"}``; ``radius`` is the second-moment spectral radius per tick (below 1:
mean-square stable).
"""
from __future__ import annotations

import math

import numpy as np

from ..network.fifo_chain import fifo_chain
from .jump_moments import JumpTransition, path_moments, periodic_path_moments, quadratic_in_rho, stationary_moments

__all__ = ["receiver_mean_squares", "held_loop_mean_squares", "receiver_chain", "receiver_jump_system",
           "held_loop_jump_system", "random_delay_rows", "receiver_path_certificate", "held_loop_path_certificate",
           "path_summary"]


def _check_rho(rho) -> None:
    r = np.atleast_1d(np.asarray(rho, float))
    if r.size == 0 or not np.all(np.isfinite(r)) or np.any(r < 0) or np.any(r > 1.5):
        raise ValueError(f"rho = {rho!r}: the effectiveness must be finite and in [0, 1.5] (dimensionless)")


def _summary(cost: dict, pm: dict, T: float, radius) -> dict:
    ms = {k: v / T for k, v in cost.items()}
    ratio = {k: (math.sqrt(ms[k] / pm[k]) if pm.get(k, 0) > 0 else None) for k in ms}
    out = {"ms": ms, "passive_ms": dict(pm), "ratio": ratio, "radius": radius}
    if ratio.get("wk") is not None:
        out["wk_improvement_pct"] = 100.0 * (1.0 - ratio["wk"])
    return out


# --------------------------------------------------------------------------- receiver
def receiver_chain(lp, problem):
    """The random FIFO channel of ``problem`` (uniform delays, every sample sent) as the receiver loop ``lp``
    (:func:`netsus.control.receiver_certificate.closed_loop`) sees it: ``(chain, modes, dims, transitions)``,
    ``modes[i]`` the receiver mode of chain state ``i`` (its samples in flight, all sent), ``dims[i]`` its
    state size and ``transitions`` the list of ``(i, j, p, Transition)`` in the chain's order."""
    from ..bound.ages import uniform_delay_cdf
    from .receiver_certificate import Mode, Transition

    chain = fifo_chain(lp.N, uniform_delay_cdf(lp.T, problem.delay_min, problem.delay_max))
    modes = [Mode(s.phase, (False,) * s.m) for s in chain.states]
    trans = [(i, j, p, Transition.step(modes[i], False if modes[i].phase == 0 else None, k, lp.N))
             for (i, j, k, p) in chain.transitions]
    return chain, modes, [lp.dim(md) for md in modes], trans


def receiver_jump_system(ctrl, problem, outputs=("wk", "travel", "tyre")):
    """``(chain, dims, make(rho) -> transitions, passive_ms)`` of the fixed-gain receiver on ``problem``
    (a :class:`netsus.bound.BoundProblem`) with uniform delays in its ``[delay_min, delay_max]``."""
    from ..bound.core import _setup
    from .receiver_certificate import closed_loop, tick_map

    loops = {o: closed_loop(ctrl, problem, o) for o in outputs}
    lp = loops[outputs[0]]
    chain, _modes, dims, rtr = receiver_chain(lp, problem)
    Qn = np.zeros((2 * lp.n, 2 * lp.n))
    Qn[:lp.n, :lp.n] = lp.Qd

    def make(rho: float):
        out = []
        for (i, j, p, tr) in rtr:
            A, F, _y, extra, _u = tick_map(lp, tr, rho, rho)
            Fs = {o: (F if o == outputs[0] else tick_map(loops[o], tr, rho, rho)[1]) for o in outputs}
            Ce = np.array([[lp.R]]) if "noise" in extra else np.zeros((0, 0))
            Q = np.zeros((dims[j], dims[j]))
            Q[:2 * lp.n, :2 * lp.n] = Qn
            out.append(JumpTransition(i, j, p, A, Ce, Q, Fs, {o: loops[o].noise_int for o in outputs}))
        return out

    pm = _setup(problem)[0].passive_ms
    return chain, dims, make, {o: pm[o] for o in outputs}, lp.T


def receiver_mean_squares(ctrl, problem, rho=1.0, outputs=("wk", "travel", "tyre"), periods: int = 2) -> dict:
    """Exact long-run mean squares of the fixed-gain receiver ``ctrl`` on ``problem`` with independent
    uniform delays (FIFO, every sample sent) at a constant ``rho``, or, if ``rho`` is a callable of time
    [s], along that path: the average over the last of ``periods`` spans of ``2 pi / 0.2`` s (the paper's
    rho(t) period) after starting from the stationary moments at ``rho(0)``."""
    chain, dims, make, pm, T = receiver_jump_system(ctrl, problem, outputs)
    return _evaluate(chain, dims, make, pm, T, rho, periods)


def _evaluate(chain, dims, make, pm, T, rho, periods):
    if callable(rho):
        span = 2.0 * math.pi / 0.2
        n_span = int(round(span / T))
        t = np.arange(periods * n_span) * T
        path = np.array([float(rho(x)) for x in t])
        _check_rho(path)
        st = stationary_moments(dims, make(float(path[0])), chain.pi, period=chain.N)
        skel, coef = _coefficients(make)
        res = path_moments(dims, skel, coef, chain.pi, st.X, path, average_from=(periods - 1) * n_span)
        out = _summary(res.cost, pm, T, None)
        out["path_ticks"] = int(path.size - (periods - 1) * n_span)
        return out
    _check_rho(rho)
    st = stationary_moments(dims, make(float(rho)), chain.pi, period=chain.N)
    out = _summary(st.cost, pm, T, st.radius)
    out["residual"] = st.residual
    return out


def _as_dict(t: JumpTransition) -> dict:
    return {"A": t.A, **t.F}


def _coefficients(make):
    """``(transitions at rho = 0, their quadratic_in_rho coefficients)`` for the path recursions."""
    skel = make(0.0)
    return skel, [quadratic_in_rho(lambda r, i=i: _as_dict(make(r)[i])) for i in range(len(skel))]


def _periodic(chain, dims, make, pm, T, fault, period) -> dict:
    """:func:`periodic_path_moments` of a jump system along ``fault`` (a profile with ``effectiveness(t)``,
    ``describe()``) repeated every ``period`` [s] (default ``2 pi / omega`` of a sinusoid), summarised."""
    if period is None:
        omega = getattr(fault, "omega", None)
        if not omega:
            raise ValueError(f"period: give the path's period [s] for {fault.describe()!r} (only a sinusoid has one "
                             f"by default)")
        period = 2.0 * math.pi / float(omega)
    if isinstance(period, bool) or not isinstance(period, (int, float)) or not (T <= period <= 3600.0):
        raise ValueError(f"period = {period!r} [s] must be in [{T:g}, 3600] (one controller tick to an hour)")
    n = int(round(float(period) / T))
    path = np.asarray(fault.effectiveness(np.arange(n) * T), float)
    _check_rho(path)
    skel, coef = _coefficients(make)
    res = periodic_path_moments(dims, skel, coef, chain.pi, path)
    out = _summary(res.cost, pm, T, None)
    ms_err = {k: v / T for k, v in res.error.items()}
    out.update(
        proven=True, contraction=res.contraction, contraction_periods=res.periods, ms_error=ms_err,
        period_s=n * T, ticks=n,
        rho_min=float(path.min()), rho_max=float(path.max()), fault=fault.describe(),
        ratio_upper={k: (math.sqrt((out["ms"][k] + ms_err[k]) / pm[k]) if pm.get(k, 0) > 0 else None)
                     for k in out["ms"]},
        claim=(f"for delays independent per packet and uniform (FIFO, every sample sent) and rho per controller "
               f"tick of {T:g} s following {_words(fault)} repeated every {n * T:.6g} s (rho in "
               f"[{path.min():.4g}, {path.max():.4g}]): mean-square exponentially stable (second moments shrink "
               f"by {res.contraction:.3g} over {res.periods} period{'s' if res.periods > 1 else ''}), and the "
               f"long-run mean squares are the figures given, within ms_error"))
    return out


def path_summary(cert: dict) -> dict:
    """The compact form of a path certificate (:func:`receiver_path_certificate`, :func:`held_loop_path_certificate`)
    that the design certificate and ``netsus analyze --path`` carry: the proof, the figures, no moments."""
    out = {k: cert[k] for k in ("proven", "claim", "ratio", "ratio_upper", "wk_improvement_pct", "contraction",
                                "contraction_periods", "period_s", "rho_min", "rho_max", "fault")}
    out["never_worse_than_passive"] = cert["ratio_upper"]["wk"] <= 1.0
    return out


def _words(fault) -> str:
    d = fault.describe()
    if d.get("kind") == "sinusoid":
        ph = f" + {d['phase']:g}" if d["phase"] else ""
        return f"rho(t) = {d['offset']:g} + {d['amplitude']:g} sin({d['omega']:g} t{ph})"
    return str(d)


def receiver_path_certificate(ctrl, problem, fault=None, period: float | None = None,
                              outputs=("wk", "travel", "tyre")) -> dict:
    """Proof of mean-square stability and the exact long-run mean squares of the fixed-gain receiver
    ``ctrl`` on ``problem`` (a :class:`netsus.bound.BoundProblem`) along a periodic effectiveness path.

    ``fault``: a profile of :mod:`netsus.faults.effectiveness` (default
    :func:`~netsus.faults.effectiveness.paper_fault`, ``0.6 + 0.3 sin(0.2 t)``), sampled at each controller
    tick (the tick's force and the sample taken at it see that value) and repeated every ``period`` [s].
    Returns :func:`receiver_mean_squares`' keys plus ``proven``, ``contraction`` (over
    ``contraction_periods`` periods), ``ms_error`` (a proven bound on each mean square's error),
    ``ratio_upper`` (RMS over passive with that error added) and ``claim``. Raises ``ValueError`` when the
    stability is not proven. Delay patterns picked by an adversary are not covered (the receiver
    certificate of :mod:`netsus.control.receiver_certificate` is, at constant rho).
    """
    from ..faults.effectiveness import paper_fault

    chain, dims, make, pm, T = receiver_jump_system(ctrl, problem, outputs)
    return _periodic(chain, dims, make, pm, T, paper_fault() if fault is None else fault, period)


# --------------------------------------------------------------------------- held-sample DOFC
def held_loop_jump_system(problem, controller, substeps: int = 4):
    """``(chain, dims, make(rho) -> transitions, passive_ms, T)`` of ``controller`` (a
    :class:`netsus.control.ControllerMatrices`, or None for passive) behind the hold on ``problem``'s
    network (a :class:`netsus.design.Problem`), with Wk, travel and tyre-load outputs.

    Road velocity: white, unit variance per sub-step of ``T / substeps`` (ratios to passive do not depend
    on its level; the ISO 8608 road with waviness 2 has a white velocity). Travel ``x1`` and the dynamic tyre
    load ``-kt x2 - ct (x4 - w)`` are integrated over the tick exactly (Van Loan), as Wk is.
    """
    from ..bound.ages import uniform_delay_cdf
    from ..design.switched import _plant_for_output, switched_model, tick_energy_rows

    net = problem.network
    model = switched_model(problem, controller, max_missed=0, substeps=substeps, output="wk")
    q = problem.plant
    A, B, B1, *_r = _plant_for_output(problem, "wk")
    npl = A.shape[0]
    dt = model.T / model.S
    kt, ct = q.tyre_stiffness, q.tyre_damping
    Cs = {"travel": (np.eye(1, npl, 0), np.zeros((1, 1)), np.zeros((1, 1))),
          "tyre": (np.hstack([[[0.0, -kt, 0.0, -ct]], np.zeros((1, npl - 4))]), np.zeros((1, 1)), np.array([[ct]]))}
    rows = {o: tick_energy_rows(A, B, B1, Cz, Dz, dt, model.S, Dw=Dw) for o, (Cz, Dz, Dw) in Cs.items()}
    chain = fifo_chain(model.N, uniform_delay_cdf(model.T, net.delay_min, net.delay_max))
    nc = model.n_ctrl
    iu = npl + nc
    I = np.eye(model.n)
    W = np.eye(model.S)

    def make(rho: float):
        out = []
        for (i, j, _k, p) in chain.transitions:
            age = chain.held_age((i, j, _k, p))
            kph, slot = age % model.N, age // model.N
            A0, Lx = model.mode_matrices(kph, slot, rho)
            U = next(A1 for (jj, _a0, A1, _l0, _l1) in model.modes[kph] if jj == slot)[iu]
            Fs = {"wk": np.hstack([Lx, model.Lw])}
            for o, L in rows.items():
                Lxo = L[:, :npl] @ I[:npl] + rho * np.outer(L[:, npl], U)
                Fs[o] = np.hstack([Lxo, L[:, npl + 1:]])
            out.append(JumpTransition(i, j, p, np.hstack([A0, model.Bw]), W, np.zeros((model.n, model.n)), Fs, {}))
        return out

    dims = [model.n] * len(chain.states)
    return chain, dims, make, None, model.T


def held_loop_mean_squares(problem, controller, rho=1.0, substeps: int = 4, periods: int = 2) -> dict:
    """Exact long-run mean squares (Wk, travel, tyre load) of ``controller`` behind the hold, with
    independent uniform delays on ``problem``'s network (FIFO, every sample sent), against passive on
    the same model; ``rho`` a constant or a callable of time [s] as in :func:`receiver_mean_squares`."""
    chain, dims, make, _none, T = held_loop_jump_system(problem, controller, substeps)
    return _evaluate(chain, dims, make, _held_passive_ms(problem, substeps), T, rho, periods)


def _held_passive_ms(problem, substeps: int) -> dict:
    """Passive mean squares on the held-loop model of :func:`held_loop_jump_system` (rho does not enter)."""
    pchain, pdims, pmake, _n, T = held_loop_jump_system(problem, None, substeps)
    pas = stationary_moments(pdims, pmake(1.0), pchain.pi, period=pchain.N)
    return {k: v / T for k, v in pas.cost.items()}


def held_loop_path_certificate(problem, controller, fault=None, period: float | None = None,
                               substeps: int = 4) -> dict:
    """:func:`receiver_path_certificate` for ``controller`` (:class:`netsus.control.ControllerMatrices`)
    behind the hold on ``problem`` (a :class:`netsus.design.Problem`), against passive on the same model."""
    from ..faults.effectiveness import paper_fault

    chain, dims, make, _none, T = held_loop_jump_system(problem, controller, substeps)
    return _periodic(chain, dims, make, _held_passive_ms(problem, substeps), T,
                     paper_fault() if fault is None else fault, period)


def random_delay_rows(problem, controller, rhos=None) -> list[dict]:
    """Rows ``{rho, wk_improvement_pct, travel_ratio, tyre_ratio, radius_per_tick}`` of
    :func:`held_loop_mean_squares` for a fixed :class:`netsus.control.DOFController` (one vertex) at
    ``rhos`` (default: the ends of ``problem``'s effectiveness interval). A ``ValueError`` for a
    rho-scheduled controller (it needs rho known online) and for a loop that is not mean-square stable.
    """
    if len(controller.vertices) != 1:
        raise ValueError("the random-delay mean squares take a fixed controller (one vertex); this one is "
                         f"scheduled on rho at {controller.rho_vertices}")
    f = problem.faults
    rhos = (f.effectiveness_max, f.effectiveness_min) if rhos is None else tuple(rhos)
    rows = []
    for rho in rhos:
        r = held_loop_mean_squares(problem, controller.vertices[0], float(rho))
        rows.append({"rho": float(rho), "wk_improvement_pct": r["wk_improvement_pct"],
                     "travel_ratio": r["ratio"]["travel"], "tyre_ratio": r["ratio"]["tyre"],
                     "radius_per_tick": r["radius"]})
    return rows

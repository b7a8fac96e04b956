"""A controller that reads the packets' time stamps: the LQG controller of the random-delay limit.

The achievable figure of the random-delay limit (:mod:`netsus.bound.ages`, pattern ``"fifo"``;
``random_delay.achievable`` of :func:`netsus.bound.bound`) is the cost of ``u_k = -L E[xbar_k | I_k]``,
``I_k`` every sample up to the newest one delivered in order, each packet carrying its sample index
``l`` (its time stamp ``l h``). This module runs that controller on the simulator's network
(:func:`simulate_timestamped`, a node of :func:`netsus.sim.node_loop.run_node_loop`), so that the
limit can be checked against the simulated ride, with the event trigger, the random delays and the
effectiveness the controller does not know.

Model: the bound's tick model (:func:`netsus.bound.model.discretise`: quarter car, ISO 8608 road
velocity filter, ISO 2631-1 Wk filter; ``xbar_(k+1) = Phi xbar_k + Gamma u_k + v_k``,
``Cov v = Qd``) and its LQR gain ``L`` at the dual optimum of the budgets
(:func:`netsus.bound.core.random_delay_solution`). Per controller tick ``n``, with ``(xs, P)`` the
filter's estimate of ``xbar`` at tick ``t_s`` and its error covariance:

1. for every packet the hold accepted since the last tick (sample ``l``, value ``y_l``; oldest first),
   propagate from ``t_s`` to ``lN`` with the controller's own past forces,
   ``xs <- Phi xs + Gamma u_k``, ``P <- Phi P Phi' + Qd`` (``k = t_s .. lN - 1``), and update with
   ``y_l = Cy xbar(lN^-) + Dy u_(lN-1) + r_l`` (the left-limit sample of the simulator)::

       S = Cy P Cy' + R,  K = P Cy' S^-1,  xs <- xs + K (y_l - Cy xs - Dy u_(lN-1)),  P <- P - K S K'

   then ``t_s = lN`` (Kalman 1960; the time-stamped, out-of-sequence-free case of Schenato et al.,
   Proc. IEEE 95(1), 2007). ``gain="time_varying"`` is this filter, optimal for the samples that do
   arrive whatever the trigger or the losses (without ``silence``, step 1b, it ignores what a
   trigger's silence tells);
   ``gain="stationary"`` fixes ``K`` to the periodic filter's (:func:`netsus.bound.lqg.sample_kalman`),
   the controller whose cost the bound's formula gives when every sample is sent;
   1b. ``silence = eps`` (optional; FIFO channel, no loss): a sample that has not arrived by its
   deadline ``lN + ceil(tau_M / T)``, or that a later packet overtook in the index order, was not
   sent; the trigger's silence says it was close to the last sent value ``y_ref``, and it is used as
   the measurement ``y_l = y_ref + v`` with ``v`` uniform on ``+- eps |y_ref|`` taken as Gaussian of
   the same variance (``eps^2 y_ref^2 / 3``; the Gaussian approximation of the set-valued
   information of send-on-delta sensing: Sijs & Lazar, IEEE TAC 57(10), 2012; Wu, Jia, Johansson &
   Shi, IEEE TAC 58(4), 2013); the band is the relative trigger's ``|y_ref - y| <= eps |y|`` to
   first order in eps, a heuristic for the integral trigger's window condition;
2. ``xhat_n = Phi^(n - t_s) xs + sum_(k = t_s)^(n-1) Phi^(n-1-k) Gamma u_k`` (propagated afresh when a
   packet came, else ``xhat_n = Phi xhat_(n-1) + Gamma u_(n-1)``);
3. ``u_n = -L xhat_n`` [N].

The applied force is ``rho u`` with rho unknown to the controller; its filter assumes
``rho_f u`` (``filter_effectiveness``, default 1).
With ``gain="stationary"`` an unsent sample (``silence``) is processed with the fixed gain
``K_silence = P_prior Cy' / (Cy P_prior Cy' + R + eps^2 E[y^2] / 3)`` (the pseudo-measurement's
variance at the passive accelerometer mean square ``E[y^2]``), so the receiver is a switched linear
system (:mod:`netsus.control.receiver_certificate` writes it out exactly). With every sample sent and
the actuator at ``rho = rho_f`` it is certified by separation (:mod:`netsus.control.separation`: the
worst case over every FIFO delay pattern is the worst constant delay); over an effectiveness interval,
or with an event trigger, no certificate covers it (``docs/bound.md``, section 9): it is validated by
simulation, by the covariance formula and by the exact loops at constant delays only.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

__all__ = ["KIND", "TimeStampedLQG", "TimeStampedNode", "GAINS", "CHECK_RHOS", "simulate_timestamped",
           "constant_delay_check", "constant_delay_mean_squares", "constant_delay_summary"]

#: the ``kind`` field of a receiver's JSON (a DOFC file has none)
KIND = "timestamped_lqg"
#: Kalman gains of the time-stamped controller
GAINS = ("time_varying", "stationary")
#: effectiveness values [dimensionless] :func:`constant_delay_check` visits by default
CHECK_RHOS = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2)


@dataclass(frozen=True)
class TimeStampedLQG:
    """The time-stamped LQG controller (module docstring); plain matrices of the bound's tick model.

    ``T`` controller period [s], ``N`` ticks per sensor sample, ``Phi``, ``Gamma``, ``Qd`` the tick
    model, ``Cy``, ``Dy`` the accelerometer (m/s^2 per state, per N), ``R`` its noise variance
    [(m/s^2)^2], ``L`` the LQR gain (N per state), ``P_prior``, ``K`` the periodic filter's prior
    covariance and gain, ``gain`` one of :data:`GAINS`; ``info`` what it was built from.
    """

    T: float
    N: int
    Phi: np.ndarray
    Gamma: np.ndarray
    Qd: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray
    R: float
    L: np.ndarray
    P_prior: np.ndarray
    K: np.ndarray
    gain: str = "time_varying"
    silence: float | None = None
    deadline_ticks: int | None = None
    K_silence: np.ndarray | None = None
    name: str = "time-stamped LQG"
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.gain not in GAINS:
            raise ValueError(f"gain = {self.gain!r} is not allowed; use one of {GAINS}")
        if self.silence is not None:
            sil = self.silence
            if isinstance(sil, bool) or not isinstance(sil, (int, float)) or not (0.0 < sil < 1.0):
                raise ValueError(f"silence = {sil!r} (dimensionless, |y - y_ref| / |y_ref| of an unsent "
                                 f"sample) must be a number in (0, 1), or None")
            if self.gain == "stationary" and self.K_silence is None:
                raise ValueError("silence with gain = 'stationary' needs K_silence (the fixed gain of the "
                                 "unsent samples; TimeStampedLQG.from_bound computes it)")
            d = self.deadline_ticks
            if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or d < 0:
                raise ValueError(f"deadline_ticks = {d!r} must be an integer >= 0 (controller ticks after a "
                                 f"sample's instant by which a transmitted sample has arrived) when silence "
                                 f"is used")

    @property
    def n(self) -> int:
        return self.Phi.shape[0]

    @classmethod
    def from_bound(cls, problem, objective: str = "wk", gain: str = "time_varying",
                   filter_effectiveness: float = 1.0, silence: float | None = None,
                   solution: tuple | None = None, force_scale: float | None = None,
                   force_noise: float | None = None,
                   filter_sensor_noise: float | None = None) -> "TimeStampedLQG":
        """The controller of ``problem``'s random-delay achievable figure (a :class:`netsus.bound.BoundProblem`).

        ``objective`` "wk" or "rms": what the LQG minimises under the problem's budgets (the gain
        ``L``, at full effectiveness). ``filter_effectiveness`` rho_f: the effectiveness the
        filter's model assumes (its prediction and its accelerometer model take the force as
        ``rho_f u``, :func:`netsus.bound.model.with_effectiveness`); 1 gives the bound's own
        controller, optimal at rho = 1 and not robust to a weaker actuator (``docs/bound.md``,
        section 7). ``silence``: use the samples an event trigger did not send (module docstring,
        step 1b), with the deadline ``ceil(delay_max / T)`` ticks. ``solution``: the ``(tick,
        estimator, DualSolution)`` of :func:`netsus.bound.core.random_delay_solution` for ``problem``,
        ``objective`` and the pattern "fifo", when the caller has already solved it (the dual is not
        solved again). ``force_scale`` F0 [N] (optional): a robust variant whose LQR weights are the
        dual's plus ``1 / F0^2`` on the force's mean square, in the dual's normalised cost (passive
        objective = 1), so that an RMS force of F0 costs as much as the passive objective. A gentler
        gain keeps the loop stable where the filter's force model is wrong (rho != rho_f; the
        paper network's receiver loses stability at 15 ms without it: ``docs/bound.md``, section 7);
        the budgets then hold only approximately, and ``info["attained_ms"]`` is the new gain's
        random-delay figure at rho = 1 (:func:`netsus.bound.lqg.separation_mean_squares` on the
        bound's own filter). ``force_noise`` f_e [N] (optional, >= 0): the filter's model adds a white
        force error of RMS f_e, constant over each tick, to the applied force (process noise
        ``f_e^2 Gamma_1 Gamma_1'`` per tick, ``Gamma_1`` the tick's force input at effectiveness 1):
        the standard input-noise model of an uncertain actuator, here standing for the unknown
        ``(rho - rho_f) u``. The bound's accelerometer is noise-free (``sensor_noise_rms = 0``), so
        without it the filter matches the measured acceleration exactly and trusts its force model
        fully; a few newtons make it rely on the measurements where that model is wrong, which keeps
        the loop stable at a weak actuator (on the fast network a filter at rho_f = 0.7 is unstable at
        a constant 7.5 ms delay and rho = 0.2 without it and stable at every constant delay and rho
        with 7 N; ``docs/bound.md``, section 13). It changes the filter only (``K``, ``P_prior``,
        ``Qd``), not the gain ``L`` nor ``info["attained_ms"]``. ``filter_sensor_noise`` [m/s^2]
        (optional, >= 0): the accelerometer noise RMS the filter assumes instead of the problem's
        ``sensor_noise_rms`` (the plant's noise stays the problem's): the same effect through the
        measurement (``R``); on the paper network it keeps the RMS travel nearer its budget than
        ``force_noise`` does at equal robustness (``docs/bound.md``, section 13). Raises
        ``ValueError`` for ``information = "state"`` (this receiver takes the accelerometer), a
        ``force_scale`` that is not a positive number or a ``force_noise`` or
        ``filter_sensor_noise`` that is not a number >= 0.
        """
        from .._validate import nonnegative, positive
        from ..bound.core import random_delay_solution
        from ..bound.lqg import measurement_matrices, sample_kalman
        from ..bound.model import discretise, with_effectiveness

        if problem.information != "output":
            raise ValueError(f"bound.information = {problem.information!r}: the time-stamped controller "
                             f"takes the accelerometer ('output') only")
        rho_f = positive("filter_effectiveness", filter_effectiveness, "(dimensionless)")
        tick, est, sol = solution or random_delay_solution(problem, objective, "fifo")
        L, attained = sol.L[0].copy(), sol.ms
        if force_scale is not None:
            from ..bound.dual import _constraints, _weights
            from ..bound.lqg import lqr_gain, separation_mean_squares
            from ..bound.model import OUTPUTS

            F0 = positive("force_scale", force_scale, "N")
            out = sol.objective                         # the model output ("acc" for "rms")
            lam = np.array([sol.lam[c] for c in _constraints(out, sol.budgets_ms)])
            w = _weights(out, lam, tick.model.passive_ms[out], sol.budgets_ms)
            w[OUTPUTS.index("force")] += 1.0 / F0 ** 2
            L = lqr_gain(tick, w)[0].copy()
            attained = dict(zip(OUTPUTS, (float(v) for v in separation_mean_squares(tick, est, L[None, :]))))
        ftick = tick if rho_f == 1.0 else discretise(with_effectiveness(tick.model, rho_f), tick.T)
        if force_noise is not None:
            fe = nonnegative("force_noise", force_noise, "N")
            g = tick.Gamma[:, 0]
            ftick = replace(ftick, Qd=ftick.Qd + fe ** 2 * np.outer(g, g))
        r_f = (problem.sensor_noise_rms if filter_sensor_noise is None else
               nonnegative("filter_sensor_noise", filter_sensor_noise, "m/s^2"))
        kal = sample_kalman(ftick, problem.ticks_per_sample, 0, r_f ** 2)
        Cy, Dy = measurement_matrices(ftick)
        K_sil = None
        if silence is not None and gain == "stationary":
            # the pseudo-measurement's variance at the passive accelerometer mean square (step 1b)
            var = float(kal.R[0, 0]) + silence ** 2 * tick.model.passive_ms["acc"] / 3.0
            PC = kal.P_prior @ Cy[0]
            K_sil = PC / (float(Cy[0] @ PC) + var)
        return cls(T=tick.T, N=problem.ticks_per_sample, Phi=ftick.Phi, Gamma=ftick.Gamma[:, 0].copy(),
                   Qd=ftick.Qd, Cy=Cy[0].copy(), Dy=Dy[0].copy(), R=float(kal.R[0, 0]), L=L,
                   P_prior=kal.P_prior, K=kal.K[:, 0].copy(), gain=gain, silence=silence,
                   deadline_ticks=problem.delay_ticks(problem.delay_max), K_silence=K_sil,
                   info={"objective": objective, "pattern": "fifo", "filter_effectiveness": rho_f,
                         "silence": silence, "force_scale": force_scale,
                         "force_noise": force_noise, "filter_sensor_noise": filter_sensor_noise,
                         "lambda": sol.lam, "dual_converged": sol.converged, "attained_ms": attained,
                         "mean_age_s": est.mean_age_ticks * tick.T})

    # -- JSON ------------------------------------------------------------------
    _ARRAYS = ("Phi", "Gamma", "Qd", "Cy", "Dy", "L", "P_prior", "K", "K_silence")

    def to_dict(self) -> dict:
        """Plain data (JSON): ``kind`` "timestamped_lqg", every matrix as nested lists, ``info``."""
        from .._io import json_safe

        d = {"kind": KIND, "name": self.name, "T": self.T, "N": self.N, "R": self.R, "gain": self.gain,
             "silence": self.silence, "deadline_ticks": self.deadline_ticks}
        for k in self._ARRAYS:
            val = getattr(self, k)
            d[k] = None if val is None else np.asarray(val, dtype=float).tolist()
        d["info"] = json_safe(self.info)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TimeStampedLQG":
        """Inverse of :meth:`to_dict`; a missing field or a wrong ``kind`` is a ``ValueError``."""
        if d.get("kind") != KIND:
            raise ValueError(f"controller kind = {d.get('kind')!r}: not a time-stamped receiver ({KIND!r})")
        try:
            arrays = {k: None if d.get(k) is None else np.asarray(d[k], dtype=float) for k in cls._ARRAYS}
            for k in ("Phi", "Gamma", "Qd", "Cy", "Dy", "L", "P_prior", "K"):
                if arrays[k] is None:
                    raise KeyError(k)
            dl = d.get("deadline_ticks")
            return cls(T=float(d["T"]), N=int(d["N"]), R=float(d["R"]), gain=str(d.get("gain", "stationary")),
                       silence=d.get("silence"), deadline_ticks=None if dl is None else int(dl),
                       name=str(d.get("name", "time-stamped LQG")), info=dict(d.get("info", {})), **arrays)
        except KeyError as exc:
            raise ValueError(f"receiver file: missing field {exc}") from None

    def save(self, path) -> Path:
        """Write JSON atomically (temporary file, then rename)."""
        from .._io import atomic_write_json

        return atomic_write_json(path, self.to_dict())

    def node(self, estimator=None) -> "TimeStampedNode":
        """A fresh receiver (zero estimate at tick 0) for :func:`netsus.sim.node_loop.run_node_loop`.

        ``estimator``: optional online effectiveness estimate (an object with ``command(tick, u)``,
        ``measurement(tick, y)``, ``estimate(tick)``, e.g.
        :class:`netsus.estimation.EffectivenessKalmanFilter`); the force is then divided by it.
        """
        return TimeStampedNode(self, estimator)


class TimeStampedNode:
    """One run of a :class:`TimeStampedLQG`: its estimate, covariance and the forces it sent."""

    def __init__(self, ctrl: TimeStampedLQG, estimator=None):
        self.c = ctrl
        self.estimator = estimator
        self.xs = np.zeros(ctrl.n)          # estimate of xbar at tick t_s
        self.P = ctrl.P_prior.copy()        # its error covariance (the prior before sample 0)
        self.t_s = 0
        self.xhat = np.zeros(ctrl.n)        # estimate of xbar at the current tick
        self.u: list[float] = []            # u_0 .. u_(n-1) [N], the force the filter's model applies
        self.rho_hat: list[float] = []      # the estimate the force was divided by, per tick (1: none)
        self.updates = 0
        self.silent_updates = 0
        self.next_l = 0                     # the first sample index not yet processed
        self.y_ref: float | None = None     # the last received value (the sensor's register, in order)

    def sampled(self, l: int) -> None:
        """Sensor instants carry no information for the receiver (the packets do)."""

    def _propagate(self, x: np.ndarray, k0: int, k1: int, P: np.ndarray | None = None):
        c = self.c
        for k in range(k0, k1):
            x = c.Phi @ x + c.Gamma * self.u[k]
            if P is not None:
                P = c.Phi @ P @ c.Phi.T + c.Qd
        return x, P

    def _update(self, l: int, y: float, variance: float | None = None) -> None:
        c = self.c
        t = l * c.N
        if t < self.t_s:
            return                          # older than the estimate (cannot happen in order)
        self.next_l = l + 1
        tv = c.gain == "time_varying"
        self.xs, P = self._propagate(self.xs, self.t_s, t, self.P if tv else None)
        u_prev = self.u[t - 1] if t > 0 else 0.0
        innovation = y - c.Cy @ self.xs - c.Dy[0] * u_prev
        if tv:
            PC = P @ c.Cy
            s = float(c.Cy @ PC) + (c.R if variance is None else variance)
            K = PC / s
            self.P = P - np.outer(K, K) * s
            self.P = 0.5 * (self.P + self.P.T)
        else:
            K = c.K if variance is None else c.K_silence
        self.xs = self.xs + K * innovation
        self.t_s = t
        self.updates += 1

    def _silent(self, l: int) -> None:
        """Sample ``l`` was not sent: ``y_l = y_ref + v``, ``v`` uniform on ``+- silence |y_ref|``."""
        if self.y_ref is None:
            self.next_l = l + 1             # nothing received yet: no reference value
            return
        half = self.c.silence * abs(self.y_ref)
        self._update(l, self.y_ref, self.c.R + half * half / 3.0)
        self.silent_updates += 1

    def command(self, n: int, accepted, held=None) -> float:
        """``u_n`` [N] after the packets ``accepted`` at tick ``n`` (objects with ``index``, ``value``).

        With an estimator: ``u_n = -L xhat_n / rho_hat_n`` (gain compensation, as
        :mod:`netsus.estimation.loop`); the filter's model keeps ``-L xhat_n``, the force the
        compensated actuator applies when ``rho_hat = rho``.
        """
        est = self.estimator
        c = self.c
        fresh = bool(accepted)
        for p in accepted:
            if est is not None:
                est.measurement(int(p.index) * c.N, float(p.value))
            if c.silence is not None:
                for j in range(self.next_l, int(p.index)):     # skipped in order: not sent
                    self._silent(j)
            self._update(int(p.index), float(p.value))
            self.y_ref = float(p.value)
        if c.silence is not None and self.y_ref is not None:
            while self.next_l * c.N + c.deadline_ticks <= n:   # past its deadline: not sent
                self._silent(self.next_l)
                fresh = True
        if fresh:
            self.xhat, _ = self._propagate(self.xs, self.t_s, n)
        elif n > 0:
            self.xhat = self.c.Phi @ self.xhat + self.c.Gamma * self.u[n - 1]
        u = -float(self.c.L @ self.xhat)
        self.u.append(u)
        if est is None:
            self.rho_hat.append(1.0)
            return u
        from ..estimation.loop import checked_estimate   # here: estimation imports the simulator, which imports control

        rho_hat = checked_estimate(est, n)
        self.rho_hat.append(rho_hat)
        est.command(n, u / rho_hat)
        return u / rho_hat

    def describe(self) -> dict:
        from ..estimation.loop import describe_estimator

        est = self.estimator
        return {"kind": self.c.name, "gain": self.c.gain,
                "estimator": None if est is None else describe_estimator(est),
                **{k: v for k, v in self.c.info.items()
                   if k in ("objective", "pattern", "filter_effectiveness", "silence", "lambda")}}


def simulate_timestamped(ctrl: TimeStampedLQG, vehicle, road, duration: float, *, network=None, trigger=None,
                         fault=None, estimator=None, substeps: int = 4, x0=None, label: str = ""):
    """Simulate the quarter car with ``ctrl`` in the loop (:func:`netsus.sim.node_loop.run_node_loop`).

    The controller rate is the controller's (``1 / ctrl.T``) and the network's sample period must be
    ``ctrl.N`` ticks; ``estimator`` an optional online effectiveness estimate
    (:meth:`TimeStampedLQG.node`; None: rho unknown, no division); other parameters as
    :func:`netsus.sim.simulate`. Returns a :class:`netsus.estimation.EstimatedRun` (the
    simulator's result, the true rho and the estimate per tick, 1 without an estimator).
    """
    from ..estimation.loop import EstimatedRun
    from ..network import Network
    from ..sim.node_loop import run_node_loop

    network = network or Network()
    h = network.sample_period
    if abs(h - ctrl.N * ctrl.T) > 1e-9 * h:
        raise ValueError(f"network sample period h = {h:g} s does not match the controller's "
                         f"N T = {ctrl.N} x {ctrl.T:g} s = {ctrl.N * ctrl.T:g} s")
    node = ctrl.node(estimator)
    res = run_node_loop(vehicle, road, duration, node, network=network, trigger=trigger, fault=fault,
                        controller_rate=1.0 / ctrl.T, substeps=substeps, x0=x0, label=label or ctrl.name)
    return EstimatedRun(result=res, t_tick=np.arange(res.tick_force.size) * ctrl.T, rho=res.tick_effectiveness,
                        rho_hat=np.array(node.rho_hat), estimator=res.info["controller"]["estimator"])


def require_same_model(ctrl: TimeStampedLQG, model) -> None:
    """``ValueError`` unless ``ctrl``'s filter model and the problem's augmented ``model`` have the same states
    (a receiver designed with a We budget carries the two-state We branch, :func:`netsus.bound.model.augmented_model`)."""
    if ctrl.n != model.n:
        raise ValueError(f"the controller's model has {ctrl.n} states and the problem's {model.n}: a receiver "
                         f"designed with a We budget needs the problem's budget.we (the model's We branch), and "
                         f"one without it a problem without it")


def constant_delay_mean_squares(ctrl: TimeStampedLQG, problem, delay_ticks, rhos) -> dict:
    """Exact mean squares of :data:`netsus.bound.model.OUTPUTS` of ``ctrl`` (stationary gain, every
    sample sent) at each constant delay of ``delay_ticks`` [controller ticks] and constant rho of ``rhos``.

    For a constant delay of ``d`` ticks the receiver is the periodic linear controller
    :func:`netsus.bound.lqg.build_controller` of its own filter model (the same update written as a
    periodic system; ``tests/control/test_timestamped.py`` checks the two agree tick by tick); the
    plant is ``problem``'s tick model with the force ``rho u``
    (:func:`netsus.bound.model.with_effectiveness`) and the accelerometer noise of the problem, and the
    mean squares are exact (:func:`netsus.bound.lqg.closed_loop_mean_squares`, a periodic Lyapunov
    equation). Returns ``{(d, rho): array over OUTPUTS}``, ``None`` where the loop is unstable.
    """
    from ..bound.core import _setup
    from ..bound.lqg import Estimator, build_controller, closed_loop_mean_squares, sample_kalman
    from ..bound.model import TickModel, discretise, with_effectiveness

    model, _tick = _setup(problem)
    require_same_model(ctrl, model)
    ftick = TickModel(T=ctrl.T, Phi=ctrl.Phi, Gamma=ctrl.Gamma[:, None], Qd=ctrl.Qd, M=_tick.M,
                      noise_int=_tick.noise_int,
                      model=with_effectiveness(model, ctrl.info.get("filter_effectiveness", 1.0)))
    plants = {float(r): discretise(with_effectiveness(model, float(r)), ctrl.T) for r in rhos}
    out = {}
    for d in sorted({int(d) for d in delay_ticks}):
        ref = sample_kalman(ftick, ctrl.N, d, ctrl.R)
        est = Estimator(N=ref.N, d=d, R=ref.R, information="output", P_prior=ref.P_prior, P_post=ref.P_post,
                        K=ctrl.K[:, None], E=ref.E, S=ref.S)
        periodic = build_controller(ftick, est, ctrl.L[None, :])
        for rho, plant in plants.items():
            try:
                out[(d, rho)] = closed_loop_mean_squares(plant, periodic, float(problem.sensor_noise_rms) ** 2)
            except ValueError:
                out[(d, rho)] = None
    return out


def constant_delay_check(ctrl: TimeStampedLQG, problem, rhos=CHECK_RHOS, delays=None) -> list[dict]:
    """Exact closed loops of ``ctrl`` (stationary gain) at constant delays and constant effectiveness.

    :func:`constant_delay_mean_squares` at ``delays`` [s] (default: every controller tick in
    ``[delay_min, delay_max]``), each taken as ``ceil(tau / T)`` ticks, and at ``rhos`` (default
    :data:`CHECK_RHOS`, 0.2 to 1 in steps of 0.1). A sparser grid can miss an unstable loop: the
    paper network's receiver with ``rho_f = 0.8`` is stable at 10, 20, 30, 40 and 50 ms and unstable
    at 15 ms and rho = 1 (``tests/control/test_timestamped.py`` confirms it in simulation). Returns
    one row per (delay, rho): ``delay_ticks``, ``rho``, ``stable`` and, when stable,
    ``wk_improvement_pct``, ``travel_ratio``, ``tyre_ratio`` (RMS over passive). At ``rho = rho_f``
    the worst of all delays is the worst case over every FIFO delay pattern
    (:mod:`netsus.control.separation`); at another rho it is a necessary check, not a proof: a random
    delay or a time-varying rho switches between these loops, and switching can destabilise loops that
    are each stable. :func:`constant_delay_summary` condenses the rows.
    """
    from ..bound.core import _setup
    from ..bound.model import OUTPUTS

    pm = _setup(problem)[0].passive_ms
    if delays is None:
        ds = list(range(problem.delay_ticks(problem.delay_min), problem.delay_ticks(problem.delay_max) + 1))
    else:
        ds = sorted({problem.delay_ticks(float(d)) for d in delays})
    table = constant_delay_mean_squares(ctrl, problem, ds, rhos)
    rows = []
    for d in ds:
        for rho in (float(r) for r in rhos):
            row = {"delay_ticks": d, "delay_s": d * ctrl.T, "rho": rho}
            ms = table[(d, rho)]
            if ms is None:
                row["stable"] = False
            else:
                row.update(stable=True,
                           wk_improvement_pct=100.0 * (1.0 - math.sqrt(ms[OUTPUTS.index("wk")] / pm["wk"])),
                           travel_ratio=math.sqrt(ms[OUTPUTS.index("travel")] / pm["travel"]),
                           tyre_ratio=math.sqrt(ms[OUTPUTS.index("tyre")] / pm["tyre"]))
            rows.append(row)
    return rows


def constant_delay_summary(rows: list[dict]) -> dict:
    """``{"all_stable", "worst_wk_improvement_pct" (-inf if a loop is unstable), "rows"}`` of
    :func:`constant_delay_check`'s rows."""
    return {"all_stable": all(r["stable"] for r in rows),
            "worst_wk_improvement_pct": min(r.get("wk_improvement_pct", -math.inf) for r in rows),
            "rows": rows}

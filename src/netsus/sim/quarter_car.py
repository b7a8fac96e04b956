"""Closed-loop simulation of the networked quarter car (Fig. 1 and 3 of the paper).

:func:`simulate` builds the exact discretisations and calls the compiled
kernel (:mod:`netsus.sim.kernel`); :func:`run_cases` runs the paper's five
cases (Passive, TET NFT, TET FT, IET NFT, IET FT) on one road, fault and
network realisation.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from .._linalg import expm_cached
from ..control.controller import DOFController, discretise_zoh
from ..faults import Constant, effectiveness_profile
from ..network import IntegralTrigger, Network, PeriodicTrigger, RelativeTrigger
from ..network.channel import REORDER
from ..vehicle.quarter_car import QuarterCar
from . import kernel
from ._setup import DELAY_READINGS, check_run_options, road_on_grid, tick_grid

__all__ = ["simulate", "run_cases", "QuarterCarResult", "discretise_plant", "PAPER_CASES"]

def _on_grid(a: np.ndarray, substeps: int) -> np.ndarray:
    """Tick values (axis 0: ticks) held over their ``substeps`` grid steps; the last grid point
    repeats the last tick. Shape (n, ...) -> (n * substeps + 1, ...)."""
    n = a.shape[0]
    out = np.empty((n * substeps + 1,) + a.shape[1:])
    out[:-1].reshape((n, substeps) + a.shape[1:])[:] = a[:, None]
    out[-1] = a[-1]
    return out


def discretise_plant(A, B, B1, dt):
    """Exact ZOH discretisation of x' = A x + B u_f + B1 w over ``dt`` [s].

    With u_f and w constant over the step, ``x+ = Phi x + Gu u_f + Gw w``
    where ``expm([[A, B, B1], [0, 0, 0]] dt) = [[Phi, Gu, Gw], [0, I, 0]...]``
    (Van Loan 1978; Franklin, Powell, Workman sec. 4.3.3).
    """
    n = A.shape[0]
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = A
    M[:n, n] = np.ravel(B)
    M[:n, n + 1] = np.ravel(B1)
    E = expm_cached(M, dt)
    return E[:n, :n].copy(), E[:n, n].copy(), E[:n, n + 1].copy()


@dataclass(frozen=True)
class QuarterCarResult:
    """Time series on the simulation grid ``t`` [s] and the packet log.

    Arrays on ``t`` (length n_steps + 1): ``x`` (states of eq. 2), ``zr`` road
    [m], ``w`` road velocity on [t_i, t_i+1) [m/s], ``sprung_acceleration``
    y = zs'' [m/s^2], ``held_measurement`` y~ [m/s^2], ``control`` u [N],
    ``force`` u_f = rho u [N], ``effectiveness`` rho, ``suspension_deflection``
    x1 [m], ``tyre_load`` total vertical tyre load [N]. The four held signals
    are stored once per controller tick (``tick_held``, ``tick_control``,
    ``tick_force``, ``tick_effectiveness``, length n_ticks) and laid on the grid
    when first read (each tick's value over its ``substeps`` grid steps).
    Packet log, one row per sensor sample: ``packets`` (pandas DataFrame).
    """
    t: np.ndarray
    x: np.ndarray
    zr: np.ndarray
    w: np.ndarray
    sprung_acceleration: np.ndarray
    tick_held: np.ndarray
    tick_control: np.ndarray
    tick_force: np.ndarray
    tick_effectiveness: np.ndarray
    substeps: int
    tyre_load: np.ndarray
    static_tyre_load: float
    travel_limit: float
    sample_period: float
    controller_period: float
    sample_time: np.ndarray
    sample_value: np.ndarray
    sent: np.ndarray
    delay: np.ndarray
    lost: np.ndarray
    arrival_time: np.ndarray
    applied_time: np.ndarray
    stale: np.ndarray
    label: str = ""
    info: dict = field(default_factory=dict)

    @functools.cached_property
    def held_measurement(self) -> np.ndarray:
        """y~ on the grid [m/s^2] (the hold's output over each tick)."""
        return _on_grid(self.tick_held, self.substeps)

    @functools.cached_property
    def control(self) -> np.ndarray:
        """u on the grid [N]."""
        return _on_grid(self.tick_control, self.substeps)

    @functools.cached_property
    def force(self) -> np.ndarray:
        """u_f = rho u on the grid [N]."""
        return _on_grid(self.tick_force, self.substeps)

    @functools.cached_property
    def effectiveness(self) -> np.ndarray:
        """rho on the grid (its tick-start value over the tick)."""
        return _on_grid(self.tick_effectiveness, self.substeps)

    @property
    def suspension_deflection(self) -> np.ndarray:
        return self.x[:, 0]

    @property
    def dynamic_tyre_load(self) -> np.ndarray:
        return self.tyre_load - self.static_tyre_load

    @property
    def transmission_rate(self) -> float:
        return float(np.mean(self.sent))

    @property
    def packets(self):
        """One row per sensor sample: sample_time, y, sent, delay, lost, arrival_time, applied_time, stale."""
        import pandas as pd

        return pd.DataFrame({
            "sample_time": self.sample_time, "y": self.sample_value, "sent": self.sent,
            "delay": np.where(self.sent, self.delay, np.nan), "lost": self.lost & self.sent,
            "arrival_time": self.arrival_time, "applied_time": self.applied_time, "stale": self.stale,
        })

    def timeseries(self):
        """All time series as a pandas DataFrame (one row per grid point)."""
        import pandas as pd

        return pd.DataFrame({
            "t": self.t, "zr": self.zr, "w": self.w,
            "suspension_deflection": self.x[:, 0], "tyre_deflection": self.x[:, 1],
            "sprung_velocity": self.x[:, 2], "unsprung_velocity": self.x[:, 3],
            "sprung_acceleration": self.sprung_acceleration, "held_measurement": self.held_measurement,
            "control": self.control, "force": self.force, "effectiveness": self.effectiveness,
            "tyre_load": self.tyre_load,
        })

    def metrics(self, settle: float = 0.0) -> dict:
        from ..metrics import summarise

        return summarise(self, settle=settle)


def _controller_tables(controller: DOFController, Tc: float, rho_tick: np.ndarray, resolution: float):
    """Exact discretisations at the scheduling points the run visits.

    A fixed controller has one table entry. A scheduled one (eq. 42) is
    discretised exactly at rho quantised to ``resolution`` (a look-up table,
    as an ECU would hold), and each tick uses the entry nearest to rho(t_n).
    """
    if controller.scheduled:
        q = np.round(rho_tick / resolution).astype(np.int64)
        keys, idx = np.unique(q, return_inverse=True)
        rhos = keys * resolution
    else:
        idx = np.zeros(rho_tick.shape[0], dtype=np.int64)
        rhos = np.array([1.0])
    mats = [controller.at(float(r)) for r in rhos]
    if mats[0].B.shape[1] != 1 or mats[0].C.shape[0] != 1:
        raise ValueError(f"the quarter-car loop needs a SISO controller (1 measurement, 1 force); "
                         f"got {mats[0].B.shape[1]} inputs and {mats[0].C.shape[0]} outputs")
    disc = [discretise_zoh(m, Tc) for m in mats]
    Ad = np.ascontiguousarray(np.array([d[0] for d in disc]))
    Bd = np.ascontiguousarray(np.array([d[1][:, 0] for d in disc]))
    Bdd = np.ascontiguousarray(np.array([d[2] for d in disc]))
    Cc = np.ascontiguousarray(np.array([m.C[0] for m in mats]))
    Dc = np.array([m.D[0, 0] for m in mats])
    has_delay = any(m.has_delay_term for m in mats)
    return Ad, Bd, Bdd, Cc, Dc, idx.astype(np.int64), has_delay


def trigger_array(trigger, h: float) -> np.ndarray:
    p = trigger.params(h)
    return np.array([trigger.kind_code, p["eps2"], p["window_samples"], p["force_samples"],
                     p["window_mode"], p["rhs_mode"], p["lam"], p["theta"], h], dtype=float)


def _simulate_receiver(vehicle, road, duration, controller, network, trigger, fault, controller_rate, substeps,
                       delay_reading, x0, label) -> QuarterCarResult:
    """A time-stamped receiver (``netsus.control.TimeStampedLQG``) runs in the node loop
    (:func:`netsus.control.timestamped.simulate_timestamped`, interpreted Python, not the compiled kernel)."""
    from ..control.timestamped import TimeStampedLQG, simulate_timestamped

    if not isinstance(controller, TimeStampedLQG):
        raise ValueError(f"controller must be a DOFController, a TimeStampedLQG or None; got "
                         f"{type(controller).__name__}")
    if abs(controller_rate * controller.T - 1.0) > 1e-9:
        raise ValueError(f"controller_rate = {controller_rate:g} Hz does not match the receiver's own rate "
                         f"{1.0 / controller.T:g} Hz (it was designed for that controller period)")
    if delay_reading != "packet":
        raise ValueError(f"delay_reading = {delay_reading!r}: the receiver reads each packet's time stamp; only "
                         f"'packet' applies")
    return simulate_timestamped(controller, vehicle, road, duration, network=network, trigger=trigger, fault=fault,
                                substeps=substeps, x0=x0, label=label).result


def simulate(vehicle: QuarterCar, road, duration: float, *, controller: DOFController | None = None,
             network: Network | None = None, trigger=None, fault=None, controller_rate: float = 400.0,
             substeps: int = 4, delay_reading: str = "packet", rho_resolution: float = 1e-3,
             x0=None, label: str = "", compiled: bool = True) -> QuarterCarResult:
    """Simulate the networked quarter car of Fig. 3 (eq. 2, 3, 5-9).

    Parameters
    ----------
    vehicle : QuarterCar (eq. 2, Table I)
    road : any object with ``elevation(t) -> zr`` [m] (see :mod:`netsus.road`)
    duration : simulated time [s], > 0
    controller : DOFController (eq. 8), a time-stamped receiver (``netsus.control.TimeStampedLQG``, run in
        the interpreted node loop, :func:`netsus.control.timestamped.simulate_timestamped`), or None for the
        passive suspension (u = 0)
    network : Network (h, delay model, loss, ordering, seed); default Table II
    trigger : PeriodicTrigger / RelativeTrigger / IntegralTrigger / DynamicTrigger;
        default periodic
    fault : effectiveness profile rho(t) (:mod:`netsus.faults`), a number, or None (rho = 1)
    controller_rate : controller frequency [Hz] (paper: 400); h must be a whole
        multiple of its period
    substeps : plant steps per controller tick (output grid dt = 1 / (rate * substeps))
    delay_reading : how eta(t) of the delayed controller-state term is read:
        "packet" (default; eta = t - i_k h, the held packet's sampling time) or
        "subinterval" (eq. 12)
    rho_resolution : quantisation of rho for a scheduled controller's look-up table
    x0 : initial plant state (default zero: static equilibrium on the road)
    compiled : run the numba kernel (True) or the same code in the interpreter

    Notes
    -----
    The plant is linear and integrated exactly: u_f is held over each
    controller tick and zr is linear between grid points (w piecewise
    constant). rho(t) acts on the plant at its tick-start value. The sensor
    sample is the left limit y(lh^-) so that a zero-delay packet is causal.
    """
    duration, controller_rate, substeps = check_run_options(duration, controller_rate, substeps,
                                                            delay_reading, rho_resolution)
    network = network or Network()
    if controller is not None and not isinstance(controller, DOFController):
        return _simulate_receiver(vehicle, road, duration, controller, network, trigger, fault, controller_rate,
                                  substeps, delay_reading, x0, label)
    trigger = trigger or PeriodicTrigger()
    fault = effectiveness_profile(fault if fault is not None else Constant(1.0))
    h = network.sample_period
    grid = tick_grid(duration, controller_rate, substeps, h)
    Tc, tps, n_ticks, dt, t = grid.controller_period, grid.ticks_per_sample, grid.n_ticks, grid.dt, grid.t
    zr, w_ext = road_on_grid(road, grid, extend=True)
    w = w_ext[:-1]
    rho_tick = np.asarray(fault.effectiveness(grid.t_tick), dtype=float)
    if np.any(~np.isfinite(rho_tick)) or np.any(rho_tick < 0):
        raise ValueError("the effectiveness profile returned a negative or non-finite value")
    Phi, Gu, Gw = discretise_plant(vehicle.A, vehicle.B, vehicle.B1, dt)
    C1 = vehicle.C1[0].copy()
    D1 = float(vehicle.D1[0, 0])
    n_samp = grid.n_samples
    tau, lost = network.draw(n_samp)
    trig = trigger_array(trigger, h)
    if controller is None:
        Ad = np.zeros((1, 0, 0)); Bd = np.zeros((1, 0)); Bdd = np.zeros((1, 0, 0))
        Cc = np.zeros((1, 0)); Dc = np.zeros(1); ridx = np.zeros(n_ticks, np.int64); has_delay = False
    else:
        Ad, Bd, Bdd, Cc, Dc, ridx, has_delay = _controller_tables(controller, Tc, rho_tick, rho_resolution)
    delay_mode = DELAY_READINGS[delay_reading] if has_delay else -1
    x0 = np.zeros(4) if x0 is None else np.asarray(x0, dtype=float).reshape(4)
    rows = ((vehicle.C1[0], D1, 0.0),
            (vehicle.C_tyre[0], 0.0, vehicle.tyre_damping, vehicle.static_tyre_load))
    X, U, UF, YH, Ys, sent, arrival, applied, Y = kernel.run_quarter_car(
        Phi, Gu, Gw, C1, D1, w, rho_tick, x0, substeps, tps, Tc,
        controller is not None, Ad, Bd, Bdd, Cc, Dc, ridx, delay_mode,
        trig, tau, lost, REORDER[network.reorder], compiled=compiled, rows=rows)
    w_grid = w_ext
    acc = Y[:, 0]
    tyre = Y[:, 1]  # total tyre load: the static load is the row's constant
    applied_time = np.where(applied >= 0, applied * Tc, np.nan)
    return QuarterCarResult(
        t=t, x=X, zr=zr, w=w_grid, sprung_acceleration=acc, tick_held=YH, tick_control=U, tick_force=UF,
        tick_effectiveness=rho_tick, substeps=substeps, tyre_load=tyre,
        static_tyre_load=vehicle.static_tyre_load, travel_limit=vehicle.travel_limit,
        sample_period=h, controller_period=Tc, sample_time=np.arange(n_samp) * h, sample_value=Ys,
        sent=sent, delay=tau, lost=lost, arrival_time=arrival, applied_time=applied_time,
        stale=applied == -2, label=label,
        info={"trigger": trigger.describe(), "network": network.describe(),
              "fault": fault.describe(), "controller": None if controller is None else controller.name,
              "controller_rate": controller_rate, "substeps": substeps, "delay_reading": delay_reading,
              "duration": duration, "road": road.describe() if hasattr(road, "describe") else repr(road)},
    )


PAPER_CASES = ("Passive", "TET NFT", "TET FT", "IET NFT", "IET FT")


def run_cases(vehicle: QuarterCar, road, duration: float, *, nft: DOFController, ft: DOFController,
              network: Network | None = None, fault=None, tet=None, iet=None, **kw) -> dict:
    """The paper's five cases (Section IV) on one road, fault and network realisation.

    ``nft`` and ``ft`` are the non-fault-tolerant and fault-tolerant
    controllers; ``tet`` (default RelativeTrigger(eps^2 = 0.1)) and ``iet``
    (default IntegralTrigger(eps^2 = 0.1, h_M = 1 s)) the two triggers. The
    fault acts in every active case (the actuator degrades whatever the
    controller was designed for). All cases share the delay draws (common
    random numbers). Returns ``{case: QuarterCarResult}`` in PAPER_CASES order.
    """
    network = network or Network()
    tet = tet or RelativeTrigger()
    iet = iet or IntegralTrigger()
    runs = {"Passive": (None, PeriodicTrigger()), "TET NFT": (nft, tet), "TET FT": (ft, tet),
            "IET NFT": (nft, iet), "IET FT": (ft, iet)}
    return {name: simulate(vehicle, road, duration, controller=c, network=network, trigger=tr,
                           fault=fault, label=name, **kw)
            for name, (c, tr) in runs.items()}

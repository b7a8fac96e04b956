"""Closed-loop simulation of the non-linear 7-DOF full car with four networked corner loops.

As in the paper's CarSim study (Section IV): four decoupled quarter-car
controllers, one per corner, each fed by its own accelerometer on the body
above its wheel through its own sensor node (sampling, trigger) and channel
(delay, order, loss), all sharing one network configuration. Each corner
may carry its own controller, trigger and fault profile. The plant is the
non-linear model of :mod:`netsus.vehicle.full_car` (lift-off, bump stops,
optional progressive spring, asymmetric damper, anti-roll bars, actuator
limit and lag), integrated by Runge-Kutta (Kutta's third-order method by
default, or the classical fourth-order one) at the output grid (``substeps`` per controller tick) with the road linear between
grid points. The compiled kernel is :func:`netsus.sim.kernel.run_loops`
(plant_mode 1); the networked parts are the same code as the quarter car's.
Time-stamped receivers at the corners run in the Python tick loop
(:func:`netsus.sim.node_loop.run_full_car_node_loop`) on the same plant steps.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from ..faults import Constant, effectiveness_profile
from ..network import Network, PeriodicTrigger
from ..network.channel import REORDER
from ..road.tracks import TrackPair
from ..vehicle.full_car import (CORNERS, OUT_CG_ACC, OUT_CORNER_ACC, OUT_DEFLECTION, OUT_FORCE, OUT_TYRE_LOAD,
                                 OUT_WIDTH, FullCarParams, make_rhs, state_size)
from . import kernel
from ._memory import float_block
from ._setup import DELAY_READINGS, all_finite, check_run_options, tick_grid
from .quarter_car import _controller_tables, _on_grid, trigger_array

__all__ = ["simulate_full_car", "FullCarResult"]


def _four(name, value):
    if isinstance(value, (list, tuple)):
        if len(value) != 4:
            raise ValueError(f"{name}: give one value or four (corners {', '.join(CORNERS)}); got {len(value)}")
        return list(value)
    return [value] * 4


@dataclass(frozen=True)
class FullCarResult:
    """Full-car time series on ``t`` [s]; per-corner arrays have shape (T, 4) in order FL, FR, RL, RR.

    ``heave_acceleration`` [m/s^2], ``pitch_acceleration`` and
    ``roll_acceleration`` [rad/s^2] are at the centre of gravity;
    ``corner_acceleration`` is what each accelerometer sees;
    ``tyre_load`` is the total vertical load [N] (0 = lifted off). The command u and the
    effectiveness rho are stored once per controller tick (``tick_control``,
    ``tick_effectiveness``, shape (4, n_ticks)) and laid on the grid when first read
    (``control``, ``effectiveness``).
    """
    t: np.ndarray
    x: np.ndarray
    zr: np.ndarray
    heave_acceleration: np.ndarray
    pitch_acceleration: np.ndarray
    roll_acceleration: np.ndarray
    corner_acceleration: np.ndarray
    suspension_deflection: np.ndarray
    tyre_load: np.ndarray
    static_tyre_load: np.ndarray
    tick_control: np.ndarray
    force: np.ndarray
    tick_effectiveness: np.ndarray
    substeps: int
    travel_limit: float
    sample_period: float
    controller_period: float
    sent: np.ndarray          # (4, n_samples)
    sample_value: np.ndarray  # (4, n_samples)
    delay: np.ndarray
    lost: np.ndarray
    arrival_time: np.ndarray
    applied_time: np.ndarray
    label: str = ""
    info: dict = field(default_factory=dict)

    @functools.cached_property
    def control(self) -> np.ndarray:
        """u of each corner on the grid [N], shape (T, 4)."""
        return _on_grid(self.tick_control.T, self.substeps)

    @functools.cached_property
    def effectiveness(self) -> np.ndarray:
        """rho of each corner on the grid (its tick-start value over the tick), shape (T, 4)."""
        return _on_grid(self.tick_effectiveness.T, self.substeps)

    @property
    def transmission_rate(self) -> float:
        """Total packets sent / total samples over the four nodes."""
        return float(np.mean(self.sent))

    @property
    def transmission_rates(self) -> np.ndarray:
        return self.sent.mean(axis=1)

    @property
    def packets(self):
        """One row per corner and sensor sample."""
        import pandas as pd

        n = self.sent.shape[1]
        frames = []
        for c, name in enumerate(CORNERS):
            frames.append(pd.DataFrame({
                "corner": name, "sample_time": np.arange(n) * self.sample_period, "y": self.sample_value[c],
                "sent": self.sent[c], "delay": np.where(self.sent[c], self.delay[c], np.nan),
                "lost": self.lost[c] & self.sent[c], "arrival_time": self.arrival_time[c],
                "applied_time": self.applied_time[c]}))
        return pd.concat(frames, ignore_index=True)

    def timeseries(self):
        import pandas as pd

        cols = {"t": self.t, "heave_acceleration": self.heave_acceleration,
                "pitch_acceleration": self.pitch_acceleration, "roll_acceleration": self.roll_acceleration}
        for c, name in enumerate(CORNERS):
            cols[f"zr_{name}"] = self.zr[:, c]
            cols[f"corner_acceleration_{name}"] = self.corner_acceleration[:, c]
            cols[f"suspension_deflection_{name}"] = self.suspension_deflection[:, c]
            cols[f"tyre_load_{name}"] = self.tyre_load[:, c]
            cols[f"force_{name}"] = self.force[:, c]
            cols[f"effectiveness_{name}"] = self.effectiveness[:, c]
        return pd.DataFrame(cols)

    def metrics(self, settle: float = 0.0) -> dict:
        from ..metrics.full_car import summarise_full_car

        return summarise_full_car(self, settle=settle)


# the kernel's plant_mode for each integrator of the full car
INTEGRATORS = {"rk4": 1, "rk3": 2}


def simulate_full_car(vehicle: FullCarParams, road, duration: float, *, controller=None, network=None,
                      trigger=None, fault=None, controller_rate: float = 400.0, substeps: int = 4,
                      delay_reading: str = "packet", rho_resolution: float = 1e-3, label: str = "",
                      integrator: str = "rk3", compiled: bool = True) -> FullCarResult:
    """Simulate the full car with four networked corner loops.

    Parameters
    ----------
    vehicle : FullCarParams (:func:`netsus.vehicle.full_car.full_car`)
    road : a :class:`~netsus.road.tracks.TrackPair`, or a single-track road
        (then both tracks are identical and the rear wheels follow after
        wheelbase / speed; the road must have a ``speed`` attribute)
    controller : one DOFController for all corners, four (one per corner), or None (passive); or
        time-stamped receivers (``netsus.control.TimeStampedLQG``, one or four, None corners passive),
        which run in the Python tick loop (:func:`netsus.sim.node_loop.run_full_car_node_loop`; about
        26 x real time, 100 x slower than the compiled kernel with DOFCs: ``bench/bench_node_loop.py``)
    trigger, fault : one for all corners or four
    network : one Network; each corner draws its own delays and losses from
        ``network.seed`` and its corner index
    integrator : "rk3" (default; Kutta's three-stage third-order method) or "rk4" (classical),
        one step per grid interval dt = 1 / (controller_rate * substeps). With the road
        linear between grid points, the error against an 8x finer grid is set by the grid,
        not by the method: on ISO B and D roads and an 80 mm bump the two give the same error
        (within 1.5 %; docs/simulator.md, ``bench/full_car_accuracy.py``), and "rk3" needs 3
        evaluations of the model per step instead of 4.
    Other parameters as :func:`netsus.sim.simulate`.
    """
    duration, controller_rate, substeps = check_run_options(duration, controller_rate, substeps,
                                                            delay_reading, rho_resolution)
    ctrls = _four("controller", controller)
    from ..control.controller import DOFController
    from ..control.timestamped import TimeStampedLQG

    if any(isinstance(c, TimeStampedLQG) for c in ctrls):
        return _simulate_receivers(vehicle, road, duration, ctrls, network, trigger, fault, controller_rate,
                                   substeps, delay_reading, integrator, label)
    for c in ctrls:
        if c is not None and not isinstance(c, DOFController):
            raise ValueError(f"the full car takes DOFControllers (eq. 8) or time-stamped receivers "
                             f"(netsus.control.TimeStampedLQG) at its corners; got a {type(c).__name__}")
    run = prepare_run(vehicle, road, duration, network, trigger, fault, controller_rate, substeps, integrator)
    road, network, trigs, faults, grid, zr, rho_tick = (run.road, run.network, run.triggers, run.faults, run.grid,
                                                        run.zr, run.rho_tick)
    h = network.sample_period
    Tc, tps, n_ticks = grid.controller_period, grid.ticks_per_sample, grid.n_ticks
    n_samp = grid.n_samples
    taus, losts = [], []
    for c in range(4):
        tau_c, lost_c = corner_network(network, c).draw(n_samp)
        taus.append(tau_c)
        losts.append(lost_c)
    tau = np.ascontiguousarray(np.array(taus))
    lost = np.ascontiguousarray(np.array(losts))
    trig = np.ascontiguousarray(np.array([trigger_array(tr, h) for tr in trigs]))
    # controller tables: concatenate per-corner tables; rho_idx points into the stack
    active = [c for c in ctrls if c is not None]
    orders = {c.order for c in active}
    if len(orders) > 1:
        raise ValueError(f"the four corner controllers must have the same order; got {sorted(orders)}")
    tabs, ridx, offset, has_delay = [], np.zeros((4, n_ticks), np.int64), 0, False
    shared = {}  # a fixed controller used at several corners is discretised once
    for c, ctrl in enumerate(ctrls):
        if ctrl is None:
            continue
        if not ctrl.scheduled and id(ctrl) in shared:
            ridx[c] = shared[id(ctrl)]
            continue
        Ad, Bd, Bdd, Cc, Dc, idx, hd = _controller_tables(ctrl, Tc, rho_tick[c], rho_resolution)
        tabs.append((Ad, Bd, Bdd, Cc, Dc))
        ridx[c] = idx + offset
        if not ctrl.scheduled:
            shared[id(ctrl)] = ridx[c].copy()
        offset += Ad.shape[0]
        has_delay |= hd
    if tabs:
        Ad, Bd, Bdd, Cc, Dc = (np.ascontiguousarray(np.concatenate([tb[k] for tb in tabs])) for k in range(5))
    else:
        Ad, Bd, Bdd, Cc, Dc = np.zeros((1, 0, 0)), np.zeros((1, 0)), np.zeros((1, 0, 0)), np.zeros((1, 0)), np.zeros(1)
    delay_mode = DELAY_READINGS[delay_reading] if has_delay else -1
    p, _ = make_rhs(vehicle)
    nx = state_size(vehicle)
    fn = kernel.run_loops if compiled else kernel.run_loops.py_func
    # every large array of the run in one allocation, filled by the kernel (netsus.sim._memory)
    Xb, OUT, Ub, UFb, YHb = float_block((grid.n_steps + 1, nx), (grid.n_steps + 1, OUT_WIDTH),
                                        (4, n_ticks), (4, n_ticks), (4, n_ticks))
    X, U, UF, YH, Ys, sent, arrival, applied = fn(
        INTEGRATORS[integrator], np.zeros((1, 1)), np.zeros((1, 4)), np.zeros((1, 1)), np.zeros((4, 1)), np.zeros((4, 4)), p,
        np.zeros((1, 1)), zr, rho_tick, np.zeros(nx), substeps, tps, Tc,
        np.array([c is not None for c in ctrls]), Ad, Bd, Bdd, Cc, Dc, ridx, delay_mode, trig, tau, lost,
        REORDER[network.reorder], OUT, Xb, Ub, UFb, YHb)
    return full_car_result(vehicle, road, grid, X, OUT, zr, U, rho_tick, Ys, sent, tau, lost, arrival,
                           np.where(applied >= 0, applied * Tc, np.nan), label,
                           {"network": network.describe(), "triggers": [tr.describe() for tr in trigs],
                            "faults": [f.describe() for f in faults],
                            "controllers": [None if c is None else c.name for c in ctrls], "duration": duration,
                            "controller_rate": controller_rate, "substeps": substeps, "integrator": integrator})


def prepare_run(vehicle, road, duration, network, trigger, fault, controller_rate, substeps,
                integrator) -> SimpleNamespace:
    """The checked inputs of a full-car run, shared by the compiled and the Python loop: the track pair
    ``road``, the ``network``, four ``triggers`` and ``faults``, the tick ``grid``, the road heights ``zr``
    (n_steps + 1, 4) [m] and the effectiveness per corner and tick ``rho_tick`` (4, n_ticks)."""
    if not isinstance(vehicle, FullCarParams):
        raise ValueError(f"vehicle must be FullCarParams (netsus.vehicle.full_car.full_car()); got {type(vehicle).__name__}")
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r} is not known; allowed: {sorted(INTEGRATORS)}")
    network = network or Network()
    if not isinstance(road, TrackPair):
        speed = getattr(road, "speed", None)
        if speed is None:
            raise ValueError("a single-track road for the full car needs a speed attribute [m/s]; "
                             "or pass a netsus.road.tracks.TrackPair")
        road = TrackPair.identical(road, vehicle.wheelbase, speed)
    trigs = [t or PeriodicTrigger() for t in _four("trigger", trigger)]
    faults = [effectiveness_profile(f if f is not None else Constant(1.0)) for f in _four("fault", fault)]
    grid = tick_grid(duration, controller_rate, substeps, network.sample_period)
    zr = np.ascontiguousarray(road.elevations(grid.t), dtype=float)
    if zr.shape != (grid.t.size, 4) or not all_finite(zr):
        raise ValueError("the track pair must return finite heights [m] of shape (T, 4)")
    rho_tick = np.ascontiguousarray(np.array([f.effectiveness(grid.t_tick) for f in faults], dtype=float))
    if np.any(~np.isfinite(rho_tick)) or np.any(rho_tick < 0):
        raise ValueError("an effectiveness profile returned a negative or non-finite value")
    return SimpleNamespace(road=road, network=network, triggers=trigs, faults=faults, grid=grid, zr=zr,
                           rho_tick=rho_tick)


def _simulate_receivers(vehicle, road, duration, ctrls, network, trigger, fault, controller_rate, substeps,
                        delay_reading, integrator, label) -> FullCarResult:
    """Time-stamped receivers (``netsus.control.TimeStampedLQG``) at the corners run in the Python tick loop
    (:func:`netsus.sim.node_loop.run_full_car_node_loop`): each corner's receiver reads its own packets' time
    stamps; a None corner is passive."""
    from ..control.timestamped import TimeStampedLQG
    from .node_loop import PassiveNode, run_full_car_node_loop

    for c in ctrls:
        if c is not None and not isinstance(c, TimeStampedLQG):
            raise ValueError(f"with a time-stamped receiver at one corner, every active corner must carry one "
                             f"(got a {type(c).__name__}); a DOFC runs in the compiled loop")
        if c is not None and abs(controller_rate * c.T - 1.0) > 1e-9:
            raise ValueError(f"controller_rate = {controller_rate:g} Hz does not match the receiver's own rate "
                             f"{1.0 / c.T:g} Hz (it was designed for that controller period)")
    if delay_reading != "packet":
        raise ValueError(f"delay_reading = {delay_reading!r}: the receiver reads each packet's time stamp; only "
                         f"'packet' applies")
    h = (network or Network()).sample_period
    for c in ctrls:
        if c is not None and abs(h - c.N * c.T) > 1e-9 * h:
            raise ValueError(f"network sample period h = {h:g} s does not match the receiver's "
                             f"N T = {c.N} x {c.T:g} s = {c.N * c.T:g} s")
    nodes = [PassiveNode() if c is None else c.node() for c in ctrls]
    return run_full_car_node_loop(vehicle, road, duration, nodes, network=network, trigger=trigger, fault=fault,
                                  controller_rate=controller_rate, substeps=substeps, integrator=integrator,
                                  label=label, info={"controllers": [None if c is None else c.name for c in ctrls]})


def corner_network(network: Network, c: int) -> Network:
    """Corner ``c``'s own network (0-3, FL FR RL RR): ``network`` with the seed ``4 seed + c``, so that each
    corner draws its own delays and losses, the same in the compiled and the Python loop."""
    return Network(network.sample_period, network.delay, network.loss_probability, network.reorder,
                   network.seed * 4 + c)


def full_car_result(vehicle, road, grid, X, OUT, zr, U, rho_tick, Ys, sent, tau, lost, arrival, applied_time,
                    label: str, info: dict) -> FullCarResult:
    """The :class:`FullCarResult` of a run: the states ``X`` and kernel outputs ``OUT`` on ``grid`` and the
    per-corner tick and packet arrays (``applied_time`` [s], NaN where a sample was never applied);
    ``info`` is merged into the run's description."""
    from ..vehicle.full_car import static_tyre_loads

    return FullCarResult(
        t=grid.t, x=X, zr=zr, heave_acceleration=OUT[:, OUT_CG_ACC], pitch_acceleration=OUT[:, OUT_CG_ACC + 1],
        roll_acceleration=OUT[:, OUT_CG_ACC + 2], corner_acceleration=OUT[:, OUT_CORNER_ACC:OUT_CORNER_ACC + 4],
        suspension_deflection=OUT[:, OUT_DEFLECTION:OUT_DEFLECTION + 4],
        tyre_load=OUT[:, OUT_TYRE_LOAD:OUT_TYRE_LOAD + 4], static_tyre_load=static_tyre_loads(vehicle),
        tick_control=U, force=OUT[:, OUT_FORCE:OUT_FORCE + 4], tick_effectiveness=rho_tick,
        substeps=grid.substeps, travel_limit=vehicle.travel_limit, sample_period=grid.sample_period,
        controller_period=grid.controller_period, sent=sent, sample_value=Ys, delay=tau, lost=lost,
        arrival_time=arrival, applied_time=applied_time, label=label,
        info={"vehicle": vehicle.name, "road": road.describe(), **info})

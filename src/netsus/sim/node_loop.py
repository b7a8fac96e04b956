"""The networked quarter car around any controller node, written tick by tick in Python.

The compiled simulator (:func:`netsus.sim.simulate`) runs the DOFC of eq. (8)
only. Controllers that are not a fixed linear system -- one that divides its
force by an effectiveness estimate (:mod:`netsus.estimation.loop`), or one that
reads the time stamps of the packets (:mod:`netsus.control.timestamped`) -- run
in this loop instead. The sensor, channel and hold are those of the reference
simulator (:class:`netsus.sim.reference.SensorNode`, ``Channel``, ``Hold``),
and the timing is the kernel's (:mod:`netsus.sim.kernel`). Per controller tick
n (t_n = n Tc):

1. if t_n = l h is a sensor instant: sample ``y_l = C1 x_n + D1 u_f,n-1`` (left
   limit), tell the node (``node.sampled(l)``), run the trigger and, if it fires,
   put the packet on the channel (delay draws, loss, FIFO or drop-stale);
2. deliver to the hold every packet with arrival <= t_n, in arrival order (the
   hold keeps the newest by sample index and discards an older one as stale);
3. ``u_n = node.command(n, accepted, held)``: ``accepted`` the packets the hold
   took since the last tick (oldest sample first; each carries its sample index
   l, i.e. its time stamp l h), ``held`` the packet the hold now carries;
4. ``u_f = rho(t_n) u_n`` is held over the tick; the plant advances ``substeps``
   exact steps (:func:`netsus.sim.quarter_car.discretise_plant`) with the road
   velocity constant on each step.

A node is any object with ``sampled(l)``, ``command(n, accepted, held) -> u``
[N] and ``describe() -> dict``.
"""
from __future__ import annotations

import math

import numpy as np

from ..faults import Constant, effectiveness_profile
from ..network import Network, PeriodicTrigger
from ..vehicle.quarter_car import QuarterCar
from ._setup import TickGrid, check_run_options, road_on_grid, tick_grid
from .quarter_car import QuarterCarResult, discretise_plant
from .reference import Channel, Hold, SensorNode, packet_arrays

__all__ = ["run_node_loop", "run_full_car_node_loop", "loop_grid", "PassiveNode"]


def loop_grid(duration: float, controller_rate: float, substeps: int, network: Network | None) -> TickGrid:
    """The tick grid of :func:`run_node_loop` (options validated; ``network`` None: the default)."""
    duration, controller_rate, substeps = check_run_options(duration, controller_rate, substeps,
                                                            "packet", 1e-3)
    return tick_grid(duration, controller_rate, substeps, (network or Network()).sample_period)


class _Corner:
    """One loop's sensor node, channel, hold and controller node (steps 1-3 of the module docstring)."""

    def __init__(self, network: Network, trigger, n_samples: int, h: float, Tc: float, node):
        self.sensor = SensorNode(trigger, h)
        self.channel = Channel(network, n_samples, h)
        self.hold = Hold()
        self.node = node
        self.in_flight: list = []                  # packets on the channel, not yet arrived
        self.Tc = Tc
        self.quantum = 1e-9 * Tc                   # instants equal up to rounding coincide

    def sample(self, l: int, y: float) -> None:
        """Step 1 at sensor instant ``l``: the node is told, the trigger decides, the channel takes the packet."""
        self.node.sampled(l)
        if self.sensor.sample(l, y):
            p = self.channel.transmit(l, y)
            if math.isfinite(p.arrival):
                self.in_flight.append(p)

    def command(self, n: int) -> float:
        """Steps 2-3 at tick ``n``: deliver the due packets in arrival order (ties: transmission order), then
        ``u_n`` [N] from the node."""
        now = round(n * self.Tc / self.quantum)
        due = [p for p in self.in_flight if round(p.arrival / self.quantum) <= now]
        if due:
            self.in_flight = [p for p in self.in_flight if round(p.arrival / self.quantum) > now]
            for p in sorted(due, key=lambda p: round(p.arrival / self.quantum)):   # stable: FIFO ties
                self.hold.receive(p)
        accepted = sorted(self.hold.unread, key=lambda p: p.index)
        held = self.hold.read(n)
        u = float(self.node.command(n, accepted, held))
        if not math.isfinite(u):
            raise ValueError(f"the controller node returned u = {u!r} N at tick {n}; it must be finite")
        return u


def run_node_loop(vehicle: QuarterCar, road, duration: float, node, *, network: Network | None = None,
                  trigger=None, fault=None, controller_rate: float = 400.0, substeps: int = 4, x0=None,
                  label: str = "", info: dict | None = None) -> QuarterCarResult:
    """Simulate the loop of the module docstring around ``node``; returns a :class:`QuarterCarResult`.

    Parameters as :func:`netsus.sim.simulate` (``delay_reading`` is "packet");
    ``info`` is merged into the result's ``info``.
    """
    network = network or Network()
    grid = loop_grid(duration, controller_rate, substeps, network)
    trigger = trigger or PeriodicTrigger()
    fault = effectiveness_profile(fault if fault is not None else Constant(1.0))
    h = network.sample_period
    Tc, tps, n_ticks, n_samples = grid.controller_period, grid.ticks_per_sample, grid.n_ticks, grid.n_samples
    substeps = grid.substeps
    zr, w = road_on_grid(road, grid)
    rho_tick = np.asarray(fault.effectiveness(grid.t_tick), dtype=float)
    if np.any(~np.isfinite(rho_tick)) or np.any(rho_tick < 0):
        raise ValueError("the effectiveness profile returned a negative or non-finite value")
    Phi, Gu, Gw = discretise_plant(vehicle.A, vehicle.B, vehicle.B1, grid.dt)
    C1 = vehicle.C1[0].copy()
    D1 = float(vehicle.D1[0, 0])
    x = np.zeros(4) if x0 is None else np.asarray(x0, dtype=float).reshape(4).copy()

    corner = _Corner(network, trigger, n_samples, h, Tc, node)
    X = np.empty((n_ticks * substeps + 1, 4))
    X[0] = x
    U, UF, YH = (np.empty(n_ticks) for _ in range(3))
    sample_value = np.zeros(n_samples)
    uf_prev = 0.0
    for n in range(n_ticks):
        # 1. sensor
        if n % tps == 0:
            l = n // tps
            y = float(C1 @ x + D1 * uf_prev)
            sample_value[l] = y
            corner.sample(l, y)
        # 2-3. deliveries and the controller node
        u = corner.command(n)
        # 4. plant
        u_f = rho_tick[n] * u
        for s in range(substeps):
            i = n * substeps + s
            x = Phi @ x + Gu * u_f + Gw * w[i]
            X[i + 1] = x
        U[n], UF[n], YH[n] = u, u_f, corner.hold.value
        uf_prev = u_f

    sensor, channel = corner.sensor, corner.channel
    arrival, applied_time, stale = packet_arrays(channel, n_samples, Tc)
    force = np.append(np.repeat(UF, substeps), UF[-1])
    w_grid = np.append(w, w[-1])
    return QuarterCarResult(
        tick_held=YH, tick_control=U, tick_force=UF, tick_effectiveness=rho_tick, substeps=substeps,
        t=grid.t, x=X, zr=zr, w=w_grid, sprung_acceleration=X @ C1 + D1 * force,
        tyre_load=vehicle.static_tyre_load + X @ vehicle.C_tyre[0] + vehicle.tyre_damping * w_grid,
        static_tyre_load=vehicle.static_tyre_load, travel_limit=vehicle.travel_limit,
        sample_period=h, controller_period=Tc, sample_time=np.arange(n_samples) * h,
        sample_value=sample_value, sent=np.array(sensor.sent, dtype=bool), delay=channel.tau,
        lost=channel.lost, arrival_time=arrival, applied_time=applied_time, stale=stale, label=label,
        info={"trigger": trigger.describe(), "network": network.describe(), "fault": fault.describe(),
              "controller": node.describe(), "controller_rate": controller_rate, "substeps": substeps,
              "delay_reading": "packet", "duration": float(duration), "implementation": "netsus.sim.node_loop",
              "road": road.describe() if hasattr(road, "describe") else repr(road), **(info or {})})


class PassiveNode:
    """A node that never pushes: ``u = 0`` (a passive corner of the full car)."""

    def sampled(self, l: int) -> None:
        pass

    def command(self, n: int, accepted, held=None) -> float:
        return 0.0

    def describe(self) -> None:
        return None


def run_full_car_node_loop(vehicle, road, duration: float, nodes, *, network: Network | None = None, trigger=None,
                           fault=None, controller_rate: float = 400.0, substeps: int = 4, integrator: str = "rk3",
                           label: str = "", info: dict | None = None):
    """The non-linear full car (:mod:`netsus.vehicle.full_car`) with four corner loops of the module docstring,
    one per node of ``nodes`` (FL, FR, RL, RR), in Python; returns a :class:`netsus.sim.full_car.FullCarResult`.

    The inputs are those of :func:`netsus.sim.full_car.simulate_full_car` (one trigger and fault for all
    corners, or four; each corner's channel draws from :func:`~netsus.sim.full_car.corner_network`), and the
    plant is stepped by the compiled :func:`netsus.sim.full_car_steps.full_car_tick`: the same model,
    integrator, road and timing as the compiled kernel, whose DOFC runs this loop reproduces.
    Per tick: the four accelerometers are sampled at a sensor instant (the left limit, with the previous
    tick's forces), each corner runs steps 1-3 with its own node, then the car advances ``substeps`` steps
    with the forces ``rho_c u_c`` held.
    """
    from .full_car import INTEGRATORS, corner_network, full_car_result, prepare_run
    from .full_car_steps import full_car_accelerations, full_car_final_outputs, full_car_tick
    from ..vehicle.full_car import OUT_WIDTH, make_rhs, state_size

    nodes = list(nodes)
    if len(nodes) != 4:
        raise ValueError(f"nodes: give four controller nodes (FL, FR, RL, RR); got {len(nodes)}")
    duration, controller_rate, substeps = check_run_options(duration, controller_rate, substeps, "packet", 1e-3)
    run = prepare_run(vehicle, road, duration, network, trigger, fault, controller_rate, substeps, integrator)
    grid, zr, rho_tick, network = run.grid, run.zr, run.rho_tick, run.network
    h, Tc, tps, n_ticks, n_sub = (grid.sample_period, grid.controller_period, grid.ticks_per_sample, grid.n_ticks,
                                  grid.substeps)
    corners = [_Corner(corner_network(network, c), run.triggers[c], grid.n_samples, h, Tc, nodes[c])
               for c in range(4)]
    p_full, _ = make_rhs(vehicle)
    nx = state_size(vehicle)
    mode = INTEGRATORS[integrator]
    X = np.empty((grid.n_steps + 1, nx))
    OUT = np.empty((grid.n_steps + 1, OUT_WIDTH))
    x = np.zeros(nx)
    X[0] = x
    U = np.empty((4, n_ticks))
    Ys = np.zeros((4, grid.n_samples))
    uf, uf_prev = np.zeros(4), np.zeros(4)
    for n in range(n_ticks):
        if n % tps == 0:
            l = n // tps
            Ys[:, l] = full_car_accelerations(x, uf_prev, zr, n * n_sub, grid.dt, p_full)
            for c in range(4):
                corners[c].sample(l, float(Ys[c, l]))
        for c in range(4):
            U[c, n] = corners[c].command(n)
        uf = rho_tick[:, n] * U[:, n]
        full_car_tick(mode, x, uf, zr, n * n_sub, n_sub, grid.dt, p_full, OUT, X)
        uf_prev = uf
    full_car_final_outputs(x, uf, zr, p_full, OUT)
    packets = [packet_arrays(k.channel, grid.n_samples, Tc) for k in corners]
    return full_car_result(
        vehicle, run.road, grid, X, OUT, zr, U, rho_tick, Ys, np.array([k.sensor.sent for k in corners], dtype=bool),
        np.array([k.channel.tau for k in corners]), np.array([k.channel.lost for k in corners]),
        np.array([a for a, _, _ in packets]), np.array([t for _, t, _ in packets]), label,
        {"network": network.describe(), "triggers": [tr.describe() for tr in run.triggers],
         "faults": [f.describe() for f in run.faults], "controllers": [k.node.describe() for k in corners],
         "duration": duration, "controller_rate": controller_rate, "substeps": substeps, "integrator": integrator,
         "implementation": "netsus.sim.node_loop", **(info or {})})

"""The bound problem: vehicle, network, road, budgets; read from TOML or a dict.

TOML layout (``examples/bound/paper_network.toml``)::

    [vehicle]  parameter_set = "viadero2022"      (plus optional parameter overrides)
    [network]  sample_period = 0.02               alias h
               delay = 0.03 | [0.01, 0.05]        or tau_m / tau_M
               controller_rate = 400              [Hz]
    [road]     class = "B", speed = 20            ISO 8608 class, m/s
               cutoff_high = 10, cutoff_low = 0   [cycles/m], optional
    [budget]   travel = 1.0, tyre_load = 1.0      multiples of passive RMS
               force_rms = 10000                  [N], optional
               acceleration = 1.0                 unweighted RMS zs'', x passive, optional
               we = 1.0                           ISO 2631-1 We-weighted RMS zs'', x passive, optional
    [sensor]   noise_rms = 0.0                    [m/s^2] per sample, optional
    [bound]    information = "output"             or "state" (ideal full state)
    [sweep]    sample_periods = [...], delays = [...]   [s], optional

Unknown sections and unknown keys of the shared sections (``vehicle``,
``network``, ``road``) are ignored, so another tool's problem file (for
example a design problem with ``[network] h, tau_m, tau_M``) can be passed
as it is; unknown keys of ``[budget]``, ``[sensor]``, ``[bound]`` and
``[sweep]`` are errors.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from .. import _validate as v
from ..vehicle import quarter_car

__all__ = ["BoundProblem", "load_problem", "load_bound_problem", "problem_from_dict"]

_VEHICLE_FIELDS = ("sprung_mass", "unsprung_mass", "suspension_stiffness", "suspension_damping",
                   "tyre_stiffness", "tyre_damping", "travel_limit")


@dataclass(frozen=True)
class BoundProblem:
    """Everything :func:`netsus.bound.bound` needs (SI units).

    Parameters
    ----------
    sample_period : sensor period h [s] (paper: 0.02)
    delay_min, delay_max : network delay interval [tau_m, tau_M] [s] (paper: 0.01, 0.05)
    controller_rate : controller frequency [Hz] (paper: 400)
    road_class, speed : ISO 8608 class and vehicle speed [m/s]
    cutoff_high, cutoff_low : road-velocity band limits [cycles/m]
    budget_travel, budget_tyre : RMS suspension travel / dynamic tyre load
        allowed, as multiples of the passive RMS (default 1.0)
    budget_force_rms : RMS actuator force allowed [N] (default 10 kN, far above
        what the optimum uses; it keeps the problem well posed)
    budget_acceleration : unweighted RMS zs'' allowed to the Wk-optimal
        controller, multiple of passive (default None: no limit)
    budget_we : ISO 2631-1 We-weighted RMS zs'' allowed, multiple of passive (default None: no limit
        and no We branch in the model, :func:`netsus.bound.model.augmented_model`); it keeps the Wk
        objective from moving body acceleration into 1-4 Hz, where the pitch weighting We is large
    sensor_noise_rms : accelerometer noise per sample [m/s^2] (default 0)
    information : "output" (the accelerometer) or "state" (ideal, every state)
    """

    vehicle_parameters: dict = field(default_factory=dict)
    parameter_set: str = "viadero2022"
    sample_period: float = 0.02
    delay_min: float = 0.01
    delay_max: float = 0.05
    controller_rate: float = 400.0
    road_class: str = "B"
    speed: float = 20.0
    cutoff_high: float = 10.0
    cutoff_low: float = 0.0
    budget_travel: float = 1.0
    budget_tyre: float = 1.0
    budget_force_rms: float = 1e4
    budget_acceleration: float | None = None
    budget_we: float | None = None
    sensor_noise_rms: float = 0.0
    information: str = "output"
    sweep_sample_periods: tuple | None = None
    sweep_delays: tuple | None = None
    source: str = ""

    def __post_init__(self) -> None:
        s = object.__setattr__
        s(self, "sample_period", v.positive("network.sample_period", self.sample_period, "s"))
        s(self, "delay_min", v.nonnegative("network.delay (minimum)", self.delay_min, "s"))
        s(self, "delay_max", v.nonnegative("network.delay (maximum)", self.delay_max, "s"))
        if self.delay_max < self.delay_min:
            raise ValueError(f"network delay interval [{self.delay_min:g}, {self.delay_max:g}] s "
                             "is empty: the maximum must be >= the minimum")
        s(self, "controller_rate", v.positive("network.controller_rate", self.controller_rate, "Hz"))
        if self.sample_period * self.controller_rate < 1 - 1e-9:
            raise ValueError(f"network.sample_period = {self.sample_period:g} s is shorter than the "
                             f"controller period {1 / self.controller_rate:g} s")
        rc = str(self.road_class).strip().upper()
        if rc not in "ABCDEFGH" or len(rc) != 1:
            raise ValueError(f"road.class = {self.road_class!r} is not an ISO 8608 class; allowed: A..H")
        s(self, "road_class", rc)
        s(self, "speed", v.positive("road.speed", self.speed, "m/s"))
        s(self, "cutoff_high", v.positive("road.cutoff_high", self.cutoff_high, "cycles/m"))
        s(self, "cutoff_low", v.nonnegative("road.cutoff_low", self.cutoff_low, "cycles/m"))
        s(self, "budget_travel", v.positive("budget.travel", self.budget_travel, "x passive"))
        s(self, "budget_tyre", v.positive("budget.tyre_load", self.budget_tyre, "x passive"))
        s(self, "budget_force_rms", v.positive("budget.force_rms", self.budget_force_rms, "N"))
        if self.budget_acceleration is not None:
            s(self, "budget_acceleration",
              v.positive("budget.acceleration", self.budget_acceleration, "x passive"))
        if self.budget_we is not None:
            s(self, "budget_we", v.positive("budget.we", self.budget_we, "x passive"))
        s(self, "sensor_noise_rms", v.nonnegative("sensor.noise_rms", self.sensor_noise_rms, "m/s^2"))
        if self.information not in ("output", "state"):
            raise ValueError(f"bound.information = {self.information!r}; allowed: 'output', 'state'")
        for name in ("sweep_sample_periods", "sweep_delays"):
            val = getattr(self, name)
            if val is not None:
                s(self, name, _float_list(f"sweep.{name[6:]}", val, positive=name == "sweep_sample_periods"))

    # -- derived -----------------------------------------------------------------------
    @property
    def controller_period(self) -> float:
        return 1.0 / self.controller_rate

    @property
    def ticks_per_sample(self) -> int:
        """``N = round(h / T)`` (h is quantised to a whole number of controller periods)."""
        return max(1, int(round(self.sample_period * self.controller_rate)))

    def delay_ticks(self, delay: float) -> int:
        """``d = ceil(tau / T)``: a 400 Hz controller first uses a sample at the next tick."""
        return int(math.ceil(delay * self.controller_rate - 1e-9))

    def vehicle(self):
        return quarter_car(self.parameter_set, **self.vehicle_parameters)

    def with_network(self, sample_period: float, delay: float) -> "BoundProblem":
        """Copy with one sensor period and a constant delay."""
        return replace(self, sample_period=sample_period, delay_min=delay, delay_max=delay)


def _float_list(name, val, positive=False) -> tuple:
    if isinstance(val, (int, float)):
        val = [val]
    try:
        out = tuple(v.positive(name, x, "s") if positive else v.nonnegative(name, x, "s") for x in val)
    except TypeError:
        raise ValueError(f"{name} must be a list of numbers (in s); got {val!r}") from None
    if not out:
        raise ValueError(f"{name} must not be empty")
    return out


def _pick(section: dict, names: tuple, where: str):
    found = [n for n in names if n in section]
    if len(found) > 1:
        raise ValueError(f"[{where}] gives both {found[0]!r} and {found[1]!r}; give one")
    return section[found[0]] if found else None


def _check_keys(section: dict, allowed: set, where: str) -> None:
    bad = sorted(set(section) - allowed)
    if bad:
        raise ValueError(f"unknown key(s) {bad} in [{where}]; allowed: {sorted(allowed)}")


def problem_from_dict(data: dict, source: str = "") -> BoundProblem:
    """Build a :class:`BoundProblem` from the parsed TOML tables (see module docstring)."""
    if not isinstance(data, dict):
        raise ValueError("the problem must be a table of sections")
    kw: dict = {"source": source}
    veh = data.get("vehicle", {}) or {}
    if "parameter_set" in veh:
        kw["parameter_set"] = str(veh["parameter_set"])
    kw["vehicle_parameters"] = {k: veh[k] for k in _VEHICLE_FIELDS if k in veh}

    net = data.get("network", {}) or {}
    h = _pick(net, ("sample_period", "h"), "network")
    if h is not None:
        kw["sample_period"] = h
    delay = net.get("delay")
    tau_m = _pick(net, ("tau_m", "delay_min"), "network")
    tau_M = _pick(net, ("tau_M", "delay_max"), "network")
    if delay is not None and (tau_m is not None or tau_M is not None):
        raise ValueError("[network] gives both 'delay' and 'tau_m'/'tau_M'; give one")
    if delay is not None:
        if isinstance(delay, (list, tuple)):
            if len(delay) != 2:
                raise ValueError(f"network.delay must be a number or [min, max] (in s); got {delay!r}")
            tau_m, tau_M = delay
        else:
            tau_m = tau_M = delay
    if tau_m is not None or tau_M is not None:
        tau_m = tau_M if tau_m is None else tau_m
        tau_M = tau_m if tau_M is None else tau_M
        kw["delay_min"], kw["delay_max"] = tau_m, tau_M
    rate = _pick(net, ("controller_rate",), "network")
    if rate is not None:
        kw["controller_rate"] = rate

    road = data.get("road", {}) or {}
    rc = _pick(road, ("class", "road_class"), "road")
    if rc is not None:
        kw["road_class"] = rc
    for key in ("speed", "cutoff_high", "cutoff_low"):
        if key in road:
            kw[key] = road[key]

    bud = data.get("budget", {}) or {}
    _check_keys(bud, {"travel", "tyre_load", "force_rms", "acceleration", "we"}, "budget")
    for key, name in (("travel", "budget_travel"), ("tyre_load", "budget_tyre"),
                      ("force_rms", "budget_force_rms"), ("acceleration", "budget_acceleration"),
                      ("we", "budget_we")):
        if key in bud:
            kw[name] = bud[key]

    sen = data.get("sensor", {}) or {}
    _check_keys(sen, {"noise_rms"}, "sensor")
    if "noise_rms" in sen:
        kw["sensor_noise_rms"] = sen["noise_rms"]

    bnd = data.get("bound", {}) or {}
    _check_keys(bnd, {"information"}, "bound")
    if "information" in bnd:
        kw["information"] = bnd["information"]

    sw = data.get("sweep", {}) or {}
    _check_keys(sw, {"sample_periods", "delays"}, "sweep")
    if "sample_periods" in sw:
        kw["sweep_sample_periods"] = sw["sample_periods"]
    if "delays" in sw:
        kw["sweep_delays"] = sw["delays"]
    return BoundProblem(**kw)


def load_problem(path) -> BoundProblem:
    """Read a bound problem from a TOML file (see module docstring)."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"problem file {str(p)!r} does not exist")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{p}: not valid TOML: {exc}") from None
    return problem_from_dict(data, source=str(p))


#: alias used by :mod:`netsus.reproduce`
load_bound_problem = load_problem

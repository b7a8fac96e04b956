"""Input checks and the time grid shared by the simulators.

:func:`netsus.sim.simulate` (quarter car, compiled kernel),
:func:`netsus.sim.full_car.simulate_full_car` and
:func:`netsus.sim.reference.simulate_loop` take the same run options and lay
out the same grids: controller ticks t_n = n Tc (Tc = 1 / controller_rate),
sensor samples every h = ticks_per_sample Tc, and the output grid of
``substeps`` plant steps per tick, dt = Tc / substeps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["DELAY_READINGS", "check_run_options", "TickGrid", "tick_grid", "road_on_grid", "all_finite"]

# how eta(t) of the delayed controller-state term is read -> the kernel's code
DELAY_READINGS = {"packet": 0, "subinterval": 1}


def check_run_options(duration, controller_rate, substeps, delay_reading, rho_resolution):
    """Validate the run options; return ``(duration [s], controller_rate [Hz], substeps as int)``."""
    duration = v.positive("duration", duration, "s")
    controller_rate = v.positive("controller_rate", controller_rate, "Hz")
    if int(substeps) != substeps or substeps < 1:
        raise ValueError(f"substeps = {substeps!r} must be an integer >= 1")
    if delay_reading not in DELAY_READINGS:
        raise ValueError(f"delay_reading = {delay_reading!r} unknown; allowed: {sorted(DELAY_READINGS)}")
    v.positive("rho_resolution", rho_resolution, "(dimensionless)")
    return duration, controller_rate, int(substeps)


@dataclass(frozen=True)
class TickGrid:
    """Controller ticks, sensor samples and the output grid of one run (all times in s)."""
    controller_period: float    # Tc
    sample_period: float        # h
    ticks_per_sample: int       # h / Tc
    substeps: int
    n_ticks: int                # ticks t_n = n Tc, n = 0 .. n_ticks - 1, covering [0, duration)
    n_samples: int              # sensor samples l h within the ticks
    dt: float                   # Tc / substeps
    n_steps: int                # n_ticks substeps
    t: np.ndarray               # output grid, n_steps + 1 points

    @property
    def t_tick(self) -> np.ndarray:
        return np.arange(self.n_ticks) * self.controller_period


def _times(n: int, dt: float) -> np.ndarray:
    """j dt for j = 0 .. n-1 [s] (the same values as ``np.arange(n) * dt``, one array)."""
    t = np.arange(n, dtype=float)
    t *= dt
    return t


def tick_grid(duration: float, controller_rate: float, substeps: int, sample_period: float) -> TickGrid:
    """The grids of a run; raises if h is not a whole multiple of the controller period."""
    Tc = 1.0 / controller_rate
    tps = v.integer_ratio("sample_period (h)", sample_period, "the controller period", Tc)
    n_ticks = int(np.ceil(duration / Tc - 1e-9))
    dt = Tc / substeps
    n_steps = n_ticks * substeps
    return TickGrid(controller_period=Tc, sample_period=sample_period, ticks_per_sample=tps,
                    substeps=substeps, n_ticks=n_ticks, n_samples=(n_ticks - 1) // tps + 1, dt=dt,
                    n_steps=n_steps, t=_times(n_steps + 1, dt))


def all_finite(a: np.ndarray) -> bool:
    """True if every entry of ``a`` is finite. A finite sum proves it (NaN and inf propagate
    through the sum); only a sum that overflows needs the element-wise check: one pass over a
    long array and no temporary, instead of two."""
    with np.errstate(over="ignore", invalid="ignore"):
        total = np.add.reduce(a, axis=None)
    return bool(np.isfinite(total) or np.all(np.isfinite(a)))


def road_on_grid(road, grid: TickGrid, extend: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(zr [m] on ``grid.t``, w [m/s] = its slope on each step): the road linear between grid points.

    With ``extend`` w has one more entry, the last slope repeated (the value the results report
    at the last grid point); ``w[:-1]`` is then the slope array itself.
    """
    zr = np.asarray(road.elevation(grid.t), dtype=float)
    if zr.shape != grid.t.shape or not all_finite(zr):
        raise ValueError("road.elevation(t) must return finite heights [m], one per time point")
    n = zr.size - 1
    w = np.empty(n + 1 if extend else n)
    np.subtract(zr[1:], zr[:-1], out=w[:n])
    w[:n] /= grid.dt
    if extend:
        w[n] = w[n - 1]
    return zr, w

"""The non-linear full car advanced one controller tick at a time, for the Python tick loop.

:func:`netsus.sim.kernel.run_loops` integrates the full car inside its compiled loop around DOFCs. A
controller that is not a fixed linear system (the time-stamped receiver, :mod:`netsus.control.timestamped`)
runs in the interpreted loop of :func:`netsus.sim.node_loop.run_full_car_node_loop`, which calls the two
compiled functions of this module once per tick: the same model (:func:`netsus.vehicle.full_car._rhs_work`,
:func:`~netsus.vehicle.full_car._write_outputs`), the same road (linear between grid points), the same
integrators and the same left-limit accelerometer sample as the kernel, so a DOFC run through the Python
loop reproduces the kernel's (``tests/full_car/test_full_car_node_loop.py``, to 1e-9).

The step is written out here rather than shared with the kernel: as a function called from the kernel's
loop (inlined or not) it made the compiled full car 20-25 % slower (measured in session 17, 20 runs of the
60 s benchmark road of ``bench/run.py``: best 20.1 ms against 24.4 ms inlined and 26.1 ms called).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..vehicle.full_car import _rhs_work, _write_outputs
from .kernel import CONTRACT

__all__ = ["full_car_tick", "full_car_accelerations", "full_car_final_outputs"]


@njit(cache=True, error_model="numpy", fastmath=CONTRACT)
def full_car_tick(plant_mode, x, uf, zr, first, n_sub, dt, p_full, OUT, X):
    """Advance ``x`` (in place) over ``n_sub`` grid steps from grid point ``first`` with the forces ``uf``
    (4, [N]) held: ``plant_mode`` 1 classical RK4, 2 Kutta's three-stage third-order method (Hairer,
    Norsett & Wanner, *Solving ODEs I*, Table 1.1); ``zr`` (n_steps + 1, 4) [m] linear over each step.
    Writes the states after each step to ``X[first + 1 ..]`` and the outputs at each step's start to
    ``OUT[first ..]`` (the kernel's layout, :data:`netsus.vehicle.full_car.OUT_WIDTH`)."""
    nx = x.shape[0]
    k1, k2, k3, k4, xs = np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx)
    zr0, zrm, zr1, zrd = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    work = np.empty(12)
    inv_dt = 1.0 / dt
    for s in range(n_sub):
        i0 = first + s
        for j in range(4):
            zr0[j] = zr[i0, j]
            zr1[j] = zr[i0 + 1, j]
            zrm[j] = 0.5 * (zr0[j] + zr1[j])
            zrd[j] = (zr1[j] - zr0[j]) * inv_dt
        _rhs_work(x, uf, zr0, zrd, p_full, k1, work)
        _write_outputs(x, uf, k1, work, p_full, OUT, i0)
        for i in range(nx):
            xs[i] = x[i] + 0.5 * dt * k1[i]
        _rhs_work(xs, uf, zrm, zrd, p_full, k2, work)
        if plant_mode == 2:
            for i in range(nx):
                xs[i] = x[i] - dt * k1[i] + 2.0 * dt * k2[i]
            _rhs_work(xs, uf, zr1, zrd, p_full, k3, work)
            for i in range(nx):
                x[i] += dt / 6.0 * (k1[i] + 4.0 * k2[i] + k3[i])
        else:
            for i in range(nx):
                xs[i] = x[i] + 0.5 * dt * k2[i]
            _rhs_work(xs, uf, zrm, zrd, p_full, k3, work)
            for i in range(nx):
                xs[i] = x[i] + dt * k3[i]
            _rhs_work(xs, uf, zr1, zrd, p_full, k4, work)
            for i in range(nx):
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        for i in range(nx):
            X[i0 + 1, i] = x[i]


@njit(cache=True, error_model="numpy", fastmath=CONTRACT)
def full_car_accelerations(x, uf_prev, zr, i0, dt, p_full):
    """The four accelerometers' readings [m/s^2] at grid point ``i0``: the vertical body acceleration above
    each wheel (FL, FR, RL, RR) with the previous tick's forces ``uf_prev`` (the left limit, as the kernel)
    and the road rate of the step that ends at ``i0``."""
    zr0, zrd = np.empty(4), np.empty(4)
    inv_dt = 1.0 / dt
    for j in range(4):
        zr0[j] = zr[i0, j]
        zrd[j] = (zr[i0, j] - zr[i0 - 1, j]) * inv_dt if i0 > 0 else 0.0
    dx = np.empty(x.shape[0])
    work = np.empty(12)
    _rhs_work(x, uf_prev, zr0, zrd, p_full, dx, work)
    out = np.empty(4)
    for c in range(4):
        out[c] = dx[7] - p_full[12 + c] * dx[8] + p_full[16 + c] * dx[9]
    return out


@njit(cache=True, error_model="numpy", fastmath=CONTRACT)
def full_car_final_outputs(x, uf, zr, p_full, OUT):
    """The outputs at the last grid point (road rate taken as zero, as the kernel)."""
    i0 = OUT.shape[0] - 1
    zr0, zrd = np.empty(4), np.zeros(4)
    for j in range(4):
        zr0[j] = zr[i0, j]
    dx = np.empty(x.shape[0])
    work = np.empty(12)
    _rhs_work(x, uf, zr0, zrd, p_full, dx, work)
    _write_outputs(x, uf, dx, work, p_full, OUT, i0)

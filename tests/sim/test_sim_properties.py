"""Properties of both simulators against independent computations.

* passive response vs scipy.signal.lsim on a finer grid (zr piecewise linear => w piecewise constant);
* closed loop: plant states vs scipy.integrate.solve_ivp (rtol 1e-10) with u_f held per tick,
  the sensor samples as the left limit y(l h^-), and the controller output vs solve_ivp of eq. (8);
* triggers: periodic rate 1, forced transmissions keep every gap <= h_M / max_interval;
* channel: no reordering, FIFO delays within [tau_m, tau_M], application within one tick;
* tyre load and deflection against hand calculations (constant force, road offset).
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from _simhelpers import RampHoldRoad, skyhook
from netsus.control import ControllerMatrices, DOFController
from netsus.faults import Constant
from netsus.network import (DynamicTrigger, IntegralTrigger, Network, PeriodicTrigger, RelativeTrigger,
                            TraceDelay, UniformDelay)
from netsus.sim import simulate
from netsus.sim.reference import simulate_reference

IMPLEMENTATIONS = {"kernel": simulate, "reference": simulate_reference}
impl = pytest.mark.parametrize("sim", list(IMPLEMENTATIONS.values()), ids=list(IMPLEMENTATIONS))


@impl
def test_passive_response_matches_lsim_on_a_finer_grid(sim, vehicle, road):
    r = sim(vehicle, road, 2.0)
    assert np.all(r.force == 0)
    fine = 8
    dt = r.t[1] - r.t[0]
    t_fine = np.arange((r.t.size - 1) * fine + 1) * (dt / fine)
    w_fine = np.append(np.repeat(r.w[:-1], fine), r.w[-1])   # the road velocity, constant per grid step
    sys = scipy.signal.StateSpace(vehicle.A, vehicle.B1, np.eye(4), np.zeros((4, 1)))
    _, _, x_fine = scipy.signal.lsim(sys, w_fine, t_fine, X0=np.zeros(4), interp=False)
    x_ref = x_fine[::fine]
    scale = np.max(np.abs(x_ref), axis=0)
    np.testing.assert_allclose(r.x, x_ref, rtol=1e-8, atol=1e-9 * scale.max())
    # and the road velocity is the slope of the road between grid points
    np.testing.assert_allclose(r.w[:-1], np.diff(road.elevation(r.t)) / dt, rtol=1e-12)


@impl
def test_closed_loop_matches_solve_ivp(sim, vehicle, road):
    """Plant, sensor and controller of one closed-loop run, integrated independently (RK, rtol 1e-10)."""
    ctrl = skyhook()
    r = sim(vehicle, road, 1.0, controller=ctrl, trigger=RelativeTrigger(),
            network=Network(delay=UniformDelay(0.0, 0.06), seed=3))
    A, B, B1 = vehicle.A, vehicle.B[:, 0], vehicle.B1[:, 0]
    x = np.zeros(4)
    X = [x]
    for i in range(r.t.size - 1):
        uf, w = r.force[i], r.w[i]          # u_f held over the tick, w over the step
        sol = scipy.integrate.solve_ivp(lambda t, s: A @ s + B * uf + B1 * w, (r.t[i], r.t[i + 1]), x,
                                        method="DOP853", rtol=1e-10, atol=1e-14)
        x = sol.y[:, -1]
        X.append(x)
    X = np.array(X)
    np.testing.assert_allclose(r.x, X, rtol=1e-7, atol=1e-8 * np.max(np.abs(X)))
    # the sample is the left limit at l h: C1 x(l h) + D1 u_f on the tick before
    substeps = int(round(r.controller_period / (r.t[1] - r.t[0])))
    grid_index = np.round(r.sample_time / (r.t[1] - r.t[0])).astype(int)
    uf_before = np.where(grid_index > 0, r.force[np.maximum(grid_index - substeps, 0)], 0.0)
    y_left = X[grid_index] @ vehicle.C1[0] + vehicle.D1[0, 0] * uf_before
    np.testing.assert_allclose(r.sample_value, y_left, rtol=1e-6, atol=1e-7 * np.max(np.abs(y_left)))
    # the controller: x_c' = A x_c + B y~ with y~ held per tick, u = C x_c (eq. 8)
    m = ctrl.at()
    tick = np.arange(0, r.t.size - 1, substeps)
    xc, u_ivp = np.zeros(1), []
    for n in tick:
        u_ivp.append(float(m.C[0] @ xc + m.D[0, 0] * r.held_measurement[n]))
        yh = r.held_measurement[n]
        sol = scipy.integrate.solve_ivp(lambda t, s: m.A @ s + m.B[:, 0] * yh, (0.0, r.controller_period), xc,
                                        method="DOP853", rtol=1e-11, atol=1e-15)
        xc = sol.y[:, -1]
    u_ivp = np.array(u_ivp)
    np.testing.assert_allclose(r.control[tick], u_ivp, rtol=1e-7, atol=1e-8 * np.max(np.abs(u_ivp)))


@impl
def test_periodic_trigger_sends_every_sample(sim, vehicle, road):
    r = sim(vehicle, road, 2.0, controller=skyhook(), trigger=PeriodicTrigger())
    assert r.transmission_rate == 1.0
    assert r.sent.size == 100          # samples at 0, 0.02, ..., 1.98 s


@impl
@pytest.mark.parametrize("trigger,limit", [
    (IntegralTrigger(max_interval=0.2), 0.2),
    (IntegralTrigger(max_interval=0.05, window="sliding", rhs="current"), 0.05),  # not a multiple of h
    (IntegralTrigger(epsilon=0.9, max_interval=1.0, rhs="held"), 1.0),
    (RelativeTrigger(epsilon=0.9, max_interval=0.1), 0.1),
    (DynamicTrigger(epsilon=0.9, max_interval=0.3), 0.3),
], ids=["integral-0.2", "integral-0.05-sliding", "integral-1.0-held", "relative", "dynamic"])
def test_no_gap_between_transmissions_exceeds_the_maximum(sim, trigger, limit, vehicle, road):
    r = sim(vehicle, road, 4.0, controller=skyhook(), trigger=trigger)
    times = r.sample_time[r.sent]
    assert times[0] == 0.0
    gaps = np.diff(np.append(times, r.sample_time[-1]))
    assert gaps.max() <= limit + 1e-12
    assert r.transmission_rate < 1.0          # the trigger does skip samples


@impl
@pytest.mark.parametrize("reorder", ["fifo", "drop_stale"])
def test_channel_never_reorders(sim, reorder, vehicle, road):
    tau_m, tau_M = 0.005, 0.065
    net = Network(delay=UniformDelay(tau_m, tau_M), reorder=reorder, loss_probability=0.1, seed=9)
    r = sim(vehicle, road, 4.0, controller=skyhook(), trigger=RelativeTrigger(), network=net)
    applied = ~np.isnan(r.applied_time)
    idx = np.flatnonzero(applied)
    assert idx.size > 20
    assert np.all(np.diff(idx) > 0)
    assert np.all(np.diff(r.applied_time[idx]) >= 0)
    assert not np.any(applied & (r.lost | ~r.sent | r.stale))
    # the held measurement is always the value of the newest applied packet
    Tc = r.controller_period
    substeps = int(round(Tc / (r.t[1] - r.t[0])))
    for n, t in enumerate(r.t[:-1:substeps]):
        done = idx[r.applied_time[idx] <= t + 1e-12]
        expect = r.sample_value[done[-1]] if done.size else 0.0
        assert r.held_measurement[n * substeps] == expect
    delivered = r.sent & ~r.lost & ~r.stale & np.isfinite(r.arrival_time)
    delay = r.arrival_time[delivered] - r.sample_time[delivered]
    assert np.all(delay >= tau_m - 1e-12) and np.all(delay <= tau_M + 1e-12)
    wait = r.applied_time[idx] - r.arrival_time[idx]
    assert np.all(wait >= -1e-12) and np.all(wait < Tc + 1e-12)
    if reorder == "fifo":
        assert not r.stale.any()
        assert np.all(np.diff(r.arrival_time[delivered]) >= 0)
    else:
        assert r.stale.any()


def _frozen_hold_network(n_samples):
    """Sample 0 arrives at once; every later packet is still travelling at the end of the run."""
    return Network(delay=TraceDelay((0.0,) + (1e6,) * (n_samples - 1)))


def _constant_force_controller(gain):
    """u = D y~ with no dynamics: with y~ frozen at y_0 the force is constant, F = D y_0."""
    return DOFController((ControllerMatrices(A=[[-1.0]], B=[[0.0]], C=[[0.0]], D=[[gain]]),), name="constant")


@impl
def test_static_equilibrium_with_a_constant_force(sim, vehicle):
    """x0 = [F/ks, 0, 0, 0] is an equilibrium under a constant force F: nothing moves, tyre load static."""
    ms, ks = vehicle.sprung_mass, vehicle.suspension_stiffness
    d0 = 0.012
    # y_0 = C1 x0 = -ks d0 / ms, and u = -ms y_0 = ks d0
    r = sim(vehicle, RampHoldRoad(offset=0.0), 1.0, controller=_constant_force_controller(-ms),
            network=_frozen_hold_network(50), x0=[d0, 0.0, 0.0, 0.0])
    F = ks * d0
    np.testing.assert_allclose(r.force, F, rtol=1e-12)
    np.testing.assert_allclose(r.x, np.tile([d0, 0, 0, 0], (r.t.size, 1)), atol=1e-12)
    np.testing.assert_allclose(r.tyre_load, (vehicle.sprung_mass + vehicle.unsprung_mass) * 9.80665,
                               rtol=1e-12)
    np.testing.assert_allclose(r.sprung_acceleration, 0.0, atol=1e-9)


@impl
@pytest.mark.parametrize("rho", [1.0, 0.4])
def test_constant_force_gives_deflection_F_over_ks(sim, rho, vehicle):
    """From x0 = [d0, 0, 0, 0] a force u = 2 ks d0 (times rho, eq. 3) settles at x1 = rho u / ks, x2 = 0."""
    ms, ks = vehicle.sprung_mass, vehicle.suspension_stiffness
    d0 = 0.005
    r = sim(vehicle, RampHoldRoad(offset=0.0), 5.0, controller=_constant_force_controller(-2 * ms),
            network=_frozen_hold_network(250), fault=Constant(rho), x0=[d0, 0.0, 0.0, 0.0])
    F = rho * 2 * ks * d0
    np.testing.assert_allclose(r.force, F, rtol=1e-12)
    end = r.x[-1]
    assert end[0] == pytest.approx(F / ks, rel=1e-6)          # ms: -ks x1 + F = 0
    assert abs(end[1]) < 1e-6 * F / ks                          # mu: ks x1 - kt x2 - F = 0 -> x2 = 0
    assert np.max(np.abs(end[2:])) < 1e-6
    assert r.tyre_load[-1] == pytest.approx(vehicle.static_tyre_load, rel=1e-9)
    # during the transient the force is taken by the tyre: the load really changes
    assert np.max(np.abs(r.dynamic_tyre_load)) > 10.0


@impl
@pytest.mark.parametrize("active", [False, True], ids=["passive", "skyhook"])
def test_road_offset_gives_zero_steady_deflection(sim, active, vehicle):
    road = RampHoldRoad(offset=0.05, t0=0.2, t1=0.3)
    r = sim(vehicle, road, 8.0, controller=skyhook() if active else None, trigger=RelativeTrigger())
    assert r.zr[-1] == 0.05
    assert np.max(np.abs(r.x[:, 0])) > 1e-3                     # the ramp does deflect the suspension
    assert abs(r.x[-1, 0]) < 1e-6 * 0.05 and abs(r.x[-1, 1]) < 1e-6 * 0.05
    assert r.tyre_load[-1] == pytest.approx(vehicle.static_tyre_load, rel=1e-7)
    # during the ramp w = 0.5 m/s; the tyre-damping part of the load is ct (w - x4)
    on_ramp = (r.t > 0.2) & (r.t < 0.3 - 1e-9)
    np.testing.assert_allclose(r.w[on_ramp], 0.5, rtol=1e-9)
    hand = vehicle.static_tyre_load - vehicle.tyre_stiffness * r.x[:, 1] \
        + vehicle.tyre_damping * (r.w - r.x[:, 3])
    np.testing.assert_allclose(r.tyre_load, hand, rtol=1e-12)


@impl
def test_sprung_acceleration_is_the_newton_balance(sim, vehicle, road):
    """zs'' = (-ks x1 - cs (x3 - x4) + u_f) / ms at every grid point (eq. 1)."""
    r = sim(vehicle, road, 1.0, controller=skyhook())
    ms, ks, cs = vehicle.sprung_mass, vehicle.suspension_stiffness, vehicle.suspension_damping
    hand = (-ks * r.x[:, 0] - cs * (r.x[:, 2] - r.x[:, 3]) + r.force) / ms
    np.testing.assert_allclose(r.sprung_acceleration, hand, rtol=1e-10, atol=1e-12)

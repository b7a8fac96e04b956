"""Benchmark: networked quarter car, simulated seconds per wall-clock second.

Scenario (the paper's network, Table II): quarter car of Table I, integral
trigger (eps^2 = 0.1, h_M = 1 s), h = 20 ms, random delay UniformDelay(10 ms,
50 ms), controller at 400 Hz with 4 plant substeps, and the lead's simple
stable DOFC (leaky-integrator "skyhook": x_c' = -pi x_c + y~, u = -1500 x_c),
on a bump-plus-sine road.

Four implementations of the same loop, in the same process:

* ``compiled``: :func:`netsus.sim.simulate` (numba kernel), after a warm-up call;
  the first-call time in this process (numba cache load, or compile if the
  cache is cold) and the compile time from scratch (a fresh interpreter with
  an empty numba cache directory) are reported separately;
* ``interpreted``: the same kernel code run by the interpreter (``compiled=False``);
* ``reference``: the event-driven reference :func:`netsus.sim.reference.simulate_reference`;
* ``solve_ivp``: the reference's sensor / trigger / channel / controller nodes
  with the plant integrated by ``scipy.integrate.solve_ivp`` (RK45,
  rtol 1e-8) between controller ticks (split at the plant substeps, where the
  road velocity changes) instead of the exact discretisation.

Slow implementations run a shorter simulated time; every factor is simulated
seconds / wall second, so they compare directly. Nothing is asserted.

Run: ``.venv/bin/python bench/bench_quarter_car.py [duration_s]``.
"""
from __future__ import annotations

import sys
import time

import numpy as np
import scipy.integrate

from netsus.control import ControllerMatrices, DOFController
from netsus.network import IntegralTrigger, Network, UniformDelay
from netsus.sim import simulate
from netsus.sim.reference import ExactPlant, simulate_loop, simulate_reference
from netsus.vehicle import quarter_car

__all__ = ["run"]


class BenchRoad:
    """Raised-cosine bumps (4 cm, every 5 s) on a 1 cm, 1.3 Hz sine [m]."""

    def elevation(self, t):
        """The same values as :meth:`elevation_naive`, with the cosine only where a bump is."""
        t = np.asarray(t, dtype=float)
        z = 0.01 * np.sin(2 * np.pi * 1.3 * t)
        s = np.mod(t, 5.0)
        on = np.flatnonzero((s > 0.5) & (s < 0.75))
        s_on = (s[on] - 0.5) / 0.25
        z[on] = 0.02 * (1 - np.cos(2 * np.pi * s_on)) + z[on]
        return z

    def elevation_naive(self, t):
        t = np.asarray(t, dtype=float)
        s = (np.mod(t, 5.0) - 0.5) / 0.25
        bump = np.where((s > 0) & (s < 1), 0.02 * (1 - np.cos(2 * np.pi * s)), 0.0)
        return bump + 0.01 * np.sin(2 * np.pi * 1.3 * t)


class IvpPlant(ExactPlant):
    """The quarter car (eq. 2) integrated by solve_ivp (RK45) over each substep, u_f and w held."""

    rtol, atol = 1e-8, 1e-12

    def advance(self, t0, u_f, w_steps):
        A, B, B1 = self.vehicle.A, self.vehicle.B[:, 0], self.vehicle.B1[:, 0]
        out = []
        for k, w in enumerate(w_steps):
            f = B * u_f + B1 * w
            sol = scipy.integrate.solve_ivp(lambda t, x: A @ x + f, (t0 + k * self.dt, t0 + (k + 1) * self.dt),
                                            self.x, method="RK45", rtol=self.rtol, atol=self.atol)
            self.x = sol.y[:, -1].copy()
            out.append(self.x.copy())
        return out


def _setup():
    ctrl = DOFController((ControllerMatrices(A=[[-2 * np.pi * 0.5]], B=[[1.0]], C=[[-1500.0]]),), name="skyhook")
    kw = dict(controller=ctrl, network=Network(delay=UniformDelay(0.010, 0.050), seed=1),
              trigger=IntegralTrigger(epsilon=0.1 ** 0.5, max_interval=1.0))
    return quarter_car(), BenchRoad(), kw


def _timed(fn, *a, repeat=1, **kw):
    """Best wall time of ``repeat`` calls and the last result. Each call's result is released before
    the next call, as a Monte-Carlo loop that keeps only metrics does (a caller that keeps every
    result pays page faults on fresh memory instead: ``bench/page_faults.py``, docs/scale.md)."""
    best, out = np.inf, None
    for _ in range(repeat):
        out = None
        t0 = time.perf_counter()
        out = fn(*a, **kw)
        best = min(best, time.perf_counter() - t0)
    return best, out


_COMPILE_PROBE = r"""
import time
import bench_quarter_car as b
from netsus.sim import simulate
vehicle, road, kw = b._setup()
t0 = time.perf_counter(); simulate(vehicle, road, 0.5, **kw); t1 = time.perf_counter()
simulate(vehicle, road, 0.5, **kw); t2 = time.perf_counter()
print(repr((t1 - t0) - (t2 - t1)))
"""


def _fresh_compile_seconds() -> float:
    """Compile time of the kernel from scratch: first-call minus warm-call time of a short run
    in a fresh interpreter whose numba cache directory is empty (the shared cache is untouched)."""
    import os
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [os.path.dirname(os.path.abspath(__file__)),
                                                          env.get("PYTHONPATH")]))
        out = subprocess.run([sys.executable, "-c", _COMPILE_PROBE], env=env, capture_output=True,
                             text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def _kernel_seconds(vehicle, road, duration, kw) -> float:
    """Best of three wall times of the compiled part alone inside ``simulate``:
    ``kernel.run_quarter_car`` (the tick loop ``run_loops`` and the sub-step fill-in)."""
    from netsus.sim import kernel

    orig, spent = kernel.run_quarter_car, []

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        out = orig(*args, **kwargs)
        spent.append(time.perf_counter() - t0)
        return out

    kernel.run_quarter_car = timed
    try:
        for _ in range(3):
            simulate(vehicle, road, duration, **kw)
    finally:
        kernel.run_quarter_car = orig
    return min(spent)


def _road_seconds(road, t) -> float:
    """Best of three wall times of the bench road's own evaluation on the simulation grid."""
    return min(_timed(road.elevation, t)[0] for _ in range(3))


def run(duration: float = 200.0) -> dict:
    """Benchmark the four implementations; return realtime factors (simulated s per wall s)."""
    vehicle, road, kw = _setup()
    # compiled: first call (numba cache load or compile), then warm runs
    first_call, _ = _timed(simulate, vehicle, road, 0.5, **kw)
    compile_s = _fresh_compile_seconds()
    t_comp, r_comp = _timed(simulate, vehicle, road, duration, repeat=3, **kw)
    t_kernel = _kernel_seconds(vehicle, road, duration, kw)
    t_road = _road_seconds(road, r_comp.t)
    kw1 = dict(kw, substeps=1)
    t_comp1, _ = _timed(simulate, vehicle, road, duration, repeat=3, **kw1)
    t_kernel1 = _kernel_seconds(vehicle, road, duration, kw1)
    d_interp, d_ref, d_ivp = duration / 20.0, duration / 20.0, duration / 100.0
    t_interp, _ = _timed(simulate, vehicle, road, d_interp, compiled=False, **kw)
    t_ref, r_ref = _timed(simulate_reference, vehicle, road, d_ref, **kw)
    t_ivp, r_ivp = _timed(simulate_loop, vehicle, road, d_ivp, plant_factory=IvpPlant, **kw)
    # accuracy context: solve_ivp and reference against the compiled kernel on the common span
    n_ivp, n_ref = r_ivp.t.size, r_ref.t.size
    scale = np.max(np.abs(r_comp.x[:n_ref]), axis=0)
    err_ivp = float(np.max(np.abs(r_ivp.x - r_comp.x[:n_ivp]) / scale))
    err_ref = float(np.max(np.abs(r_ref.x - r_comp.x[:n_ref]) / scale))
    f_comp, f_interp = duration / t_comp, d_interp / t_interp
    f_ref, f_ivp = d_ref / t_ref, d_ivp / t_ivp
    return {
        "quarter_car_realtime_factor": f_comp,
        "quarter_car_vs_solve_ivp": f_comp / f_ivp,
        "quarter_car_vs_reference": f_comp / f_ref,
        "quarter_car_vs_interpreted": f_comp / f_interp,
        "compile_seconds": compile_s,
        "first_call_seconds": first_call,
        "realtime_factor_compiled": f_comp,
        "realtime_factor_kernel_only": duration / t_kernel,
        "road_evaluation_seconds": t_road,
        "realtime_factor_excluding_road": duration / max(t_comp - t_road, 1e-12),
        "realtime_factor_compiled_substeps1": duration / t_comp1,
        "realtime_factor_kernel_only_substeps1": duration / t_kernel1,
        "realtime_factor_interpreted": f_interp,
        "realtime_factor_reference": f_ref,
        "realtime_factor_solve_ivp": f_ivp,
        "simulated_seconds": {"compiled": duration, "interpreted": d_interp, "reference": d_ref,
                              "solve_ivp": d_ivp},
        "wall_seconds": {"compiled": t_comp, "interpreted": t_interp, "reference": t_ref, "solve_ivp": t_ivp},
        "max_state_error_vs_compiled": {"reference": err_ref, "solve_ivp": err_ivp},
        "transmission_rate": r_comp.transmission_rate,
    }


def _print_table(res: dict) -> None:
    rows = [("compiled (numba)", "compiled"), ("interpreted kernel", "interpreted"),
            ("reference (event-driven)", "reference"), ("solve_ivp RK45 loop", "solve_ivp")]
    print(f"{'implementation':26s} {'sim s':>8s} {'wall s':>9s} {'sim s / wall s':>15s} {'compiled is x faster':>21s}")
    for label, key in rows:
        f = res[f"realtime_factor_{key}"]
        print(f"{label:26s} {res['simulated_seconds'][key]:8.1f} {res['wall_seconds'][key]:9.3f} {f:15.1f} "
              f"{res['realtime_factor_compiled'] / f:21.1f}")
    print(f"compiled part alone (run_quarter_car: tick loop + sub-step fill): "
          f"{res['realtime_factor_kernel_only']:.0f} x real time; with substeps=1 "
          f"(400 Hz output grid): simulate {res['realtime_factor_compiled_substeps1']:.0f} x, kernel "
          f"{res['realtime_factor_kernel_only_substeps1']:.0f} x")
    print(f"of which the road's own evaluation on the grid: {res['road_evaluation_seconds'] * 1e3:.2f} ms; "
          f"simulate without it: {res['realtime_factor_excluding_road']:.0f} x real time")
    print(f"first call of simulate (numba cache load or compile): {res['first_call_seconds']:.3f} s")
    print(f"compile the kernel from scratch (empty numba cache):  {res['compile_seconds']:.3f} s")
    print(f"max relative state error vs compiled: reference {res['max_state_error_vs_compiled']['reference']:.1e}, "
          f"solve_ivp {res['max_state_error_vs_compiled']['solve_ivp']:.1e}; "
          f"transmission rate {res['transmission_rate']:.3f}")


if __name__ == "__main__":
    _print_table(run(float(sys.argv[1]) if len(sys.argv) > 1 else 200.0))

"""The single benchmark entry point: ``python bench/run.py [--json FILE] [--quick]``.

Measures (nothing is asserted; speed is reported as numbers and ratios):

* ``full_vehicle_realtime_factor``: simulated s / wall s of the full car
  (:func:`netsus.sim.full_car.simulate_full_car`) with four integral-trigger
  loops (eps^2 = 0.1, h_M = 1 s), random delays UniformDelay(0.01, 0.05) s,
  the demo controller ``netsus.control.examples.demo_skyhook()`` in every
  corner, the default integrator (RK3 at 1.6 kHz), on an ISO 8608 class B
  road at 20 m/s for 60 s, after a warm-up
  call; best of 3 (1 with --quick). ``full_vehicle_breakdown`` splits one
  run's wall time by function (cProfile cumulative times).
* ``montecarlo_1000x20s_seconds``: wall time of 1,000 runs of 20 s of that
  full car (one case) through :func:`netsus.montecarlo.run_montecarlo` on 2
  worker processes, including pool start-up and the per-run metrics. With
  --quick 100 runs are timed and the time is scaled by 10
  (``montecarlo_extrapolated`` says so).
* ``sweep_scaling_1_to_2``: wall(1 worker) / wall(2 workers) of the same
  simulation-only sweep (demo controller, 24 points x 300 s of quarter car;
  --quick 8 x 120 s; best of 2) on a Dask LocalCluster; cluster start-up and the
  workers' warm-up (imports, numba cache load) are excluded, the point files
  and the final table included. 2.0 would be perfect scaling.
* collected from the other bench modules if importable (else null):
  ``quarter_car_realtime_factor`` and ``quarter_car_vs_solve_ivp``
  (bench/bench_quarter_car.py ``run()``), ``design_seconds``
  (bench/bench_design.py ``run()``).

The machine's load average at the start is recorded (``load_average``):
other processes on a shared machine slow every number down.
"""
from __future__ import annotations

import os

# the targets are per core: one BLAS/OpenMP thread per process (numpy, scipy, Clarabel), set before
# numpy loads, so that a per-core figure uses one core and the 2-process figures two (unless the
# caller set these variables)
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import importlib
import inspect
import sys
import tempfile
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
KEYS = ("quarter_car_realtime_factor", "quarter_car_vs_solve_ivp", "full_vehicle_realtime_factor",
        "montecarlo_1000x20s_seconds", "sweep_scaling_1_to_2", "design_seconds")


# --------------------------------------------------------------------------- full car
def _full_car_setup(duration: float, seed: int = 1):
    from netsus.control.examples import demo_skyhook
    from netsus.network import IntegralTrigger, Network, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.vehicle.full_car import full_car

    road = ISO8608Road("B", speed=20.0, duration=duration, seed=seed)
    kw = dict(controller=demo_skyhook(), network=Network(0.02, UniformDelay(0.01, 0.05), seed=seed),
              trigger=IntegralTrigger(epsilon=0.1 ** 0.5, max_interval=1.0))
    return full_car(), road, kw


def bench_full_vehicle(quick: bool) -> dict:
    import cProfile
    import pstats

    from netsus.sim.full_car import simulate_full_car

    duration = 60.0
    veh, road, kw = _full_car_setup(duration)
    simulate_full_car(veh, road, 1.0, **kw)  # warm-up: numba cache load / compile
    best = float("inf")
    r = None
    for _ in range(1 if quick else 3):
        r = None  # released before the next run (as bench_quarter_car._timed)
        t0 = time.perf_counter()
        r = simulate_full_car(veh, road, duration, **kw)
        best = min(best, time.perf_counter() - t0)
    prof = cProfile.Profile()
    prof.enable()
    r = simulate_full_car(veh, road, duration, **kw)
    r.metrics()
    prof.disable()
    st = pstats.Stats(prof)
    parts = {"kernel with outputs (run_loops)": "run_loops", "road (TrackPair.elevations)": "elevations",
             "controller tables (expm)": "_controller_tables",
             "metrics (summarise_full_car)": "summarise_full_car"}
    cum = {}
    for (_, _, fname), (_, _, _, ct, _) in st.stats.items():
        for label, fn in parts.items():
            if fname == fn:
                cum[label] = cum.get(label, 0.0) + ct
    total = sum(v[3] for k, v in st.stats.items() if k[2] == "simulate_full_car") + cum.get(
        "metrics (summarise_full_car)", 0.0)
    return {"full_vehicle_realtime_factor": duration / best, "full_vehicle_wall_seconds": best,
            "full_vehicle_simulated_seconds": duration, "full_vehicle_transmission_rate": r.transmission_rate,
            "full_vehicle_breakdown_seconds": {**cum, "total (simulate + metrics, profiled)": total}}


# --------------------------------------------------------------------------- Monte Carlo
def montecarlo_scenario(duration: float = 20.0):
    from netsus.scenario import scenario_from_dict

    return scenario_from_dict({
        "scenario": {"name": "bench full car", "duration": duration, "seed": 1},
        "vehicle": {"model": "full_car"},
        "road": {"kind": "iso8608", "class": "B", "speed": 20.0},
        "network": {"sample_period": 0.02, "tau_min": 0.01, "tau_max": 0.05},
        "cases": [{"name": "IET demo", "controller": "demo",
                   "trigger": {"kind": "integral", "epsilon2": 0.1, "max_interval": 1.0}}],
    })


def bench_montecarlo(quick: bool) -> dict:
    from netsus.montecarlo import run_montecarlo

    runs = 100 if quick else 1000
    sc = montecarlo_scenario(20.0)
    t0 = time.perf_counter()
    res = run_montecarlo(sc, runs, jobs=2)
    wall = time.perf_counter() - t0
    return {"montecarlo_1000x20s_seconds": wall * 1000 / runs, "montecarlo_runs_measured": runs,
            "montecarlo_measured_seconds": wall, "montecarlo_extrapolated": runs != 1000,
            "montecarlo_seconds_per_run_per_worker": 2 * wall / runs,
            "montecarlo_chunk_size": res.info["chunk_size"]}


# --------------------------------------------------------------------------- sweep scaling
def sweep_spec(points: int, duration: float):
    from netsus.sweep import sweep_from_dict

    eps = [round(0.02 + 0.2 * i / points, 4) for i in range(points // 2)]
    return sweep_from_dict({
        "sweep": {"name": "bench sweep", "controller": "demo"},
        "simulation": {"duration": duration, "seed": 1, "road": {"kind": "iso8608", "class": "B", "speed": 20.0}},
        "grid": {"sample_period": [0.01, 0.02], "epsilon_squared": eps}})


def bench_sweep(quick: bool) -> dict:
    from distributed import Client, LocalCluster

    from netsus.sweep import run_sweep
    from netsus.sweep.point import warm_worker

    points, duration = (8, 120.0) if quick else (24, 300.0)
    spec = sweep_spec(points, duration)
    walls = {}
    for n in (1, 2):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0") as cl, \
                Client(cl) as client, tempfile.TemporaryDirectory() as tmp:
            client.run(warm_worker)  # worker start-up (imports, numba cache load) is not timed
            walls[n] = float("inf")
            for rep in range(2):  # best of 2, each into a fresh folder (nothing skipped)
                t0 = time.perf_counter()
                res = run_sweep(spec, Path(tmp) / f"r{rep}", client=client, figures=False)
                walls[n] = min(walls[n], time.perf_counter() - t0)
                if len(res.computed) != len(spec.points):
                    raise RuntimeError(f"sweep bench: {len(res.computed)} of {len(spec.points)} points computed")
    return {"sweep_scaling_1_to_2": walls[1] / walls[2], "sweep_wall_seconds_1_worker": walls[1],
            "sweep_wall_seconds_2_workers": walls[2], "sweep_points": len(spec.points),
            "sweep_simulated_seconds_per_point": duration}


# --------------------------------------------------------------------------- other modules
def _call_module(name: str, quick: bool):
    sys.path.insert(0, str(HERE))
    try:
        mod = importlib.import_module(name)
    except ImportError as exc:
        return None, f"{name} not importable: {exc}"
    finally:
        sys.path.pop(0)
    fn = getattr(mod, "run", None)
    if not callable(fn):
        return None, f"{name} has no run()"
    kw = {}
    params = inspect.signature(fn).parameters
    if quick and "quick" in params:
        kw["quick"] = True
    elif quick and "duration" in params:
        kw["duration"] = 20.0
    try:
        return fn(**kw), None
    except Exception:  # noqa: BLE001 - a failing module is reported, the others still run
        return None, f"{name}.run() failed: {traceback.format_exc(limit=3).strip().splitlines()[-1]}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", default=None, help="write the results to this JSON file (atomically)")
    ap.add_argument("--quick", action="store_true", help="scaled-down runs (extrapolated where said)")
    ap.add_argument("--only", default=None, help="comma list of parts: quarter_car, design, full, montecarlo, sweep")
    args = ap.parse_args(argv)
    parts = set((args.only or "quarter_car,design,full,montecarlo,sweep").split(","))
    res: dict = {k: None for k in KEYS}
    res.update({"quick": args.quick, "load_average": list(os.getloadavg()), "cpu_count": os.cpu_count(),
                "errors": {}})
    from netsus import __version__

    res["netsus_version"] = __version__
    t_all = time.perf_counter()
    if "quarter_car" in parts:
        out, err = _call_module("bench_quarter_car", args.quick)
        if out:
            res["quarter_car_realtime_factor"] = out.get("quarter_car_realtime_factor")
            res["quarter_car_vs_solve_ivp"] = out.get("quarter_car_vs_solve_ivp")
            res["quarter_car"] = out
        if err:
            res["errors"]["quarter_car"] = err
    if "design" in parts:
        out, err = _call_module("bench_design", args.quick)
        if out:
            res["design_seconds"] = out.get("design_seconds") if isinstance(out, dict) else out
            res["design"] = out
        if err:
            res["errors"]["design"] = err
    for key, fn in (("full", bench_full_vehicle), ("montecarlo", bench_montecarlo), ("sweep", bench_sweep)):
        if key in parts:
            try:
                res.update(fn(args.quick))
            except Exception:  # noqa: BLE001
                res["errors"][key] = traceback.format_exc(limit=4).strip().splitlines()[-1]
    res["bench_wall_seconds"] = time.perf_counter() - t_all
    _print(res)
    if args.json:
        from netsus._io import atomic_write_json

        atomic_write_json(args.json, res, strict=True)
        print(f"written {args.json}")
    return 0


def _print(res: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    notes = {"quarter_car_realtime_factor": "simulated s / wall s (bench_quarter_car)",
             "quarter_car_vs_solve_ivp": "compiled kernel vs solve_ivp loop (bench_quarter_car)",
             "full_vehicle_realtime_factor": "full car, 4 IET loops, ISO B 60 s, after warm-up",
             "montecarlo_1000x20s_seconds": ("wall s, 2 processes" + (
                 f" (extrapolated from {res.get('montecarlo_runs_measured')} runs)"
                 if res.get("montecarlo_extrapolated") else "")),
             "sweep_scaling_1_to_2": "wall(1 worker) / wall(2 workers), ideal 2",
             "design_seconds": "bench_design"}
    t = Table(title=f"netsus bench{' (quick)' if res['quick'] else ''}; load average {res['load_average'][0]:.2f}, "
                    f"{res['cpu_count']} CPUs")
    t.add_column("key")
    t.add_column("value", justify="right")
    t.add_column("what")
    for k in KEYS:
        v = res.get(k)
        t.add_row(k, "null" if v is None else (f"{v:.4g}" if isinstance(v, (int, float)) else str(v)[:40]), notes[k])
    Console().print(t)
    bd = res.get("full_vehicle_breakdown_seconds")
    if bd:
        print("full car, one 60 s run, wall time by part (cProfile, inflated by profiling):")
        for k, v in bd.items():
            print(f"  {k:40s} {v:7.3f} s")
    for k, e in res["errors"].items():
        print(f"  {k}: {e}")


if __name__ == "__main__":
    sys.exit(main())

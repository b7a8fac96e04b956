"""Speed of the Python tick loop (netsus.sim.node_loop) against the compiled kernel, in one process.

    python bench/bench_node_loop.py [--duration 60] [--repeat 3]

Three runs of the paper network (h 20 ms, delays uniform on 10-50 ms, integral trigger, ISO 8608
class B at 20 m/s, 400 Hz controller, 1.6 kHz plant grid), best of ``--repeat`` each:

* ``compiled``: ``netsus.sim.simulate`` with the certified paper-network controller (order 6);
* ``node_loop_dofc``: the same controller in the Python loop (``netsus.estimation.simulate_estimated``
  with the frozen estimate 1, which reproduces the compiled run to 1e-9);
* ``node_loop_timestamped``: the time-stamped LQG receiver (``netsus.control.timestamped``);

and two of the non-linear full car (Goka 650 buggy, four corner loops, the same road on both tracks):

* ``full_car_compiled``: ``netsus.sim.full_car.simulate_full_car`` with the DOFC at every corner;
* ``full_car_node_loop_timestamped``: the receiver at every corner, which runs in the Python loop
  (``netsus.sim.node_loop.run_full_car_node_loop``).

Reports simulated s / wall s of each and the ratios to the compiled run (nothing is asserted).
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run(duration: float = 60.0, repeat: int = 3) -> dict:
    from netsus.bound import load_problem as load_bound
    from netsus.control import DOFController
    from netsus.control.timestamped import TimeStampedLQG, simulate_timestamped
    from netsus.design import load_problem
    from netsus.estimation import simulate_estimated
    from netsus.network import IntegralTrigger, Network, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate
    from netsus.sim.full_car import simulate_full_car
    from netsus.vehicle.full_car import full_car

    p = load_problem(ROOT / "examples/paper/problem.toml")
    ctrl = DOFController.load(ROOT / "examples/sound/paper_direct/paper_direct_mean_design_certified.json")
    bp = load_bound(ROOT / "examples/bound/paper_network.toml")
    ts = TimeStampedLQG.from_bound(bp, filter_effectiveness=0.8, silence=0.316)
    road = ISO8608Road(road_class="B", speed=20.0, duration=duration, seed=11)
    net = Network(sample_period=0.02, delay=UniformDelay(0.01, 0.05), seed=4)
    trig = IntegralTrigger()
    fc = full_car()
    runs = {
        "compiled": lambda: simulate(p.plant, road, duration, controller=ctrl, network=net, trigger=trig),
        "node_loop_dofc": lambda: simulate_estimated(p.plant, road, duration, controller=ctrl, network=net,
                                                     trigger=trig),
        "node_loop_timestamped": lambda: simulate_timestamped(ts, bp.vehicle(), road, duration, network=net,
                                                              trigger=trig),
        "full_car_compiled": lambda: simulate_full_car(fc, road, duration, controller=ctrl, network=net,
                                                       trigger=trig),
        "full_car_node_loop_timestamped": lambda: simulate_full_car(fc, road, duration, controller=ts,
                                                                    network=net, trigger=trig),
    }
    runs["compiled"]()                       # numba compilation or cache load
    simulate_full_car(fc, road, 1.0, controller=ts, network=net, trigger=trig)   # the per-tick helpers too
    wall = {k: _best(fn, repeat) for k, fn in runs.items()}
    out = {f"{k}_realtime_factor": duration / w for k, w in wall.items()}
    out.update({f"{k}_wall_seconds": w for k, w in wall.items()})
    out["compiled_over_node_loop_dofc"] = wall["node_loop_dofc"] / wall["compiled"]
    out["compiled_over_node_loop_timestamped"] = wall["node_loop_timestamped"] / wall["compiled"]
    out["timestamped_over_dofc_in_the_loop"] = wall["node_loop_timestamped"] / wall["node_loop_dofc"]
    out["full_car_compiled_over_node_loop_timestamped"] = (wall["full_car_node_loop_timestamped"]
                                                           / wall["full_car_compiled"])
    out["full_car_over_quarter_car_node_loop_timestamped"] = (wall["full_car_node_loop_timestamped"]
                                                              / wall["node_loop_timestamped"])
    out["simulated_seconds"] = duration
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="simulated time per run [s]")
    ap.add_argument("--repeat", type=int, default=3, help="runs per variant (best is kept)")
    a = ap.parse_args(argv)
    print(json.dumps(run(a.duration, a.repeat), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

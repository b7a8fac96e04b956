"""Page faults and wall time per run of the two simulators (no asserts; prints a table).

The bench scenarios of ``bench_quarter_car.py`` (200 s) and ``run.py`` (full car, 60 s): a warm-up
call, then six runs, each with its minor page faults (``resource.getrusage``: first writes to
fresh memory) and its wall time, in three ways of using the results: ``drop`` (each result
released before the next run, as a Monte-Carlo loop that keeps metrics), ``keep-previous`` (the
previous result alive during the next run) and ``keep-all`` (every result kept).
docs/scale.md, "Memory, the road, and what the kernels cost now".
Run: ``.venv/bin/python bench/page_faults.py`` (about 10 s).
"""
import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_quarter_car  # noqa: E402
import run as bench_run  # noqa: E402
from netsus.sim import simulate  # noqa: E402
from netsus.sim.full_car import simulate_full_car  # noqa: E402


def _faults() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def measure(fn, *args, mode: str, runs: int = 6, **kw):
    fn(*args[:2], 1.0, **kw)  # warm-up (numba cache load)
    rows, kept, prev = [], [], None
    for _ in range(runs):
        f0, t0 = _faults(), time.perf_counter()
        res = fn(*args, **kw)
        rows.append((_faults() - f0, time.perf_counter() - t0))
        if mode == "keep-previous":
            prev = res
        elif mode == "keep-all":
            kept.append(res)
        del res
    return rows


if __name__ == "__main__":
    vq, rq, kq = bench_quarter_car._setup()
    vf, rf, kf = bench_run._full_car_setup(60.0)
    for mode in ("drop", "keep-previous", "keep-all"):
        for name, rows in (("quarter car 200 s", measure(simulate, vq, rq, 200.0, mode=mode, **kq)),
                           ("full car 60 s", measure(simulate_full_car, vf, rf, 60.0, mode=mode, **kf))):
            print(f"{mode:13s} {name:18s} faults {[f for f, _ in rows]}, ms {[round(1e3 * s, 1) for _, s in rows]}")

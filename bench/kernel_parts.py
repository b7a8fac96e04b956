"""Where the full-car kernel's time goes: compiled variants of ``run_loops`` with one part removed.

Each variant is ``netsus.sim.kernel.run_loops`` compiled again from its own source with one
text substitution (the same numba flags), and all run on the same inputs (the benchmark's
60 s full car, ``bench/run.py``) in the same process, interleaved, best of ``--repeat``. The
cost of a part is the time of the kernel minus the time without it. Removing a part changes
what the rest does (no sensor samples: no packets), except in ``replay sends``, which replaces
the trigger decision by the decisions the kernel made, so that its states are identical:
the difference is what the decisions cost. A negative part is a variant that does more (RK4).
Nothing is asserted on time.

Run: ``.venv/bin/python bench/kernel_parts.py [--repeat N]``.
"""
from __future__ import annotations

import argparse
import inspect
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import _full_car_setup  # noqa: E402

import netsus.sim.full_car as sim_full_car  # noqa: E402
from netsus.sim import kernel  # noqa: E402

TRIGGER_START = "                kind = int(trig[c, 0])\n"
TRIGGER_END = "                sent[c, l] = s\n"


@numba.njit(inline="always")
def _rhs_trivial(x, u, zr, zr_dot, p, out, work):
    """A stand-in right-hand side of the same shape (14 outputs), almost no work."""
    for k in range(14):
        out[k] = 0.001 * x[k] + zr[0]


def _kernel_inputs():
    """The arguments ``simulate_full_car`` passes to the kernel in the benchmark's run."""
    veh, road, kw = _full_car_setup(60.0)
    seen = {}
    compiled = kernel.run_loops

    def capture(*args):
        seen["args"] = args
        return compiled(*args)

    kernel.run_loops = capture
    try:
        sim_full_car.simulate_full_car(veh, road, 60.0, **kw)
    finally:
        kernel.run_loops = compiled
    return seen["args"]


def _variant(source: str, subs=(), **names):
    for old, new in subs:
        if old not in source:
            raise RuntimeError(f"bench/kernel_parts.py is out of date with run_loops: {old.strip()[:60]!r} not found")
        source = source.replace(old, new)
    scope = dict(kernel.__dict__)
    scope.update(names)
    exec(compile(source, "<run_loops variant>", "exec"), scope)
    return numba.njit(error_model="numpy", fastmath=kernel.CONTRACT)(scope["run_loops"])


def variants(args) -> dict:
    source = inspect.getsource(kernel.run_loops.py_func).split("\n", 1)[1]  # without the decorator
    i0, i1 = source.index(TRIGGER_START), source.index(TRIGGER_END)
    sent = kernel.run_loops(*args)[5].copy()
    outputs = ("                _write_outputs(x, uf, k1, work, p_full, OUT, i0)\n", "")
    states = ("            for i in range(nx):\n                X[i0 + 1, i] = x[i]\n", "")
    return {
        "kernel": _variant(source),
        "no output rows": _variant(source, [outputs]),
        "no output rows, no state rows": _variant(source, [outputs, states]),
        "no sensor instants": _variant(source, [("        if n % ticks_per_sample == 0:\n",
                                                 "        if n % ticks_per_sample == 0 and n < 0:\n")]),
        "replay sends (no trigger work)": _variant(source, [(source[i0:i1], "                s = SENT[c, l]\n")],
                                                   SENT=sent),
        "no controller ticks": _variant(source, [("            if ctrl_on[c]:\n", "            if ctrl_on[c] and n < 0:\n")]),
        "trivial right-hand side": _variant(source, _rhs_work=_rhs_trivial),
        "RK4 instead of RK3 (one more stage)": _variant(source, [("if plant_mode == 2:", "if plant_mode == -2:")]),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    opts = ap.parse_args(argv)
    args = _kernel_inputs()
    fns = variants(args)
    X = args[-4]  # the kernel writes its states into this caller-allocated array
    ref = fns["kernel"](*args)[0].copy()
    same = {}
    for name, fn in fns.items():  # compiles each variant, and checks the replay
        X[:] = np.nan
        same[name] = bool(np.array_equal(fn(*args)[0], ref))
    best = {name: np.inf for name in fns}
    for _ in range(opts.repeat):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn(*args)
            best[name] = min(best[name], time.perf_counter() - t0)
    base = best["kernel"]
    n_steps = args[-4].shape[0] - 1
    print(f"full-car kernel, 60 s, {n_steps} RK3 steps: {1e3 * base:.2f} ms ({1e9 * base / n_steps:.0f} ns per step)")
    print(f"{'variant':34s} {'ms':>7s} {'part ms':>8s} {'share':>6s}  states as the kernel's")
    for name, t in best.items():
        part = base - t
        print(f"{name:34s} {1e3 * t:7.2f} {1e3 * part:8.2f} {100 * part / base:5.1f}%  {same[name]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``netsus bound PROBLEM.toml``: the limit any causal controller with the same information can reach."""
from __future__ import annotations

import json
import math
import sys


def register(sub) -> None:
    p = sub.add_parser(
        "bound", help="the best comfort any causal controller with the same network information can reach "
                      "(LQG limit with travel / tyre-load budgets)",
        description="Optimal H2/LQG bound for the sampled, delayed accelerometer on an ISO 8608 road: "
                    "RMS and ISO 2631 Wk-weighted body acceleration against passive, with the RMS "
                    "suspension travel and dynamic tyre load budgets (multiples of passive) handled by "
                    "Lagrange duality. The bound is taken at the minimum delay (valid for any delay in "
                    "the interval); the value at the maximum delay is achievable with a play-out buffer. "
                    "For delays uniform on the interval and independent per packet, 'random_delay' gives "
                    "the bound and the value a time-stamped Kalman filter achieves. See docs/bound.md.")
    p.add_argument("problem", help="problem TOML ([vehicle], [network], [road], [budget], optional [sweep])")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.add_argument("--sweep", action="store_true",
                   help="also sweep sensor period x delay (the problem's [sweep] lists, else defaults)")
    p.add_argument("--plot", metavar="PATH", default=None,
                   help="write the chart 'achievable comfort vs network quality' (implies --sweep)")
    p.add_argument("--csv", metavar="PATH", default=None, help="write the sweep table as CSV (implies --sweep)")
    p.add_argument("--check", type=int, metavar="RUNS", default=0,
                   help="Monte Carlo check of the bound's own controller with RUNS runs of 20 s")
    p.add_argument("--seed", type=int, default=0, help="seed of the Monte Carlo check (default 0)")
    p.set_defaults(func=run)


def _finite(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


def _write_csv_atomic(df, path) -> None:
    from pathlib import Path

    from .._io import atomic_commit

    p = Path(path)
    if not p.parent.exists():
        raise ValueError(f"output folder {str(p.parent)!r} does not exist")
    atomic_commit(p, lambda tmp: df.to_csv(tmp, index=False), make_parents=False)


def run(args) -> int:
    from ..bound import bound, bound_sweep, load_problem, plot_bound_sweep, simulate_closed_loop

    if args.check < 0:
        raise ValueError(f"--check = {args.check} is not allowed: it must be >= 0 runs")
    problem = load_problem(args.problem)
    result = bound(problem)
    out = result.to_dict()
    if args.check:
        s = result.settings
        mc = simulate_closed_loop(result.tick.model, result.controller, T=problem.controller_period,
                                  N=s["ticks_per_sample"], d=problem.delay_ticks(problem.delay_min),
                                  runs=args.check, sensor_noise_rms=problem.sensor_noise_rms,
                                  seed=args.seed)
        att = result.dual["wk"]["min"]["attained"]
        keys = {"acc": "rms", "wk": "wk", "travel": "travel_rms", "tyre": "tyre_rms", "force": "force_rms"}
        out["monte_carlo"] = {
            "runs": mc.runs, "duration_s": mc.duration, "seed": args.seed,
            "rms": {keys[k]: math.sqrt(v) for k, v in mc.ms.items()},
            "covariance_rms": {keys[k]: att[keys[k]] for k in mc.ms},
            "stderr_rel_ms": {keys[k]: mc.stderr[k] / mc.ms[k] if mc.ms[k] > 0 else None for k in mc.ms},
        }
    df = None
    if args.sweep or args.plot or args.csv:
        df = bound_sweep(problem)
        out["sweep"] = df.to_dict(orient="records")
        if args.csv:
            _write_csv_atomic(df, args.csv)
        if args.plot:
            plot_bound_sweep(df, args.plot)
    if args.json:
        json.dump(_finite(out), sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    print(result.summary())
    if "monte_carlo" in out:
        m = out["monte_carlo"]
        print(f"Monte Carlo ({m['runs']} runs x {m['duration_s']:g} s): "
              + ", ".join(f"{k} {m['rms'][k]:.4g} (cov. {m['covariance_rms'][k]:.4g})" for k in m["rms"]))
    if df is not None:
        cols = ["sample_period_used", "delay_used", "improvement_wk_pct", "improvement_rms_pct"]
        print("sweep (improvement over passive, %):")
        print(df[cols].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
        if args.plot:
            print(f"chart written to {args.plot}")
        if args.csv:
            print(f"table written to {args.csv}")
    return 0

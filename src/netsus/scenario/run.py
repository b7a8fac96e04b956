"""Running a scenario: resolve controllers (designs cached by problem data), simulate, save.

Saved results (``out`` folder), each written atomically:

* ``timeseries/<case>.parquet`` and ``packets/<case>.parquet`` (pandas/pyarrow);
* ``metrics.json`` and ``metrics.csv`` (one row per case);
* ``controllers/<case>.json`` (the controller with its certificate, if any);
* ``manifest.json``: the scenario as read, the netsus version, seeds, and the
  design-cache keys, so that a run can be repeated exactly.
"""
from __future__ import annotations

import functools
import hashlib
import json
import operator
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from .. import __version__
from .._io import atomic_write_parquet, atomic_write_text
from .._progress import progress_bar
from ..control.controller import write_json_atomic
from ..control.files import load_controller
from .schema import CaseSpec, ControllerRef, Scenario

__all__ = ["resolve_controller", "run_scenario", "simulate_case", "design_cache_dir", "save_results"]


def design_cache_dir() -> Path:
    """Design cache folder: $NETSUS_CACHE_DIR, else ~/.cache/netsus/designs."""
    env = os.environ.get("NETSUS_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "netsus" / "designs"


@functools.lru_cache(maxsize=1)
def _design_code_digest() -> str:
    """SHA-256 of the sources that decide a design (design, bound, vehicle, metrics, control packages).

    Part of the cache key, so that a changed design code never serves a stale cached controller.
    """
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for pkg in ("design", "bound", "vehicle", "metrics", "control"):
        for f in sorted((root / pkg).rglob("*.py")):
            h.update(f.relative_to(root).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def _design_key(ref: ControllerRef) -> str:
    """Cache key: problem file bytes, method, FT flag, objective, netsus version and design-code digest."""
    h = hashlib.sha256()
    h.update(ref.path.read_bytes())
    h.update(json.dumps({"method": ref.method, "ft": ref.fault_tolerant, "objective": ref.objective,
                         "version": __version__, "code": _design_code_digest()}, sort_keys=True).encode())
    return h.hexdigest()[:24]


def design_cache_files(ref: ControllerRef, cache: Path | None = None) -> tuple[str, Path, Path]:
    """``(key, controller file, failure file)`` of a design reference in the cache folder."""
    cache = cache or design_cache_dir()
    key = _design_key(ref)
    return key, cache / f"{key}.json", cache / f"{key}.failed.json"


def resolve_controller(ref: ControllerRef, cache: Path | None = None):
    """Return ``(controller or None, info dict)`` for a case's controller reference.

    A design problem is solved once; the result (controller + certificate) is
    cached under its key, the SHA-256 of the problem file's bytes, the method,
    the fault-tolerance flag, the objective and the netsus version.
    """
    if ref.kind == "passive":
        return None, {"kind": "passive"}
    if ref.kind == "demo":
        from ..control.examples import demo_skyhook

        c = demo_skyhook()
        return c, {"kind": "demo", "name": c.name, "certified": False}
    if ref.kind == "file":
        c = load_controller(ref.path)
        return c, {"kind": "file", "path": str(ref.path), "name": c.name}
    from ..design import DesignError, design, load_problem

    key, f, failed = design_cache_files(ref, cache)
    if f.is_file():
        c = load_controller(f)
        return c, {"kind": "design", "cache_key": key, "cached": True, "method": ref.method,
                   "certificate": json.loads(f.read_text()).get("certificate")}
    if failed.is_file():  # a design that ended without a controller is not solved again
        msg = json.loads(failed.read_text()).get("message", "design failed")
        raise type_for(json.loads(failed.read_text()).get("error"))(f"{msg} (cached result of an earlier run, "
                                                                     f"key {key}; delete {failed} to retry)")
    problem = load_problem(ref.path)
    if not ref.fault_tolerant:
        problem = problem.non_fault_tolerant()
    if ref.objective is not None:
        problem = problem.replace(objective=ref.objective)
    try:
        res = design(problem, method=ref.method)
    except DesignError as exc:
        write_json_atomic(failed, {"error": type(exc).__name__, "message": str(exc), "method": ref.method,
                                   "problem": str(ref.path), "fault_tolerant": ref.fault_tolerant})
        raise
    cert = res.certificate.to_dict() if hasattr(res.certificate, "to_dict") else res.certificate
    d = res.controller.to_dict()
    d["certificate"] = cert
    write_json_atomic(f, d)
    return res.controller, {"kind": "design", "cache_key": key, "cached": False, "method": ref.method,
                            "certificate": cert}


def type_for(name: str | None):
    """The netsus design error class called ``name`` (DesignError if unknown)."""
    from .. import design as d

    cls = getattr(d, name or "", None)
    return cls if isinstance(cls, type) and issubclass(cls, d.DesignError) else d.DesignError


def simulate_case(scenario: Scenario, case_or_index, controller, *, vehicle=None):
    """Simulate one case of ``scenario`` with its (resolved) ``controller`` (None: passive).

    ``case_or_index``: a :class:`CaseSpec` or its index in ``scenario.cases``.
    The case's fault, else the scenario's, acts; road, network, duration and
    runtime options are the scenario's. ``vehicle``: the scenario's vehicle
    if already built (default: ``scenario.vehicle()``). Returns the
    simulator's result (:func:`netsus.sim.simulate` for the quarter car,
    :func:`netsus.sim.full_car.simulate_full_car` for the full car).
    """
    from ..sim import simulate

    case = case_or_index if isinstance(case_or_index, CaseSpec) else scenario.cases[operator.index(case_or_index)]
    fault = case.fault if case.fault is not None else scenario.fault
    veh = vehicle if vehicle is not None else scenario.vehicle()
    if scenario.vehicle_model == "full_car":
        from ..sim.full_car import simulate_full_car

        return simulate_full_car(veh, scenario.road, scenario.duration, controller=controller,
                                 network=scenario.network, trigger=case.trigger, fault=fault,
                                 label=case.name, **scenario.runtime)
    return simulate(veh, scenario.road, scenario.duration, controller=controller, network=scenario.network,
                    trigger=case.trigger, fault=fault, label=case.name, **scenario.runtime)


def run_scenario(scenario: Scenario, out=None, jobs: int = 1, progress: bool = False, cache: Path | None = None):
    """Run every case of ``scenario``; return ``(results, metrics, controller_info)``.

    ``jobs > 1`` runs cases in parallel processes. If ``out`` is given the
    results are saved there (see the module docstring).
    """
    if int(jobs) != jobs or jobs < 1:
        raise ValueError(f"jobs = {jobs!r} must be an integer >= 1")
    ctrl, info = {}, {}
    for case in scenario.cases:
        ctrl[case.name], info[case.name] = resolve_controller(case.controller, cache)
    n = len(scenario.cases)
    controllers = [ctrl[c.name] for c in scenario.cases]
    bar = progress_bar(progress, n, f"simulating {scenario.name}")
    results = {}
    if jobs == 1 or n == 1:
        for i, c in enumerate(controllers):
            r = simulate_case(scenario, i, c)
            results[r.label] = r
            bar.update(1)
    else:
        with ProcessPoolExecutor(max_workers=int(jobs)) as ex:
            for r in ex.map(simulate_case, [scenario] * n, range(n), controllers):
                results[r.label] = r
                bar.update(1)
    bar.close()
    metrics = {name: r.metrics(settle=scenario.settle) for name, r in results.items()}
    if out is not None:
        save_results(Path(out), scenario, results, metrics, ctrl, info)
    return results, metrics, info


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in name).strip("_").lower() or "case"


def save_results(out: Path, scenario: Scenario, results: dict, metrics: dict, ctrl: dict, info: dict) -> None:
    import pandas as pd

    out.mkdir(parents=True, exist_ok=True)
    for name, r in results.items():
        if scenario.output.get("timeseries", True):
            atomic_write_parquet(out / "timeseries" / f"{_slug(name)}.parquet", r.timeseries())
        if scenario.output.get("packets", True):
            atomic_write_parquet(out / "packets" / f"{_slug(name)}.parquet", r.packets)
        if ctrl.get(name) is not None:
            d = ctrl[name].to_dict()
            if info[name].get("certificate") is not None:
                d["certificate"] = info[name]["certificate"]
            write_json_atomic(out / "controllers" / f"{_slug(name)}.json", d)
    write_json_atomic(out / "metrics.json", metrics)
    atomic_write_text(out / "metrics.csv", pd.DataFrame(metrics).T.rename_axis("case").to_csv())
    manifest = {"netsus_version": __version__, "scenario_name": scenario.name,
                "scenario_file": None if scenario.source is None else str(scenario.source),
                "scenario": scenario.raw, "seed": scenario.seed, "network_seed": scenario.network.seed,
                "road": scenario.road.describe(), "fault": scenario.fault.describe(),
                "network": scenario.network.describe(), "runtime": scenario.runtime,
                "controllers": {k: {kk: vv for kk, vv in v.items() if kk != "certificate"} for k, v in info.items()}}
    write_json_atomic(out / "manifest.json", manifest)

"""``design(problem, method=...)``: one entry point, methods in a registry.

A method is a function ``f(problem) -> MethodOutput`` registered under a name::

    from netsus.design.registry import register_method, MethodOutput

    @register_method("sound")
    def design_sound(problem): ...
        return MethodOutput(controller=..., gamma=..., status="optimal", info={...})

A method living in ``netsus/design/<name>.py`` that registers itself on import needs no
other edit: :func:`design` imports ``netsus.design.<name>`` when ``<name>`` is not yet
registered. ``design`` then runs the independent checks (``analysis.analyze``) on the
controller and attaches the certificate.
"""
from __future__ import annotations

import importlib
import time
from dataclasses import dataclass, field
from typing import Callable

from ..control import DOFController
from .analysis import AnalysisReport, analyze
from .certificate import make_certificate
from .problem import DesignProblem

__all__ = ["MethodOutput", "DesignResult", "register_method", "available_methods", "design", "DEFAULT_METHOD"]

# "sound" is the default: it returns a controller only with a certificate that proves its
# guarantee (docs/design-sound.md); "paper" is the faithful rebuild, for reproduction.
DEFAULT_METHOD = "sound"

_METHODS: dict[str, Callable[[DesignProblem], "MethodOutput"]] = {}


@dataclass
class MethodOutput:
    """What a design method returns: the controller, its LMI level and plain-data details.

    ``info`` should hold ``build_seconds``, ``solve_seconds``, ``n_solves``, ``n_variables``,
    ``lmi_sizes`` and ``margins`` (the re-checked LMI margins) when they apply.
    """

    controller: DOFController
    gamma: float | None
    status: str
    info: dict = field(default_factory=dict)
    raw: object = None
    #: a method whose controller is not a DOFC (``[sound] route = "receiver"``) builds its own certificate
    #: (the DOFC checks of ``analysis.analyze`` do not apply to it)
    certificate: dict | None = None


@dataclass
class DesignResult:
    """Result of :func:`design`: the controller, gamma, the certificate (dict) and the analysis.

    ``controller`` is a DOFC, or a ``netsus.control.TimeStampedLQG`` for ``[sound] route = "receiver"``
    (then ``gamma`` and ``analysis`` are None: its certificate bounds an RMS, not an L2 gain).
    """

    controller: DOFController
    gamma: float | None
    status: str
    method: str
    certificate: dict
    analysis: AnalysisReport | None
    info: dict
    raw: object = None


def register_method(name: str):
    """Decorator registering a design method under ``name``."""
    def deco(func):
        _METHODS[name] = func
        return func
    return deco


def _lookup(name: str):
    if name not in _METHODS:
        try:
            importlib.import_module(f"{__package__}.{name}")
        except ModuleNotFoundError:
            pass
    if name not in _METHODS:
        raise ValueError(f"design method {name!r} is not known; available: {available_methods()}")
    return _METHODS[name]


def available_methods() -> list[str]:
    """Names of the registered methods (the built-in "paper" is always imported)."""
    importlib.import_module(f"{__package__}.paper")
    return sorted(_METHODS)


def design(problem: DesignProblem, method: str = DEFAULT_METHOD, *, certify: bool = True,
           simulate: Callable | None = None) -> DesignResult:
    """Design a controller for ``problem`` with ``method`` and certify it.

    ``certify=False`` skips the independent checks (the certificate then says so).
    Errors (infeasible, solver failure, failed re-check) raise a ``DesignError``
    (a ``ValueError``) with a one-line message; no controller is returned then.
    """
    func = _lookup(method)
    t0 = time.perf_counter()
    out = func(problem)
    info = dict(out.info)
    info.setdefault("design_seconds", time.perf_counter() - t0)
    info["status"] = out.status
    info["gamma"] = out.gamma
    if out.certificate is not None:                 # its own proof and exact checks (not a DOFC)
        cert = dict(out.certificate, status=out.status)
        cert.setdefault("time", {})["design_seconds"] = info["design_seconds"]
        return DesignResult(controller=out.controller, gamma=out.gamma, status=out.status, method=method,
                            certificate=cert, analysis=None, info=info, raw=out.raw)
    report = analyze(out.controller, problem, simulate=simulate, gamma=out.gamma) if certify else None
    cert = make_certificate(out.controller, problem, method=method, report=report, design_info=info)
    return DesignResult(controller=out.controller, gamma=out.gamma, status=out.status, method=method,
                        certificate=cert, analysis=report, info=info, raw=out.raw)
